//! Recording a run, all in one place: the [`Recorder`] interface through
//! which the loop hands out everything it computes (steps, replans,
//! events), recorders that keep it in memory or pass it on, the
//! [`McapRecorder`] that maps it onto the MCAP channels, and
//! [`run_to_file`], which records a run into a file safely.
//!
//! The MCAP format itself (schemas, the writer, reading a file back,
//! `inspect`) is [`crate::record`]: it knows nothing of the loop, so
//! `report` and the CLI read recordings without running anything.

mod file;
mod mcap;
mod ros2;

pub(crate) use file::panic_message;
pub use file::{
    run_mirrored, run_mirrored_bag, run_to_bag, run_to_bag_with, run_to_file, run_to_file_with,
    RecordingError,
};
pub use mcap::McapRecorder;
pub use ros2::{bag_topics, Ros2Recorder};

use std::time::Duration;

use super::Outcome;
use crate::estimate::Estimate;
use crate::mtc::{GivenUp, PlanError, State, Trajectory};
use crate::sim::{Reading, TrueState};
use crate::steer::{ActiveView, Replan, ReplanOutcome, TrackingCommand, TrackingErrors};

/// Everything about one physics step.
#[derive(Clone, Debug)]
pub struct StepRecord {
    /// Physics step index.
    pub step: u64,
    /// Simulated time, s.
    pub t: f64,
    /// The true state.
    pub truth: TrueState,
    /// True arc length, m.
    pub s_true: f64,
    /// Errors of the true pose against the path and the reference.
    pub true_errors: TrackingErrors,
    /// True acceleration (10 ms difference), m/s².
    pub a_true: f64,
    /// True jerk (10 ms difference), m/s³.
    pub j_true: f64,
    /// What reached the estimator.
    pub reading: Reading,
    /// The estimate the supervisor and the controller acted on.
    pub estimate: Estimate,
    /// Estimated jerk (10 ms difference of the estimated acceleration), m/s³.
    pub j_estimated: f64,
    /// The active plan's state now.
    pub reference: State,
    /// The active plan's jerk now, m/s³.
    pub reference_jerk: f64,
    /// Errors of the estimated pose, which the controller acts on.
    pub errors: TrackingErrors,
    /// The controller's command.
    pub command: TrackingCommand,
    /// Whether the robot touched an obstacle in the step before.
    pub in_contact: bool,
    /// Whether the step counts for limit compliance.
    pub judged: bool,
}

/// One replan and its wall-clock solve time.
pub struct ReplanRecord<'a> {
    /// Simulated time, s.
    pub t: f64,
    /// What the supervisor did.
    pub replan: &'a Replan,
    /// The plan active after it.
    pub active: Option<ActiveView<'a>>,
    /// Wall-clock solve time: nondeterministic, keep it apart.
    pub solve_time: Duration,
}

/// Something worth a log line.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// The measured state was outside the limits; the planner recovered.
    Recovery {
        /// Simulated time, s.
        t: f64,
        /// The condition that failed.
        cause: String,
        /// Velocity excess, m/s.
        excess_v: f64,
        /// Acceleration excess, m/s².
        excess_a: f64,
    },
    /// No horizon met every limit; the least-violation plan is used.
    DegradedPlan {
        /// Simulated time, s.
        t: f64,
        /// The constraint it gives up.
        constraint: GivenUp,
        /// By how much, in the constraint's unit.
        amount: f64,
    },
    /// The planner failed; the previous plan stays.
    PlannerFailure {
        /// Simulated time, s.
        t: f64,
        /// The planner's error.
        error: PlanError,
    },
    /// The robot touched an obstacle.
    Collision {
        /// Simulated time, s.
        t: f64,
    },
    /// The goal was reached.
    GoalReached {
        /// Simulated time, s.
        t: f64,
    },
    /// The time-out passed.
    Timeout {
        /// Simulated time, s.
        t: f64,
    },
    /// The run was stopped from outside (Ctrl-C).
    Interrupted {
        /// Simulated time, s.
        t: f64,
    },
    /// The supervisor could not go on ([`Supervisor::fault`](crate::steer::Supervisor::fault)).
    SupervisorFailed {
        /// Simulated time, s.
        t: f64,
        /// Why.
        reason: String,
    },
    /// A true `|v|`, `|a|` or `|j|` rose above its limit plus the criteria's
    /// tolerance (once per excursion).
    LimitViolation {
        /// Simulated time, s.
        t: f64,
        /// `velocity`, `acceleration` or `jerk`.
        quantity: &'static str,
        /// The true value (m/s, m/s², m/s³).
        value: f64,
        /// The limit, same unit.
        limit: f64,
        /// The limit with the tolerance, same unit.
        bound: f64,
    },
}

impl Event {
    /// The event of a replan at `t` (s), if it is one worth a log line.
    pub fn of_replan(t: f64, outcome: &ReplanOutcome) -> Option<Event> {
        match outcome {
            ReplanOutcome::Planned {
                recovery: Some(r), ..
            } => Some(Event::Recovery {
                t,
                cause: r.cause.condition.to_string(),
                excess_v: r.excess.v_above_max.max(r.excess.v_below_min),
                excess_a: r.excess.a_above_max.max(r.excess.a_below_min),
            }),
            ReplanOutcome::Degraded { degradation, .. } => Some(Event::DegradedPlan {
                t,
                constraint: degradation.constraint,
                amount: degradation.amount,
            }),
            ReplanOutcome::Failed { error } => Some(Event::PlannerFailure {
                t,
                error: error.clone(),
            }),
            _ => None,
        }
    }

    /// The event of how a run ended; `fault` is the supervisor's, for
    /// [`Outcome::SupervisorFailed`].
    pub fn of_outcome(outcome: &Outcome, fault: Option<&str>) -> Event {
        match *outcome {
            Outcome::GoalReached { time } => Event::GoalReached { t: time },
            Outcome::Collision { time } => Event::Collision { t: time },
            Outcome::Timeout { time } => Event::Timeout { t: time },
            Outcome::Interrupted { time } => Event::Interrupted { t: time },
            Outcome::SupervisorFailed { time } => Event::SupervisorFailed {
                t: time,
                reason: fault.unwrap_or("no reason given").to_string(),
            },
        }
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        match *self {
            Event::Recovery { t, .. }
            | Event::PlannerFailure { t, .. }
            | Event::DegradedPlan { t, .. }
            | Event::Collision { t }
            | Event::GoalReached { t }
            | Event::Timeout { t }
            | Event::Interrupted { t }
            | Event::SupervisorFailed { t, .. }
            | Event::LimitViolation { t, .. } => t,
        }
    }
}

/// Receives a run's data.
pub trait Recorder {
    /// Every physics step.
    fn step(&mut self, _record: &StepRecord) {}
    /// Every replan.
    fn replan(&mut self, _record: &ReplanRecord) {}
    /// Every event.
    fn event(&mut self, _event: &Event) {}
}

/// Records nothing.
pub struct NullRecorder;

impl Recorder for NullRecorder {}

/// Keeps replans and events (and, when asked, every step) in memory.
#[derive(Default)]
pub struct MemoryRecorder {
    /// Keep every step record.
    pub keep_steps: bool,
    /// Step records, when kept.
    pub steps: Vec<StepRecord>,
    /// Replans, with the head they produced (if any): the part of the
    /// active plan that the replan planned.
    pub replans: Vec<(Replan, Option<Trajectory>)>,
    /// Events.
    pub events: Vec<Event>,
}

impl Recorder for MemoryRecorder {
    fn step(&mut self, record: &StepRecord) {
        if self.keep_steps {
            self.steps.push(record.clone());
        }
    }
    fn replan(&mut self, record: &ReplanRecord) {
        let plan = match record.replan.outcome {
            ReplanOutcome::Planned { .. } | ReplanOutcome::Degraded { .. } => {
                record.active.as_ref().map(|a| a.head.clone())
            }
            _ => None,
        };
        self.replans.push((record.replan.clone(), plan));
    }
    fn event(&mut self, event: &Event) {
        self.events.push(event.clone());
    }
}

/// Hands everything to two recorders.
pub struct Tee<'a>(pub &'a mut dyn Recorder, pub &'a mut dyn Recorder);

impl Recorder for Tee<'_> {
    fn step(&mut self, record: &StepRecord) {
        self.0.step(record);
        self.1.step(record);
    }
    fn replan(&mut self, record: &ReplanRecord) {
        self.0.replan(record);
        self.1.replan(record);
    }
    fn event(&mut self, event: &Event) {
        self.0.event(event);
        self.1.event(event);
    }
}
