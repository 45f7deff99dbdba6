//! The front door: the types and functions most users start from, one
//! `use` away.
//!
//! ```
//! use itersteer::prelude::*;
//!
//! // A world in closed loop, judged against its criteria.
//! let world = World::default_world();
//! let summary = run(&world, RunOptions::default(), &mut NullRecorder);
//! assert_eq!(summary.verdict(), Verdict::Pass);
//!
//! // The planner alone.
//! let request = PlanRequest::new(
//!     State::at_rest(0.0),
//!     State::at_rest(2.0),
//!     Limits::symmetric(0.65, 0.5, 0.5),
//!     0.01,
//! );
//! let p = plan(&request, &PlannerSettings::default()).unwrap();
//! assert!(p.kf_star > 0);
//! ```
//!
//! Everything else stays reachable by its module.

pub use crate::mtc::{plan, Limits, Plan, PlanError, PlanRequest, PlannerSettings, State};
pub use crate::record::read::RunLog;
pub use crate::record::ros2::Distro;
pub use crate::scenario::{
    run, run_to_bag, run_to_file, McapRecorder, MemoryRecorder, NullRecorder, Recorder, RunOptions,
    RunSummary,
};
pub use crate::steer::{PeriodicSupervisor, Planner, Supervisor};
pub use crate::world::{Check, Override, Verdict, World, WorldError};
