//! A supervisor for any planner: every replan period (and at once when
//! the estimate leaves the plan) it plans from the estimated state to the
//! goal with a [`Planner`], and tracks the result.
//!
//! This is the replanning logic without the MTC supervisor's road legs
//! and heads: what a user's planner needs to run against the shipped
//! worlds, criteria, recordings and sweeps. The planner sees the world's
//! limits and speed cap along the path; keeping to them is its job, and
//! the judge says whether it did.

use crate::mtc::{CapProfile, Limits, PlanError, State, Trajectory};
use crate::world::{cap, World};

use super::supervisor::{approach_time, deviates, ActiveView, Replan, ReplanOutcome, Supervisor};
use super::DEVIATION_HOLDOFF;

/// A plan being tracked, and the physics step it started at: the state a
/// supervisor that plans whole profiles keeps ([`PeriodicSupervisor`],
/// the Python package's supervisors).
#[derive(Clone, Debug)]
pub struct ActivePlan {
    /// The plan, from the state it was planned from.
    pub trajectory: Trajectory,
    /// The physics step it starts at.
    pub start_step: u64,
}

impl ActivePlan {
    /// Seconds into the plan at `step`, physics steps of `dt` s.
    fn elapsed(&self, step: u64, dt: f64) -> f64 {
        step.saturating_sub(self.start_step) as f64 * dt
    }

    /// The reference state and jerk (m/s³) at `step`.
    pub fn reference(&self, step: u64, dt: f64) -> (State, f64) {
        self.trajectory.evaluate(self.elapsed(step, dt))
    }

    /// Whether `estimated` at `step` is on the final approach to `goal`:
    /// closer than `min_replan_distance` (m), or with less time left in the
    /// plan than a change from `v_max` to the goal's velocity takes
    /// ([`approach_time`]). There a state a hair ahead of a plan at the
    /// limits has no plan that stops at the goal; this one brings the
    /// robot there.
    pub fn final_approach(
        &self,
        step: u64,
        dt: f64,
        estimated: State,
        (goal, limits): (State, &Limits),
        min_replan_distance: f64,
    ) -> bool {
        let approach = approach_time(limits.v_max, goal.v, limits);
        let left = self.trajectory.duration() - self.elapsed(step, dt);
        goal.s - estimated.s < min_replan_distance || left < approach
    }

    /// The plan as the recorder shows it: a head without a tail.
    pub fn view(&self) -> ActiveView<'_> {
        ActiveView {
            head: &self.trajectory,
            kf_star: self.trajectory.steps(),
            tail: Vec::new(),
            search: None,
        }
    }
}

/// What a [`Planner`] is asked for.
#[derive(Clone, Copy, Debug)]
pub struct PlanTask<'a> {
    /// The estimated state along the path (m, m/s, m/s²).
    pub start: State,
    /// The goal state: its arc length (m), velocity and acceleration.
    pub goal: State,
    /// The world's velocity, acceleration and jerk limits.
    pub limits: Limits,
    /// The world's speed cap along the path, m/s by arc length: the
    /// curvature cap from `a_lat_max` and the speed zones.
    pub caps: &'a CapProfile,
    /// The world's planner sampling period `Ts`, s.
    pub ts: f64,
}

/// A replanning method: from a start state to the goal.
///
/// Implement it to put your own planner into the loop with
/// [`PeriodicSupervisor`]; `itersteer` ships [`TrapezoidPlanner`](super::TrapezoidPlanner).
pub trait Planner {
    /// The profile from `task.start` to `task.goal`; it starts at
    /// `task.start` exactly. Beyond its end the loop extrapolates it at
    /// zero jerk, so a plan to a goal at rest should end at rest.
    fn plan(&mut self, task: &PlanTask<'_>) -> Result<Trajectory, PlanError>;
}

/// Runs a [`Planner`] every replan period and on deviations; see the
/// module docs.
pub struct PeriodicSupervisor<P> {
    planner: P,
    goal: State,
    limits: Limits,
    caps: CapProfile,
    ts: f64,
    dt: f64,
    replan_steps: u64,
    min_replan_distance: f64,
    /// The active plan.
    active: Option<ActivePlan>,
}

impl<P: Planner> PeriodicSupervisor<P> {
    /// `planner` in the loop of `world`, with its `supervisor` settings
    /// (replan period, `Ts`, `min_replan_distance`).
    pub fn new(world: &World, planner: P) -> Self {
        let spec = &world.spec;
        let sup = &spec.supervisor;
        PeriodicSupervisor {
            planner,
            goal: State::new(world.goal_s, spec.goal.v, spec.goal.a),
            limits: world.limits(),
            caps: cap::cap_profile(world),
            ts: sup.ts,
            dt: spec.sim.dt,
            replan_steps: ((sup.replan_period / spec.sim.dt).round() as u64).max(1),
            min_replan_distance: sup.min_replan_distance,
            active: None,
        }
    }

    /// The planner.
    pub fn planner(&self) -> &P {
        &self.planner
    }
}

impl<P: Planner> Supervisor for PeriodicSupervisor<P> {
    /// Every replan period; between them, when the estimate deviates from
    /// the plan (at most every [`DEVIATION_HOLDOFF`] s). Once a plan
    /// exists, never on the final approach: closer to the goal than
    /// `min_replan_distance`, or with less time left in the plan than a
    /// change from `v_max` to the goal's velocity takes. That last stretch
    /// of a plan at the limits leaves a state a hair ahead of it no plan
    /// that stops at the goal; the active one brings the robot there.
    fn due(&self, step: u64, estimated: State) -> bool {
        let Some(active) = &self.active else {
            return step % self.replan_steps == 0;
        };
        let goal = (self.goal, &self.limits);
        if active.final_approach(step, self.dt, estimated, goal, self.min_replan_distance) {
            return false;
        }
        if step % self.replan_steps == 0 {
            return true;
        }
        let holdoff = (DEVIATION_HOLDOFF / self.dt).round() as u64;
        let reference = self.reference(step).map(|(x, _)| x);
        step >= active.start_step + holdoff
            && reference.is_some_and(|r| deviates(estimated, r, self.limits.a_max))
    }

    fn replan(&mut self, step: u64, estimated: State, _sigma: State) -> Replan {
        let task = PlanTask {
            start: estimated,
            goal: self.goal,
            limits: self.limits,
            caps: &self.caps,
            ts: self.ts,
        };
        let outcome = match self.planner.plan(&task) {
            Ok(trajectory) => {
                let outcome = ReplanOutcome::planned(&trajectory, 0);
                self.active = Some(ActivePlan {
                    trajectory,
                    start_step: step,
                });
                outcome
            }
            Err(error) => ReplanOutcome::Failed { error },
        };
        let v_max = self.caps.at(estimated.s).min(self.limits.v_max);
        Replan::from_measured(step, estimated, v_max, self.ts, outcome)
    }

    fn reference(&self, step: u64) -> Option<(State, f64)> {
        Some(self.active.as_ref()?.reference(step, self.dt))
    }

    fn active(&self) -> Option<ActiveView<'_>> {
        Some(self.active.as_ref()?.view())
    }
}
