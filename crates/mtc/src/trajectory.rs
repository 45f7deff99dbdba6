//! A planned motion: a jerk sequence held over periods of `Ts`, its sampled
//! states, and exact evaluation between them.

use serde::Serialize;

use super::dynamics::{integrate, velocity_range};
use super::State;

/// A piecewise-constant jerk profile and the states it passes through.
///
/// `jerk[k]` is held over `[k Ts, (k+1) Ts)`; `states[k]` is the state at
/// `k Ts`, so `states.len() == jerk.len() + 1`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trajectory {
    ts: f64,
    jerk: Vec<f64>,
    states: Vec<State>,
}

/// Extreme values of a trajectory, over its samples or over continuous time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Extremes {
    /// Smallest velocity, m/s.
    pub v_min: f64,
    /// Largest velocity, m/s.
    pub v_max: f64,
    /// Smallest acceleration, m/s².
    pub a_min: f64,
    /// Largest acceleration, m/s².
    pub a_max: f64,
    /// Largest jerk magnitude, m/s³.
    pub j_abs_max: f64,
}

impl Extremes {
    /// Largest velocity magnitude, m/s.
    pub fn v_abs_max(&self) -> f64 {
        self.v_max.max(-self.v_min)
    }
    /// Largest acceleration magnitude, m/s².
    pub fn a_abs_max(&self) -> f64 {
        self.a_max.max(-self.a_min)
    }
}

impl Trajectory {
    /// Simulates `jerk` from `start` exactly.
    pub fn from_jerk(start: State, jerk: Vec<f64>, ts: f64) -> Self {
        let mut states = Vec::with_capacity(jerk.len() + 1);
        states.push(start);
        let mut x = start;
        // A mapped slice iterator has an exact length: no capacity checks.
        states.extend(jerk.iter().map(|&j| {
            x = integrate(x, j, ts);
            x
        }));
        Self { ts, jerk, states }
    }

    /// A profile given by its sampled velocity and acceleration (a
    /// Python supervisor's, say), `v[k]` and `a[k]` at `k Ts`, from arc
    /// length `s0`: the jerk held over each period is the acceleration's
    /// difference quotient, and the arc length the exact integral of each
    /// period's state and jerk, as the planner's own. The velocities are
    /// kept as given. `v` and `a` have the same length, at least one.
    pub fn from_samples(s0: f64, v: &[f64], a: &[f64], ts: f64) -> Self {
        assert!(
            !v.is_empty() && v.len() == a.len(),
            "one v and a per sample"
        );
        let jerk: Vec<f64> = a.windows(2).map(|w| (w[1] - w[0]) / ts).collect();
        let mut s = s0;
        let mut states = Vec::with_capacity(v.len());
        for k in 0..v.len() {
            states.push(State::new(s, v[k], a[k]));
            if let Some(&j) = jerk.get(k) {
                s = integrate(states[k], j, ts).s;
            }
        }
        Self { ts, jerk, states }
    }

    /// The same motion started at arc length `s` (m): every state's arc
    /// length moved by `s − start().s`, nothing integrated again.
    pub fn moved_to(&self, s: f64) -> Self {
        let ds = s - self.states[0].s;
        let states = self
            .states
            .iter()
            .map(|x| State::new(x.s + ds, x.v, x.a))
            .collect();
        Self {
            ts: self.ts,
            jerk: self.jerk.clone(),
            states,
        }
    }

    /// Appends another trajectory that starts where this one ends.
    pub fn append(&mut self, other: Trajectory) {
        let mut x = *self.states.last().expect("a trajectory has a start");
        let ts = self.ts;
        self.states.extend(other.jerk.iter().map(|&j| {
            x = integrate(x, j, ts);
            x
        }));
        self.jerk.extend(other.jerk);
    }

    /// Sampling period, s.
    pub fn ts(&self) -> f64 {
        self.ts
    }
    /// Number of steps `kf`.
    pub fn steps(&self) -> usize {
        self.jerk.len()
    }
    /// Duration `kf Ts`, s.
    pub fn duration(&self) -> f64 {
        self.jerk.len() as f64 * self.ts
    }
    /// The jerk held over each step, m/s³.
    pub fn jerk(&self) -> &[f64] {
        &self.jerk
    }
    /// The state at each sample `k Ts`, `k = 0 ..= kf`.
    pub fn states(&self) -> &[State] {
        &self.states
    }
    /// The first state.
    pub fn start(&self) -> State {
        self.states[0]
    }
    /// The last state.
    pub fn end(&self) -> State {
        *self.states.last().expect("a trajectory has a start")
    }

    /// The exact state and jerk at time `t` (s). Before 0 it is the start;
    /// after the end the motion goes on with zero jerk from the last state.
    pub fn evaluate(&self, t: f64) -> (State, f64) {
        if t.is_nan() || t <= 0.0 {
            return (self.states[0], self.jerk.first().copied().unwrap_or(0.0));
        }
        let steps = self.jerk.len();
        let k = (t / self.ts).floor();
        if k >= steps as f64 {
            let end = self.end();
            return (integrate(end, 0.0, t - self.duration()), 0.0);
        }
        let k = k as usize;
        let j = self.jerk[k];
        (integrate(self.states[k], j, t - k as f64 * self.ts), j)
    }

    /// Extremes at the samples only (what the LP constrains).
    pub fn sampled_extremes(&self) -> Extremes {
        let mut e = Extremes {
            v_min: f64::INFINITY,
            v_max: f64::NEG_INFINITY,
            a_min: f64::INFINITY,
            a_max: f64::NEG_INFINITY,
            j_abs_max: 0.0,
        };
        for x in &self.states {
            e.v_min = e.v_min.min(x.v);
            e.v_max = e.v_max.max(x.v);
            e.a_min = e.a_min.min(x.a);
            e.a_max = e.a_max.max(x.a);
        }
        for j in &self.jerk {
            e.j_abs_max = e.j_abs_max.max(j.abs());
        }
        e
    }

    /// Extremes over continuous time: the velocity's interior peaks where
    /// the acceleration crosses zero inside a period are included. The
    /// acceleration is linear in each period, so its extremes are sampled.
    pub fn continuous_extremes(&self) -> Extremes {
        let mut e = self.sampled_extremes();
        for (k, &j) in self.jerk.iter().enumerate() {
            let (lo, hi) = velocity_range(self.states[k], j, self.ts);
            e.v_min = e.v_min.min(lo);
            e.v_max = e.v_max.max(hi);
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluate_hits_samples_and_extrapolates_with_zero_jerk() {
        let traj = Trajectory::from_jerk(State::at_rest(0.0), vec![1.0, 0.0, -1.0], 0.5);
        for (k, x) in traj.states().iter().enumerate() {
            let (y, _) = traj.evaluate(k as f64 * 0.5);
            assert!((y.s - x.s).abs() < 1e-15 && (y.v - x.v).abs() < 1e-15);
        }
        let end = traj.end();
        let (late, j) = traj.evaluate(traj.duration() + 2.0);
        assert_eq!(j, 0.0);
        assert!((late.s - (end.s + 2.0 * end.v + 2.0 * end.a)).abs() < 1e-12);
    }

    #[test]
    fn continuous_extremes_see_peak_between_samples() {
        // a = +0.5 then jerk -1 over a 1 s period: v peaks mid-period.
        let traj = Trajectory::from_jerk(State::new(0.0, 1.0, 0.5), vec![-1.0], 1.0);
        assert!((traj.sampled_extremes().v_max - 1.0).abs() < 1e-12);
        assert!((traj.continuous_extremes().v_max - 1.125).abs() < 1e-12);
    }
}
