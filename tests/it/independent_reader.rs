//! Recorded runs read by a reader this project did not write: Foxglove's
//! Python `mcap` package with `mcap-protobuf-support`, pinned in
//! `tests/python/requirements.txt` and installed into `target/python-venv`
//! by `tests/python/setup.sh` (which `.ci/run` calls; the tests call it too,
//! and it does nothing when the environment is already there).

use crate::common;

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use common::python::venv_python;

/// The reader's JSON findings, or its error message.
fn read(path: &Path) -> Result<serde_json::Value, String> {
    let o = Command::new(venv_python())
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_mcap.py"))
        .arg(path)
        .output()
        .unwrap();
    if o.status.success() {
        Ok(serde_json::from_slice(&o.stdout).unwrap())
    } else {
        Err(String::from_utf8_lossy(&o.stderr).trim().to_string())
    }
}

fn out(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("independent_reader");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn their_counts(findings: &serde_json::Value) -> BTreeMap<String, u64> {
    findings["channels"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(topic, c)| (topic.clone(), c["messages"].as_u64().unwrap()))
        .collect()
}

#[test]
fn independent_reader_decodes_every_message_of_a_recorded_run() {
    let path = out("push.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args([
            "run",
            "worlds/push_recovery.toml",
            "--quiet",
            "--solve-times",
        ])
        .arg("--out")
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let findings = read(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(their_counts(&findings), common::message_counts(&path));
    // 14 protobuf channels (with /planner/timing), the clouds of the path,
    // the goal, the footprint, the track and the plan, and four signals.
    assert_eq!(findings["channels"].as_object().unwrap().len(), 14 + 5 + 4);
    assert_eq!(
        findings["channels"]["/signals/v"]["schema"],
        "std_msgs/msg/Float64MultiArray"
    );
    assert_eq!(
        findings["channels"]["/scene"]["schema"],
        "foxglove.SceneUpdate"
    );
    assert_eq!(
        findings["channels"]["/state"]["schema"],
        "robotstate.RobotState"
    );
    assert!(findings["time_fields_checked"].as_u64().unwrap() > 1000);
    assert_eq!(findings["metadata"]["summary"]["stopped"], "goal reached");
    assert_eq!(findings["metadata"]["summary"]["verdict"], "PASS");
    assert_eq!(findings["metadata"]["run"]["world"], "push-recovery");
    assert_eq!(
        findings["attachments"][0]["name"],
        "worlds/push_recovery.toml"
    );
}

#[test]
fn independent_reader_rejects_a_file_without_message_indexes() {
    // The reader's checks can fail: a file written without message indexes.
    let path = out("unindexed.mcap");
    let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let mut writer = mcap::WriteOptions::new()
        .emit_message_indexes(false)
        .create(file)
        .unwrap();
    let schema = writer.add_schema("empty", "", &[]).unwrap();
    let channel = writer
        .add_channel(schema, "/x", "json", &BTreeMap::new())
        .unwrap();
    writer
        .write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: channel,
                sequence: 0,
                log_time: 5,
                publish_time: 5,
            },
            b"{}",
        )
        .unwrap();
    writer.finish().unwrap();
    drop(writer);
    let err = read(&path).unwrap_err();
    assert!(
        err.starts_with("read_mcap: chunk at ") && err.ends_with(" has no message indexes"),
        "{err}"
    );
}

#[test]
fn run_interrupted_by_sigint_leaves_a_finished_file_with_its_stop_reason() {
    let path = out("interrupted.mcap");
    let _ = std::fs::remove_file(&path);
    let mut child = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(["run", "worlds/figure_eight.toml", "--out"])
        .arg(&path)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The first progress line comes at 10 s of simulated time, part-way
    // through the 74 s run.
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    loop {
        line.clear();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "no progress line");
        if line.starts_with("t =") && line.contains(" replans ") {
            break;
        }
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{rest}");
    assert!(rest.contains("wrote "), "{rest}");

    let findings = read(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(their_counts(&findings), common::message_counts(&path));
    let summary = &findings["metadata"]["summary"];
    assert_eq!(summary["stopped"], "interrupted");
    assert_eq!(summary["verdict"], "INTERRUPTED");
    let end: f64 = summary["end_time_s"].as_str().unwrap().parse().unwrap();
    assert!((10.0..70.0).contains(&end), "stopped at {end} s");
    let json: serde_json::Value =
        serde_json::from_str(summary["summary"].as_str().unwrap()).unwrap();
    assert_eq!(json["outcome"]["kind"], "interrupted");
}
