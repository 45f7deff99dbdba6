//! The judge stage: the true state against the path, the limits and the
//! criteria, and whether the run has ended.

use std::collections::VecDeque;

use super::{
    Event, Outcome, RunSummary, StepRecord, Timing, DIFF_WINDOW, PUSH_EXCLUSION, STOPPED_SPEED,
};
use crate::estimate::{ArcLength, Estimate};
use crate::mtc::State;
use crate::sim::{Reading, TrueState};
use crate::steer::{TrackingCommand, TrackingErrors};
use crate::world::{DisturbanceSpec, World};

/// What the stages before the judge computed in one physics step.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Physics step index.
    pub step: u64,
    /// The true state.
    pub truth: TrueState,
    /// What reached the estimator.
    pub reading: Reading,
    /// The estimate the supervisor and the controller acted on.
    pub estimate: Estimate,
    /// The active plan's state now.
    pub reference: State,
    /// The active plan's jerk now, m/s³.
    pub reference_jerk: f64,
    /// Errors of the estimate against the path and the reference.
    pub errors: TrackingErrors,
    /// The shaped command.
    pub command: TrackingCommand,
}

/// Finite differences over a fixed window of [`DIFF_WINDOW`] steps.
pub struct Differ {
    window: VecDeque<f64>,
    dt: f64,
}

impl Differ {
    /// A difference over steps of `dt` s.
    pub fn new(dt: f64) -> Self {
        Self {
            window: VecDeque::with_capacity(DIFF_WINDOW + 1),
            dt,
        }
    }

    /// Takes the next value; returns the difference quotient over the window.
    pub fn push(&mut self, x: f64) -> f64 {
        self.window.push_back(x);
        if self.window.len() > DIFF_WINDOW + 1 {
            self.window.pop_front();
        }
        let n = self.window.len() - 1;
        if n == 0 {
            0.0
        } else {
            (self.window[n] - self.window[0]) / (n as f64 * self.dt)
        }
    }
}

/// Watches one true quantity for excursions above its criterion bound.
struct ViolationWatch {
    quantity: &'static str,
    limit: f64,
    bound: f64,
    above: bool,
}

impl ViolationWatch {
    fn new(quantity: &'static str, limit: f64, tolerance: f64) -> Self {
        Self {
            quantity,
            limit,
            bound: limit * (1.0 + tolerance),
            above: false,
        }
    }

    /// The event of a new excursion above the bound, once per excursion.
    fn check(&mut self, t: f64, value: f64) -> Option<Event> {
        let above = value.abs() > self.bound;
        let rose = above && !self.above;
        self.above = above;
        rose.then_some(Event::LimitViolation {
            t,
            quantity: self.quantity,
            value,
            limit: self.limit,
            bound: self.bound,
        })
    }
}

/// The judge of one run.
pub struct Judge<'a> {
    world: &'a World,
    summary: RunSummary,
    s_true: ArcLength,
    true_acceleration: Differ,
    true_jerk: Differ,
    estimated_jerk: Differ,
    watches: [ViolationWatch; 3],
    pushes: Vec<f64>,
    in_contact: bool,
    max_steps: u64,
}

impl<'a> Judge<'a> {
    /// The judge of `world` run with `seed`.
    pub fn new(world: &'a World, seed: u64) -> Self {
        let spec = &world.spec;
        let dt = spec.sim.dt;
        let limits = world.limits();
        let tolerance = spec.criteria.limit_tolerance;
        Judge {
            world,
            summary: RunSummary::new(world, seed),
            s_true: ArcLength::new(&world.path, world.start_s),
            true_acceleration: Differ::new(dt),
            true_jerk: Differ::new(dt),
            estimated_jerk: Differ::new(dt),
            watches: [
                ViolationWatch::new("velocity", limits.v_max.max(-limits.v_min), tolerance),
                ViolationWatch::new("acceleration", limits.a_abs_max(), tolerance),
                ViolationWatch::new("jerk", limits.j_max, tolerance),
            ],
            pushes: spec
                .disturbances
                .iter()
                .filter_map(|d| match d {
                    DisturbanceSpec::Impulse { time, .. } => Some(*time),
                    _ => None,
                })
                .collect(),
            in_contact: false,
            max_steps: (spec.goal.timeout / dt).round() as u64,
        }
    }

    /// The summary being built, for the supervise stage's counts.
    pub(super) fn summary_mut(&mut self) -> &mut RunSummary {
        &mut self.summary
    }

    /// Whether the step counts for limit compliance: the differences have a
    /// full window and no impulse happened in the last [`PUSH_EXCLUSION`] s.
    fn judged(&self, step: u64) -> bool {
        let t = step as f64 * self.world.spec.sim.dt;
        let pushed = self
            .pushes
            .iter()
            .any(|&p| t >= p && t < p + PUSH_EXCLUSION);
        step as usize > 2 * DIFF_WINDOW && !pushed
    }

    /// Judges one step: the true quantities, added to the summary.
    pub fn step(&mut self, sample: Sample) -> StepRecord {
        let path = &self.world.path;
        let truth = sample.truth;
        let true_proj = path.project_pose(truth.pose, Some(self.s_true.get()));
        let s_true = self.s_true.update(true_proj.s);
        let a_true = self.true_acceleration.push(truth.v_forward);
        let record = StepRecord {
            step: sample.step,
            t: sample.step as f64 * self.world.spec.sim.dt,
            truth,
            s_true,
            true_errors: TrackingErrors {
                along: sample.reference.s - s_true,
                lateral: true_proj.lateral,
                heading: true_proj.heading_error,
            },
            a_true,
            j_true: self.true_jerk.push(a_true),
            reading: sample.reading,
            estimate: sample.estimate,
            j_estimated: self.estimated_jerk.push(sample.estimate.a),
            reference: sample.reference,
            reference_jerk: sample.reference_jerk,
            errors: sample.errors,
            command: sample.command,
            in_contact: self.in_contact,
            judged: self.judged(sample.step),
        };
        if record.judged {
            let excess = truth.v_forward.abs() / self.world.speed_cap(s_true) - 1.0;
            self.summary.speed_cap_excess = self.summary.speed_cap_excess.max(excess);
        }
        self.summary.add_step(&record);
        record
    }

    /// The limit violations that begin at this step.
    pub fn events(&mut self, r: &StepRecord) -> Vec<Event> {
        if !r.judged {
            return Vec::new();
        }
        self.watches
            .iter_mut()
            .zip([r.truth.v_forward, r.a_true, r.j_true])
            .filter_map(|(watch, value)| watch.check(r.t, value))
            .collect()
    }

    /// How the run ends at this step, if it does: goal, collision,
    /// time-out, or `stop` asking.
    pub fn ended(&self, r: &StepRecord, stop: &dyn Fn() -> bool) -> Option<Outcome> {
        let spec = &self.world.spec;
        let t = r.t;
        let reached = if spec.goal.v.abs() < 1e-9 {
            (r.s_true - self.world.goal_s).abs() <= spec.goal.tolerance
                && r.truth.v_forward.abs() < STOPPED_SPEED
        } else {
            r.s_true >= self.world.goal_s - spec.goal.tolerance
        };
        if reached {
            Some(Outcome::GoalReached { time: t })
        } else if self.in_contact {
            Some(Outcome::Collision { time: t })
        } else if r.step >= self.max_steps {
            Some(Outcome::Timeout { time: t })
        } else if stop() {
            Some(Outcome::Interrupted { time: t })
        } else {
            None
        }
    }

    /// Whether the robot touches an obstacle after the physics step.
    pub fn contact(&mut self, in_contact: bool) {
        self.in_contact = in_contact;
    }

    /// The verdict.
    pub fn finish(mut self, outcome: Outcome, world: &World, timing: Timing) -> RunSummary {
        self.summary.goal_distance = (world.goal_s - self.s_true.get()).abs();
        self.summary.finish(outcome, world, timing);
        self.summary
    }
}
