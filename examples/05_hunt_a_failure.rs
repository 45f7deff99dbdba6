//! Search a randomized world for the parameters that break it, shrink the
//! failure, and run the minimal world it leaves.
//! `cargo run --release --example 05_hunt_a_failure [WORLD]`
//!
//! The world file's distributions (`worlds/README.md`) are the space; the
//! search minimises the run's robustness margin with CMA-ES and stops at
//! the first generation with a failure.

use itersteer::scenario::falsify::{falsify, Settings};
use itersteer::scenario::{run, NullRecorder, RunOptions};
use itersteer::world::{Check, World};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let file = std::env::args().nth(1);
    let world = World::load(file.as_deref().unwrap_or("worlds/randomized_s_curve.toml"))?;
    let settings = Settings::default().with_budget(200).with_seed(8);
    let found = falsify(&world, &settings, &|runs, best| {
        eprintln!("{runs:4} runs, best margin {best:+.4}");
    })?;
    let Some(shrunk) = found.shrunk else {
        println!("no failure in {} runs", found.evaluations.len());
        return Ok(());
    };
    println!(
        "failure at run {}; off nominal: {:?}",
        found.found.unwrap_or(0),
        shrunk.differing
    );
    // The minimal world is a plain world: run it like any other.
    let space = world.space.as_ref().expect("falsify needs distributions");
    let minimal = space.world_at(&shrunk.quantiles, "shrunk")?;
    let options = RunOptions {
        seed: Some(minimal.spec.sim.seed),
    };
    let summary = run(&minimal, options, &mut NullRecorder);
    let failed = Check::list(&summary.failed_checks);
    println!("minimal world: {}, failed {failed}", summary.verdict());
    Ok(())
}
