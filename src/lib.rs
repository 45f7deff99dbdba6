#![warn(missing_docs)]
//! # itersteer
//!
//! A simulation-in-the-loop harness for iterative-steering navigation: a
//! differential-drive robot in a rapier2d world follows a fixed path while
//! a supervisor replans the rest of its velocity profile with the MTC
//! minimum-time planner ([`mtc`]) from the estimated state along the path.
//! Every run is judged against the world's criteria and can be recorded to
//! MCAP.
//!
//! ## Start here
//! [`prelude`] holds what most users start from, and the crate root
//! re-exports it:
//! - a world and its verdict: [`World`], [`Verdict`], [`Check`];
//! - a run: [`run`] with its [`RunOptions`] and [`RunSummary`], into a
//!   recording with [`run_to_file`] or a ROS 2 bag with [`run_to_bag`]
//!   ([`Distro`]);
//! - what a run hands out: the [`Recorder`] trait, [`MemoryRecorder`],
//!   [`McapRecorder`], [`NullRecorder`];
//! - your own replanning: the [`Supervisor`] and [`Planner`] traits and
//!   [`PeriodicSupervisor`];
//! - the planner: [`plan`] a [`PlanRequest`] of [`State`]s under
//!   [`Limits`] with [`PlannerSettings`], into a [`Plan`] or a
//!   [`PlanError`];
//! - a recording read back: [`RunLog`] ([`record::read::read`]).
//!
//! Everything else stays reachable by its module, one per stage of the
//! pipeline: [`world`], [`path`], [`sim`], [`estimate`], [`steer`],
//! [`scenario`], [`record`], [`report`], [`stats`] and the planner [`mtc`].
//!
//! ## The loop
//! One physics step is these stages in order (see [`scenario`]):
//! sense ([`sim::Sensors`]) → estimate ([`estimate::Estimator`]) →
//! supervise ([`steer::Supervisor`]) → control ([`steer::track`] and the
//! [`steer::CommandShaper`]) → actuate → physics step ([`sim::Sim`]) →
//! judge ([`scenario::Judge`]) → record ([`scenario::Recorder`]).
//!
//! ## A regression test on replanning behaviour
//! ```
//! use itersteer::scenario::{run, MemoryRecorder, RunOptions};
//! use itersteer::steer::ReplanOutcome;
//! use itersteer::world::World;
//!
//! // The embedded S-curve; `World::load` reads a file instead.
//! let world = World::default_world();
//! let mut recorder = MemoryRecorder::default();
//! let summary = run(&world, RunOptions::default(), &mut recorder);
//!
//! // Every criterion of the world holds, within 2 % of every limit.
//! assert!(summary.passed, "{:?}", summary.failed_checks);
//! assert!(summary.jerk.true_max <= summary.jerk.limit * 1.02);
//! // A replan was due every 0.2 s; it planned away from the ends of its
//! // legs (the goal and each change of the speed cap) and, in legs of
//! // varying cap, only off their plan; never from a least-violation plan.
//! assert!(summary.replans > 10);
//! assert!(summary.on_plan_skips > 10);
//! let due = summary.replans + summary.final_approach_skips + summary.on_plan_skips;
//! assert!(due > 80);
//! assert_eq!(summary.degraded_plans, 0);
//! let planned = recorder
//!     .replans
//!     .iter()
//!     .filter(|(r, _)| matches!(r.outcome, ReplanOutcome::Planned { .. }))
//!     .count();
//! assert_eq!(planned as u32, summary.replans);
//! ```
//!
//! ## Your own replanning under test
//! The loop knows replanning only through the [`steer::Supervisor`] trait.
//! A world picks a shipped one (`supervisor.kind = "mtc"`, the default, or
//! `"trapezoid"`, a simple baseline), so one sweep compares them
//! (`--set supervisor.kind=mtc,trapezoid`). Your own [`steer::Planner`]
//! runs in the same loop with [`steer::PeriodicSupervisor`] and
//! [`scenario::run_with`] (`examples/04_your_own_planner.rs`):
//! ```
//! use itersteer::mtc::{PlanError, Trajectory};
//! use itersteer::scenario::{run_with, NullRecorder, RunOptions};
//! use itersteer::steer::{PeriodicSupervisor, PlanTask, Planner, TrapezoidPlanner};
//! use itersteer::world::World;
//!
//! /// Yours: here the shipped trapezoid, planned to a goal 1 mm short.
//! struct Mine;
//! impl Planner for Mine {
//!     fn plan(&mut self, task: &PlanTask<'_>) -> Result<Trajectory, PlanError> {
//!         let mut task = *task;
//!         task.goal.s -= 0.001;
//!         TrapezoidPlanner.plan(&task)
//!     }
//! }
//!
//! let world = World::default_world();
//! let mut supervisor = PeriodicSupervisor::new(&world, Mine);
//! let summary = run_with(&world, RunOptions::default(), &mut supervisor, &mut NullRecorder);
//! assert!(summary.passed, "{:?}", summary.failed_checks);
//! ```

pub mod estimate;
/// The MTC planner, from the workspace's planner-only crate
/// (`crates/mtc`, `itersteer-mtc`): no physics, no I/O, no clock.
pub use itersteer_mtc as mtc;
pub mod path;
pub mod prelude;
pub use prelude::*;
pub mod record;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod stats;
pub mod steer;
pub mod world;
