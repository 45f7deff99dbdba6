//! Real errors: the request cannot be planned. A horizon that is merely
//! infeasible is an outcome ([`Feasibility`](super::Feasibility)), not an error.

use thiserror::Error;

use super::LpStatus;

/// Why a request could not be planned.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// A field of the request or the settings is out of its domain.
    #[error("invalid {field} = {value}: {reason}")]
    InvalidInput {
        /// Dotted name of the field, e.g. `limits.v_max`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// Why it is refused.
        reason: String,
    },
    /// A step of a cap profile is out of its domain.
    #[error("invalid caps[{index}].{field} = {value}: {reason}")]
    InvalidCap {
        /// Which step, from 0.
        index: usize,
        /// `s` or `v_cap`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// Why it is refused.
        reason: String,
    },
    /// The start state is outside the limits (or fails Proposition 1) and
    /// the settings forbid recovery.
    #[error(
        "start state violates {condition}: {quantity} = {value} exceeds its bound {bound}, \
         and recovery is disabled"
    )]
    StartOutsideLimits {
        /// Which condition, e.g. `limits.v_max` or `Proposition 1 (14)`.
        condition: &'static str,
        /// What was measured, e.g. `v0 + a0^2/(2 j_max)`.
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// The bound it breaks.
        bound: f64,
    },
    /// The largest allowed horizon is shorter than the limits allow any
    /// motion from start to goal to be.
    #[error(
        "no feasible horizon: settings.max_steps = {max_steps} steps ({horizon} s at Ts = {ts} s) \
         is below the {lower_bound} steps that the limits need at least"
    )]
    HorizonTooShort {
        /// The largest horizon allowed, steps.
        max_steps: usize,
        /// That horizon in seconds.
        horizon: f64,
        /// Sampling period, s.
        ts: f64,
        /// The rigorous lower bound on `kf*`, steps.
        lower_bound: usize,
    },
    /// No horizon up to the largest allowed one is feasible.
    #[error(
        "no feasible horizon up to settings.max_steps = {max_steps} steps ({horizon} s at Ts = {ts} s): \
         the smallest violation there is {violation:.3e}, above the tolerance {tolerance:e}"
    )]
    NoFeasibleHorizon {
        /// The largest horizon tried, steps.
        max_steps: usize,
        /// That horizon in seconds.
        horizon: f64,
        /// Sampling period, s.
        ts: f64,
        /// The elastic LP's optimum at `max_steps` (SI units).
        violation: f64,
        /// The tolerance it had to meet.
        tolerance: f64,
        /// The LPs the failed search solved (its cost; not in the message).
        lp_solves: usize,
    },
    /// A planner that simulates its profile forward (not MTC's) did not
    /// reach the goal within its longest profile.
    #[error(
        "the profile does not reach the goal within {horizon} s: it ends {distance:.3} m short"
    )]
    GoalNotReached {
        /// The longest profile, s.
        horizon: f64,
        /// How far short of the goal it ends, m.
        distance: f64,
    },
    /// The interior-point solver returned neither a solution nor anything
    /// that could be verified, even on the retry.
    #[error("LP solver failed at kf = {kf}: status {status}")]
    Solver {
        /// The horizon being tested.
        kf: usize,
        /// Clarabel's last status.
        status: LpStatus,
    },
    /// The LP found a horizon feasible that the continuous-time lower
    /// bound rules out: the bound or the LP is wrong. Never expected;
    /// please report it with the request.
    #[error(
        "inconsistent search: kf = {kf} is feasible by the LP, below the continuous-time \
         lower bound of {lower_bound} steps"
    )]
    BoundContradicted {
        /// The horizon the LP found feasible.
        kf: usize,
        /// The continuous-time lower bound, steps.
        lower_bound: usize,
    },
}

impl PlanError {
    /// The LPs solved before the planner gave up: what a failed plan cost.
    pub fn lp_solves(&self) -> usize {
        match self {
            PlanError::NoFeasibleHorizon { lp_solves, .. } => *lp_solves,
            _ => 0,
        }
    }
}
