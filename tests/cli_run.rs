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
    let o = itersteer(&["run", "worlds/paper_example_1.toml"]);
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
    let o = itersteer(&["run", "worlds/wall_across_path.toml", "--quiet"]);
    assert_eq!(o.status.code(), Some(3));
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        "worlds/wall_across_path.toml: FAIL\n"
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
    assert_eq!(a.stdout, b.stdout);
    let doc: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    assert_eq!(doc["seed"], 4);
    assert_eq!(doc["outcome"]["kind"], "goal_reached");
}
