//! The no-jerk time-optimal bound (`world::bound`): against toppra (pinned
//! in `tests/python/requirements.txt`) on the shipped worlds, and against
//! the runs it bounds.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::python::venv_python;
use itersteer::scenario::{run, NullRecorder, Outcome, RunOptions};
use itersteer::world::bound::{no_jerk_bound, GRID_SPACING};
use itersteer::world::World;

fn world_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("worlds")
        .join(format!("{name}.toml"))
}

/// `itersteer check --format json --bound-profile`: the facts, and the CSV.
fn check(name: &str) -> (serde_json::Value, PathBuf) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no_jerk_bound");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join(format!("{name}.csv"));
    let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .arg("check")
        .arg(world_file(name))
        .args(["--format", "json", "--bound-profile"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (serde_json::from_slice(&o.stdout).unwrap(), csv)
}

/// toppra's time on `gridpoints` points from the bound's caps.
fn toppra_time(csv: &Path, world: &World, gridpoints: usize) -> f64 {
    let l = world.limits();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/topp_bound.py");
    let o = Command::new(venv_python())
        .arg(script)
        .arg(csv)
        .args([l.a_min, l.a_max, world.spec.start.v, world.spec.goal.v].map(|x| x.to_string()))
        .arg(gridpoints.to_string())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    out["time"].as_f64().unwrap()
}

#[test]
fn no_jerk_bound_agrees_with_toppra_on_the_shipped_worlds() {
    for name in ["s_curve", "corridor", "figure_eight", "low_friction_curve"] {
        let world = World::load(world_file(name)).unwrap();
        let (facts, csv) = check(name);
        let ours = facts["no_jerk_bound"].as_f64().unwrap();
        let rows = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
        let expected_rows = ((world.goal_s - world.start_s) / GRID_SPACING).ceil() as usize + 1;
        assert_eq!(rows, expected_rows, "{name}: profile rows");
        let theirs = toppra_time(&csv, &world, 4000);
        assert!(
            (ours - theirs).abs() <= 2e-3 * theirs,
            "{name}: ours {ours} s, toppra {theirs} s"
        );
    }
}

#[test]
fn no_jerk_bound_is_below_every_time_to_goal() {
    for name in ["s_curve", "corridor", "paper_example_1"] {
        let world = World::load(world_file(name)).unwrap();
        let bound = no_jerk_bound(&world, GRID_SPACING).time;
        let summary = run(&world, RunOptions::default(), &mut NullRecorder);
        let Outcome::GoalReached { time: arrival } = summary.outcome else {
            panic!("{name}: {:?}", summary.outcome);
        };
        assert_eq!(summary.no_jerk_bound, bound, "{name}: the summary's bound");
        assert!(
            bound < arrival,
            "{name}: bound {bound} s against the arrival at {arrival} s"
        );
    }
}

#[test]
fn no_jerk_bound_converges_as_the_grid_refines() {
    let world = World::load(world_file("s_curve")).unwrap();
    let coarse = no_jerk_bound(&world, 0.01).time;
    let fine = no_jerk_bound(&world, 0.001).time;
    let finer = no_jerk_bound(&world, 0.0005).time;
    assert!(
        (fine - finer).abs() < 1e-3 * finer,
        "{coarse} {fine} {finer}"
    );
    assert!(
        (coarse - finer).abs() < 1e-2 * finer,
        "{coarse} {fine} {finer}"
    );
}
