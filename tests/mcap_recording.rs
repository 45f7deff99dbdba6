//! The MCAP file of a run, read back with the `mcap` crate's reader.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

fn record(world: &str, name: &str) -> (PathBuf, Vec<u8>) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mcap_recording");
    let path = dir.join(name);
    let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(["run", world, "--quiet", "--out", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let bytes = std::fs::read(&path).unwrap();
    (path, bytes)
}

#[test]
fn recording_has_indexed_channels_with_schemas_and_ordered_times() {
    let (_, bytes) = record("worlds/paper_example_1.toml", "ex1.mcap");
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    assert!(!summary.chunk_indexes.is_empty(), "no chunk indexes");
    assert_eq!(summary.attachment_indexes.len(), 1);
    assert_eq!(summary.metadata_indexes.len(), 2);
    let stats = summary.stats.as_ref().expect("statistics");
    assert!(stats.message_count > 1000);
    let mut topics: BTreeMap<String, (String, String)> = BTreeMap::new();
    for channel in summary.channels.values() {
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(channel.message_encoding, "protobuf");
        assert_eq!(schema.encoding, "protobuf");
        assert!(!schema.data.is_empty());
        topics.insert(
            channel.topic.clone(),
            (schema.name.clone(), channel.message_encoding.clone()),
        );
    }
    assert_eq!(topics["/tf"].0, "foxglove.FrameTransforms");
    assert_eq!(topics["/robot/pose"].0, "foxglove.PoseInFrame");
    assert_eq!(topics["/path"].0, "foxglove.PosesInFrame");
    assert_eq!(topics["/events"].0, "foxglove.Log");
    for topic in [
        "/state",
        "/tracking",
        "/planner/stats",
        "/planner/timing",
        "/plan/trajectory",
    ] {
        assert!(topics.contains_key(topic), "{topic} missing");
    }

    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut last_time: BTreeMap<String, u64> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let topic = message.channel.topic.clone();
        assert_eq!(message.log_time, message.publish_time);
        let last = last_time.entry(topic.clone()).or_insert(0);
        assert!(message.log_time >= *last, "{topic} goes back in time");
        *last = message.log_time;
        *counts.entry(topic).or_default() += 1;
    }
    assert_eq!(counts["/path"], 1);
    // 10 ms decimation over a ~5 s run.
    assert!(
        counts["/tf"] > 400 && counts["/tf"] == counts["/state"],
        "{counts:?}"
    );
    assert!(counts["/planner/stats"] >= 10);
    assert_eq!(counts["/planner/stats"], counts["/planner/timing"]);
    assert_eq!(counts["/limits"], counts["/state"]);
    assert_eq!(counts["/plan/profile"], counts["/plan/trajectory"]);
    assert!(counts["/plan/profile"] >= 5);
    assert!(counts["/events"] >= 1);
}

#[test]
fn same_run_gives_the_same_bytes_apart_from_solve_times() {
    let (_, a) = record("worlds/paper_example_3.toml", "a.mcap");
    let (_, b) = record("worlds/paper_example_3.toml", "b.mcap");
    // Everything but the wall-clock channel is identical: compare the
    // messages of every other topic.
    let collect = |bytes: &[u8]| -> Vec<(String, u64, Vec<u8>)> {
        mcap::MessageStream::new(bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .filter(|m| m.channel.topic != "/planner/timing")
            .map(|m| (m.channel.topic.clone(), m.log_time, m.data.into_owned()))
            .collect()
    };
    assert_eq!(collect(&a), collect(&b));
}

#[test]
fn failed_recording_leaves_no_file() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mcap_none");
    let _ = std::fs::remove_dir_all(&dir);
    let path = dir.join("run.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(["run", "worlds/absent.toml", "--out", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(!path.exists());
}
