//! `itersteer check` as a user runs it.

use std::path::PathBuf;
use std::process::{Command, Output};

fn itersteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_check");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn every_shipped_world_checks_clean() {
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let o = itersteer(&["check", path.to_str().unwrap()]);
            let out = String::from_utf8(o.stdout).unwrap();
            assert!(
                o.status.success(),
                "{}: {}",
                path.display(),
                String::from_utf8_lossy(&o.stderr)
            );
            assert!(out.contains(": valid world \""), "{out}");
            for line in [
                "path ",
                "curvature ",
                "limits ",
                "lateral cap ",
                "clearance ",
                "Proposition 1 ",
            ] {
                assert!(
                    out.contains(&format!("  {line}")),
                    "{}: no {line:?} line in\n{out}",
                    path.display()
                );
            }
        }
    }
}

#[test]
fn check_without_a_file_checks_the_embedded_default() {
    let o = itersteer(&["check"]);
    assert!(o.status.success());
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(
        out.starts_with("<embedded>/s_curve.toml: valid world \"s-curve\""),
        "{out}"
    );
    assert!(
        out.contains("lateral cap        0.624 m/s on s = 1.44 .. 2.44 m"),
        "{out}"
    );
}

#[test]
fn json_has_the_world_facts() {
    let o = itersteer(&["check", "worlds/figure_eight.toml", "--format", "json"]);
    assert!(o.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["name"], "figure-eight");
    assert_eq!(doc["closed"], true);
    assert_eq!(doc["laps"], 2);
    let length = doc["path_length"].as_f64().unwrap();
    assert!((doc["goal_s"].as_f64().unwrap() - 2.0 * length).abs() < 1e-9);
    assert_eq!(doc["proposition1"]["holds"], true);
}

#[test]
fn invalid_world_exits_1_with_the_message() {
    let text = include_str!("../fixtures/base_world.toml").replacen(
        "mass = 20.0              # kg",
        "mass = -5.0",
        1,
    );
    let path = scratch("negative_mass.toml", &text);
    let o = itersteer(&["check", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        String::from_utf8(o.stderr).unwrap(),
        format!(
            "error: {}:10: robot.mass = -5: must be positive\n",
            path.display()
        )
    );
    assert!(o.stdout.is_empty());
}

#[test]
fn missing_world_exits_1() {
    let o = itersteer(&["check", "worlds/absent.toml"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8(o.stderr)
        .unwrap()
        .starts_with("error: worlds/absent.toml: cannot read the world file: "));
}

#[test]
fn binary_garbage_exits_1_without_panicking() {
    let path = scratch("garbage.toml", "\u{0}\u{1}[[[\nmass = = 3\n\u{7f}");
    let o = itersteer(&["check", path.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn check_warns_when_a_world_is_outside_the_supported_envelope() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/realistic_robot.toml"
    ))
    .unwrap()
    .replace("delay = 0.01 ", "delay = 0.08 ");
    let path = scratch("outside_envelope.toml", &text);
    let o = itersteer(&["check", path.to_str().unwrap()]);
    assert!(o.status.success());
    let out = String::from_utf8(o.stdout).unwrap();
    let warnings: Vec<&str> = out.lines().filter(|l| l.contains("warning")).collect();
    assert_eq!(
        warnings,
        ["  warning            disturbances[0].delay = 0.08: outside the supported envelope (at most 0.05 s); limit compliance is not shown there"]
    );
    // Shipped worlds are inside it.
    let o = itersteer(&[
        "check",
        concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/realistic_robot.toml"),
    ]);
    assert!(!String::from_utf8(o.stdout).unwrap().contains("warning"));
}

#[test]
fn check_still_takes_the_former_envelope_flag_for_the_bound_profile() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_check");
    std::fs::create_dir_all(&dir).unwrap();
    let (new, old) = (dir.join("bound_profile.csv"), dir.join("envelope.csv"));
    for (flag, file) in [("--bound-profile", &new), ("--envelope", &old)] {
        let o = itersteer(&["check", flag, file.to_str().unwrap()]);
        assert!(
            o.status.success(),
            "{flag}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let profile = std::fs::read_to_string(&new).unwrap();
    assert!(profile.starts_with("s,cap,speed\n"), "{}", &profile[..40]);
    // The default world's 11.1 m path every millimetre, and its header.
    assert!(
        profile.lines().count() > 10_000,
        "{}",
        profile.lines().count()
    );
    assert_eq!(std::fs::read_to_string(&old).unwrap(), profile);
}
