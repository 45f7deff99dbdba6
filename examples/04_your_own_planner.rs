//! Put your own replanning into the loop and judge it against a world's
//! criteria, beside the shipped supervisors.
//! `cargo run --release --example 04_your_own_planner [WORLD]`
//!
//! The planner here plans with the MTC planner under one speed, the
//! lowest cap on the route left (what a supervisor without cap-aware
//! plans does), and keeps a tenth of the acceleration and jerk for the
//! tracking controller: a minimum-time plan at the full limits leaves a
//! robot a hair ahead of it unable to stop at the goal. Yours can be
//! anything that returns a jerk profile from the estimated state.

use itersteer::mtc::{plan, PlanError, PlanRequest, PlannerSettings, Trajectory};
use itersteer::scenario::{run, run_with, NullRecorder, RunOptions, RunSummary};
use itersteer::steer::{PeriodicSupervisor, PlanTask, Planner};
use itersteer::world::World;

struct LowestCap;

impl Planner for LowestCap {
    fn plan(&mut self, task: &PlanTask<'_>) -> Result<Trajectory, PlanError> {
        let left = task.caps.steps_within(task.start.s, task.goal.s);
        let v_max = left.fold(task.caps.at(task.start.s), |v, (_, cap)| v.min(cap));
        let mut limits = task.limits;
        limits.v_max = v_max.min(limits.v_max);
        (limits.a_max, limits.a_min, limits.j_max) =
            (0.9 * limits.a_max, 0.9 * limits.a_min, 0.9 * limits.j_max);
        let request = PlanRequest::new(task.start, task.goal, limits, task.ts);
        // A horizon of at most 10 minutes: a search never runs away.
        let settings = PlannerSettings::default().max_steps((600.0 / task.ts) as usize);
        Ok(plan(&request, &settings)?.trajectory)
    }
}

fn line(name: &str, s: &RunSummary) {
    let end = s.outcome.describe();
    println!("{name:<12} {:<5} {end}, {} replans", s.verdict(), s.replans);
}

fn main() -> Result<(), itersteer::world::WorldError> {
    let world = match std::env::args().nth(1) {
        Some(file) => World::load(file)?,
        None => World::default_world(), // the S-curve
    };
    let options = RunOptions::default();
    let mut mine = PeriodicSupervisor::new(&world, LowestCap);
    let lowest_cap = run_with(&world, options, &mut mine, &mut NullRecorder);
    // The world's own supervisor (`supervisor.kind`, the MTC road plans).
    let shipped = run(&world, options, &mut NullRecorder);
    line("lowest cap", &lowest_cap);
    line("world's own", &shipped);
    for check in lowest_cap.checks.iter().filter(|c| !c.passed) {
        println!("  {}", check.line());
    }
    // Slower than the road plans, and (exit 3, as `itersteer run`) not
    // always within the world's criteria: what a regression test shows.
    assert!(lowest_cap.duration >= shipped.duration);
    std::process::exit(if lowest_cap.as_expected { 0 } else { 3 })
}
