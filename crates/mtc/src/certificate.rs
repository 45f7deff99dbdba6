//! Feasibility certificates: a jerk sequence of exactly `kf` steps built
//! without an LP and verified by exact simulation, which proves horizon
//! `kf` feasible.
//!
//! # Construction
//! 1. Take a continuous-time profile that lasts exactly `kf·Ts` and keeps
//!    the limits ([`profile_of_duration`](super::continuous::profile_of_duration)):
//!    two velocity changes and a cruise, its cruise velocity held a margin
//!    below the velocity bound. Each correction round (step 3) continues
//!    from the last round's junction (its cruise velocity, or the `(vm,
//!    am)` of a profile without cruise), the first from a cruise at the bound.
//! 2. Project it onto the samples ([`project_runs`]): a period inside one
//!    phase takes the phase's jerk; a period that holds a switch opens a
//!    window of two periods whose jerks put the sampled acceleration and
//!    velocity back on the profile at the window's end. So the sampled
//!    motion does not drift from the profile: a cruise runs at the
//!    profile's velocity, and the acceleration and jerk bounds hold (the
//!    window's inner sample is checked against them; where it fails, the
//!    periods take their mean jerk, which keeps the acceleration on the
//!    profile, and the velocity is put back by the next window). The
//!    sequence has the structure of the continuous optimum: constant-jerk
//!    segments and two transition samples per switch (three where a
//!    window falls back and a later one puts the velocity back).
//! 3. Correct it onto the goal: the projection moves the position by
//!    `O(J Ts³)` per switch (and the velocity where a window could not
//!    match), so the profile is aimed at a shifted goal until the
//!    projected sequence lands on the goal itself (Broyden's method on the
//!    miss; the map is the identity plus a small term, so a few rounds
//!    suffice).
//! 4. Verify: simulate the sequence exactly ([`violation`]) against the
//!    sampled limits and the goal. Only a verified sequence is returned.
//!
//! A start on the request's velocity limit lies above the bound tightened
//! for the continuous-time limit, and its way back inside is shorter than a
//! period, which the projection cannot keep: there the first jerk puts
//! sample 1 on the bound and the rest is certified from sample 1.
//!
//! A certificate can fail (the margin costs time, or the optimum needs a
//! shape the construction does not build); then the caller falls back to
//! the LP. It can never be wrong: step 4 is the same check that accepts an
//! LP's answer.

use super::continuous::{profile_of_duration_near, Junction, Phase, Profile};
use super::dynamics::integrate;
use super::lp::{violation, SampledProblem};
use super::{Limits, State};

/// Runs of constant jerk: `(jerk m/s³, steps)`.
pub type Runs = Vec<(f64, usize)>;

/// Rounds of the correction onto the goal.
const CORRECTION_ROUNDS: usize = 12;
/// Largest correction step, as a multiple of the miss.
const MAX_STEP_GROWTH: f64 = 4.0;
/// Halvings of a correction step that finds no profile.
const HALVINGS: usize = 6;
/// Cruise speeds tried.
const CRUISE_TRIES: usize = 3;

/// A verified jerk sequence: the proof that its horizon is feasible.
#[derive(Clone, Debug, PartialEq)]
pub struct Certificate {
    /// Jerk of each step, m/s³.
    pub jerk: Vec<f64>,
    /// Its worst violation of the sampled limits and the goal, SI units
    /// (at most the tolerance it was certified for).
    pub violation: f64,
}

/// A jerk sequence of `kf` steps that meets the sampled limits and lands on
/// the goal within `tolerance`, or `None` when the construction finds none.
pub fn certify(problem: &SampledProblem, kf: usize, tolerance: f64) -> Option<Certificate> {
    direct(problem, kf, tolerance).or_else(|| braked(problem, kf, tolerance))
}

/// A start whose first sample, at zero jerk, would leave the velocity
/// bounds (a start on the request's limit, above the bounds tightened for
/// the continuous-time limit): its first jerk puts sample 1 on the bound,
/// and the rest is certified from there. The profile's own way back inside
/// is shorter than a period, so its projection cannot keep sample 1 in.
fn braked(problem: &SampledProblem, kf: usize, tolerance: f64) -> Option<Certificate> {
    let (x0, ts) = (problem.start, problem.ts);
    let coast = x0.v + ts * x0.a;
    let target = if coast > problem.v_hi {
        problem.v_hi
    } else if coast < problem.v_lo {
        problem.v_lo
    } else {
        return None;
    };
    if kf < 2 {
        return None;
    }
    let first = (2.0 * (target - coast) / (ts * ts)).clamp(-problem.j_max, problem.j_max);
    let rest = SampledProblem {
        start: integrate(x0, first, ts),
        ..*problem
    };
    let mut jerk = direct(&rest, kf - 1, tolerance)?.jerk;
    jerk.insert(0, first);
    let violation = violation(problem, &jerk);
    (violation <= tolerance).then_some(Certificate { jerk, violation })
}

/// Steps 1–4 from the problem's own start.
fn direct(problem: &SampledProblem, kf: usize, tolerance: f64) -> Option<Certificate> {
    if kf == 0 {
        return None;
    }
    // The bounds hold at samples 1 .. kf − 1 only, so the profile may
    // start and end outside them (a start at rest under a velocity bound
    // tightened above zero); the verification checks the samples.
    let (x0, xf) = (problem.start, problem.goal);
    // The aim may sit past a velocity bound by the projection's error,
    // `O(J Ts²)`, when the goal is on it.
    let aim_room = problem.j_max * problem.ts * problem.ts;
    let limits = Limits {
        v_max: problem.v_hi.max(x0.v).max(xf.v) + aim_room,
        v_min: problem.v_lo.min(x0.v).min(xf.v) - aim_room,
        a_max: problem.a_hi.max(x0.a).max(xf.a),
        a_min: problem.a_lo.min(x0.a).min(xf.a),
        j_max: problem.j_max,
    };
    let bound = if problem.goal.s >= problem.start.s {
        problem.v_hi
    } else {
        -problem.v_lo
    };
    // The cruise runs at the bound first, as far past it as the LP's
    // verdict would accept (half the tolerance); where the projection
    // pushes a sample past a velocity bound, again that much (twice) lower.
    let mut cruise = bound + 0.5 * tolerance;
    for _ in 0..CRUISE_TRIES {
        let jerk = aimed(problem, &limits, cruise, kf)?;
        let violation = violation(problem, &jerk);
        if violation <= tolerance {
            return Some(Certificate { jerk, violation });
        }
        let excess = velocity_excess(problem, &jerk);
        if excess <= tolerance {
            return None;
        }
        cruise -= 2.0 * excess;
    }
    None
}

/// The largest excess of a sampled velocity (samples `1 .. kf − 1`) over
/// its bounds, m/s.
fn velocity_excess(problem: &SampledProblem, jerk: &[f64]) -> f64 {
    let mut x = problem.start;
    let (mut top, mut bottom) = (f64::NEG_INFINITY, f64::INFINITY);
    for &j in &jerk[..jerk.len().saturating_sub(1)] {
        x = integrate(x, j, problem.ts);
        top = top.max(x.v);
        bottom = bottom.min(x.v);
    }
    (top - problem.v_hi).max(problem.v_lo - bottom).max(0.0)
}

/// Steps 1–3: the projected sequence, aimed so that it lands on the goal.
/// The aim's position and velocity are found by Broyden's method on the
/// miss (the acceleration lands exactly by construction), starting from
/// the identity: the projection moves the end by a small smooth amount.
fn aimed(problem: &SampledProblem, limits: &Limits, cruise: f64, kf: usize) -> Option<Vec<f64>> {
    let duration = kf as f64 * problem.ts;
    let goal = problem.goal;
    // The junction of the last round's profile: the next aim is near. The
    // first round starts from a cruise at `cruise`, where a long move cruises.
    let junction = std::cell::Cell::new(Some(Junction::Cruise {
        vm: cruise.min(limits.v_max),
    }));
    let miss_of = |aim: [f64; 2]| -> Option<([f64; 2], Runs)> {
        let aim = State::new(aim[0], aim[1], goal.a);
        let (profile, found) =
            profile_of_duration_near(problem.start, aim, limits, cruise, duration, junction.get())?;
        junction.set(Some(found));
        let runs = project_runs(&profile, problem, kf);
        // A run of constant jerk integrates in one go, exactly.
        let end = runs.iter().fold(problem.start, |x, &(j, n)| {
            integrate(x, j, n as f64 * problem.ts)
        });
        Some(([end.s - goal.s, end.v - goal.v], runs))
    };
    let mut x = [goal.s, goal.v];
    let (mut f, mut runs) = miss_of(x)?;
    // Inverse Jacobian estimate of the miss in the aim.
    let mut h = [[1.0, 0.0], [0.0, 1.0]];
    let small = 1e-13 * (1.0 + goal.s.abs() + goal.v.abs());
    for _ in 0..CORRECTION_ROUNDS {
        if f[0].abs().max(f[1].abs()) <= small {
            break;
        }
        let mut dx = [
            -(h[0][0] * f[0] + h[0][1] * f[1]),
            -(h[1][0] * f[0] + h[1][1] * f[1]),
        ];
        // The miss is not smooth everywhere (a switch of the profile can
        // cross a sample): a step far larger than the miss means the
        // estimate went wrong, and the plain correction restarts.
        let size = f[0].abs().max(f[1].abs());
        if dx[0].abs().max(dx[1].abs()) > MAX_STEP_GROWTH * size {
            h = [[1.0, 0.0], [0.0, 1.0]];
            dx = [-f[0], -f[1]];
        }
        // Halve a step that leaves the profiles of this duration (near a
        // change of shape).
        let mut step = None;
        for _ in 0..HALVINGS {
            let next = [x[0] + dx[0], x[1] + dx[1]];
            if let Some(found) = miss_of(next) {
                step = Some((next, found));
                break;
            }
            dx = [0.5 * dx[0], 0.5 * dx[1]];
        }
        let (next, (f_next, runs_next)) = step?;
        let df = [f_next[0] - f[0], f_next[1] - f[1]];
        // Good Broyden update of the inverse: h += (dx − h df) dxᵀ h / (dxᵀ h df).
        let h_df = [
            h[0][0] * df[0] + h[0][1] * df[1],
            h[1][0] * df[0] + h[1][1] * df[1],
        ];
        let dxt_h = [
            dx[0] * h[0][0] + dx[1] * h[1][0],
            dx[0] * h[0][1] + dx[1] * h[1][1],
        ];
        let denom = dx[0] * h_df[0] + dx[1] * h_df[1];
        if denom.abs() > f64::MIN_POSITIVE {
            let u = [dx[0] - h_df[0], dx[1] - h_df[1]];
            for r in 0..2 {
                for c in 0..2 {
                    h[r][c] += u[r] * dxt_h[c] / denom;
                }
            }
        }
        (x, f, runs) = (next, f_next, runs_next);
    }
    let mut jerk = Vec::with_capacity(kf);
    for (j, n) in runs {
        jerk.extend(std::iter::repeat_n(j, n));
    }
    Some(jerk)
}

/// The profile projected onto `kf` periods of `ts` as runs `(jerk, steps)`.
///
/// A period inside one phase takes the phase's jerk. A period that holds a
/// switch opens a window of two periods whose jerks put the sampled
/// acceleration *and velocity* back on the profile at the window's end
/// (two equations, two unknowns): so the sampled motion does not drift
/// from the profile, and a cruise runs at the profile's velocity, not
/// `O(J Ts²)` off it. Where that would need more than the jerk bound (a
/// phase much shorter than a period) or put the sample inside the window
/// past the problem's bounds (a switch onto an acceleration plateau), each
/// period takes its mean jerk instead, which keeps the acceleration on the
/// profile and leaves the velocity to the next window. Runs inside a phase cost one step each, so the projection
/// costs `O(phases)`, not `O(kf)`.
pub fn project_runs(profile: &Profile, problem: &SampledProblem, kf: usize) -> Runs {
    let ts = problem.ts;
    let mut walker = Walker::new(profile);
    let mut x = profile.start;
    let mut runs: Runs = Vec::with_capacity(3 * profile.phases.len() + 2);
    let mut push = |j: f64, n: usize| match runs.last_mut() {
        Some(last) if last.0 == j => last.1 += n,
        _ => runs.push((j, n)),
    };
    let mut k = 0;
    // Whether the sampled velocity is off the profile's (a window could
    // not match it), to be put back at the first chance.
    let mut drift = false;
    while k < kf {
        let mut whole = ((walker.left() / ts).floor()).min((kf - k) as f64) as usize;
        // The last window takes two periods, so that the end lands on the
        // profile's velocity whichever period its switch falls in.
        if whole > 0 && k + whole + 1 == kf {
            whole -= 1;
        }
        // A drift is put back inside a phase that leaves room for it
        // (not a bang, whose jerk is at the bound).
        let correct = drift && whole >= 2 && walker.jerk().abs() < problem.j_max;
        if whole > 0 && !correct {
            let j = walker.jerk();
            push(j, whole);
            x = integrate(x, j, whole as f64 * ts);
            walker.advance(whole as f64 * ts);
            k += whole;
            continue;
        }
        let jerks = window(x, &mut walker, kf - k, problem);
        drift = jerks.len() == 1 && kf - k > 1;
        for &u in &jerks {
            push(u, 1);
            x = integrate(x, u, ts);
        }
        k += jerks.len();
    }
    runs
}

/// The jerks of the window that starts at the sampled state `x` (whose
/// acceleration is the profile's), `left` periods before the end: two
/// that put the acceleration and velocity on the profile, or, where that
/// cannot be done within the bounds, one period's mean jerk. Advances
/// `walker` past them.
fn window(x: State, walker: &mut Walker, left: usize, problem: &SampledProblem) -> Vec<f64> {
    let ts = problem.ts;
    let before = walker.clone();
    walker.advance(ts);
    let mid = walker.state;
    let mean = vec![(mid.a - x.a) / ts];
    if left < 2 {
        return mean;
    }
    walker.advance(ts);
    let end = walker.state;
    // a₂ = a₀ + Ts (u₀ + u₁),  v₂ = v₀ + 2 Ts a₀ + Ts² (3 u₀ + u₁) / 2.
    let sum = (end.a - x.a) / ts;
    let weighted = 2.0 * (end.v - x.v - 2.0 * ts * x.a) / (ts * ts);
    let u0 = 0.5 * (weighted - sum);
    let u1 = sum - u0;
    let inside = integrate(x, u0, ts);
    let p = problem;
    if u0.abs().max(u1.abs()) <= p.j_max
        && (p.a_lo..=p.a_hi).contains(&inside.a)
        && (p.v_lo..=p.v_hi).contains(&inside.v)
    {
        return vec![u0, u1];
    }
    *walker = before;
    walker.advance(ts);
    mean
}

/// Walks a profile forward in time: its state, and the phase it is in.
#[derive(Clone)]
struct Walker<'a> {
    phases: &'a [Phase],
    /// Index of the current phase (past the end: the motion holds zero jerk).
    index: usize,
    /// Time left in the current phase, s.
    left: f64,
    /// The profile's state now.
    state: State,
}

impl<'a> Walker<'a> {
    fn new(profile: &'a Profile) -> Self {
        let mut walker = Walker {
            phases: &profile.phases,
            index: 0,
            left: 0.0,
            state: profile.start,
        };
        walker.enter(0);
        walker
    }

    /// Moves to the first phase from `index` on that lasts a positive time.
    fn enter(&mut self, mut index: usize) {
        while index < self.phases.len() && self.phases[index].0 <= 0.0 {
            index += 1;
        }
        self.index = index;
        self.left = self.phases.get(index).map_or(f64::INFINITY, |p| p.0);
    }

    fn jerk(&self) -> f64 {
        self.phases.get(self.index).map_or(0.0, |p| p.1)
    }

    fn left(&self) -> f64 {
        self.left
    }

    fn advance(&mut self, mut dt: f64) {
        while dt > 0.0 {
            let step = self.left.min(dt);
            self.state = integrate(self.state, self.jerk(), step);
            dt -= step;
            self.left -= step;
            if self.left <= 0.0 {
                self.enter(self.index + 1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper_example;

    fn problem_of(example: u8, ts: f64) -> SampledProblem {
        let r = paper_example(example, ts).unwrap();
        SampledProblem {
            start: r.start,
            goal: r.goal,
            v_lo: r.limits.v_min,
            v_hi: r.limits.v_max,
            a_lo: r.limits.a_min,
            a_hi: r.limits.a_max,
            j_max: r.limits.j_max,
            ts,
            goal_weight: 1.0,
        }
    }

    #[test]
    fn example_one_is_certified_at_its_minimum_horizon() {
        let p = problem_of(1, 0.01);
        let jerk = certify(&p, 538, 1e-6)
            .expect("certificate at kf* = 538")
            .jerk;
        assert_eq!(jerk.len(), 538);
        assert!(violation(&p, &jerk) <= 1e-6);
    }

    #[test]
    fn certified_jerk_is_constant_between_switches() {
        let p = problem_of(1, 0.01);
        let jerk = certify(&p, 540, 1e-6).unwrap().jerk;
        let changes = jerk
            .windows(2)
            .filter(|w| (w[1] - w[0]).abs() > 1e-12)
            .count();
        // Rest to rest with cruise: six switches, two transition samples
        // each, so at most three changes of the jerk per switch.
        assert!(changes <= 18, "{changes} changes of the jerk");
    }

    /// A closed-loop replan of the figure-eight world (Ts = 0.02 s): the
    /// sampled bounds are the limits tightened by `j_max Ts²/8`.
    fn figure_eight(start: State, v_hi: f64) -> SampledProblem {
        SampledProblem {
            start,
            goal: State::new(48.771917798191545, 0.0, 0.0),
            v_lo: 4.5e-5,
            v_hi,
            a_lo: -0.45,
            a_hi: 0.45,
            j_max: 0.9,
            ts: 0.02,
            goal_weight: 1.0,
        }
    }

    fn certified(p: &SampledProblem, kf: usize) -> Vec<f64> {
        let jerk = certify(p, kf, 1e-6).expect("a certificate").jerk;
        assert_eq!(jerk.len(), kf);
        assert!(violation(p, &jerk) <= 1e-6);
        jerk
    }

    #[test]
    fn start_on_the_request_limit_is_certified() {
        // v0 = 0.66 m/s is the request's limit, above the sampled bound.
        let p = figure_eight(State::new(6.907131767247496, 0.66, 0.0), 0.659955);
        let jerk = certified(&p, 3221);
        let first = integrate(p.start, jerk[0], p.ts);
        assert!(first.v <= p.v_hi, "sample 1 at {} m/s", first.v);
    }

    #[test]
    fn cruise_keeps_the_profile_velocity_after_a_switch_early_in_a_window() {
        // The profile's first switch falls 0.05 periods into a window,
        // where two jerks within the bound cannot match the velocity; the
        // cruise must not carry the difference (1 mm over 65 s).
        let p = figure_eight(
            State::new(
                4.0692609781519655,
                0.678478378677014,
                -0.0018757565057942365,
            ),
            0.679955,
        );
        let jerk = certified(&p, 3338);
        // The cruise is one run of zero jerk.
        let longest = jerk
            .chunk_by(|a, b| a == b)
            .map(|run| (run.len(), run[0]))
            .max_by_key(|r| r.0)
            .unwrap();
        assert!(longest.0 > 3000 && longest.1 == 0.0, "{longest:?}");
    }

    #[test]
    fn goal_velocity_lands_whichever_period_the_last_switch_falls_in() {
        let p = figure_eight(
            State::new(18.97512801206045, 0.6796174844224658, 0.0),
            0.679955,
        );
        certified(&p, 2245);
    }
}
