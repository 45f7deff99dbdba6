//! `itersteer falsify`: the search finds the randomized S-curve's failing
//! corner, shrinks it to a minimal failing world, writes what reproduces
//! it, and refuses worlds it cannot search with exact messages.

use crate::common;
use common::{fresh_dir, itersteer};

use std::path::Path;
use std::process::Output;

use rayon::prelude::*;

use itersteer::scenario::falsify::{falsify, Method, Settings};
use itersteer::scenario::{run, NullRecorder, RunOptions};
use itersteer::world::World;

const WORLD: &str = "worlds/randomized_s_curve.toml";

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn passes(world: &World) -> bool {
    let options = RunOptions {
        seed: Some(world.spec.sim.seed),
    };
    run(world, options, &mut NullRecorder).passed
}

/// The first failing run of the default search at budget 200, without
/// shrinking, for seeds 1 to 10; each search keeps its budget.
fn first_failures(world: &World) -> Vec<Option<usize>> {
    (1..=10u64)
        .into_par_iter()
        .map(|seed| {
            let settings = Settings::default()
                .with_budget(200)
                .with_seed(seed)
                .with_shrink(false);
            let f = falsify(world, &settings, &|_, _| {}).unwrap();
            assert!(f.evaluations.len() <= 200);
            assert!(f.shrunk.is_none());
            f.found
        })
        .collect()
}

#[test]
fn falsify_finds_a_failure_within_200_runs_in_9_of_10_searches() {
    // Only the search is counted here: shrinking is the next test's.
    let found = first_failures(&World::load(WORLD).unwrap());
    let hits = found.iter().flatten().count();
    assert!(hits >= 9, "{found:?}");
    eprintln!("the first failing run of each search: {found:?}");
}

#[test]
fn shrunk_failure_fails_and_each_remaining_field_is_needed() {
    let world = World::load(WORLD).unwrap();
    let settings = Settings::default().with_budget(200).with_seed(8);
    let f = falsify(&world, &settings, &|_, _| {}).unwrap();
    let shrunk = f.shrunk.expect("seed 8 finds the corner");
    assert!(shrunk.margin < 0.0);
    let space = world.space.clone().unwrap();
    let minimal = space.world_at(&shrunk.quantiles, "shrunk").unwrap();
    assert!(!passes(&minimal));
    // Fewer fields than the search's failure, and each one needed: back at
    // nominal, the run passes.
    let before_differing = shrunk
        .before
        .iter()
        .zip(space.nominal())
        .filter(|(s, n)| s.quantile != *n)
        .count();
    assert!(shrunk.differing.len() < before_differing, "{shrunk:?}");
    assert!(shrunk.differing.contains(&"start.y".to_string()));
    let nominal = space.nominal();
    for field in &shrunk.differing {
        let k = space
            .parameters
            .iter()
            .position(|p| &p.field == field)
            .unwrap();
        let mut u = shrunk.quantiles.clone();
        u[k] = nominal[k];
        assert!(passes(&space.world_at(&u, "test").unwrap()), "{field}");
    }
    // The fields not listed are at their nominal values.
    for (s, n) in shrunk.after.iter().zip(&nominal) {
        assert_eq!(shrunk.differing.contains(&s.field), s.quantile != *n);
    }
}

#[test]
fn falsify_writes_a_minimal_world_that_fails_its_recording_and_its_results() {
    let out = fresh_dir("falsify_cli");
    let o = itersteer(&[
        "falsify",
        WORLD,
        "--budget",
        "200",
        "--seed",
        "8",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("failure found at run 20"), "{text}");
    let minimal = out.join("randomized_s_curve.minimal.toml");
    let rerun = itersteer(&["run", minimal.to_str().unwrap(), "--quiet"]);
    assert_eq!(rerun.status.code(), Some(3));
    assert!(Path::new(&out.join("randomized_s_curve.minimal.mcap")).exists());
    let results: serde_json::Value = serde_json::from_slice(
        &std::fs::read(out.join("randomized_s_curve.falsify.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(results["method"], "portfolio");
    assert_eq!(results["found"], 20);
    let generations = results["best_per_generation"].as_array().unwrap();
    assert_eq!(generations.len(), 3);
    assert!(generations[2].as_f64().unwrap() < 0.0);
    assert_eq!(results["shrunk"]["before"].as_array().unwrap().len(), 8);
    assert_eq!(results["shrunk"]["after"].as_array().unwrap().len(), 8);
    assert!(results["evaluations"][20]["margin"].as_f64().unwrap() < 0.0);
}

#[test]
fn falsify_gives_the_same_search_on_one_job_and_on_two() {
    let results = |jobs: &str| {
        let out = fresh_dir(&format!("falsify_jobs{jobs}"));
        let o = itersteer(&[
            "falsify",
            WORLD,
            "--budget",
            "40",
            // A search that fails nowhere in its budget: all 40 runs are
            // the search's, spread over the jobs, none of them shrinking's
            // (which is sequential, whatever the jobs).
            "--seed",
            "9",
            "--jobs",
            jobs,
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        std::fs::read(out.join("randomized_s_curve.falsify.json")).unwrap()
    };
    assert_eq!(results("1"), results("2"));
}

#[test]
fn falsify_exits_0_when_the_budget_runs_out_without_a_failure() {
    let out = fresh_dir("falsify_budget");
    let o = itersteer(&[
        "falsify",
        WORLD,
        "--budget",
        "20",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("no failure within the budget"));
    assert!(!out.join("randomized_s_curve.minimal.toml").exists());
    let results: serde_json::Value = serde_json::from_slice(
        &std::fs::read(out.join("randomized_s_curve.falsify.json")).unwrap(),
    )
    .unwrap();
    assert!(results["shrunk"].is_null());
    // The nominal run and one whole generation of 10: a second one would
    // pass the budget.
    assert_eq!(results["evaluations"].as_array().unwrap().len(), 11);
}

#[test]
fn random_search_is_the_baseline_method() {
    let world = World::load(WORLD).unwrap();
    // 20 runs: the test asserts where the draws fall and the budget, no
    // statistic over them (60 before; cut for CI's time, issue 28).
    let settings = Settings::default()
        .with_budget(20)
        .with_method(Method::Random)
        .with_seed(3);
    let f = falsify(&world, &settings, &|_, _| {}).unwrap();
    assert_eq!(f.method, Method::Random);
    // Its draws spread over the whole box, unlike a search from nominal.
    assert!(f.evaluations.len() > 2);
    for e in &f.evaluations[1..] {
        assert!(e.parameters.iter().all(|p| p.quantile != 0.5), "{e:?}");
    }
    assert!(f.evaluations.len() <= 20);
}

#[test]
fn worlds_that_cannot_be_falsified_are_refused() {
    let cases: [(&[&str], &str); 4] = [
        (
            &["falsify", "worlds/s_curve.toml"],
            "error: worlds/s_curve.toml: has no distribution to search: give a field a uniform, normal or choice (see worlds/README.md)\n",
        ),
        (
            &["falsify", WORLD, "--set", "criteria.expected_failures=[\"max_cross_track_error\"]"],
            "error: worlds/randomized_s_curve.toml (with --set criteria.expected_failures=[\"max_cross_track_error\"]): criteria.expected_failures = [max_cross_track_error]: falsify searches for failures of a world expected to pass\n",
        ),
        (
            &["falsify", WORLD, "--check", "max_heading_error"],
            "error: worlds/randomized_s_curve.toml: --check max_heading_error: the world does not check it\n",
        ),
        (&["falsify", WORLD, "--budget", "0"], "error: --budget 0: needs at least one run\n"),
    ];
    for (args, message) in cases {
        let out = fresh_dir("falsify_refused");
        let mut args = args.to_vec();
        args.extend(["--out", out.to_str().unwrap()]);
        let o = itersteer(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert_eq!(stderr(&o), message);
        let written = std::fs::read_dir(&out).unwrap().count();
        assert_eq!(written, 0, "{args:?} wrote output");
    }
}

#[test]
fn portfolio_finds_the_region_behind_a_flat_margin_in_10_of_10_searches() {
    // The benchmark world whose failing region (tyre friction in the bottom
    // 1.2 % of its range, a_max in its upper part) sits behind a margin of
    // about 0.09 everywhere else: CMA-ES alone found it in 2 of 20 searches,
    // uniform random draws find it within 200 runs with probability 74 %
    // (benches/falsification/README.md).
    let world = World::load("benches/falsification/flat_margin.toml").unwrap();
    for seed in 1..=10u64 {
        let settings = Settings::default()
            .with_budget(200)
            .with_seed(seed)
            .with_shrink(false);
        let f = falsify(&world, &settings, &|_, _| {}).unwrap();
        assert_eq!(f.method, Method::Portfolio);
        let found = f.found.unwrap_or_else(|| panic!("seed {seed}: no failure"));
        // Within the space-filling start: half the budget.
        assert!(found < 100, "seed {seed}: found at run {found}");
        assert!(f.evaluations.len() <= 200);
    }
}

#[test]
fn portfolio_finds_the_interior_band_past_its_plateaus_in_9_of_10_searches() {
    // The benchmark world whose failures lie in one band of push times
    // (quantiles 0.68-0.72), beside two plateaus where the jerk limit's
    // margin is lower than anywhere but the band: CMA-ES from the start's
    // best point wandered a plateau. Uniform random draws find the band
    // within 200 runs with probability 71 %, 9 or more of 10 searches
    // with probability 0.16 (benches/falsification/README.md; scipy's
    // binom.sf).
    let found = first_failures(&World::load("benches/falsification/band.toml").unwrap());
    // The local searches come after the space-filling start (half the
    // budget): a failure found past it was found by them or by CMA-ES.
    let hits = found.iter().flatten().count();
    assert!(hits >= 9, "{found:?}");
    assert!(found.iter().flatten().any(|&i| i >= 100), "{found:?}");
}

#[test]
fn every_method_keeps_its_budget_and_repeats_for_its_seed() {
    // The two-parameter corner world: cheap runs, and failures for every
    // method to stop at, or not.
    let world = World::load("benches/falsification/corner.toml").unwrap();
    for method in Method::ALL {
        let settings = Settings::default()
            .with_budget(37)
            .with_seed(3)
            .with_method(method)
            .with_shrink(false);
        let a = falsify(&world, &settings, &|_, _| {}).unwrap();
        let b = falsify(&world, &settings, &|_, _| {}).unwrap();
        assert!(
            a.evaluations.len() <= 37,
            "{method:?}: {}",
            a.evaluations.len()
        );
        assert_eq!(a.found, b.found, "{method:?}");
        let quantiles = |f: &itersteer::scenario::falsify::Falsification| -> Vec<Vec<u64>> {
            f.evaluations
                .iter()
                .map(|e| e.parameters.iter().map(|p| p.quantile.to_bits()).collect())
                .collect()
        };
        assert_eq!(quantiles(&a), quantiles(&b), "{method:?}");
        // Every draw inside the box.
        for e in &a.evaluations {
            assert!(e
                .parameters
                .iter()
                .all(|p| p.quantile > 0.0 && p.quantile < 1.0));
        }
    }
}
