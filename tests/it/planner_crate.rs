//! The planner is a crate of its own (`crates/mtc`, `itersteer-mtc`): a
//! user who wants only the planner builds clarabel and a few small crates,
//! nothing of the physics, the recordings, the viewers or the CLI.

use std::collections::BTreeSet;
use std::process::Command;

/// The crate names in `cargo tree -p PACKAGE -e normal` with `flags`.
fn tree(package: &str, flags: &[&str]) -> BTreeSet<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let o = Command::new(cargo)
        .args(["tree", "-p", package, "-e", "normal", "--prefix", "none"])
        .args(["--offline", "--locked"])
        .args(flags)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect()
}

#[test]
fn the_library_without_its_cli_feature_depends_on_no_cli_crate() {
    let library = tree("itersteer", &["--no-default-features"]);
    assert!(library.contains("rapier2d"), "{library:?}");
    for absent in ["clap", "indicatif", "ctrlc"] {
        assert!(!library.contains(absent), "{absent} in the library's tree");
    }
    // anyhow stays in the tree as a build-time dependency of prost's
    // derive macro; the library itself no longer depends on it.
    let direct = tree("itersteer", &["--no-default-features", "--depth", "1"]);
    assert!(!direct.contains("anyhow"), "{direct:?}");
    let tool = tree("itersteer", &["--depth", "1"]);
    for present in ["clap", "indicatif", "anyhow", "ctrlc"] {
        assert!(
            tool.contains(present),
            "{present} missing from the tool's tree"
        );
    }
    // The Python package's native module takes the library without them.
    let python = tree("itersteer-python", &[]);
    assert!(
        python.contains("pyo3") && python.contains("numpy"),
        "{python:?}"
    );
    assert!(!python.contains("clap") && !python.contains("indicatif"));
}

#[test]
fn the_planner_crate_depends_on_no_physics_io_viewer_or_cli_crate() {
    let names = tree("itersteer-mtc", &[]);
    assert!(names.contains("clarabel"), "{names:?}");
    for absent in [
        "rapier2d",
        "parry2d",
        "nalgebra",
        "tokio",
        "foxglove",
        "mcap",
        "plotters",
        "clap",
        "indicatif",
        "prost-reflect",
        "toml",
    ] {
        assert!(
            !names.contains(absent),
            "{absent} in the planner's tree: {names:?}"
        );
    }
    // Few enough to read: 42 names with their versions today, against the
    // library's 231.
    assert!(names.len() < 60, "{} crates: {names:?}", names.len());
}
