//! Feasibility certificates: a jerk sequence of exactly `kf` steps built
//! without an LP and verified by exact simulation, which proves horizon
//! `kf` feasible.
//!
//! # Construction
//! 1. Take a continuous-time profile that lasts exactly `kf·Ts` and keeps
//!    the limits ([`profile_of_duration`]): two velocity changes and a
//!    cruise, its cruise velocity held a margin below the velocity bound.
//! 2. Project it onto the samples: the jerk of step `k` is the mean of the
//!    profile's jerk over `[k Ts, (k + 1) Ts]`. The acceleration at every
//!    sample is then the profile's own, so the acceleration and jerk
//!    bounds hold exactly; only a step that contains a switch of the
//!    profile gets an intermediate value. So the sequence has the
//!    structure of the continuous optimum: constant-jerk segments and one
//!    transition sample per switch.
//! 3. Correct it onto the goal: the projection moves the velocity and the
//!    position by `O(J Ts²)` per switch, so the profile is aimed at a
//!    shifted goal, `goal + (goal − reached)`, until the projected sequence
//!    lands on the goal itself (a fixed-point iteration; the map is the
//!    identity plus a small smooth term, so a few rounds suffice).
//! 4. Verify: simulate the sequence exactly ([`violation`]) against the
//!    sampled limits and the goal. Only a verified sequence is returned.
//!
//! A certificate can fail (the margin costs time, or the optimum needs a
//! shape the construction does not build); then the caller falls back to
//! the LP. It can never be wrong: step 4 is the same check that accepts an
//! LP's answer.

use super::continuous::{profile_of_duration, Phase, Profile};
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
/// Cruise caps tried.
const CAP_TRIES: usize = 3;

/// A jerk sequence of `kf` steps that meets the sampled limits and lands on
/// the goal within `tolerance`, or `None` when the construction finds none.
pub fn certify(problem: &SampledProblem, kf: usize, tolerance: f64) -> Option<Vec<f64>> {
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
    let mut cap = bound + 0.5 * tolerance;
    for _ in 0..CAP_TRIES {
        let jerk = aimed(problem, &limits, cap, kf)?;
        if violation(problem, &jerk) <= tolerance {
            return Some(jerk);
        }
        let excess = velocity_excess(problem, &jerk);
        if excess <= tolerance {
            return None;
        }
        cap -= 2.0 * excess;
    }
    None
}

/// The largest excess of a sampled velocity (samples `1 .. kf − 1`) over
/// its bounds, m/s.
fn velocity_excess(problem: &SampledProblem, jerk: &[f64]) -> f64 {
    let mut x = problem.start;
    let mut worst: f64 = 0.0;
    for &j in &jerk[..jerk.len().saturating_sub(1)] {
        x = integrate(x, j, problem.ts);
        worst = worst.max(x.v - problem.v_hi).max(problem.v_lo - x.v);
    }
    worst
}

/// Steps 1–3: the projected sequence, aimed so that it lands on the goal.
/// The aim's position and velocity are found by Broyden's method on the
/// miss (the acceleration lands exactly by construction), starting from
/// the identity: the projection moves the end by a small smooth amount.
fn aimed(problem: &SampledProblem, limits: &Limits, cap: f64, kf: usize) -> Option<Vec<f64>> {
    let duration = kf as f64 * problem.ts;
    let goal = problem.goal;
    let miss_of = |aim: [f64; 2]| -> Option<([f64; 2], Runs)> {
        let aim = State::new(aim[0], aim[1], goal.a);
        let profile = profile_of_duration(problem.start, aim, limits, cap, duration)?;
        let runs = project_runs(&profile, kf, problem.ts);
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

/// The mean jerk of `profile` over each of `kf` periods of `ts`: the
/// acceleration change of the period over its length.
pub fn project(profile: &Profile, kf: usize, ts: f64) -> Vec<f64> {
    let mut jerk = Vec::with_capacity(kf);
    for (j, n) in project_runs(profile, kf, ts) {
        jerk.extend(std::iter::repeat_n(j, n));
    }
    jerk
}

/// [`project`] as runs `(jerk, steps)`: the periods inside one phase share
/// its jerk, so the projection costs `O(phases)`, not `O(kf)`.
pub fn project_runs(profile: &Profile, kf: usize, ts: f64) -> Runs {
    let mut phases = profile.phases.iter().copied();
    let mut current: Option<Phase> = phases.next();
    let mut left = current.map_or(0.0, |p| p.0);
    let mut runs: Vec<(f64, usize)> = Vec::with_capacity(2 * profile.phases.len() + 2);
    let mut push = |j: f64, n: usize| match runs.last_mut() {
        Some(last) if last.0 == j => last.1 += n,
        _ => runs.push((j, n)),
    };
    let mut k = 0;
    while k < kf {
        let Some((_, j)) = current else {
            push(0.0, kf - k);
            break;
        };
        let whole = ((left / ts).floor() as usize).min(kf - k);
        if whole > 0 {
            push(j, whole);
            k += whole;
            left -= whole as f64 * ts;
            if left <= 0.0 {
                current = phases.next();
                left = current.map_or(0.0, |p| p.0);
            }
            continue;
        }
        // A period that holds a switch: the mean over the phases it spans.
        let mut need = ts;
        let mut delta_a = 0.0;
        while need > 0.0 {
            let Some((_, j)) = current else { break };
            let dt = left.min(need);
            delta_a += j * dt;
            need -= dt;
            left -= dt;
            if left <= 0.0 {
                current = phases.next();
                left = current.map_or(0.0, |p| p.0);
            }
        }
        push(delta_a / ts, 1);
        k += 1;
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mtc::paper_example;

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
        let jerk = certify(&p, 538, 1e-6).expect("certificate at kf* = 538");
        assert_eq!(jerk.len(), 538);
        assert!(violation(&p, &jerk) <= 1e-6);
    }

    #[test]
    fn certified_jerk_is_constant_between_switches() {
        let p = problem_of(1, 0.01);
        let jerk = certify(&p, 540, 1e-6).unwrap();
        let changes = jerk
            .windows(2)
            .filter(|w| (w[1] - w[0]).abs() > 1e-12)
            .count();
        // Rest to rest with cruise: six switches, one transition sample
        // each, so at most two changes of the jerk per switch.
        assert!(changes <= 12, "{changes} changes of the jerk");
    }
}
