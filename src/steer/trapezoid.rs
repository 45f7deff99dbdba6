//! A deliberately simple planner to compare the MTC supervisor against:
//! a jerk-limited trapezoidal velocity profile, found by simulating a
//! speed controller forward, with no optimization and no LP.
//!
//! From the start it drives the velocity towards a target speed with a
//! proportional law whose acceleration is held within the limits and
//! whose rate within the jerk limit. The target is the speed cap ahead,
//! lowered to where the robot can still brake at [`TRAPEZOID_BRAKING`] of
//! `|a_min|` to every later cap and to the goal; near the goal it creeps
//! at [`CREEP_SPEED`]. So it accelerates, cruises and brakes, as a
//! trapezoid does, with rounded corners. It meets a moving goal at its
//! velocity but not its acceleration. It is not minimum time: it brakes
//! gently and starts braking by its own lag early. Selected by
//! `supervisor.kind = "trapezoid"`.

use crate::mtc::dynamics::integrate;
use crate::mtc::{PlanError, State, Trajectory};

use super::periodic::{PlanTask, Planner};

/// Braking deceleration of the target speed, as a share of `|a_min|`.
pub const TRAPEZOID_BRAKING: f64 = 0.5;
/// Speed at which the profile creeps onto a goal at rest, m/s.
pub const CREEP_SPEED: f64 = 0.01;
/// The profile ends within this distance of the goal, m.
pub const END_TOLERANCE: f64 = 1e-4;
/// A profile at rest at its goal is within this of the goal's velocity,
/// m/s, and of its acceleration, m/s².
const SETTLED: (f64, f64) = (1e-3, 1e-2);
/// Arc length over which the target's slope is differenced, m.
const SLOPE_STEP: f64 = 0.01;
/// Longest profile, s: a plan that has not reached the goal by then fails.
pub const MAX_PROFILE_TIME: f64 = 3600.0;

/// The trapezoidal planner; see the module docs.
#[derive(Clone, Copy, Debug, Default)]
pub struct TrapezoidPlanner;

impl Planner for TrapezoidPlanner {
    fn plan(&mut self, task: &PlanTask<'_>) -> Result<Trajectory, PlanError> {
        let l = &task.limits;
        // The gain at which a saturated jerk ramp ends without overshoot, 1/s.
        let gain = l.j_max / (2.0 * l.a_max);
        // Look ahead by the jerk ramp into the braking, s.
        let lead = l.a_max / l.j_max;
        let max_steps = (MAX_PROFILE_TIME / task.ts).ceil() as usize;
        let mut x = task.start;
        let mut jerk = Vec::new();
        while !arrived(x, task.goal) {
            if jerk.len() >= max_steps {
                return Err(PlanError::GoalNotReached {
                    horizon: MAX_PROFILE_TIME,
                    distance: task.goal.s - x.s,
                });
            }
            let ahead = x.s + x.v.max(0.0) * lead;
            let target = target_speed(task, ahead, x.s);
            // Feed forward the target's own rate of change, so the speed
            // loop follows a braking curve without lagging behind it.
            let slope = (target_speed(task, ahead + SLOPE_STEP, x.s) - target) / SLOPE_STEP;
            let a = (gain * (target - x.v) + slope.min(0.0) * x.v).clamp(l.a_min, l.a_max);
            let j = ((a - x.a) / task.ts).clamp(-l.j_max, l.j_max);
            x = integrate(x, j, task.ts);
            jerk.push(j);
        }
        Ok(Trajectory::from_jerk(task.start, jerk, task.ts))
    }
}

/// Whether `x` is at the goal. A goal at rest: within [`END_TOLERANCE`]
/// of it (or past it) at rest, with no acceleration left to speak of. A
/// moving goal: at its arc length, at whatever acceleration the speed
/// loop has there (the trapezoid does not match a goal's acceleration).
fn arrived(x: State, goal: State) -> bool {
    if goal.v.abs() >= CREEP_SPEED {
        return x.s >= goal.s;
    }
    let settled = (x.v - goal.v).abs() < SETTLED.0 && (x.a - goal.a).abs() < SETTLED.1;
    goal.s - x.s <= END_TOLERANCE && settled
}

/// The target speed at arc length `ahead` (m) for a robot at `s`, m/s:
/// the lowest cap from `s` to `ahead`, and the speed from which braking
/// at [`TRAPEZOID_BRAKING`] still meets every later cap and the goal.
fn target_speed(task: &PlanTask<'_>, ahead: f64, s: f64) -> f64 {
    let b = TRAPEZOID_BRAKING * task.limits.a_min.abs();
    let v_max = task.limits.v_max;
    let brake_to = |v: f64, at: f64| (v * v + 2.0 * b * (at - ahead).max(0.0)).sqrt();
    // Caps beyond this reach cannot bind below v_max.
    let reach = ahead + v_max * v_max / (2.0 * b);
    let caps = task.caps;
    let here = caps
        .steps_within(s, ahead + f64::EPSILON)
        .fold(caps.at(s), |v, (_, cap)| v.min(cap));
    let later = caps
        .steps_within(ahead, reach)
        .fold(f64::INFINITY, |v, (at, cap)| v.min(brake_to(cap, at)));
    let goal = brake_to(task.goal.v, task.goal.s);
    let target = here.min(v_max).min(later).min(goal);
    if task.goal.s - s > END_TOLERANCE {
        target.max(CREEP_SPEED.min(v_max))
    } else {
        task.goal.v
    }
}
