//! A rosbag2 bag: `metadata.yaml` beside one MCAP file of the `ros2`
//! profile, written as the rosbag2 of each supported distribution writes
//! it ([`Distro`]).
//!
//! What differs between the two:
//! - `metadata.yaml`'s version: 5 on Humble, 9 on Jazzy, which adds each
//!   topic's `type_description_hash` (RIHS01), `custom_data` and
//!   `ros_distro`;
//! - the QoS profiles: on Humble a YAML string inside the YAML with the
//!   policies as numbers, on Jazzy a YAML list with them as words;
//! - the MCAP channel metadata: Jazzy adds `topic_type_hash`;
//! - the MCAP `rosbag2` metadata record: `ROS_DISTRO` on Humble, the whole
//!   serialized metadata on Jazzy.
//!
//! QoS are written as rosbag2 records them from discovery: history
//! unknown and depth 0 (discovery carries neither), reliable, durability
//! transient-local for the latched topics (`/tf_static`, `/path`,
//! `/markers`, `/rosout`) and volatile for the rest, liveliness automatic,
//! and no deadline, lifespan or lease (the infinite duration).

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use super::itersteer as msgs;
use super::schema::MessageType;
use super::types::{self, RosMessage};
use crate::record::{
    create_writer, write_header, write_summary, Mirror, RecordError, RecordSettings,
};
use crate::world::{Verdict, World};

/// The ROS 2 distribution whose rosbag2 a bag is written for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Distro {
    /// Humble Hawksbill (LTS to 2027): metadata version 5.
    Humble,
    /// Jazzy Jalisco (LTS to 2029): metadata version 9. The default.
    #[default]
    Jazzy,
}

impl Distro {
    /// Every supported distribution.
    pub const ALL: [Distro; 2] = [Distro::Humble, Distro::Jazzy];

    /// `humble`, `jazzy`.
    pub fn name(self) -> &'static str {
        match self {
            Distro::Humble => "humble",
            Distro::Jazzy => "jazzy",
        }
    }

    /// The `version` of the `metadata.yaml` its rosbag2 writes.
    pub fn metadata_version(self) -> u32 {
        match self {
            Distro::Humble => 5,
            Distro::Jazzy => 9,
        }
    }
}

impl std::str::FromStr for Distro {
    type Err = String;
    fn from_str(name: &str) -> Result<Self, String> {
        Distro::ALL
            .into_iter()
            .find(|d| d.name() == name)
            .ok_or_else(|| {
                format!("{name:?} is not a supported ROS 2 distribution (humble, jazzy)")
            })
    }
}

impl std::fmt::Display for Distro {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// The topics of a bag.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum BagTopic {
    /// Simulated time, `rosgraph_msgs/Clock`.
    Clock,
    /// `odom → base_link` (the true pose), `tf2_msgs/TFMessage`.
    Tf,
    /// `map → odom` (identity: the simulation does not drift).
    TfStatic,
    /// The true pose and body velocity, `nav_msgs/Odometry`.
    Odom,
    /// The estimator's pose along the path and velocity.
    OdomEstimate,
    /// The controller's command as a body twist, `geometry_msgs/TwistStamped`.
    CmdVel,
    /// The fixed path, `nav_msgs/Path`.
    Path,
    /// The active plan's path ahead, `nav_msgs/Path`.
    PlanPath,
    /// Obstacles, zones, path line, goal and footprint,
    /// `visualization_msgs/MarkerArray`.
    Markers,
    /// Events, `rcl_interfaces/Log`.
    Rosout,
    /// `itersteer_msgs/RobotState`.
    State,
    /// `itersteer_msgs/LimitChecks`.
    Limits,
    /// `itersteer_msgs/TrackingErrors`.
    Tracking,
    /// `itersteer_msgs/EstimatorState`.
    Estimate,
    /// `itersteer_msgs/PlanProfile`.
    PlanProfile,
    /// `itersteer_msgs/PlannerStats`.
    PlannerStats,
    /// `itersteer_msgs/PlannerTiming`, only when asked.
    PlannerTiming,
}

impl BagTopic {
    /// Every topic, in channel order.
    pub const ALL: [BagTopic; 17] = [
        BagTopic::Clock,
        BagTopic::Tf,
        BagTopic::TfStatic,
        BagTopic::Odom,
        BagTopic::OdomEstimate,
        BagTopic::CmdVel,
        BagTopic::Path,
        BagTopic::PlanPath,
        BagTopic::Markers,
        BagTopic::Rosout,
        BagTopic::State,
        BagTopic::Limits,
        BagTopic::Tracking,
        BagTopic::Estimate,
        BagTopic::PlanProfile,
        BagTopic::PlannerStats,
        BagTopic::PlannerTiming,
    ];

    /// The topic's name. Those the default format has too keep its names.
    pub fn name(self) -> &'static str {
        match self {
            BagTopic::Clock => "/clock",
            BagTopic::Tf => "/tf",
            BagTopic::TfStatic => "/tf_static",
            BagTopic::Odom => "/odom",
            BagTopic::OdomEstimate => "/odom/estimate",
            BagTopic::CmdVel => "/cmd_vel",
            BagTopic::Path => "/path",
            BagTopic::PlanPath => "/plan/path",
            BagTopic::Markers => "/markers",
            BagTopic::Rosout => "/rosout",
            BagTopic::State => "/state",
            BagTopic::Limits => "/limits",
            BagTopic::Tracking => "/tracking",
            BagTopic::Estimate => "/estimate",
            BagTopic::PlanProfile => "/plan/profile",
            BagTopic::PlannerStats => "/planner/stats",
            BagTopic::PlannerTiming => "/planner/timing",
        }
    }

    /// Its message type.
    pub fn message_type(self) -> &'static MessageType {
        match self {
            BagTopic::Clock => &types::CLOCK,
            BagTopic::Tf | BagTopic::TfStatic => &types::TF_MESSAGE,
            BagTopic::Odom | BagTopic::OdomEstimate => &types::ODOMETRY,
            BagTopic::CmdVel => &types::TWIST_STAMPED,
            BagTopic::Path | BagTopic::PlanPath => &types::PATH,
            BagTopic::Markers => &types::MARKER_ARRAY,
            BagTopic::Rosout => &types::LOG,
            BagTopic::State => &msgs::ROBOT_STATE,
            BagTopic::Limits => &msgs::LIMIT_CHECKS,
            BagTopic::Tracking => &msgs::TRACKING_ERRORS,
            BagTopic::Estimate => &msgs::ESTIMATOR_STATE,
            BagTopic::PlanProfile => &msgs::PLAN_PROFILE,
            BagTopic::PlannerStats => &msgs::PLANNER_STATS,
            BagTopic::PlannerTiming => &msgs::PLANNER_TIMING,
        }
    }

    /// Whether a late subscriber gets the last messages
    /// (transient-local durability).
    pub(crate) fn latched(self) -> bool {
        matches!(
            self,
            BagTopic::TfStatic | BagTopic::Path | BagTopic::Markers | BagTopic::Rosout
        )
    }
}

/// `rmw`'s infinite duration, as rosbag2 writes it: no deadline, lifespan
/// or lease.
const INFINITE: (u64, u64) = (9_223_372_036, 854_775_807);

/// The offered QoS profile of `topic` as one YAML list item, indented by
/// `indent` spaces, in `distro`'s spelling.
fn qos_yaml(topic: BagTopic, distro: Distro, indent: usize) -> String {
    let (history, reliability, durability, liveliness) = match distro {
        // rmw's enum values: history unknown 3, reliable 1,
        // transient local 1 / volatile 2, automatic 1.
        Distro::Humble => ("3", "1", if topic.latched() { "1" } else { "2" }, "1"),
        Distro::Jazzy => (
            "unknown",
            "reliable",
            if topic.latched() {
                "transient_local"
            } else {
                "volatile"
            },
            "automatic",
        ),
    };
    let pad = " ".repeat(indent);
    let time = |key: &str| {
        format!(
            "{pad}  {key}:\n{pad}    sec: {}\n{pad}    nsec: {}\n",
            INFINITE.0, INFINITE.1
        )
    };
    format!(
        "{pad}- history: {history}\n{pad}  depth: 0\n{pad}  reliability: {reliability}\n\
         {pad}  durability: {durability}\n{}{}{pad}  liveliness: {liveliness}\n{}\
         {pad}  avoid_ros_namespace_conventions: false\n",
        time("deadline"),
        time("lifespan"),
        time("liveliness_lease_duration"),
    )
}

/// A double-quoted YAML scalar of `text`.
fn quoted(text: &str) -> String {
    serde_json::to_string(text).unwrap_or_default()
}

/// What a bag holds, for its `metadata.yaml`.
#[derive(Clone, Debug, PartialEq)]
pub struct BagInfo {
    /// The distribution written for.
    pub distro: Distro,
    /// The MCAP file's name, relative to the bag directory.
    pub file: String,
    /// Messages per topic, every topic of the bag listed.
    pub counts: Vec<(BagTopic, u64)>,
    /// Time of the first and the last message, ns (simulated).
    pub span: (u64, u64),
}

impl BagInfo {
    /// All messages.
    pub fn message_count(&self) -> u64 {
        self.counts.iter().map(|(_, n)| n).sum()
    }

    /// `metadata.yaml`, as the distribution's rosbag2 writes it.
    pub fn metadata_yaml(&self) -> String {
        let d = self.distro;
        let (start, end) = self.span;
        let duration = end - start;
        let mut y = format!(
            "rosbag2_bagfile_information:\n  version: {}\n  storage_identifier: mcap\n  \
             duration:\n    nanoseconds: {duration}\n  starting_time:\n    \
             nanoseconds_since_epoch: {start}\n  message_count: {}\n  topics_with_message_count:\n",
            d.metadata_version(),
            self.message_count()
        );
        for &(topic, count) in &self.counts {
            let ty = topic.message_type();
            y.push_str(&format!(
                "    - topic_metadata:\n        name: {}\n        type: {}\n        \
                 serialization_format: cdr\n",
                topic.name(),
                ty.name
            ));
            match d {
                Distro::Humble => y.push_str(&format!(
                    "        offered_qos_profiles: {}\n",
                    quoted(qos_yaml(topic, d, 0).trim_end())
                )),
                Distro::Jazzy => {
                    y.push_str("        offered_qos_profiles:\n");
                    y.push_str(&qos_yaml(topic, d, 10));
                    y.push_str(&format!(
                        "        type_description_hash: {}\n",
                        ty.type_hash()
                    ));
                }
            }
            y.push_str(&format!("      message_count: {count}\n"));
        }
        y.push_str(&format!(
            "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    \
             - {file}\n  files:\n    - path: {file}\n      starting_time:\n        \
             nanoseconds_since_epoch: {start}\n      duration:\n        nanoseconds: {duration}\n      \
             message_count: {}\n",
            self.message_count(),
            file = self.file,
        ));
        if d == Distro::Jazzy {
            y.push_str("  custom_data: ~\n  ros_distro: jazzy\n");
        }
        y
    }
}

struct Channel {
    id: u16,
    sequence: u32,
    count: u64,
}

/// Writes the MCAP file of a bag: the `ros2` profile, one `ros2msg` schema
/// per type, one CDR channel per topic with its QoS (and, on Jazzy, its
/// type hash) in the channel metadata; zstd chunks as the default format.
pub struct BagWriter<W: Write + Seek> {
    writer: mcap::Writer<W>,
    distro: Distro,
    file: String,
    channels: BTreeMap<BagTopic, Channel>,
    span: Option<(u64, u64)>,
    error: Option<RecordError>,
    mirror: Option<Box<dyn Mirror>>,
}

impl<W: Write + Seek> BagWriter<W> {
    /// Starts the bag's MCAP file `file` (its name in the bag) in `sink`,
    /// with a channel for each of `topics`.
    /// The file also carries the default format's world attachment and
    /// `run` metadata (and, at the end, its `summary`), which rosbag2
    /// readers pass over and `inspect`, `report` and `diff` read.
    pub fn new(
        sink: W,
        file: &str,
        distro: Distro,
        topics: &[BagTopic],
        (world, seed, settings): (&World, u64, &RecordSettings),
    ) -> Result<Self, RecordError> {
        let mut writer = create_writer(sink, "ros2")?;
        write_header(&mut writer, world, seed, settings)?;
        let mut schemas = BTreeMap::new();
        let mut channels = BTreeMap::new();
        for &topic in topics {
            let ty = topic.message_type();
            let schema_id = match schemas.get(ty.name) {
                Some(&id) => id,
                None => {
                    let id = writer.add_schema(ty.name, "ros2msg", ty.schema_text().as_bytes())?;
                    schemas.insert(ty.name, id);
                    id
                }
            };
            let mut meta = BTreeMap::new();
            let qos = qos_yaml(topic, distro, 0);
            meta.insert(
                "offered_qos_profiles".to_string(),
                qos.trim_end().to_string(),
            );
            if distro == Distro::Jazzy {
                meta.insert("topic_type_hash".to_string(), ty.type_hash());
            }
            let id = writer.add_channel(schema_id, topic.name(), "cdr", &meta)?;
            channels.insert(
                topic,
                Channel {
                    id,
                    sequence: 0,
                    count: 0,
                },
            );
        }
        Ok(Self {
            writer,
            distro,
            file: file.to_string(),
            channels,
            span: None,
            error: None,
            mirror: None,
        })
    }

    /// Writes `message` on `topic` at `ns` nanoseconds of simulated time.
    /// A topic the bag has no channel for is skipped; the first error is
    /// kept for [`finish`](Self::finish).
    pub fn write<M: RosMessage>(&mut self, topic: BagTopic, ns: u64, message: &M) {
        debug_assert_eq!(M::TYPE.name, topic.message_type().name, "{}", topic.name());
        if self.error.is_some() {
            return;
        }
        let Some(channel) = self.channels.get_mut(&topic) else {
            return;
        };
        let header = mcap::records::MessageHeader {
            channel_id: channel.id,
            sequence: channel.sequence,
            log_time: ns,
            publish_time: ns,
        };
        channel.sequence += 1;
        channel.count += 1;
        self.span = Some(self.span.map_or((ns, ns), |(a, b)| (a.min(ns), b.max(ns))));
        let data = message.to_cdr();
        if let Err(e) = self.writer.write_to_known_channel(&header, &data) {
            self.error = Some(e.into());
        }
        if let Some(mirror) = &mut self.mirror {
            mirror.message(topic.name(), ns, &data);
        }
    }

    /// Hands every message written from now on to `mirror` as well (the
    /// live server of `run --live --ros2`).
    pub fn set_mirror(&mut self, mirror: Box<dyn Mirror>) {
        self.mirror = Some(mirror);
    }

    /// Simulated time of the latest message, ns (0 before the first).
    pub fn last_ns(&self) -> u64 {
        self.span.map_or(0, |(_, end)| end)
    }

    /// What the bag holds so far.
    pub fn info(&self) -> BagInfo {
        BagInfo {
            distro: self.distro,
            file: self.file.clone(),
            counts: self.channels.iter().map(|(&t, c)| (t, c.count)).collect(),
            span: self.span.unwrap_or((0, 0)),
        }
    }

    /// Writes the `summary` metadata (`stopped`, `verdict` and `entries`,
    /// as the default format's), the `rosbag2` metadata record, the summary
    /// section and indexes, and hands back the sink and what
    /// `metadata.yaml` says.
    pub fn finish(
        mut self,
        stopped: &str,
        verdict: Verdict,
        entries: BTreeMap<String, String>,
    ) -> Result<(W, BagInfo), RecordError> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let info = self.info();
        let end = info.span.1 as f64 * 1e-9;
        write_summary(&mut self.writer, stopped, verdict, entries, end)?;
        let metadata = match self.distro {
            Distro::Humble => ("ROS_DISTRO", "humble".to_string()),
            // The metadata itself, without `metadata.yaml`'s top key.
            Distro::Jazzy => ("serialized_metadata", {
                let yaml = info.metadata_yaml();
                let body: Vec<&str> = yaml
                    .lines()
                    .skip(1)
                    .map(|l| l.strip_prefix("  ").unwrap_or(l))
                    .collect();
                body.join("\n") + "\n"
            }),
        };
        self.writer.write_metadata(&mcap::records::Metadata {
            name: "rosbag2".into(),
            metadata: [(metadata.0.to_string(), metadata.1)].into_iter().collect(),
        })?;
        self.writer.finish()?;
        Ok((self.writer.into_inner(), info))
    }
}

/// Why a directory is not a bag this crate reads.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum BagError {
    /// No `metadata.yaml`.
    #[error("{dir}: not a rosbag2 bag (no metadata.yaml)")]
    NoMetadata {
        /// The directory.
        dir: String,
    },
    /// Another storage than MCAP.
    #[error("{dir}/metadata.yaml: storage_identifier = {storage}: only mcap bags are read (ros2 bag convert writes one)")]
    Storage {
        /// The directory.
        dir: String,
        /// The storage named.
        storage: String,
    },
    /// Not exactly one file.
    #[error("{dir}/metadata.yaml: relative_file_paths lists {files} files: only a bag of one file is read")]
    Files {
        /// The directory.
        dir: String,
        /// How many it lists.
        files: usize,
    },
}

/// The MCAP file of the bag directory `dir`, from its `metadata.yaml`
/// (`storage_identifier` and `relative_file_paths`, read line by line as
/// rosbag2 writes them).
pub fn bag_file(dir: &std::path::Path) -> Result<std::path::PathBuf, BagError> {
    let name = dir.display().to_string();
    let yaml = std::fs::read_to_string(dir.join("metadata.yaml"))
        .map_err(|_| BagError::NoMetadata { dir: name.clone() })?;
    let value = |key: &str| {
        yaml.lines()
            .find_map(|l| l.trim().strip_prefix(key).map(|v| v.trim().to_string()))
    };
    let storage = value("storage_identifier:").unwrap_or_default();
    if storage != "mcap" {
        return Err(BagError::Storage { dir: name, storage });
    }
    let files: Vec<&str> = yaml
        .lines()
        .skip_while(|l| l.trim() != "relative_file_paths:")
        .skip(1)
        .map_while(|l| l.trim().strip_prefix("- "))
        .collect();
    match files.as_slice() {
        [file] => Ok(dir.join(file.trim_matches('"'))),
        _ => Err(BagError::Files {
            dir: name,
            files: files.len(),
        }),
    }
}
