//! The regression suite: every shipped world with its criteria, and small
//! seeded sweeps over replan periods and sensor noise, each run doing what
//! its world documents — passing, or failing exactly its
//! `expected_failures` (the wall across the path).

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use itersteer::scenario::{Outcome, Verdict};
use itersteer::world::Check;

use itersteer::scenario::sweep::{
    parse_seeds, parse_set, run_case, world_files, CaseResult, Format, RecordPolicy, Sweep,
};

fn run_sweep(files: &[PathBuf], sets: &[&str], seeds: Option<&str>) -> Vec<CaseResult> {
    let sets: Vec<_> = sets.iter().map(|s| parse_set(s).unwrap()).collect();
    let seeds = seeds.map(|s| parse_seeds(s).unwrap());
    let sweep = Sweep::new(files, &sets, seeds.as_deref()).unwrap();
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("regression");
    sweep
        .cases
        .par_iter()
        .map(|c| {
            run_case(
                &sweep.worlds[c.variant],
                c,
                (RecordPolicy::None, Format::Mcap),
                &out,
                &|| false,
            )
        })
        .collect()
}

fn assert_all_as_expected(results: &[CaseResult]) {
    let wrong: Vec<String> = results
        .iter()
        .filter(|r| !r.ok)
        .map(|r| format!("{} {}: {:?}", r.verdict, r.case.id, r.failed_checks))
        .collect();
    assert!(wrong.is_empty(), "{wrong:#?}");
}

#[test]
fn every_shipped_world_does_what_it_documents() {
    let files = world_files(Path::new("worlds")).unwrap();
    assert_eq!(files.len(), 17);
    let results = run_sweep(&files, &[], None);
    assert_all_as_expected(&results);
    for r in &results {
        let world = itersteer::world::World::load(Path::new(&r.case.world_file)).unwrap();
        let expected = &world.spec.criteria.expected_failures;
        if expected.is_empty() {
            assert_eq!(r.verdict, Verdict::Pass, "{}", r.case.id);
        } else {
            assert_eq!(r.verdict, Verdict::ExpectedFail, "{}", r.case.id);
            assert_eq!(
                Check::list(&r.failed_checks),
                Check::list(expected),
                "{}",
                r.case.id
            );
        }
    }
    let wall = results
        .iter()
        .find(|r| r.case.world_file.ends_with("wall_across_path.toml"))
        .unwrap();
    assert!(
        matches!(wall.ended, Some(Outcome::Collision { .. })),
        "{}",
        wall.outcome
    );
}

#[test]
fn seeded_sweep_over_replan_periods_passes() {
    let files = ["s_curve", "corridor", "low_friction_curve"]
        .map(|w| PathBuf::from(format!("worlds/{w}.toml")));
    let results = run_sweep(
        &files,
        &["supervisor.replan_period=0.1,0.2,0.5"],
        Some("1..2"),
    );
    assert_eq!(results.len(), 18);
    assert_all_as_expected(&results);
}

#[test]
fn sweep_over_sensor_noise_passes_at_the_noisy_worlds_seed_and_period() {
    // The noisy world's own seed and replan period, its noise halved and
    // kept, in position and velocity.
    let results = run_sweep(
        &[PathBuf::from("worlds/noisy_sensors.toml")],
        &[
            "disturbances[0].velocity_std=0.01,0.02",
            "disturbances[0].position_std=0.005,0.01",
        ],
        None,
    );
    assert_eq!(results.len(), 4);
    assert_all_as_expected(&results);
}

#[test]
fn world_expecting_failures_that_do_not_come_is_not_as_expected() {
    let results = run_sweep(
        &[PathBuf::from("worlds/paper_example_1.toml")],
        &["criteria.expected_failures=[\"no_collision\"]"],
        None,
    );
    assert_eq!(results[0].verdict, Verdict::UnexpectedPass);
    assert!(!results[0].ok);
}

#[test]
fn noisy_worlds_keep_their_criteria_over_fifty_seeds() {
    let files = ["noisy_sensors", "realistic_robot", "harsh_sensors"]
        .map(|w| PathBuf::from(format!("worlds/{w}.toml")));
    let results = run_sweep(&files, &[], Some("1..50"));
    assert_eq!(results.len(), 150);
    assert_all_as_expected(&results);
}

#[test]
fn randomized_worlds_keep_their_criteria_over_fifty_drawn_worlds() {
    // Each seed draws another world from the file's distributions (and,
    // for the sensors, another noise): fifty distinct worlds each.
    let files = [
        "randomized_push",
        "randomized_s_curve",
        "randomized_sensors",
    ]
    .map(|w| PathBuf::from(format!("worlds/{w}.toml")));
    let results = run_sweep(&files, &[], Some("1..50"));
    assert_eq!(results.len(), 150);
    assert_all_as_expected(&results);
    // Fifty distinct masses per world (the same field draws the same at
    // the same seed in every file: its stream is keyed by its path).
    let masses: std::collections::BTreeSet<(String, u64)> = results
        .iter()
        .map(|r| match r.parameters[0].value {
            itersteer::world::SampledValue::Number(m) => (r.world.clone(), m.to_bits()),
            _ => panic!("mass is a number"),
        })
        .collect();
    assert_eq!(masses.len(), 150);
    // randomized_s_curve declares its measured failure rate, 1.1 %: none of
    // fifty draws failing is an interval [0, 7.1 %] that holds it.
    let rates = itersteer::scenario::rate::failure_rates(&results, true);
    let s_curve = rates
        .iter()
        .find(|r| r.world == "randomized-s-curve")
        .unwrap();
    assert_eq!(
        (s_curve.failed, s_curve.runs, s_curve.declared),
        (0, 50, Some(0.011))
    );
    assert_eq!(
        s_curve.verdict,
        Some(itersteer::scenario::rate::RateVerdict::TooFewSeeds)
    );
}
