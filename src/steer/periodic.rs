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
use crate::world::{road, World};

use super::supervisor::{approach_time, deviates, ActiveView, Replan, ReplanOutcome, Supervisor};
use super::DEVIATION_HOLDOFF;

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
    /// The active plan and the physics step it starts at.
    active: Option<(Trajectory, u64)>,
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
            caps: road::cap_profile(world),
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
        let Some((trajectory, start_step)) = &self.active else {
            return step % self.replan_steps == 0;
        };
        let approach = approach_time(self.limits.v_max, self.goal.v, &self.limits);
        let left = trajectory.duration() - step.saturating_sub(*start_step) as f64 * self.dt;
        if self.goal.s - estimated.s < self.min_replan_distance || left < approach {
            return false;
        }
        if step % self.replan_steps == 0 {
            return true;
        }
        let holdoff = (DEVIATION_HOLDOFF / self.dt).round() as u64;
        let reference = self.reference(step).map(|(x, _)| x);
        step >= start_step + holdoff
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
                let outcome = ReplanOutcome::Planned {
                    kf_star: trajectory.steps(),
                    tf: trajectory.duration(),
                    lp_solves: 0,
                    recovery: None,
                    slowdown: false,
                    proposition1_holds: true,
                };
                self.active = Some((trajectory, step));
                outcome
            }
            Err(error) => ReplanOutcome::Failed { error },
        };
        Replan {
            step,
            measured: estimated,
            start: estimated,
            clamped: false,
            relaxed: false,
            v_max: self.caps.at(estimated.s).min(self.limits.v_max),
            hint: None,
            ts: self.ts,
            outcome,
        }
    }

    fn reference(&self, step: u64) -> Option<(State, f64)> {
        let (trajectory, start_step) = self.active.as_ref()?;
        let t = step.saturating_sub(*start_step) as f64 * self.dt;
        Some(trajectory.evaluate(t))
    }

    fn active(&self) -> Option<ActiveView<'_>> {
        let (trajectory, _) = self.active.as_ref()?;
        Some(ActiveView {
            head: trajectory,
            kf_star: trajectory.steps(),
            tail: Vec::new(),
            search: None,
        })
    }
}
