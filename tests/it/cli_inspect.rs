//! `itersteer inspect`: what a recording holds, and clear errors on files
//! that are not finished MCAP recordings.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn itersteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(args)
        .output()
        .unwrap()
}

fn dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_inspect");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A recording of paper example 2, made once per test.
fn recording(name: &str) -> PathBuf {
    let path = dir().join(name);
    let o = itersteer(&[
        "run",
        "worlds/paper_example_2.toml",
        "--quiet",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    path
}

fn stderr_of(args: &[&str]) -> (Option<i32>, String) {
    let o = itersteer(args);
    assert!(o.stdout.is_empty());
    (o.status.code(), String::from_utf8(o.stderr).unwrap())
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn inspect_lists_channels_counts_rates_and_the_verdict() {
    let path = recording("ok.mcap");
    let o = itersteer(&["inspect", p(&path)]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8(o.stdout).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = summary.stats.as_ref().unwrap();
    for (id, channel) in &summary.channels {
        let schema = &channel.schema.as_ref().unwrap().name;
        let count = stats.channel_message_counts[id];
        assert!(count > 0, "{}: a channel without messages", channel.topic);
        let line = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(channel.topic.as_str()))
            .unwrap_or_else(|| panic!("{} missing:\n{text}", channel.topic));
        let fields: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(fields[1], schema);
        assert_eq!(fields[2], count.to_string());
        let span = (stats.message_end_time - stats.message_start_time) as f64 * 1e-9;
        assert_eq!(fields[3], format!("{:.2}", count as f64 / span));
    }
    assert!(
        text.contains("message indexes: yes, summary section: yes"),
        "{text}"
    );
    assert!(
        text.contains("run: world \"paper-example-2\", seed "),
        "{text}"
    );
    assert!(text.contains("stopped: goal reached at "), "{text}");
    assert!(text.contains("  pass reach_goal "), "{text}");
    assert!(text.ends_with("verdict: PASS\n"), "{text}");
}

#[test]
fn inspect_json_matches_the_statistics() {
    let path = recording("json.mcap");
    let o = itersteer(&["inspect", p(&path), "--json", "--verify"]);
    assert_eq!(o.status.code(), Some(0));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let stats = mcap::Summary::read(&bytes).unwrap().unwrap().stats.unwrap();
    assert_eq!(doc["messages"], stats.message_count);
    assert_eq!(doc["end_ns"], stats.message_end_time);
    assert_eq!(doc["bytes"], bytes.len());
    assert_eq!(doc["compression"], "zstd");
    assert_eq!(doc["metadata"]["summary"]["verdict"], "PASS");
    // 13 protobuf channels (no /planner/timing), the clouds of the path,
    // the goal, the footprint, the track and the plan (no obstacles or
    // zones in this world), and four signals.
    assert_eq!(doc["channels"].as_array().unwrap().len(), 13 + 5 + 4);
}

#[test]
fn inspect_rejects_a_file_that_is_not_mcap() {
    let path = dir().join("notes.txt");
    std::fs::write(&path, "not a recording\n").unwrap();
    assert_eq!(
        stderr_of(&["inspect", p(&path)]),
        (
            Some(1),
            format!(
                "error: {}: not an MCAP file: it does not begin with the MCAP magic bytes\n",
                p(&path)
            )
        )
    );
    let empty = dir().join("empty.mcap");
    std::fs::write(&empty, "").unwrap();
    assert_eq!(
        stderr_of(&["inspect", p(&empty)]).1,
        format!(
            "error: {}: not an MCAP file: it does not begin with the MCAP magic bytes\n",
            p(&empty)
        )
    );
}

#[test]
fn inspect_rejects_a_truncated_recording() {
    let path = recording("whole.mcap");
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    assert_eq!(
        stderr_of(&["inspect", p(&cut)]),
        (
            Some(1),
            format!(
                "error: {}: truncated MCAP file: {} bytes with no footer at the end (the recording did not finish)\n",
                p(&cut),
                bytes.len() / 2
            )
        )
    );
}

#[test]
fn inspect_verify_finds_a_corrupt_chunk() {
    let path = recording("good.mcap");
    let mut bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let chunk = summary.chunk_indexes.last().unwrap();
    // Zero the middle of the last chunk's compressed data.
    let middle = (chunk.chunk_start_offset + chunk.chunk_length / 2) as usize;
    bytes[middle..middle + 64].fill(0);
    let bad = dir().join("bad.mcap");
    std::fs::write(&bad, &bytes).unwrap();
    // The summary alone still reads; reading the messages does not.
    assert_eq!(itersteer(&["inspect", p(&bad)]).status.code(), Some(0));
    let (code, err) = stderr_of(&["inspect", p(&bad), "--verify"]);
    assert_eq!(code, Some(1));
    assert!(
        err.starts_with(&format!("error: {}: corrupt MCAP file: ", p(&bad))),
        "{err}"
    );
}

#[test]
fn inspect_names_a_missing_file() {
    let path = dir().join("absent.mcap");
    assert_eq!(
        stderr_of(&["inspect", p(&path)]),
        (
            Some(1),
            format!(
                "error: cannot read {}: No such file or directory (os error 2)\n",
                p(&path)
            )
        )
    );
}
