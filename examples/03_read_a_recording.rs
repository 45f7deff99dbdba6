//! Record a run to MCAP, then read it back as series, as `itersteer report` does.
//! `cargo run --example 03_read_a_recording`

use itersteer::record::{read::read, RecordSettings};
use itersteer::scenario::{run_to_file, NullRecorder, RunOptions};
use itersteer::world::World;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let world = World::default_world();
    let path = std::env::temp_dir().join("itersteer-example-03.mcap");
    let settings = RecordSettings::default();
    let summary = run_to_file(
        &world,
        RunOptions::default(),
        &path,
        settings,
        &mut NullRecorder,
        &|| false,
    )?;
    println!(
        "recorded {} ({} bytes): {}",
        path.display(),
        std::fs::metadata(&path)?.len(),
        summary.verdict()
    );

    let log = read(&std::fs::read(&path)?)?;
    let worst_v = log.states.iter().map(|s| s.v[1]).fold(0.0f64, f64::max);
    let worst_error = log
        .estimates
        .iter()
        .map(|e| e.error[1].abs())
        .fold(0.0f64, f64::max);
    println!(
        "{} state samples, true v up to {worst_v:.3} m/s (limit {})",
        log.states.len(),
        log.limits[0]
    );
    println!(
        "{} estimate samples, |v error| up to {worst_error:.4} m/s",
        log.estimates.len()
    );
    println!("{} planned replans", log.planned().count());

    assert_eq!(log.planned().count() as u32, summary.replans);
    assert!(worst_v <= log.limits[0] * 1.02);
    std::fs::remove_file(&path)?;
    Ok(())
}
