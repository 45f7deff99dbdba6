//! Run a world in closed loop and assert on its replans and checks: the shape
//! of a regression test. `cargo run --example 02_run_a_world_and_assert [WORLD]`

use itersteer::scenario::{run, Event, MemoryRecorder, RunOptions};
use itersteer::world::World;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let world = match std::env::args().nth(1) {
        Some(file) => World::load(file)?,
        None => World::default_world(), // the S-curve
    };
    let mut recorder = MemoryRecorder::default();
    let summary = run(&world, RunOptions { seed: Some(1) }, &mut recorder);

    for check in &summary.checks {
        println!("{}", check.line());
    }
    let slowdowns = recorder.replans.iter().filter(|(r, _)| r.clamped).count();
    println!(
        "{} replans, {} recoveries, {} degraded, {} clamped starts; estimate RMS v error {:.4} m/s",
        summary.replans,
        summary.recoveries,
        summary.degraded_plans,
        slowdowns,
        summary.estimation.rms_v
    );

    // What a CI job would assert.
    assert!(summary.as_expected, "failed: {:?}", summary.failed_checks);
    assert_eq!(summary.planner_failures, 0);
    let violations = recorder
        .events
        .iter()
        .filter(|e| matches!(e, Event::LimitViolation { .. }))
        .count();
    assert_eq!(
        violations, 0,
        "a true limit was exceeded beyond its tolerance"
    );
    Ok(())
}
