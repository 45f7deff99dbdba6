//! Every example in `examples/` runs to completion (its own assertions
//! included): `cargo test` builds them, this runs them.

use std::path::PathBuf;
use std::process::Command;

/// `target/<profile>/examples`, next to this test's own `deps` folder.
fn examples_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().join("examples")
}

fn run_example(name: &str, args: &[&str]) -> String {
    let path = examples_dir().join(name);
    let o = Command::new(&path)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        o.status.success(),
        "{name} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn example_01_plans_a_profile() {
    let out = run_example("01_plan_a_profile", &[]);
    assert!(out.starts_with("kf* = "), "{out}");
}

#[test]
fn example_02_runs_a_world_and_asserts() {
    let out = run_example("02_run_a_world_and_assert", &[]);
    assert!(out.contains("pass reach_goal"), "{out}");
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/realistic_robot.toml");
    let out = run_example("02_run_a_world_and_assert", &[world]);
    assert!(out.contains("pass max_rms_cross_track_error"), "{out}");
}

#[test]
fn example_03_reads_a_recording_back() {
    let out = run_example("03_read_a_recording", &[]);
    assert!(out.contains("planned replans"), "{out}");
}

#[test]
fn example_04_runs_a_users_planner_beside_the_shipped_supervisor() {
    let out = run_example("04_your_own_planner", &[]);
    let lines: Vec<&str> = out.lines().collect();
    assert!(
        lines[0].starts_with("lowest cap   PASS  goal reached at "),
        "{out}"
    );
    assert!(
        lines[1].starts_with("world's own  PASS  goal reached at "),
        "{out}"
    );
}

#[test]
fn example_05_finds_shrinks_and_reruns_a_failure() {
    let world = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/randomized_s_curve.toml"
    );
    let out = run_example("05_hunt_a_failure", &[world]);
    let lines: Vec<&str> = out.lines().collect();
    assert!(
        lines[0].starts_with("failure at run 20; off nominal: ["),
        "{out}"
    );
    assert!(lines[0].contains("\"start.y\""), "{out}");
    assert_eq!(
        lines[1], "minimal world: FAIL, failed max_cross_track_error",
        "{out}"
    );
}
