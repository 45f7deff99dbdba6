//! `itersteer diff`: two recordings of the same world compared as a
//! replanning-behaviour regression, with exit codes that gate CI.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn itersteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(args)
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Records `world` with `set` overrides into `name` under the test's
/// folder; returns the file and the run's JSON summary.
fn record(name: &str, world: &str, set: &[&str]) -> (PathBuf, Value) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("diff");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(name);
    let mut args = vec!["run", world, "--json", "--out", file.to_str().unwrap()];
    for s in set {
        args.extend(["--set", s]);
    }
    let o = itersteer(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    (file, serde_json::from_str(&stdout(&o)).unwrap())
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn finding<'a>(json: &'a Value, quantity: &str) -> &'a Value {
    json["findings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["quantity"] == quantity)
        .unwrap_or_else(|| panic!("no {quantity}"))
}

#[test]
fn two_recordings_of_one_run_are_the_same() {
    let (a, _) = record("same_a.mcap", "worlds/s_curve.toml", &[]);
    let (b, _) = record("same_b.mcap", "worlds/s_curve.toml", &[]);
    let o = itersteer(&["diff", p(&a), p(&b)]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    let text = stdout(&o);
    assert!(text.ends_with("verdict: SAME\n"), "{text}");
    assert_eq!(text.matches("  ok\n").count(), 13, "{text}");
}

#[test]
fn a_changed_replan_period_differs_in_its_replans_and_exits_3() {
    let (a, run_a) = record("period_a.mcap", "worlds/s_curve.toml", &[]);
    let (b, run_b) = record(
        "period_b.mcap",
        "worlds/s_curve.toml",
        &["supervisor.replan_period=0.1"],
    );
    let o = itersteer(&["diff", p(&a), p(&b), "--json"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let json: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(json["same"], false);
    let replans = finding(&json, "replans");
    assert_eq!(replans["a"], run_a["replans"].as_f64().unwrap());
    assert_eq!(replans["b"], run_b["replans"].as_f64().unwrap());
    assert_eq!(replans["within"], false);
    assert_eq!(finding(&json, "replan_instants")["within"], false);
    // Neither run recovers: that count agrees.
    assert_eq!(finding(&json, "recoveries")["within"], true);
    let end = finding(&json, "end_time");
    assert_eq!(end["a"], run_a["duration"].as_f64().unwrap());

    // Loose enough tolerances pass the same pair.
    let o = itersteer(&[
        "diff",
        p(&a),
        p(&b),
        "--time-tolerance",
        "100",
        "--step-tolerance",
        "100000",
        "--count-tolerance",
        "1000",
        "--relative-tolerance",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
}

#[test]
fn recordings_of_two_worlds_are_refused() {
    let (a, _) = record("world_a.mcap", "worlds/s_curve.toml", &[]);
    let (b, _) = record("world_b.mcap", "worlds/corridor.toml", &[]);
    let o = itersteer(&["diff", p(&a), p(&b)]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        format!(
            "error: {} is world \"s-curve\", {} is world \"corridor\": diff compares two recordings of the same world\n",
            p(&a),
            p(&b)
        )
    );
}

#[test]
fn bad_tolerances_and_files_are_refused_with_their_reason() {
    let (a, _) = record("bad_a.mcap", "worlds/paper_example_1.toml", &[]);
    for (flag, value) in [("--time-tolerance", "-1"), ("--relative-tolerance", "NaN")] {
        let o = itersteer(&["diff", p(&a), p(&a), &format!("{flag}={value}")]);
        assert_eq!(o.status.code(), Some(1));
        assert_eq!(
            stderr(&o),
            format!("error: {flag} {value}: must be a finite number ≥ 0\n")
        );
    }
    let world = "worlds/paper_example_1.toml";
    let o = itersteer(&["diff", p(&a), world]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        format!("error: {world}: not an MCAP file: it does not begin with the MCAP magic bytes\n")
    );
}

#[test]
fn report_against_a_second_run_overlays_both() {
    let (a, _) = record("overlay_a.mcap", "worlds/s_curve.toml", &[]);
    let (b, _) = record(
        "overlay_b.mcap",
        "worlds/s_curve.toml",
        &["supervisor.kind=trapezoid"],
    );
    let dir = a.parent().unwrap();
    let svg = dir.join("overlay.svg");
    let o = itersteer(&["report", p(&a), "--against", p(&b), "--out", p(&svg)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    for (label, count) in [
        (format!("top view: {} and {}", p(&a), p(&b)), 1),
        (format!("{}: driven, replans as dots", p(&a)), 1),
        (format!("{}: driven, replans as dots", p(&b)), 1),
        (format!("(top {}, bottom {})", p(&a), p(&b)), 3),
    ] {
        assert_eq!(text.matches(label.as_str()).count(), count, "{label}");
    }
    for name in ["true v;", "true a;", "true j;"] {
        assert!(text.contains(name), "{name}");
    }
    let html = dir.join("overlay.html");
    let o = itersteer(&["report", p(&a), "--against", p(&b), "--out", p(&html)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("<figure id=\"overlay\">\n<svg"), "{page}");

    let (other, _) = record("overlay_c.mcap", "worlds/corridor.toml", &[]);
    let o = itersteer(&["report", p(&a), "--against", p(&other), "--out", p(&svg)]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        format!(
            "error: {} is world \"s-curve\", {} is world \"corridor\": --against overlays two recordings of the same world\n",
            p(&a),
            p(&other)
        )
    );
    let world = "worlds/s_curve.toml";
    let o = itersteer(&["report", p(&a), "--against", world, "--out", p(&svg)]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        format!("error: {world}: not an MCAP file: it does not begin with the MCAP magic bytes\n")
    );
}
