//! States that are already outside the limits, or from which a violation
//! can no longer be avoided: Proposition 1 and the recovery that closed
//! loop needs when a measured state lands there.
//!
//! # Proposition 1
//! The quantity `v + a|a|/(2 j_max)` is the velocity reached when the
//! acceleration is brought to zero as fast as the jerk limit allows. If it
//! lies beyond a velocity bound, that bound will be exceeded whatever the
//! planner does (conditions (14)–(15) for the start); the goal's
//! conditions (16)–(17) are the same argument backwards in time.
//!
//! # Recovery
//! When the start fails a limit or (14)–(15), the planner (with
//! [`RecoveryPolicy::BrakeToLimits`](super::RecoveryPolicy)) first
//! 1. brings an acceleration outside `[a_min, a_max]` back to its bound at
//!    full jerk, then
//! 2. if the velocity is, or will unavoidably be, above `v_max` (below
//!    `v_min`), makes the time-optimal velocity change to
//!    `(v_max − j_max Ts², 0)` (`(v_min + j_max Ts², 0)`): full jerk
//!    against the excess, a plateau at the acceleration bound if needed,
//!    and back to zero acceleration. The peak excess is then the
//!    unavoidable one, `v0 + a0²/(2 j_max) − v_max` for case (14).
//!
//! That continuous profile is sampled into steps of `Ts` by averaging the
//! jerk over each step, which keeps the acceleration exact at samples and
//! the jerk within its bound; the margin `j_max Ts²` absorbs the velocity
//! error of that averaging. The LP then plans from the recovered state,
//! and the plan reports the recovery, its duration and the excess over
//! each limit.

use serde::Serialize;

use super::continuous::{run_phases, velocity_transition, Phase};
use super::trajectory::Trajectory;
use super::{Limits, State};

/// One condition of the limits or of Proposition 1 that fails.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionViolation {
    /// The condition, e.g. `start.v <= limits.v_max` or `(14)`.
    pub condition: &'static str,
    /// What is compared with the bound, e.g. `v0 + a0^2/(2 j_max)`.
    pub quantity: &'static str,
    /// Its value.
    pub value: f64,
    /// The bound.
    pub bound: f64,
}

/// Proposition 1's verdict for one request.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Proposition1 {
    /// Whether every condition holds, so a solution is known to exist.
    pub holds: bool,
    /// The conditions that fail (empty when `holds`).
    pub violations: Vec<ConditionViolation>,
}

/// The start-side conditions: the start's own limits and (14)–(15).
///
/// `reach` is the velocity range the motion must stay in from the next
/// sample on; it is narrower than `limits` when the continuous-time velocity
/// limit tightens the sampled bounds. The start itself is only held to
/// `limits`: sample 0 is never constrained by the LP.
pub fn start_violations(
    start: State,
    limits: &Limits,
    reach: &Limits,
    slack: f64,
) -> Vec<ConditionViolation> {
    let j = limits.j_max;
    let mut out = Vec::new();
    let mut check = |bad: bool, condition, quantity, value, bound| {
        if bad {
            out.push(ConditionViolation {
                condition,
                quantity,
                value,
                bound,
            });
        }
    };
    check(
        start.v > limits.v_max + slack,
        "start.v <= limits.v_max",
        "v0",
        start.v,
        limits.v_max,
    );
    check(
        start.v < limits.v_min - slack,
        "start.v >= limits.v_min",
        "v0",
        start.v,
        limits.v_min,
    );
    check(
        start.a > limits.a_max + slack,
        "start.a <= limits.a_max",
        "a0",
        start.a,
        limits.a_max,
    );
    check(
        start.a < limits.a_min - slack,
        "start.a >= limits.a_min",
        "a0",
        start.a,
        limits.a_min,
    );
    let stop = start.v + start.a * start.a.abs() / (2.0 * j);
    check(
        start.a > 0.0 && stop > reach.v_max + slack,
        "(14)",
        "v0 + a0^2/(2 j_max)",
        stop,
        reach.v_max,
    );
    check(
        start.a < 0.0 && stop < reach.v_min - slack,
        "(15)",
        "v0 - a0^2/(2 j_max)",
        stop,
        reach.v_min,
    );
    out
}

/// The goal-side conditions (16)–(17) (the goal's own limits are checked
/// when the request is validated).
fn goal_violations(goal: State, limits: &Limits) -> Vec<ConditionViolation> {
    let j = limits.j_max;
    let mut out = Vec::new();
    let arrive = goal.v - goal.a * goal.a.abs() / (2.0 * j);
    if goal.a < 0.0 && arrive > limits.v_max {
        out.push(ConditionViolation {
            condition: "(16)",
            quantity: "vf + af^2/(2 j_max)",
            value: arrive,
            bound: limits.v_max,
        });
    }
    if goal.a > 0.0 && arrive < limits.v_min {
        out.push(ConditionViolation {
            condition: "(17)",
            quantity: "vf - af^2/(2 j_max)",
            value: arrive,
            bound: limits.v_min,
        });
    }
    out
}

/// Proposition 1 for `start` → `goal` within `limits`.
pub fn proposition1(start: State, goal: State, limits: &Limits) -> Proposition1 {
    let mut violations = start_violations(start, limits, limits, 0.0);
    violations.extend(goal_violations(goal, limits));
    Proposition1 {
        holds: violations.is_empty(),
        violations,
    }
}

/// How far a trajectory goes beyond each limit (≥ 0), over continuous time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Default)]
pub struct LimitExcess {
    /// `max v − v_max`, m/s.
    pub v_above_max: f64,
    /// `v_min − min v`, m/s.
    pub v_below_min: f64,
    /// `max a − a_max`, m/s².
    pub a_above_max: f64,
    /// `a_min − min a`, m/s².
    pub a_below_min: f64,
}

/// What the recovery did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Recovery {
    /// The condition that triggered it (the first one that failed).
    pub cause: ConditionViolation,
    /// Steps spent recovering.
    pub steps: usize,
    /// Their duration, s.
    pub duration: f64,
    /// The state the LP plans from.
    pub handover: State,
    /// The excess over each limit during the recovery.
    pub excess: LimitExcess,
}

/// Bounds of the recovery: the sampled bounds the LP will use.
pub(crate) struct RecoveryBounds {
    pub limits: Limits,
    pub ts: f64,
}

/// Builds the recovery trajectory from `start` (see the module docs).
pub(crate) fn recover(
    start: State,
    cause: ConditionViolation,
    bounds: &RecoveryBounds,
    original: &Limits,
) -> (Trajectory, Recovery) {
    let lim = &bounds.limits;
    let j = lim.j_max;
    let ts = bounds.ts;
    let mut phases: Vec<Phase> = Vec::new();
    let mut x = start;
    if x.a > lim.a_max {
        phases.push(((x.a - lim.a_max) / j, -j));
    } else if x.a < lim.a_min {
        phases.push(((lim.a_min - x.a) / j, j));
    }
    x = run_phases(x, &phases).0;
    let stop = x.v + x.a * x.a.abs() / (2.0 * j);
    let margin = j * ts * ts;
    let target = if x.v > lim.v_max || stop > lim.v_max {
        Some(lim.v_max - margin)
    } else if x.v < lim.v_min || stop < lim.v_min {
        Some(lim.v_min + margin)
    } else {
        None
    };
    if let Some(v_target) = target {
        phases.extend(velocity_transition(
            (x.v, x.a),
            (v_target, 0.0),
            lim.a_min,
            lim.a_max,
            j,
        ));
    }
    let jerk = sample_phases(&phases, ts);
    let trajectory = Trajectory::from_jerk(start, jerk, ts);
    let e = trajectory.continuous_extremes();
    let recovery = Recovery {
        cause,
        steps: trajectory.steps(),
        duration: trajectory.duration(),
        handover: trajectory.end(),
        excess: LimitExcess {
            v_above_max: (e.v_max - original.v_max).max(0.0),
            v_below_min: (original.v_min - e.v_min).max(0.0),
            a_above_max: (e.a_max - original.a_max).max(0.0),
            a_below_min: (original.a_min - e.a_min).max(0.0),
        },
    };
    (trajectory, recovery)
}

/// The average jerk of `phases` over each period of `ts`; zero after them.
fn sample_phases(phases: &[Phase], ts: f64) -> Vec<f64> {
    let total: f64 = phases.iter().map(|p| p.0.max(0.0)).sum();
    let steps = (total / ts - 1e-9).ceil().max(0.0) as usize;
    let mut jerk = vec![0.0; steps];
    let mut t0 = 0.0;
    for &(dt, j) in phases {
        let dt = dt.max(0.0);
        let t1 = t0 + dt;
        // Spread this phase's jerk impulse j*dt over the periods it covers.
        let mut k = (t0 / ts).floor() as usize;
        while k < steps && (k as f64) * ts < t1 {
            let lo = t0.max(k as f64 * ts);
            let hi = t1.min((k + 1) as f64 * ts);
            if hi > lo {
                jerk[k] += j * (hi - lo) / ts;
            }
            k += 1;
        }
        t0 = t1;
    }
    jerk
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampled_phases_keep_the_acceleration_exact() {
        let phases = [(0.333, 1.0), (0.25, 0.0), (0.333, -1.0)];
        let jerk = sample_phases(&phases, 0.1);
        let a_end: f64 = jerk.iter().sum::<f64>() * 0.1;
        assert!(a_end.abs() < 1e-12);
        assert!(jerk.iter().all(|j| j.abs() <= 1.0 + 1e-12));
    }

    #[test]
    fn proposition_one_flags_unavoidable_overshoot() {
        let limits = Limits::symmetric(1.0, 1.0, 1.0);
        let verdict = proposition1(State::new(0.0, 0.9, 0.5), State::at_rest(1.0), &limits);
        assert!(!verdict.holds);
        assert_eq!(verdict.violations[0].condition, "(14)");
        assert!((verdict.violations[0].value - 1.025).abs() < 1e-12);
    }
}
