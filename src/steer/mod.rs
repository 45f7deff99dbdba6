//! The iterative-steering supervisor and the tracking controller.

pub mod controller;
pub mod supervisor;

pub use controller::{track, CommandShaper, TrackingCommand, TrackingErrors};
pub use supervisor::{Replan, ReplanOutcome, Supervisor};
