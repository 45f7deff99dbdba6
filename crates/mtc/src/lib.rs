#![warn(missing_docs)]
//! The MTC minimum-time velocity planner (Lini, Consolini, Piazzi 2009).
//!
//! Along a fixed path, find the jerk sequence, held constant over periods of
//! `Ts`, that brings `(s, v, a)` from a start to a goal state in the fewest
//! steps `kf*` while the velocity, acceleration and jerk stay within their
//! limits at every sample. A search over `kf` ([`planner`]) finds the
//! smallest feasible one; each candidate is shown feasible by a
//! constructed, verified jerk sequence ([`certificate`]) where one is found,
//! else decided by a linear-programming feasibility test ([`lp`]).
//!
//! The crate is pure: no physics, no I/O, no clock. Callers time it.
//! itersteer re-exports it as `itersteer::mtc`.
//!
//! ```
//! use itersteer_mtc::{plan, paper_example, PlannerSettings};
//! let request = paper_example(1, 0.01).unwrap();
//! let plan = plan(&request, &PlannerSettings::default()).unwrap();
//! assert_eq!(plan.kf_star, 538);
//! assert!((plan.trajectory.end().s - 2.0).abs() < 1e-6);
//! ```
//!
//! Layout, after the pipeline:
//! - [`input`] — what is asked ([`PlanRequest`], [`State`], [`Limits`]);
//! - [`settings`] — how ([`PlannerSettings`]);
//! - [`dynamics`] — the exact discretization;
//! - [`certificate`] — a horizon proved feasible without an LP;
//! - [`lp`] — one horizon's feasibility test and its outcome ([`Feasibility`]);
//! - [`continuous`] — the continuous-time minimum time (first guess, oracle)
//!   and profiles of a prescribed duration (certificates);
//! - [`outside_limits`] — Proposition 1 and the recovery of states outside the limits;
//! - [`planner`] — the bounds, the first guess and the result ([`Plan`]);
//!   beside it `validate` (the refusals), `search` (the prober and the
//!   bracket) and `least_violation` (the plan that gives up least);
//! - [`road`] — plans under a speed cap that varies along the path ([`RoadPlan`]);
//! - [`windowed`] — a leg under a cap that varies within it (a sequential LP);
//! - [`trajectory`] — the output motion and its exact evaluation;
//! - [`error`] — the error type, [`PlanError`].

pub mod certificate;
pub mod continuous;
pub mod dynamics;
pub mod error;
pub mod input;
mod least_violation;
pub mod lp;
pub mod outside_limits;
pub mod planner;
pub mod road;
mod search;
pub mod settings;
pub mod trajectory;
mod validate;
pub mod windowed;

pub use error::PlanError;
pub use input::{paper_example, Limits, PlanRequest, State};
pub use lp::{Feasibility, LpProbe, LpStatus, Proof, SampledProblem};
pub use outside_limits::{ConditionViolation, LimitExcess, Proposition1, Recovery};
pub use planner::{
    feasibility, plan, plan_least_violation, validate, Degradation, GivenUp, GuessSource,
    Minimality, Plan, SearchStats,
};
pub use road::{plan_road, tighten, CapProfile, Leg, LegCap, Piece, RoadPlan};
pub use settings::{Formulation, Method, PlannerSettings, RecoveryPolicy};
pub use trajectory::{Extremes, Trajectory};
