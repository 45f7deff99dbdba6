//! The continuous-time problem (1)–(7): its minimum time, used to start the
//! bisection next to the discrete optimum, and the closed form of the
//! rest-to-rest case, used as a test oracle.
//!
//! # The time-optimal velocity change
//! Changing `(v0, a0)` into `(v1, a1)` in minimum time under
//! `a_min ≤ a ≤ a_max`, `|j| ≤ J` (no position requirement) is a
//! double-integrator problem in `(v, a)`. Its solution has at most three
//! phases: jerk `±J` to a peak acceleration `ap`, a plateau at `ap` if `ap`
//! hits its bound, and jerk `∓J` to `a1`. Going straight from `a0` to `a1`
//! changes the velocity by `(a0 + a1)|a1 − a0| / (2J)`; a larger change
//! needs the "up" shape with `ap² = J Δv + (a0² + a1²)/2`, a smaller one the
//! "down" shape with `ap² = (a0² + a1²)/2 − J Δv`.
//!
//! # The position problem
//! A minimum-time profile that reaches `sf` typically changes the velocity
//! to a peak (or valley) `vp` where the acceleration is zero, cruises
//! there, then changes it to `(vf, af)`. For a given `vp` both changes are
//! the time-optimal ones above and the cruise is `(Δs − D(vp)) / vp`, where
//! `D(vp)` is the distance the two changes cover. [`min_time`] scans `vp`
//! over `[v_min, v_max]`, refines the roots of `D(vp) = Δs` (the profiles
//! without cruise) and keeps the fastest. That covers every rest-to-rest
//! motion and most others; a profile whose acceleration never returns to
//! zero in the middle (a monotone velocity with large boundary
//! accelerations) is outside it, and then the estimate is too large or
//! absent. The planner uses it only as the first guess of its search,
//! which then verifies `kf*` and `kf* − 1` with the LP, so a wrong guess
//! costs LP solves, never a wrong answer.

use super::dynamics::{integrate, velocity_range};
use super::{Limits, State};

/// A phase of constant jerk: `(duration s, jerk m/s³)`.
pub type Phase = (f64, f64);

/// The time-optimal change of `(v0, a0)` into `(v1, a1)`; see the module
/// docs. `a0` and `a1` must lie in `[a_min, a_max]`.
pub fn velocity_transition(
    (v0, a0): (f64, f64),
    (v1, a1): (f64, f64),
    a_min: f64,
    a_max: f64,
    j_max: f64,
) -> [Phase; 3] {
    let dv = v1 - v0;
    let direct = (a0 + a1) * (a1 - a0).abs() / (2.0 * j_max);
    if dv >= direct {
        let ap = (j_max * dv + (a0 * a0 + a1 * a1) / 2.0).max(0.0).sqrt();
        if ap <= a_max {
            [
                ((ap - a0) / j_max, j_max),
                (0.0, 0.0),
                ((ap - a1) / j_max, -j_max),
            ]
        } else {
            let plateau = (dv - (2.0 * a_max * a_max - a0 * a0 - a1 * a1) / (2.0 * j_max)) / a_max;
            [
                ((a_max - a0) / j_max, j_max),
                (plateau.max(0.0), 0.0),
                ((a_max - a1) / j_max, -j_max),
            ]
        }
    } else {
        let ap = -((a0 * a0 + a1 * a1) / 2.0 - j_max * dv).max(0.0).sqrt();
        if ap >= a_min {
            [
                ((a0 - ap) / j_max, -j_max),
                (0.0, 0.0),
                ((a1 - ap) / j_max, j_max),
            ]
        } else {
            let plateau = (dv - (a0 * a0 + a1 * a1 - 2.0 * a_min * a_min) / (2.0 * j_max)) / a_min;
            [
                ((a0 - a_min) / j_max, -j_max),
                (plateau.max(0.0), 0.0),
                ((a1 - a_min) / j_max, j_max),
            ]
        }
    }
}

/// Runs phases from `state`: the end state, the duration and the velocity
/// range passed through.
pub fn run_phases(state: State, phases: &[Phase]) -> (State, f64, (f64, f64)) {
    let mut x = state;
    let mut duration = 0.0;
    let mut range = (state.v, state.v);
    for &(dt, j) in phases {
        let dt = dt.max(0.0);
        if dt == 0.0 {
            continue;
        }
        let (lo, hi) = velocity_range(x, j, dt);
        range = (range.0.min(lo), range.1.max(hi));
        x = integrate(x, j, dt);
        duration += dt;
    }
    (x, duration, range)
}

/// The minimum time (s) of the continuous-time problem from `start` to
/// `goal`, over the profiles described in the module docs; `None` when none
/// of them fits.
pub fn min_time(start: State, goal: State, limits: &Limits) -> Option<f64> {
    let delta_s = goal.s - start.s;
    let slack = 1e-9 * (1.0 + limits.v_max.abs().max(limits.v_min.abs()));
    // Two velocity changes through (vp, 0): their time and the distance left.
    let eval = |vp: f64| -> Option<(f64, f64)> {
        let first = velocity_transition(
            (start.v, start.a),
            (vp, 0.0),
            limits.a_min,
            limits.a_max,
            limits.j_max,
        );
        let (mid, t1, r1) = run_phases(start, &first);
        let second = velocity_transition(
            (vp, 0.0),
            (goal.v, goal.a),
            limits.a_min,
            limits.a_max,
            limits.j_max,
        );
        let (end, t2, r2) = run_phases(State::new(mid.s, vp, 0.0), &second);
        let lo = r1.0.min(r2.0);
        let hi = r1.1.max(r2.1);
        if lo < limits.v_min - slack || hi > limits.v_max + slack {
            return None;
        }
        Some((t1 + t2, goal.s - end.s))
    };
    let with_cruise = |vp: f64, (t, rem): (f64, f64)| -> Option<f64> {
        if rem.abs() <= 1e-12 * (1.0 + delta_s.abs()) {
            Some(t)
        } else if vp > 1e-12 && rem > 0.0 || vp < -1e-12 && rem < 0.0 {
            Some(t + rem / vp)
        } else {
            None
        }
    };

    const GRID: usize = 256;
    let span = limits.v_max - limits.v_min;
    let mut grid: Vec<f64> = (0..=GRID)
        .map(|i| limits.v_min + span * i as f64 / GRID as f64)
        .collect();
    grid.extend([start.v, goal.v, 0.0]);
    grid.retain(|v| *v >= limits.v_min && *v <= limits.v_max);
    grid.sort_by(f64::total_cmp);
    grid.dedup();

    let values: Vec<Option<(f64, f64)>> = grid.iter().map(|&vp| eval(vp)).collect();
    let mut best: Option<f64> = None;
    let mut keep = |t: f64| {
        if t.is_finite() && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    };
    for (&vp, value) in grid.iter().zip(&values) {
        if let Some(value) = *value {
            if let Some(t) = with_cruise(vp, value) {
                keep(t);
            }
        }
    }
    // Profiles without cruise: D(vp) = Δs between two grid points.
    for w in 0..grid.len().saturating_sub(1) {
        let (Some((_, r_lo)), Some((_, r_hi))) = (values[w], values[w + 1]) else {
            continue;
        };
        if r_lo.signum() == r_hi.signum() {
            continue;
        }
        let (mut lo, mut hi, mut r_at_lo) = (grid[w], grid[w + 1], r_lo);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            match eval(mid) {
                Some((_, r)) if r.signum() == r_at_lo.signum() => {
                    lo = mid;
                    r_at_lo = r;
                }
                Some(_) => hi = mid,
                None => break,
            }
        }
        if let Some((t, _)) = eval(0.5 * (lo + hi)) {
            keep(t);
        }
    }
    best
}

/// Which limit shapes a rest-to-rest profile.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RestToRestRegime {
    /// It cruises at `v_max`.
    VelocityLimited,
    /// It reaches `a_max` but not `v_max`.
    AccelerationLimited,
    /// It reaches neither: jerk pulses only.
    JerkLimited,
}

/// The closed-form rest-to-rest optimum.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RestToRest {
    /// Minimum time, s.
    pub time: f64,
    /// Highest velocity reached, m/s.
    pub peak_velocity: f64,
    /// The regime.
    pub regime: RestToRestRegime,
}

/// Minimum time to move `distance` (m, > 0) from rest to rest with
/// symmetric limits `v_max`, `a_max`, `j_max`.
///
/// The profile is symmetric: a speed-up from rest to a peak `vp` with the
/// acceleration back at zero, an optional cruise, and its mirror image.
/// The speed-up lasts `t_acc(vp) = vp/a_max + a_max/j_max` when
/// `vp ≥ a_max²/j_max` (the acceleration saturates) and
/// `t_acc(vp) = 2 √(vp/j_max)` otherwise; by symmetry it and its mirror
/// cover `vp · t_acc(vp)` together. So:
/// - if `distance ≥ v_max t_acc(v_max)`: cruise, `T = t_acc(v_max) + distance / v_max`;
/// - else, if the root of `vp² + vp a_max²/j_max − a_max distance = 0` is
///   at least `a_max²/j_max`: `T = 2 t_acc(vp)`;
/// - else `T = 4 (distance / (2 j_max))^(1/3)`.
///
/// Example 1 of the paper gives `2.3 + 2/0.65 = 5.3769 s`.
pub fn rest_to_rest_min_time(distance: f64, v_max: f64, a_max: f64, j_max: f64) -> RestToRest {
    let saturating = a_max * a_max / j_max;
    let t_acc = |vp: f64| {
        if vp >= saturating {
            vp / a_max + a_max / j_max
        } else {
            2.0 * (vp / j_max).sqrt()
        }
    };
    let full = v_max * t_acc(v_max);
    if distance >= full {
        return RestToRest {
            time: t_acc(v_max) + distance / v_max,
            peak_velocity: v_max,
            regime: RestToRestRegime::VelocityLimited,
        };
    }
    let vp = 0.5 * (-saturating + (saturating * saturating + 4.0 * a_max * distance).sqrt());
    if vp >= saturating {
        return RestToRest {
            time: 2.0 * t_acc(vp),
            peak_velocity: vp,
            regime: RestToRestRegime::AccelerationLimited,
        };
    }
    let tau = (distance / (2.0 * j_max)).cbrt();
    RestToRest {
        time: 4.0 * tau,
        peak_velocity: j_max * tau * tau,
        regime: RestToRestRegime::JerkLimited,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn example_one_closed_form_matches_the_paper() {
        let r = rest_to_rest_min_time(2.0, 0.65, 0.5, 0.5);
        assert_eq!(r.regime, RestToRestRegime::VelocityLimited);
        assert!((r.time - (2.3 + 2.0 / 0.65)).abs() < 1e-12);
    }

    #[test]
    fn transition_reaches_its_target() {
        let cases = [
            ((0.0, 0.0), (1.0, 0.0)),
            ((1.0, 0.4), (0.2, -0.3)),
            ((-0.5, -0.5), (-0.4, -0.3)),
            ((0.3, 0.5), (0.3, 0.5)),
            ((0.0, 0.2), (2.0, 0.1)),
        ];
        for ((v0, a0), (v1, a1)) in cases {
            let phases = velocity_transition((v0, a0), (v1, a1), -0.5, 0.5, 0.7);
            assert!(phases.iter().all(|p| p.0 >= -1e-12), "{phases:?}");
            let (end, _, _) = run_phases(State::new(0.0, v0, a0), &phases);
            assert!(
                (end.v - v1).abs() < 1e-9 && (end.a - a1).abs() < 1e-9,
                "{end:?}"
            );
        }
    }

    #[test]
    fn general_estimate_agrees_with_rest_to_rest_closed_form() {
        for (d, v, a, j) in [
            (2.0, 0.65, 0.5, 0.5),
            (0.3, 2.0, 1.0, 0.5),
            (0.01, 1.0, 1.0, 1.0),
            (5.0, 3.0, 0.4, 2.0),
        ] {
            let exact = rest_to_rest_min_time(d, v, a, j).time;
            let estimate = min_time(
                State::at_rest(0.0),
                State::at_rest(d),
                &Limits::symmetric(v, a, j),
            )
            .unwrap();
            assert!(
                (estimate - exact).abs() < 1e-7,
                "{d} {v} {a} {j}: {estimate} vs {exact}"
            );
        }
    }
}
