//! The supervise and control stages: the [`Supervisor`] interface and its
//! implementations, and the tracking controller.
//!
//! - [`MtcSupervisor`]: road plans with the MTC planner (the default,
//!   `supervisor.kind = "mtc"`);
//! - [`PeriodicSupervisor`] with any [`Planner`], such as the
//!   [`TrapezoidPlanner`] (`supervisor.kind = "trapezoid"`) or your own;
//! - [`for_world`]: the one a world selects.

pub mod controller;
pub mod mtc_supervisor;
pub mod periodic;
pub mod supervisor;
pub mod trapezoid;

pub use controller::{track, CommandShaper, TrackingCommand, TrackingErrors};
pub use mtc_supervisor::MtcSupervisor;
pub use periodic::{ActivePlan, PeriodicSupervisor, PlanTask, Planner};
pub use supervisor::{
    approach_time, deviates, ActiveView, Replan, ReplanOutcome, Supervisor, DEVIATION_A,
    DEVIATION_HOLDOFF, DEVIATION_V,
};
pub use trapezoid::TrapezoidPlanner;

use crate::world::{SupervisorKind, World};

/// The supervisor that `world` selects (`supervisor.kind`).
pub fn for_world(world: &World) -> Box<dyn Supervisor> {
    match world.spec.supervisor.kind {
        SupervisorKind::Mtc => Box::new(MtcSupervisor::new(world)),
        SupervisorKind::Trapezoid => Box::new(PeriodicSupervisor::new(world, TrapezoidPlanner)),
    }
}
