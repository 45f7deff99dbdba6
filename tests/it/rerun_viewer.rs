//! Recorded runs as Rerun sees them: Rerun's own MCAP importer (the Python
//! `rerun.chunk.McapReader` of `rerun-sdk`, pinned in
//! `tests/python/requirements.txt`; the importer behind `rerun FILE.mcap`
//! and `rerun mcap convert`) turns the scene, the robot, its track and the
//! plan into `Points3D`, the signals into `Scalars`, `/tf` into
//! `Transform3D` and `/events` into `TextLog`, on timelines from zero; and
//! the default blueprint names the views the recording fills.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::python::venv_python;
use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Records `world` into the scratch directory and returns the file.
fn record(world: &str, name: &str) -> PathBuf {
    let dir = common::fresh_dir(&format!("rerun_viewer_{name}"));
    let path = dir.join(format!("{name}.mcap"));
    let o = common::itersteer(&[
        "run",
        root().join(world).to_str().unwrap(),
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    path
}

/// What Rerun's importer makes of `path` (tests/python/rerun_check.py).
fn rerun_view(path: &Path) -> Value {
    let o = Command::new(venv_python())
        .arg(root().join("tests/python/rerun_check.py"))
        .arg(path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn archetypes(view: &Value, entity: &str) -> Vec<String> {
    view[entity]["archetypes"]
        .as_array()
        .unwrap_or_else(|| panic!("Rerun has no entity {entity}"))
        .iter()
        .map(|a| a.as_str().unwrap().to_string())
        .collect()
}

fn rows(view: &Value, entity: &str) -> u64 {
    view[entity]["rows"].as_u64().unwrap()
}

fn values(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn rerun_decodes_the_scene_robot_track_and_plan_as_points() {
    let path = record("worlds/corridor.toml", "corridor");
    let view = rerun_view(&path);
    for entity in [
        "/world/path",
        "/world/obstacles",
        "/world/goal",
        "/robot/footprint",
        "/robot/track",
        "/plan/path",
    ] {
        let found = archetypes(&view, entity);
        assert!(
            found.contains(&"rerun.archetypes.Points3D".to_string()),
            "{entity}: {found:?}"
        );
        assert!(
            found.iter().all(|a| a.starts_with("rerun.archetypes.")),
            "{entity} has generic structs: {found:?}"
        );
    }
    // The path's cloud starts where the path does; the track's last cloud
    // ends where the robot stopped.
    let log = itersteer::record::read::read(&std::fs::read(&path).unwrap()).unwrap();
    let first_path_point = values(&view["/world/path"]["first"]["Points3D:positions"][0]);
    let start = log.scene.path[0];
    assert!((first_path_point[0] - start[0]).abs() < 1e-6);
    assert!((first_path_point[1] - start[1]).abs() < 1e-6);
    let track = view["/robot/track"]["last"]["Points3D:positions"]
        .as_array()
        .unwrap();
    let end = values(track.last().unwrap());
    let &(_, x, y) = log.poses.last().unwrap();
    assert!(
        (end[0] - x).abs() < 1e-5 && (end[1] - y).abs() < 1e-5,
        "{end:?}"
    );
}

#[test]
fn rerun_decodes_the_signals_as_scalars_equal_to_the_state() {
    let path = record("worlds/low_friction_curve.toml", "low_friction");
    let view = rerun_view(&path);
    let log = itersteer::record::read::read(&std::fs::read(&path).unwrap()).unwrap();
    for entity in [
        "/signals/v",
        "/signals/a",
        "/signals/j",
        "/signals/tracking",
    ] {
        assert_eq!(
            archetypes(&view, entity),
            ["rerun.archetypes.Scalars"],
            "{entity}"
        );
        assert_eq!(rows(&view, entity), log.states.len() as u64, "{entity}");
    }
    assert_eq!(archetypes(&view, "/tf"), ["rerun.archetypes.Transform3D"]);
    assert_eq!(archetypes(&view, "/events"), ["rerun.archetypes.TextLog"]);
    assert!(
        archetypes(&view, "/world/friction_zones").contains(&"rerun.archetypes.Points3D".into())
    );
    // Rerun's CDR decoding gives back the recorded doubles exactly:
    // reference, true, measured, +limit, -limit.
    let limits = log.limits;
    for (end, state) in [
        ("first", log.states.first().unwrap()),
        ("last", log.states.last().unwrap()),
    ] {
        let [measured, truth, reference] = state.v;
        let v = values(&view["/signals/v"][end]["Scalars:scalars"]);
        assert_eq!(v[..3], [reference, truth, measured]);
        let [measured, truth, reference] = state.j;
        let j = values(&view["/signals/j"][end]["Scalars:scalars"]);
        assert_eq!(j[..3], [reference, truth, measured]);
        assert_eq!(j[3], limits[2]);
        assert_eq!(j[4], -limits[2]);
    }
}

#[test]
fn rerun_timelines_run_from_zero_as_durations() {
    let path = record("worlds/paper_example_2.toml", "paper2");
    let view = rerun_view(&path);
    for entity in ["/signals/v", "/tf", "/events", "/robot/track"] {
        assert_eq!(
            view[entity]["log_time"].as_str(),
            Some("duration[ns]"),
            "{entity}"
        );
    }
}

#[test]
fn rerun_mcap_convert_writes_the_same_archetypes_on_duration_timelines() {
    // The command line the README gives, headless, then the .rrd read back.
    let path = record("worlds/corridor.toml", "convert");
    let rrd = path.with_extension("rrd");
    let rerun = venv_python().with_file_name("rerun");
    let o = Command::new(rerun)
        .args(["mcap", "convert", "--timeline-type", "duration"])
        .args(["--application-id", "itersteer"])
        .arg(&path)
        .arg("-o")
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(venv_python())
        .arg(root().join("tests/python/rerun_check.py"))
        .arg("--rrd")
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let converted: Value = serde_json::from_slice(&o.stdout).unwrap();
    let imported = rerun_view(&path);
    for entity in [
        "/world/path",
        "/world/obstacles",
        "/robot/footprint",
        "/robot/track",
        "/plan/path",
        "/signals/v",
        "/signals/tracking",
        "/tf",
        "/events",
    ] {
        assert_eq!(
            archetypes(&converted, entity),
            archetypes(&imported, entity),
            "{entity}"
        );
        assert_eq!(
            rows(&converted, entity),
            rows(&imported, entity),
            "{entity}"
        );
        assert_eq!(
            converted[entity]["log_time"].as_str(),
            Some("duration[ns]"),
            "{entity}"
        );
    }
}

#[test]
fn rerun_blueprint_lays_out_the_recorded_entities() {
    let dir = common::fresh_dir("rerun_blueprint");
    let rbl = dir.join("itersteer.rbl");
    let o = Command::new(venv_python())
        .arg(root().join("scripts/rerun_blueprint.py"))
        .arg(&rbl)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(venv_python())
        .arg(root().join("tests/python/rerun_check.py"))
        .arg("--blueprint")
        .arg(&rbl)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let findings: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(findings["stores"], 1);
    let origins = findings["origins"].to_string();
    for origin in [
        "/signals/v",
        "/signals/a",
        "/signals/j",
        "/signals/tracking",
        "/events",
    ] {
        assert!(origins.contains(origin), "{origin} not in {origins}");
    }
    let contents = findings["contents"].to_string();
    for entity in [
        "/world/**",
        "/robot/footprint",
        "/robot/track",
        "/plan/path",
    ] {
        assert!(contents.contains(entity), "{entity} not in {contents}");
    }
    // Every entity the blueprint names is one a recording has.
    let path = record("worlds/paper_example_2.toml", "blueprint");
    let view = rerun_view(&path);
    for entity in [
        "/signals/v",
        "/signals/a",
        "/signals/j",
        "/signals/tracking",
        "/events",
        "/robot/footprint",
        "/robot/track",
        "/plan/path",
        "/world/path",
    ] {
        assert!(view.get(entity).is_some(), "the recording has no {entity}");
    }
}
