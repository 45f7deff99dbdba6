//! The supervise stage's interface: what the loop asks of a supervisor,
//! and what a replan tells it back.
//!
//! [`Supervisor`] is all the closed loop knows of replanning. The MTC
//! supervisor ([`MtcSupervisor`](super::MtcSupervisor)) is its first
//! implementation; [`PeriodicSupervisor`](super::PeriodicSupervisor) runs
//! any [`Planner`](super::Planner) from the estimated state to the goal,
//! so a user's replanning logic meets the same worlds, criteria,
//! recordings and sweeps (`examples/04_your_own_planner.rs`).

use crate::mtc::{Degradation, Limits, PlanError, Recovery, SearchStats, State, Trajectory};

/// Velocity deviation from the active plan that triggers a replan, m/s.
pub const DEVIATION_V: f64 = 0.05;
/// Acceleration deviation that triggers a replan, as a fraction of `a_max`.
pub const DEVIATION_A: f64 = 0.5;
/// Least time between two deviation-triggered replans, s.
pub const DEVIATION_HOLDOFF: f64 = 0.05;

/// The supervise stage: given the estimated state along the path at a
/// physics step, maybe replan; and give the reference now.
///
/// The loop calls, at every physics step `step` (`t = step · dt`):
/// [`due`](Self::due); when it says so, [`replan`](Self::replan), then
/// [`active`](Self::active) to record what it planned; and
/// [`reference`](Self::reference), which the controller tracks.
pub trait Supervisor {
    /// Whether to replan at `step` from the estimated state (`s` m, `v`
    /// m/s, `a` m/s²).
    fn due(&self, step: u64, estimated: State) -> bool;

    /// Replans from the estimated state at `step`; `sigma` holds the
    /// estimate's standard deviations of `s`, `v` and `a` (zero when
    /// unknown). Every call returns what it did, failures included: the
    /// loop counts and records each one.
    fn replan(&mut self, step: u64, estimated: State, sigma: State) -> Replan;

    /// The reference state and jerk (m/s³) at `step`; `None` before the
    /// first plan, when the loop holds the robot where it is.
    fn reference(&self, step: u64) -> Option<(State, f64)>;

    /// The active plan, as the recorder shows it; `None` without one.
    fn active(&self) -> Option<ActiveView<'_>>;

    /// The whole estimate of this physics step (pose, covariance), before
    /// [`due`](Self::due): for a supervisor that needs more than the state
    /// along the path. The default ignores it.
    fn sense(&mut self, _estimate: &crate::estimate::Estimate) {}

    /// Why the supervisor cannot go on, once it cannot (a Python
    /// supervisor's exception): the loop then ends the run as
    /// [`Outcome::SupervisorFailed`](crate::scenario::Outcome::SupervisorFailed),
    /// verdict `ERROR`. `None`, the default, while it can.
    fn fault(&self) -> Option<String> {
        None
    }
}

/// Whether `estimated` has left `reference` by more than [`DEVIATION_V`]
/// in velocity or [`DEVIATION_A`] of `a_max` (m/s²) in acceleration: a
/// push should not wait for the next replan period.
pub fn deviates(estimated: State, reference: State, a_max: f64) -> bool {
    (estimated.v - reference.v).abs() > DEVIATION_V
        || (estimated.a - reference.a).abs() > DEVIATION_A * a_max
}

/// The time a plan at the limits `l` takes to change its velocity from
/// `v_from` down to `v_to` (m/s): `(v_from − v_to)/a_max + a_max/j_max`,
/// s. With less time than this left, a minimum-time plan runs at its
/// limits, where a state a hair off it has no replan that still stops on
/// time; both supervisors keep the active plan then.
pub fn approach_time(v_from: f64, v_to: f64, l: &Limits) -> f64 {
    (v_from - v_to).max(0.0) / l.a_max + l.a_max / l.j_max
}

/// The active plan as the recorder sees it: the part the last replan
/// produced, then what it runs on into up to the goal.
#[derive(Clone, Debug)]
pub struct ActiveView<'a> {
    /// What the last replan produced, from the state it planned from.
    pub head: &'a Trajectory,
    /// The head's steps after a recovery, if any (`kf*` for an MTC plan).
    pub kf_star: usize,
    /// What the active plan runs on into after the head, in order; each
    /// starts where the one before ends. Empty when the head reaches the
    /// goal.
    pub tail: Vec<&'a Trajectory>,
    /// The MTC planner's search behind the head, when there is one.
    pub search: Option<&'a SearchStats>,
}

impl ActiveView<'_> {
    /// The whole active plan to the goal: the head and its tail, with
    /// its planned steps.
    pub fn to_goal(&self) -> (Trajectory, usize) {
        let mut trajectory = self.head.clone();
        let mut kf_star = self.kf_star;
        for t in &self.tail {
            trajectory.append((*t).clone());
            kf_star += t.steps();
        }
        (trajectory, kf_star)
    }
}

/// What one replan did.
#[derive(Clone, Debug)]
pub enum ReplanOutcome {
    /// A new plan replaced the old one.
    Planned {
        /// Its `kf*`.
        kf_star: usize,
        /// Its duration, recovery included, s.
        tf: f64,
        /// LP solves it took.
        lp_solves: usize,
        /// The recovery, when the measured state was outside the world's
        /// limits.
        recovery: Option<Recovery>,
        /// Whether the plan starts by braking to its leg's speed cap (a
        /// curve's lateral cap or a speed zone) from a state inside the
        /// world's limits but above that cap. Not a recovery.
        slowdown: bool,
        /// Whether Proposition 1 held for the measured state.
        proposition1_holds: bool,
    },
    /// No horizon met every limit from the measured state (noise or a
    /// disturbance put it where the goal cannot be reached within them):
    /// the least-violation plan replaced the old one.
    Degraded {
        /// Its horizon, steps.
        kf_star: usize,
        /// Its duration, recovery included, s.
        tf: f64,
        /// LP solves it took, the failed search included.
        lp_solves: usize,
        /// What it gives up, and by how much.
        degradation: Degradation,
    },
    /// Too close to the end of its leg (the goal, or a change of the speed
    /// cap) to replan: the active plan runs on.
    FinalApproach,
    /// In a leg of varying cap and on its plan (within the deviation
    /// thresholds): the active plan runs on, as a replan of such a leg
    /// solves LPs.
    OnPlan,
    /// The supervisor kept its active plan (a Python supervisor's
    /// `replan` returned `None`).
    Kept,
    /// The planner failed; the previous plan stays active.
    Failed {
        /// The planner's error.
        error: PlanError,
    },
}

impl ReplanOutcome {
    /// A new plan, `trajectory`, from a state inside the limits, that took
    /// `lp_solves` LPs: what a supervisor planning whole profiles reports.
    pub fn planned(trajectory: &Trajectory, lp_solves: usize) -> Self {
        ReplanOutcome::Planned {
            kf_star: trajectory.steps(),
            tf: trajectory.duration(),
            lp_solves,
            recovery: None,
            slowdown: false,
            proposition1_holds: true,
        }
    }
}

/// One replan.
#[derive(Clone, Debug)]
pub struct Replan {
    /// Physics step.
    pub step: u64,
    /// The measured state.
    pub measured: State,
    /// The state it planned from: the measured one, or that clamped onto
    /// the limits (see the module docs).
    pub start: State,
    /// Whether the measured state was clamped.
    pub clamped: bool,
    /// Whether the plan needed the full limits (the planning margin given up).
    pub relaxed: bool,
    /// The velocity limit used (its leg's speed cap), m/s.
    pub v_max: f64,
    /// The bracket hint given, steps.
    pub hint: Option<usize>,
    /// The sampling period of the plan, s.
    pub ts: f64,
    /// What happened.
    pub outcome: ReplanOutcome,
}

impl Replan {
    /// A replan from the measured state itself (not clamped, not relaxed,
    /// no bracket hint) under the velocity limit `v_max` (m/s), at `ts`.
    pub fn from_measured(
        step: u64,
        measured: State,
        v_max: f64,
        ts: f64,
        outcome: ReplanOutcome,
    ) -> Self {
        Replan {
            step,
            measured,
            start: measured,
            clamped: false,
            relaxed: false,
            v_max,
            hint: None,
            ts,
            outcome,
        }
    }
}
