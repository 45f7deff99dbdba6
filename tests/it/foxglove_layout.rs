//! The shipped Foxglove / Lichtblick layout (`docs/foxglove-layout.json`)
//! names only what a recording has: every panel in its tree is configured,
//! every topic is a channel of a recorded run, every message path leads
//! through that channel's schema to a field (a number, for a plot), and the
//! 3D panel follows a frame that `/tf` publishes.

use std::collections::{BTreeMap, BTreeSet};

use prost_reflect::{DescriptorPool, DynamicMessage, Kind, MessageDescriptor};
use serde_json::Value;

use itersteer::record::RecordSettings;
use itersteer::scenario::{run_to_file, NullRecorder, RunOptions};
use itersteer::world::World;

const LAYOUT: &str = include_str!("../../docs/foxglove-layout.json");

/// A recorded S-curve run, solve times included: its channels' descriptors
/// by topic, and its first `/tf` message.
fn recording() -> (BTreeMap<String, MessageDescriptor>, DynamicMessage) {
    let path = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("layout_check.mcap");
    let settings = RecordSettings {
        solve_times: true,
        ..RecordSettings::default()
    };
    let world = World::default_world();
    run_to_file(
        &world,
        RunOptions::default(),
        &path,
        settings,
        &mut NullRecorder,
        &|| false,
    )
    .unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let mut channels = BTreeMap::new();
    let mut tf = None;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let channel = &message.channel;
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        if schema.encoding != "protobuf" {
            continue; // the ROS 2 signals for Rerun; the layout plots /state
        }
        let pool = DescriptorPool::decode(schema.data.as_ref()).unwrap();
        let descriptor = pool.get_message_by_name(&schema.name).unwrap();
        if channel.topic == "/tf" && tf.is_none() {
            tf = Some(DynamicMessage::decode(descriptor.clone(), message.data.as_ref()).unwrap());
        }
        channels.insert(channel.topic.clone(), descriptor);
    }
    (channels, tf.expect("a /tf message"))
}

/// The panel ids in the layout tree.
fn panels(node: &Value, into: &mut BTreeSet<String>) {
    match node {
        Value::String(id) => {
            into.insert(id.clone());
        }
        Value::Object(split) => {
            panels(&split["first"], into);
            panels(&split["second"], into);
        }
        other => panic!("not a layout node: {other}"),
    }
}

/// The descriptor's field at `path` (dot-separated, `@` modifiers
/// dropped), or why there is none.
fn field_kind(descriptor: &MessageDescriptor, path: &str) -> Result<Kind, String> {
    let mut kind = Kind::Message(descriptor.clone());
    for name in path.split('.').filter(|p| !p.starts_with('@')) {
        let Kind::Message(m) = &kind else {
            return Err(format!("{name}: not a message"));
        };
        let field = m
            .get_field_by_name(name)
            .ok_or_else(|| format!("{} has no field {name}", m.full_name()))?;
        kind = field.kind();
    }
    Ok(kind)
}

/// A message path split into its channel and the field path inside it.
fn split_path<'a>(
    channels: &BTreeMap<String, MessageDescriptor>,
    path: &'a str,
) -> (&'a str, &'a str) {
    channels
        .keys()
        .filter_map(|topic| path.strip_prefix(topic.as_str()).map(|rest| (topic, rest)))
        .filter_map(|(topic, rest)| rest.strip_prefix('.').map(|f| (&path[..topic.len()], f)))
        .max_by_key(|(topic, _)| topic.len())
        .unwrap_or_else(|| panic!("{path}: no recorded channel"))
}

#[test]
fn the_foxglove_layout_names_only_recorded_topics_and_fields() {
    let layout: Value = serde_json::from_str(LAYOUT).unwrap();
    let configs = layout["configById"].as_object().unwrap();
    let mut in_tree = BTreeSet::new();
    panels(&layout["layout"], &mut in_tree);
    let configured: BTreeSet<String> = configs.keys().cloned().collect();
    assert_eq!(
        in_tree, configured,
        "the tree and configById list the same panels"
    );

    let (channels, tf) = recording();
    let mut plotted = 0;
    for (id, config) in configs {
        let kind = id.split('!').next().unwrap();
        match kind {
            "3D" => {
                for topic in config["topics"].as_object().unwrap().keys() {
                    assert!(
                        channels.contains_key(topic),
                        "{id}: {topic} is not recorded"
                    );
                }
                let frame = config["followTf"].as_str().unwrap();
                let tf = tf.get_field_by_name("transforms").unwrap();
                let children: Vec<String> = tf
                    .as_list()
                    .unwrap()
                    .iter()
                    .map(|t| {
                        let t = t.as_message().unwrap();
                        t.get_field_by_name("child_frame_id")
                            .unwrap()
                            .as_str()
                            .unwrap()
                            .to_string()
                    })
                    .collect();
                assert!(
                    children.iter().any(|c| c == frame),
                    "{frame} not in /tf: {children:?}"
                );
            }
            "Plot" => {
                for series in config["paths"].as_array().unwrap() {
                    let path = series["value"].as_str().unwrap();
                    let (topic, field) = split_path(&channels, path);
                    let kind = field_kind(&channels[topic], field)
                        .unwrap_or_else(|e| panic!("{id}: {path}: {e}"));
                    assert!(
                        matches!(
                            kind,
                            Kind::Double | Kind::Float | Kind::Uint32 | Kind::Int64
                        ),
                        "{id}: {path} is a {kind:?}, not a number"
                    );
                    plotted += 1;
                }
            }
            "Table" => {
                let topic = config["topicPath"].as_str().unwrap();
                assert!(
                    channels.contains_key(topic),
                    "{id}: {topic} is not recorded"
                );
            }
            "RosOut" => {
                let topic = config["topicToRender"].as_str().unwrap();
                assert_eq!(channels[topic].full_name(), "foxglove.Log", "{id}");
            }
            other => panic!("{id}: a {other} panel is not checked here"),
        }
    }
    // v, a, j (estimated, true, reference) each against ± their limit,
    // three tracking errors, the solve time.
    let expected = 3 * 5 + 3 + 1;
    assert!(plotted >= expected, "{plotted} plotted series");
}
