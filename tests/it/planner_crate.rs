//! The planner is a crate of its own (`crates/mtc`, `itersteer-mtc`): a
//! user who wants only the planner builds clarabel and a few small crates,
//! nothing of the physics, the recordings, the viewers or the CLI.

use std::process::Command;

#[test]
fn the_planner_crate_depends_on_no_physics_io_viewer_or_cli_crate() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let o = Command::new(cargo)
        .args([
            "tree",
            "-p",
            "itersteer-mtc",
            "-e",
            "normal",
            "--prefix",
            "none",
            "--offline",
            "--locked",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let tree = String::from_utf8(o.stdout).unwrap();
    let names: std::collections::BTreeSet<&str> = tree
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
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
