//! `itersteer run` as a user runs it: verdict and exit codes.

use std::process::Command;

fn itersteer(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn passing_world_exits_0_with_its_summary() {
    let o = itersteer(&["run", "worlds/low_friction_curve.toml"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = String::from_utf8(o.stdout).unwrap();
    for line in [
        "outcome            goal reached at",
        "cross-track",
        "|v|",
        "|a|",
        "|j|",
        "replans",
        "planner",
        "collisions",
        "verdict: PASS",
    ] {
        assert!(out.contains(line), "no {line:?} in\n{out}");
    }
}

#[test]
fn failing_criterion_exits_3() {
    let o = itersteer(&[
        "run",
        "worlds/low_friction_curve.toml",
        "--set",
        "criteria.max_cross_track_error=0.000001",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(3));
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        "worlds/low_friction_curve.toml (with --set criteria.max_cross_track_error=0.000001): FAIL\n"
    );
}

#[test]
fn invalid_world_exits_1() {
    let o = itersteer(&["run", "worlds/absent.toml"]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn json_summary_is_identical_for_the_same_seed() {
    let a = itersteer(&[
        "run",
        "worlds/paper_example_3.toml",
        "--json",
        "--seed",
        "4",
    ]);
    let b = itersteer(&[
        "run",
        "worlds/paper_example_3.toml",
        "--json",
        "--seed",
        "4",
    ]);
    assert!(a.status.success());
    // Everything but the wall-clock `timing` object is identical.
    let parse = |out: &[u8]| {
        let mut doc: serde_json::Value = serde_json::from_slice(out).unwrap();
        let timing = doc.as_object_mut().unwrap().remove("timing").unwrap();
        assert!(timing["wall_s"].as_f64().unwrap() > 0.0);
        assert!(timing["solve_time_max_ms"].as_f64().unwrap() > 0.0);
        doc
    };
    let doc = parse(&a.stdout);
    assert_eq!(doc, parse(&b.stdout));
    assert_eq!(doc["seed"], 4);
    assert_eq!(doc["outcome"]["kind"], "goal_reached");
}
