//! The MCAP file of a run, read back with the `mcap` crate and every message
//! decoded dynamically (prost-reflect) with the schema the file carries.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use itersteer::record::{RecordSettings, Topic};
use itersteer::scenario::{self, Recorder, RecordingError, RunOptions, StepRecord};
use itersteer::world::World;
use prost_reflect::{DescriptorPool, DynamicMessage, ReflectMessage, Value};

fn out_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mcap_recording");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn record_with(world: &str, name: &str, extra: &[&str]) -> (PathBuf, Vec<u8>) {
    let path = out_dir(name);
    let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(["run", world, "--quiet", "--out", path.to_str().unwrap()])
        .args(extra)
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

fn record(world: &str, name: &str) -> (PathBuf, Vec<u8>) {
    record_with(world, name, &[])
}

/// Every message decoded with its channel's schema, by topic, in file order.
fn decode_all(bytes: &[u8]) -> Vec<(String, u64, DynamicMessage)> {
    let mut pools: BTreeMap<u16, prost_reflect::MessageDescriptor> = BTreeMap::new();
    let mut out = Vec::new();
    for message in mcap::MessageStream::new(bytes).unwrap() {
        let message = message.unwrap();
        let channel = &message.channel;
        if channel.message_encoding != "protobuf" {
            continue; // the CDR signals: see `cdr_doubles`
        }
        let descriptor = pools.entry(channel.id).or_insert_with(|| {
            let schema = channel.schema.as_ref().expect("a schema");
            let pool = DescriptorPool::decode(schema.data.as_ref())
                .unwrap_or_else(|e| panic!("{}: bad FileDescriptorSet: {e}", channel.topic));
            pool.get_message_by_name(&schema.name)
                .unwrap_or_else(|| panic!("{}: schema lacks {}", channel.topic, schema.name))
        });
        let decoded = DynamicMessage::decode(descriptor.clone(), message.data.as_ref())
            .unwrap_or_else(|e| panic!("{}: decode error: {e}", channel.topic));
        out.push((channel.topic.clone(), message.log_time, decoded));
    }
    out
}

fn f64_field(m: &DynamicMessage, name: &str) -> f64 {
    m.get_field_by_name(name)
        .unwrap_or_else(|| panic!("{} has no field {name}", m.descriptor().full_name()))
        .as_f64()
        .unwrap()
}

fn str_field(m: &DynamicMessage, name: &str) -> String {
    m.get_field_by_name(name)
        .unwrap()
        .as_str()
        .unwrap()
        .to_string()
}

fn messages_field(m: &DynamicMessage, name: &str) -> Vec<DynamicMessage> {
    match m.get_field_by_name(name).unwrap().as_ref() {
        Value::List(items) => items
            .iter()
            .map(|v| v.as_message().unwrap().clone())
            .collect(),
        other => panic!("{name} is not a list: {other:?}"),
    }
}

/// A foxglove timestamp field as nanoseconds.
fn stamp_ns(m: &DynamicMessage) -> u64 {
    let t = m.get_field_by_name("timestamp").unwrap();
    let t = t.as_message().unwrap();
    let sec = t.get_field_by_name("seconds").unwrap().as_i64().unwrap() as u64;
    let nsec = t.get_field_by_name("nanos").unwrap().as_i32().unwrap() as u64;
    sec * 1_000_000_000 + nsec
}

fn metadata(bytes: &[u8], name: &str) -> BTreeMap<String, String> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    summary
        .metadata_indexes
        .iter()
        .map(|i| mcap::read::metadata(bytes, i).unwrap())
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("no {name} metadata"))
        .metadata
}

#[test]
fn every_channel_is_indexed_decodes_with_its_schema_and_is_in_time_order() {
    let (_, bytes) = record("worlds/paper_example_1.toml", "ex1.mcap");
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let stats = summary.stats.as_ref().expect("statistics");
    assert!(!summary.chunk_indexes.is_empty());
    for chunk in &summary.chunk_indexes {
        assert_eq!(chunk.compression, "zstd");
        assert!(
            !chunk.message_index_offsets.is_empty(),
            "a chunk without message indexes"
        );
    }
    assert_eq!(summary.attachment_indexes.len(), 1);
    assert_eq!(
        summary.attachment_indexes[0].name,
        "worlds/paper_example_1.toml"
    );
    assert_eq!(summary.metadata_indexes.len(), 2);

    let topics: BTreeSet<String> = summary.channels.values().map(|c| c.topic.clone()).collect();
    // Solve times are off by default; a world without obstacles or zones
    // has no clouds of them.
    let absent = [
        "/planner/timing",
        "/world/obstacles",
        "/world/friction_zones",
        "/world/speed_zones",
    ];
    let expected: BTreeSet<String> = Topic::all()
        .map(|t| t.name().to_string())
        .filter(|name| !absent.contains(&name.as_str()))
        .collect();
    assert_eq!(topics, expected);
    for c in summary.channels.values() {
        let schema = c.schema.as_ref().unwrap();
        if c.topic.starts_with("/signals/") {
            assert_eq!(c.message_encoding, "cdr");
            assert_eq!(schema.encoding, "ros2msg");
            assert_eq!(schema.name, "std_msgs/msg/Float64MultiArray");
        } else {
            assert_eq!(c.message_encoding, "protobuf");
            assert_eq!(schema.encoding, "protobuf");
        }
    }

    let decoded = decode_all(&bytes);
    let cdr: u64 = summary
        .channels
        .iter()
        .filter(|(_, c)| c.message_encoding == "cdr")
        .map(|(id, _)| stats.channel_message_counts.get(id).copied().unwrap_or(0))
        .sum();
    assert_eq!(decoded.len() as u64 + cdr, stats.message_count);
    let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
    let mut previous = 0;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        assert_eq!(message.log_time, message.publish_time);
        assert!(message.log_time >= previous, "messages out of time order");
        previous = message.log_time;
        *counts.entry(message.channel.id).or_default() += 1;
    }
    assert_eq!(counts, stats.channel_message_counts);

    let mut by_topic: BTreeMap<&str, usize> = BTreeMap::new();
    for (topic, log_time, m) in &decoded {
        *by_topic.entry(topic.as_str()).or_default() += 1;
        match topic.as_str() {
            "/state" | "/tracking" | "/limits" | "/planner/stats" => {
                assert!((f64_field(m, "t") * 1e9 - *log_time as f64).abs() < 1.0)
            }
            "/robot/pose" | "/path" | "/plan/trajectory" | "/events" => {
                assert_eq!(stamp_ns(m), *log_time)
            }
            "/tf" => {
                let tf = &messages_field(m, "transforms")[0];
                assert_eq!(stamp_ns(tf), *log_time);
                assert_eq!(str_field(tf, "parent_frame_id"), "world");
                assert_eq!(str_field(tf, "child_frame_id"), "base_link");
            }
            "/plan/profile" => {
                let t = m.get_field_by_name("t").unwrap();
                let n = t.as_list().unwrap().len();
                assert!((2..=500).contains(&n), "{n} profile samples");
            }
            _ => {}
        }
    }
    // 100 Hz per-step channels over a ~5 s run; one plan message each per
    // planned replan.
    assert!(by_topic["/tf"] > 400, "{by_topic:?}");
    for t in ["/robot/pose", "/state", "/limits", "/tracking"] {
        assert_eq!(by_topic[t], by_topic["/tf"], "{t}");
    }
    let planned = decoded
        .iter()
        .filter(|(t, _, m)| t == "/planner/stats" && str_field(m, "outcome") == "planned")
        .count();
    assert!(planned >= 5);
    assert_eq!(by_topic["/plan/profile"], planned);
    assert_eq!(by_topic["/plan/trajectory"], planned);
}

#[test]
fn scene_shows_obstacles_path_and_goal_and_is_republished_every_second() {
    let (_, bytes) = record("worlds/corridor.toml", "corridor.mcap");
    let decoded = decode_all(&bytes);
    let scenes: Vec<_> = decoded.iter().filter(|(t, _, _)| t == "/scene").collect();
    let end = decoded.last().unwrap().1 as f64 * 1e-9;
    assert_eq!(scenes.len(), end.floor() as usize + 1, "one per second");
    assert_eq!(
        decoded.iter().filter(|(t, _, _)| t == "/path").count(),
        scenes.len()
    );
    for (i, (_, log_time, m)) in scenes.iter().enumerate() {
        assert_eq!(*log_time, i as u64 * 1_000_000_000);
        let entities = messages_field(m, "entities");
        let ids: Vec<String> = entities.iter().map(|e| str_field(e, "id")).collect();
        assert_eq!(
            ids,
            [
                "obstacle/0",
                "obstacle/1",
                "obstacle/2",
                "obstacle/3",
                "path",
                "goal"
            ]
        );
        for e in &entities {
            assert_eq!(str_field(e, "frame_id"), "world");
            assert_eq!(stamp_ns(e), *log_time);
        }
        // Two walls as boxes per segment, a box, a circle as a cylinder.
        let shapes: Vec<(usize, usize)> = entities[..4]
            .iter()
            .map(|e| {
                (
                    messages_field(e, "cubes").len(),
                    messages_field(e, "cylinders").len(),
                )
            })
            .collect();
        assert!(shapes[0].0 >= 1 && shapes[1].0 >= 1, "{shapes:?}");
        assert_eq!(shapes[2], (1, 0));
        assert_eq!(shapes[3], (0, 1));
        let line = &messages_field(&entities[4], "lines")[0];
        assert!(messages_field(line, "points").len() > 100);
    }
}

#[test]
fn friction_zones_are_filled_polygons_with_their_coefficient() {
    let (_, bytes) = record("worlds/low_friction_curve.toml", "ice.mcap");
    let world = World::load(Path::new("worlds/low_friction_curve.toml")).unwrap();
    let friction = world
        .spec
        .disturbances
        .iter()
        .find_map(|d| match d {
            itersteer::world::DisturbanceSpec::FrictionZone { friction, .. } => Some(*friction),
            _ => None,
        })
        .unwrap();
    let decoded = decode_all(&bytes);
    let (_, _, scene) = decoded.iter().find(|(t, _, _)| t == "/scene").unwrap();
    let entities = messages_field(scene, "entities");
    let zone = entities
        .iter()
        .find(|e| str_field(e, "id") == "friction_zone/0")
        .expect("the friction zone");
    let triangles = &messages_field(zone, "triangles")[0];
    let points = messages_field(triangles, "points").len();
    assert!(points >= 3 && points % 3 == 0, "{points} triangle vertices");
    let text = str_field(&messages_field(zone, "texts")[0], "text");
    assert_eq!(text, format!("μ = {friction}"));
}

#[test]
fn same_world_and_seed_give_byte_identical_files() {
    let (_, a) = record("worlds/paper_example_3.toml", "a.mcap");
    let (_, b) = record("worlds/paper_example_3.toml", "b.mcap");
    assert!(a == b, "the two files differ");
    let (_, c) = record_with("worlds/paper_example_3.toml", "c.mcap", &["--seed", "2"]);
    assert_eq!(metadata(&c, "run")["seed"], "2");
}

#[test]
fn solve_times_when_asked_go_to_their_own_channel() {
    let (_, bytes) = record_with(
        "worlds/paper_example_2.toml",
        "timed.mcap",
        &["--solve-times"],
    );
    let decoded = decode_all(&bytes);
    let count = |topic: &str| decoded.iter().filter(|(t, _, _)| t == topic).count();
    assert!(count("/planner/timing") > 0);
    assert_eq!(count("/planner/timing"), count("/planner/stats"));
    for (_, _, m) in decoded.iter().filter(|(t, _, _)| t == "/planner/timing") {
        assert!(f64_field(m, "solve_time_ms") > 0.0);
    }
    let timing: serde_json::Value =
        serde_json::from_str(&metadata(&bytes, "summary")["timing"]).unwrap();
    assert!(timing["wall_s"].as_f64().unwrap() > 0.0);
    assert_eq!(metadata(&bytes, "run")["solve_times"], "true");
}

#[test]
fn metadata_holds_seed_version_criteria_and_verdict() {
    let (_, bytes) = record("worlds/wall_across_path.toml", "wall.mcap");
    let run = metadata(&bytes, "run");
    assert_eq!(run["world_file"], "worlds/wall_across_path.toml");
    assert_eq!(run["itersteer_version"], env!("CARGO_PKG_VERSION"));
    let world = World::load(Path::new("worlds/wall_across_path.toml")).unwrap();
    assert_eq!(run["seed"], world.spec.sim.seed.to_string());
    let criteria: itersteer::world::CriteriaSpec = serde_json::from_str(&run["criteria"]).unwrap();
    assert_eq!(criteria, world.spec.criteria);
    let summary = metadata(&bytes, "summary");
    assert_eq!(summary["stopped"], "collision");
    assert_eq!(summary["verdict"], "EXPECTED_FAIL");
    let json: serde_json::Value = serde_json::from_str(&summary["summary"]).unwrap();
    let no_collision = json["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "no_collision")
        .unwrap();
    assert_eq!(no_collision["passed"], false);
}

#[test]
fn events_log_every_replan_and_how_the_run_ended() {
    let (_, bytes) = record("worlds/push_recovery.toml", "push.mcap");
    let decoded = decode_all(&bytes);
    let logs: Vec<(i32, String, String)> = decoded
        .iter()
        .filter(|(t, _, _)| t == "/events")
        .map(|(_, _, m)| {
            (
                m.get_field_by_name("level")
                    .unwrap()
                    .as_enum_number()
                    .unwrap(),
                str_field(m, "name"),
                str_field(m, "message"),
            )
        })
        .collect();
    let planned = decoded
        .iter()
        .filter(|(t, _, m)| t == "/planner/stats" && str_field(m, "outcome") == "planned")
        .count();
    let replans = logs
        .iter()
        .filter(|(level, name, text)| {
            *level == 2 && name == "supervisor" && text.starts_with("replan from")
        })
        .count();
    assert_eq!(replans, planned);
    let recoveries = decoded
        .iter()
        .filter(|(t, _, m)| t == "/planner/stats" && !str_field(m, "recovery").is_empty())
        .count();
    assert!(recoveries >= 1, "the push forces a recovery");
    assert_eq!(
        logs.iter()
            .filter(|(level, _, text)| *level == 3 && text.starts_with("recovery"))
            .count(),
        recoveries
    );
    assert_eq!(
        logs.last().unwrap(),
        &(2, "run".to_string(), "goal reached".to_string())
    );
}

#[test]
fn default_world_records_under_5_mb_per_simulated_minute() {
    let path = out_dir("default.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(["run", "--quiet", "--out", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = summary.stats.unwrap();
    let minutes = (stats.message_end_time - stats.message_start_time) as f64 / 60e9;
    let per_minute = bytes.len() as f64 / minutes;
    assert!(per_minute < 5e6, "{per_minute} bytes per simulated minute");
}

#[test]
fn world_that_fails_to_load_creates_no_file_and_keeps_an_existing_one() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mcap_none");
    let _ = std::fs::remove_dir_all(&dir);
    let path = dir.join("run.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(["run", "worlds/absent.toml", "--out", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(!dir.exists(), "nothing is created for a world that fails");

    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(&path, b"previous run").unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = 3\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args([
            "run",
            bad.to_str().unwrap(),
            "--out",
            path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read(&path).unwrap(), b"previous run");
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "no temporary file left: {names:?}");
}

/// Panics once the run passes `at` seconds, like a bug deep in the loop.
struct PanicAt {
    at: f64,
}

impl Recorder for PanicAt {
    fn step(&mut self, r: &StepRecord) {
        if r.t >= self.at {
            panic!("injected failure at {:.3} s", r.t);
        }
    }
}

fn inspect(path: &Path) -> itersteer::record::inspect::Inspection {
    itersteer::record::inspect::inspect(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn run_that_fails_part_way_still_finishes_its_file_with_the_reason() {
    let world = World::load(Path::new("worlds/paper_example_1.toml")).unwrap();
    let path = out_dir("aborted.mcap");
    let _ = std::fs::remove_file(&path);
    let result = scenario::run_to_file(
        &world,
        RunOptions::default(),
        &path,
        RecordSettings::default(),
        &mut PanicAt { at: 1.0 },
        &|| false,
    );
    let Err(RecordingError::Aborted { time, reason, .. }) = result else {
        panic!("expected an aborted run");
    };
    assert_eq!(reason, "injected failure at 1.000 s");
    assert!((0.99..=1.0).contains(&time), "{time}");
    let i = inspect(&path);
    assert!(i.message_indexes && i.summary_section);
    assert_eq!(
        i.metadata["summary"]["stopped"],
        "error: injected failure at 1.000 s"
    );
    assert_eq!(i.metadata["summary"]["verdict"], "ERROR");
    // Everything up to the failure is there: 100 Hz for 1 s.
    let tf = i.channels.iter().find(|c| c.topic == "/tf").unwrap();
    assert_eq!(tf.messages, 100);
}

#[test]
fn run_stopped_from_outside_ends_interrupted_with_its_file_finished() {
    let world = World::load(Path::new("worlds/paper_example_1.toml")).unwrap();
    let path = out_dir("stopped.mcap");
    let steps = std::cell::Cell::new(0u32);
    let summary = scenario::run_to_file(
        &world,
        RunOptions::default(),
        &path,
        RecordSettings::default(),
        &mut scenario::NullRecorder,
        &|| {
            steps.set(steps.get() + 1);
            steps.get() > 2000
        },
    )
    .unwrap();
    let itersteer::scenario::Outcome::Interrupted { time } = summary.outcome else {
        panic!("{:?}", summary.outcome);
    };
    assert!((time - 2.0).abs() < 1e-9, "{time}");
    assert_eq!(summary.verdict(), itersteer::scenario::Verdict::Interrupted);
    let i = inspect(&path);
    assert_eq!(i.metadata["summary"]["stopped"], "interrupted");
    assert_eq!(i.metadata["summary"]["verdict"], "INTERRUPTED");
}

#[test]
fn every_recorded_plan_runs_to_the_goal() {
    // The S-curve's road plan has seven legs; a replan plans only the head
    // of its leg, and the recording shows the whole active plan: the head
    // and the legs it runs on into, ending at the goal.
    let (_, bytes) = record("worlds/s_curve.toml", "plans_to_goal.mcap");
    let goal_s = itersteer::world::World::load("worlds/s_curve.toml")
        .unwrap()
        .goal_s;
    let profiles: Vec<_> = decode_all(&bytes)
        .into_iter()
        .filter(|(t, _, _)| t == "/plan/profile")
        .collect();
    assert!(profiles.len() > 10);
    let arrival = |m: &DynamicMessage| f64_field(m, "t_start") + f64_field(m, "tf");
    let first = arrival(&profiles[0].2);
    for (_, _, m) in &profiles {
        let s = m.get_field_by_name("s").unwrap();
        let last = s.as_list().unwrap().last().unwrap().as_f64().unwrap();
        assert!(
            (last - goal_s).abs() < 1e-3,
            "a plan ends at s = {last}, the goal at {goal_s}"
        );
        // Every plan arrives when the first said, within 3 %.
        let at = arrival(m);
        assert!((at / first - 1.0).abs() < 0.03, "{at} against {first}");
    }
}

/// The doubles of a CDR `std_msgs/msg/Float64MultiArray` (little endian,
/// one dimension), decoded by hand from the layout the ROS 2 type defines.
fn cdr_doubles(data: &[u8]) -> Vec<f64> {
    assert_eq!(&data[..4], &[0, 1, 0, 0], "CDR little-endian header");
    let body = &data[4..];
    let u32_at = |i: usize| u32::from_le_bytes(body[i..i + 4].try_into().unwrap()) as usize;
    let dims = u32_at(0);
    let mut at = 4;
    for _ in 0..dims {
        let label = u32_at(at);
        at += 4 + label;
        at = at.div_ceil(4) * 4;
        at += 8; // size, stride
    }
    at += 4; // data_offset
    let n = u32_at(at);
    at = (at + 4).div_ceil(8) * 8;
    (0..n)
        .map(|k| f64::from_le_bytes(body[at + 8 * k..at + 8 * k + 8].try_into().unwrap()))
        .collect()
}

#[test]
fn signals_repeat_the_state_and_limits_as_ros2_arrays() {
    let (_, bytes) = record("worlds/paper_example_1.toml", "signals");
    let decoded = decode_all(&bytes);
    let states: Vec<&DynamicMessage> = decoded
        .iter()
        .filter(|(topic, _, _)| topic == "/state")
        .map(|(_, _, m)| m)
        .collect();
    let mut v_rows = Vec::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        if message.channel.topic == "/signals/v" {
            v_rows.push(cdr_doubles(&message.data));
        }
    }
    assert_eq!(v_rows.len(), states.len());
    let l = itersteer::world::World::load("worlds/paper_example_1.toml")
        .unwrap()
        .limits();
    for (row, state) in v_rows.iter().zip(&states) {
        let expected = [
            f64_field(state, "v_reference"),
            f64_field(state, "v_true"),
            f64_field(state, "v_measured"),
            l.v_max,
            l.v_min,
        ];
        assert_eq!(row[..], expected);
    }
}

#[test]
fn point_clouds_outline_the_scene_in_its_frames() {
    let (_, bytes) = record("worlds/corridor.toml", "clouds");
    let decoded = decode_all(&bytes);
    let cloud = |topic: &str| {
        decoded
            .iter()
            .find(|(t, _, _)| t == topic)
            .unwrap_or_else(|| panic!("no {topic}"))
            .2
            .clone()
    };
    for (topic, frame) in [
        ("/world/path", "world"),
        ("/world/obstacles", "world"),
        ("/robot/footprint", "base_link"),
        ("/robot/track", "world"),
        ("/plan/path", "world"),
    ] {
        let m = cloud(topic);
        assert_eq!(str_field(&m, "frame_id"), frame, "{topic}");
        let stride = m
            .get_field_by_name("point_stride")
            .unwrap()
            .as_u32()
            .unwrap();
        assert_eq!(stride, 16, "{topic}");
        let data = m.get_field_by_name("data").unwrap();
        let n = data.as_bytes().unwrap().len();
        assert!(n > 0 && n % 16 == 0, "{topic}: {n} bytes");
    }
    // Every point of the obstacles' cloud is on the outline of an obstacle
    // that `/scene` draws.
    let m = cloud("/world/obstacles");
    let data = m.get_field_by_name("data").unwrap();
    let raw = data.as_bytes().unwrap();
    let scene = itersteer::record::read::read(&bytes).unwrap().scene;
    let f32_at = |i: usize| f32::from_le_bytes(raw[i..i + 4].try_into().unwrap()) as f64;
    let on_segment = |p: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let u = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (p[0] - a[0] - u * dx).hypot(p[1] - a[1] - u * dy)
    };
    for k in 0..raw.len() / 16 {
        let p = [f32_at(16 * k), f32_at(16 * k + 4)];
        let edge = scene
            .obstacles
            .iter()
            .flat_map(|poly| (0..poly.len()).map(move |i| (poly[i], poly[(i + 1) % poly.len()])))
            .map(|(a, b)| on_segment(p, a, b))
            .chain(
                scene
                    .discs
                    .iter()
                    .map(|&(c, r)| ((p[0] - c[0]).hypot(p[1] - c[1]) - r).abs()),
            )
            .fold(f64::INFINITY, f64::min);
        assert!(
            edge < 1e-5,
            "point {p:?} is {edge} m off every obstacle outline"
        );
    }
}
