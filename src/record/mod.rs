//! MCAP files of runs, for Foxglove, Lichtblick, PlotJuggler and Rerun:
//! the writer, its channels and messages, and the reader behind
//! `itersteer inspect`.
//!
//! This module knows the file format and the world it describes (world,
//! path, plans); what a run hands it, and when, is the scenario's business
//! (`scenario::McapRecorder`).
//!
//! Protobuf on every channel: the Foxglove well-known schemas where one fits
//! (`/tf`, `/robot/pose`, `/path`, `/scene`, `/plan/trajectory`, `/events`),
//! custom messages with derived `FileDescriptorSet` schemas for the rest
//! ([`messages`]). Chunked, zstd-compressed on the writing thread (so the
//! same run gives the same bytes), with statistics, chunk, message,
//! attachment and metadata indexes.
//!
//! Time: `log_time` = `publish_time` = the message's own timestamp =
//! simulated time in nanoseconds from the start of the run, which is epoch 0
//! (viewers show 1970-01-01 00:00:00 as the start); never the wall clock.
//! Root frame `world`, robot frame `base_link`.

pub mod atomic;
pub mod diff;
pub mod inspect;
pub mod live;
pub mod messages;
pub mod read;
pub mod ros2;
mod scene;
pub mod well_known;

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use foxglove::messages::{
    FrameTransform, FrameTransforms, Log, PointCloud, Pose, PoseInFrame, PosesInFrame, Quaternion,
    SceneUpdate, Timestamp, Vector3,
};
use foxglove::Encode;
use thiserror::Error;

pub use scene::{scene, SceneId, OBSTACLE_HEIGHT, PATH_LINE_SPACING};

use crate::mtc::Trajectory;
use crate::world::{Verdict, World};
use messages::{
    EstimatorState, LimitChecks, PlanProfile, PlannerStats, PlannerTiming, RobotState,
    TrackingErrors, VelocityCommand,
};
use well_known::{Cloud, Signal, Track};

/// Version of the channel layout, in the `run` metadata; bumped whenever a
/// channel or field changes meaning.
pub const LAYOUT_VERSION: u32 = 2;
/// Largest number of samples in a `/plan/profile` message.
pub const PROFILE_SAMPLES: usize = 500;
/// Largest number of poses in a `/plan/trajectory` message.
pub const TRAJECTORY_POSES: usize = 200;
/// Spacing of the `/path` poses, m.
pub const PATH_POSE_SPACING: f64 = 0.05;

/// Why a recording failed.
#[derive(Debug, Error)]
pub enum RecordError {
    /// The MCAP writer failed (I/O or encoding).
    #[error("MCAP recording failed: {0}")]
    Write(#[from] mcap::McapError),
    /// A channel's topic has no schema to write it with.
    #[error("MCAP recording failed: no schema for {topic}")]
    NoSchema {
        /// The channel.
        topic: &'static str,
    },
    /// A message could not be encoded.
    #[error("MCAP recording failed: cannot encode a {topic} message: {reason}")]
    Encode {
        /// The channel.
        topic: &'static str,
        /// The encoder's message.
        reason: String,
    },
}

/// What goes into a recording and how often.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordSettings {
    /// Period of the per-step channels (`/tf`, `/robot/pose`, `/state`,
    /// `/limits`, `/tracking`), s; rounded to whole physics steps.
    /// Default 0.01 (100 Hz).
    pub sample_period: f64,
    /// Period at which `/scene` and `/path` are republished so that a viewer
    /// seeking anywhere shows them, s. Default 1.0.
    pub scene_period: f64,
    /// Record the planner's wall-clock solve times: the `/planner/timing`
    /// channel and the `timing` metadata. They differ from run to run, so
    /// the file is then no longer byte-identical between runs. Default false.
    pub solve_times: bool,
}

impl Default for RecordSettings {
    fn default() -> Self {
        Self {
            sample_period: 0.01,
            scene_period: 1.0,
            solve_times: false,
        }
    }
}

impl RecordSettings {
    /// Sets [`Self::sample_period`], s.
    pub fn with_sample_period(mut self, period: f64) -> Self {
        self.sample_period = period;
        self
    }
    /// Sets [`Self::scene_period`], s.
    pub fn with_scene_period(mut self, period: f64) -> Self {
        self.scene_period = period;
        self
    }
    /// Sets [`Self::solve_times`].
    pub fn with_solve_times(mut self, on: bool) -> Self {
        self.solve_times = on;
        self
    }
}

/// The channels of a recording.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Topic {
    /// `world → base_link`, foxglove.FrameTransforms.
    Tf,
    /// The true pose, foxglove.PoseInFrame.
    RobotPose,
    /// The fixed path, foxglove.PosesInFrame.
    Path,
    /// Obstacles, friction zones, the path line and the goal,
    /// foxglove.SceneUpdate.
    Scene,
    /// The current plan's future path, foxglove.PosesInFrame.
    PlanTrajectory,
    /// The current plan's samples, [`PlanProfile`].
    PlanProfile,
    /// Measured, true and reference state, [`RobotState`].
    State,
    /// `v`, `a`, `j` against their limits, [`LimitChecks`].
    Limits,
    /// Tracking errors, [`TrackingErrors`].
    Tracking,
    /// The estimator's state, covariance and innovations, [`EstimatorState`].
    Estimate,
    /// One message per replan, [`PlannerStats`].
    PlannerStats,
    /// Wall-clock solve times, [`PlannerTiming`]; only when asked.
    PlannerTiming,
    /// Log lines, foxglove.Log.
    Events,
    /// The controller's command, [`VelocityCommand`].
    CmdVel,
    /// A point cloud for viewers that map only well-known schemas.
    Cloud(Cloud),
    /// A scalar series for viewers that map only well-known schemas.
    Signal(Signal),
}

impl Topic {
    /// Every topic, in channel-id order.
    pub fn all() -> impl Iterator<Item = Topic> {
        Topic::PROTOBUF
            .into_iter()
            .chain(Cloud::ALL.map(Topic::Cloud))
            .chain(Signal::ALL.map(Topic::Signal))
    }

    /// The topics of itersteer's own and Foxglove's protobuf messages.
    const PROTOBUF: [Topic; 14] = [
        Topic::Tf,
        Topic::RobotPose,
        Topic::Path,
        Topic::Scene,
        Topic::PlanTrajectory,
        Topic::PlanProfile,
        Topic::State,
        Topic::Limits,
        Topic::Tracking,
        Topic::Estimate,
        Topic::PlannerStats,
        Topic::PlannerTiming,
        Topic::Events,
        Topic::CmdVel,
    ];

    /// The channel's topic name.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Tf => "/tf",
            Topic::RobotPose => "/robot/pose",
            Topic::Path => "/path",
            Topic::Scene => "/scene",
            Topic::PlanTrajectory => "/plan/trajectory",
            Topic::PlanProfile => "/plan/profile",
            Topic::State => "/state",
            Topic::Limits => "/limits",
            Topic::Tracking => "/tracking",
            Topic::Estimate => "/estimate",
            Topic::PlannerStats => "/planner/stats",
            Topic::PlannerTiming => "/planner/timing",
            Topic::Events => "/events",
            Topic::CmdVel => "/cmd_vel",
            Topic::Cloud(c) => c.name(),
            Topic::Signal(s) => s.name(),
        }
    }

    /// The topic of that channel name, if it is one of ours.
    pub fn of_name(name: &str) -> Option<Topic> {
        Topic::all().find(|t| t.name() == name)
    }

    /// The channel's message encoding.
    pub fn message_encoding(self) -> &'static str {
        match self {
            Topic::Signal(_) => "cdr",
            _ => "protobuf",
        }
    }

    /// The channel's schema.
    pub fn schema(self) -> Option<foxglove::Schema> {
        match self {
            Topic::Cloud(_) => PointCloud::get_schema(),
            Topic::Signal(_) => Some(foxglove::Schema::new(
                well_known::FLOAT64_MULTI_ARRAY.0,
                "ros2msg",
                well_known::FLOAT64_MULTI_ARRAY.1.as_bytes().to_vec(),
            )),
            Topic::Tf => FrameTransforms::get_schema(),
            Topic::RobotPose => PoseInFrame::get_schema(),
            Topic::Path | Topic::PlanTrajectory => PosesInFrame::get_schema(),
            Topic::Scene => SceneUpdate::get_schema(),
            Topic::PlanProfile => PlanProfile::get_schema(),
            Topic::State => RobotState::get_schema(),
            Topic::Limits => LimitChecks::get_schema(),
            Topic::Tracking => TrackingErrors::get_schema(),
            Topic::Estimate => EstimatorState::get_schema(),
            Topic::PlannerStats => PlannerStats::get_schema(),
            Topic::PlannerTiming => PlannerTiming::get_schema(),
            Topic::Events => Log::get_schema(),
            Topic::CmdVel => VelocityCommand::get_schema(),
        }
    }
}

/// The channels a recording of `world` has: every topic but
/// `/planner/timing` unless asked for, and but the scene's clouds that
/// would stay empty (a world without obstacles has no `/world/obstacles`).
pub fn topics(world: &World, settings: &RecordSettings) -> Vec<Topic> {
    channel_topics(&well_known::scene_clouds(&scene(world)), settings)
}
/// An MCAP writer of `profile` into `sink`, as both formats write: zstd
/// chunks compressed on the writing thread (so the same run gives the same
/// bytes), 4 MiB each (the crate's default is 768 KiB): zstd finds more to
/// share across the many small per-step messages, 6 % smaller on the
/// figure-eight, and a seek still decompresses one chunk.
pub(crate) fn create_writer<W: Write + Seek>(
    sink: W,
    profile: &str,
) -> Result<mcap::Writer<W>, RecordError> {
    Ok(mcap::WriteOptions::new()
        .profile(profile)
        .compression(Some(mcap::Compression::Zstd))
        .chunk_size(Some(4 << 20))
        .compression_threads(0)
        .create(sink)?)
}

/// The world file as an attachment, then the `run` metadata: what a
/// reader needs to know before the first message.
pub(crate) fn write_header<W: Write + Seek>(
    writer: &mut mcap::Writer<W>,
    world: &World,
    seed: u64,
    settings: &RecordSettings,
) -> Result<(), RecordError> {
    writer.attach(&mcap::Attachment {
        log_time: 0,
        create_time: 0,
        name: world.file.clone(),
        media_type: "application/toml".into(),
        data: std::borrow::Cow::Borrowed(world.source.as_bytes()),
    })?;
    let spec = &world.spec;
    let mut meta: BTreeMap<String, String> = [
        ("world", spec.name.clone()),
        ("world_file", world.file.clone()),
        ("seed", seed.to_string()),
        ("itersteer_version", env!("CARGO_PKG_VERSION").to_string()),
        ("layout_version", LAYOUT_VERSION.to_string()),
        (
            "time",
            "simulated; ns from the start of the run (epoch 0)".to_string(),
        ),
        ("physics_dt_s", spec.sim.dt.to_string()),
        ("sample_period_s", settings.sample_period.to_string()),
        ("scene_period_s", settings.scene_period.to_string()),
        ("solve_times", settings.solve_times.to_string()),
        ("criteria", json(&spec.criteria)),
        ("limits", json(&spec.limits)),
        ("goal", json(&spec.goal)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    if !world.sampled.is_empty() {
        // The values the seed drew for the file's distributions.
        meta.insert("drawn".into(), json(&world.sampled));
    }
    writer.write_metadata(&mcap::records::Metadata {
        name: "run".into(),
        metadata: meta,
    })?;
    Ok(())
}

/// Registers the schema and channel of every topic the recording writes.
fn add_channels<W: Write + Seek>(
    writer: &mut mcap::Writer<W>,
    statics: &[(Cloud, Vec<[f64; 2]>)],
    settings: &RecordSettings,
) -> Result<BTreeMap<Topic, Channel>, RecordError> {
    let mut channels = BTreeMap::new();
    for topic in channel_topics(statics, settings) {
        let schema = topic.schema().ok_or(RecordError::NoSchema {
            topic: topic.name(),
        })?;
        let schema_id = writer.add_schema(&schema.name, &schema.encoding, &schema.data)?;
        let id = writer.add_channel(
            schema_id,
            topic.name(),
            topic.message_encoding(),
            &BTreeMap::new(),
        )?;
        channels.insert(topic, Channel { id, sequence: 0 });
    }
    Ok(channels)
}

/// [`topics`], given the scene's clouds.
fn channel_topics(clouds: &[(Cloud, Vec<[f64; 2]>)], settings: &RecordSettings) -> Vec<Topic> {
    Topic::all()
        .filter(|&topic| match topic {
            Topic::PlannerTiming => settings.solve_times,
            Topic::Cloud(c) => clouds
                .iter()
                .find(|(kind, _)| *kind == c)
                .is_none_or(|(_, points)| !points.is_empty()),
            _ => true,
        })
        .collect()
}

/// Where a recording's messages also go as they are written: the live
/// server of `itersteer run --live`.
pub trait Mirror: Send {
    /// `data`, encoded as in the file, on `topic` at `ns` nanoseconds of
    /// simulated time.
    fn message(&mut self, topic: &'static str, ns: u64, data: &[u8]);
}

/// A sink that keeps nothing: the file of a live run that records none.
#[derive(Clone, Copy, Debug, Default)]
pub struct Discard {
    position: u64,
    end: u64,
}

impl Write for Discard {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.position += data.len() as u64;
        self.end = self.end.max(self.position);
        Ok(data.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for Discard {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        let target = match to {
            std::io::SeekFrom::Start(p) => p as i128,
            std::io::SeekFrom::End(d) => self.end as i128 + d as i128,
            std::io::SeekFrom::Current(d) => self.position as i128 + d as i128,
        };
        self.position = u64::try_from(target).map_err(|_| {
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "seek before the start")
        })?;
        Ok(self.position)
    }
}

/// Severity of an `/events` line (foxglove.Log's levels).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogLevel {
    /// Routine detail (skipped replans).
    Debug = 1,
    /// Replans, the goal.
    Info = 2,
    /// Recoveries, limit violations.
    Warning = 3,
    /// Planner failures, collisions, time-outs, interruptions.
    Error = 4,
}

/// Simulated time `t` (s) as nanoseconds from the epoch and as a timestamp.
pub fn timestamp(t: f64) -> (u64, Timestamp) {
    let ns = (t * 1e9).round().max(0.0) as u64;
    (
        ns,
        Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32),
    )
}

fn yaw(theta: f64) -> Quaternion {
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: (theta / 2.0).sin(),
        w: (theta / 2.0).cos(),
    }
}

/// A planar pose at height 0 turned by `theta` (rad) about z.
pub(crate) fn pose(x: f64, y: f64, theta: f64) -> Pose {
    Pose {
        position: Some(Vector3 { x, y, z: 0.0 }),
        orientation: Some(yaw(theta)),
    }
}

struct Channel {
    id: u16,
    sequence: u32,
}

/// Writes one MCAP file of a run: channels, world attachment and metadata
/// on creation, messages in time order, summary metadata and indexes on
/// [`finish`](Self::finish). The first write error is kept and returned by
/// `finish`; later writes are skipped.
pub struct McapWriter<W: Write + Seek> {
    writer: mcap::Writer<W>,
    channels: BTreeMap<Topic, Channel>,
    error: Option<RecordError>,
    settings: RecordSettings,
    scene: SceneUpdate,
    path_poses: Vec<Pose>,
    path: crate::path::Path,
    last_time: f64,
    /// The clouds that never change (the scene's, the robot's outline),
    /// until they are written.
    statics: Option<Vec<(Cloud, Vec<[f64; 2]>)>>,
    /// The limits as `(min, max)` of `v`, `a`, `j`.
    bounds: [(f64, f64); 3],
    track: Track,
    /// When `/robot/track` is next written, s.
    next_track: f64,
    mirror: Option<Box<dyn Mirror>>,
}

/// Period of `/robot/track`, s.
pub const TRACK_PERIOD: f64 = 1.0;

impl<W: Write + Seek> McapWriter<W> {
    /// Starts a recording of `world` run with `seed` into `sink`.
    pub fn new(
        sink: W,
        world: &World,
        seed: u64,
        settings: RecordSettings,
    ) -> Result<Self, RecordError> {
        let mut writer = create_writer(sink, "itersteer")?;
        write_header(&mut writer, world, seed, &settings)?;
        // Channels after the attachment and metadata, so that their records
        // share the first chunk with the first messages.
        let scene = scene(world);
        let mut statics = well_known::scene_clouds(&scene);
        let channels = add_channels(&mut writer, &statics, &settings)?;
        let path_poses = world
            .path
            .samples(PATH_POSE_SPACING)
            .into_iter()
            .map(|(s, p)| pose(p.x, p.y, world.path.heading(s)))
            .collect();
        statics.retain(|(_, points)| !points.is_empty());
        statics.push((
            Cloud::Footprint,
            well_known::footprint(&world.spec.robot.footprint),
        ));
        let l = world.limits();
        Ok(Self {
            writer,
            channels,
            error: None,
            settings,
            statics: Some(statics),
            scene,
            path_poses,
            path: world.path.clone(),
            last_time: 0.0,
            bounds: [(l.v_min, l.v_max), (l.a_min, l.a_max), (-l.j_max, l.j_max)],
            track: Track::default(),
            next_track: 0.0,
            mirror: None,
        })
    }

    /// Hands every message written from now on to `mirror` as well.
    pub fn set_mirror(&mut self, mirror: Box<dyn Mirror>) {
        self.mirror = Some(mirror);
    }

    /// The settings it was made with.
    pub fn settings(&self) -> RecordSettings {
        self.settings
    }

    /// Simulated time of the latest message, s.
    pub fn last_time(&self) -> f64 {
        self.last_time
    }

    /// Writes `message` on `topic` at simulated time `t` (s). A topic the
    /// settings leave out (`/planner/timing`) is skipped.
    pub fn write<M: Encode>(&mut self, topic: Topic, t: f64, message: &M) {
        if self.error.is_some() {
            return;
        }
        let mut data = Vec::new();
        if let Err(e) = message.encode(&mut data) {
            self.error = Some(RecordError::Encode {
                topic: topic.name(),
                reason: e.to_string(),
            });
            return;
        }
        self.write_bytes(topic, t, &data);
    }

    /// Writes the encoded message `data` on `topic` at `t` (s).
    fn write_bytes(&mut self, topic: Topic, t: f64, data: &[u8]) {
        if self.error.is_some() {
            return;
        }
        let Some(channel) = self.channels.get_mut(&topic) else {
            return;
        };
        let (ns, _) = timestamp(t);
        let header = mcap::records::MessageHeader {
            channel_id: channel.id,
            sequence: channel.sequence,
            log_time: ns,
            publish_time: ns,
        };
        channel.sequence += 1;
        self.last_time = self.last_time.max(t);
        if let Err(e) = self.writer.write_to_known_channel(&header, data) {
            self.error = Some(e.into());
        }
        if let Some(mirror) = &mut self.mirror {
            mirror.message(topic.name(), ns, data);
        }
    }

    /// A point cloud on `cloud`'s channel at `t` (s).
    fn write_cloud(&mut self, cloud: Cloud, t: f64, points: &[[f64; 2]]) {
        let message = well_known::point_cloud(cloud, t, points);
        self.write(Topic::Cloud(cloud), t, &message);
    }

    /// `values` on `signal`'s channel at `t` (s), in [`Signal::series`]
    /// order.
    fn write_signal(&mut self, signal: Signal, t: f64, values: &[f64]) {
        self.write_bytes(Topic::Signal(signal), t, &well_known::float64_array(values));
    }

    /// `/signals/...` at `t` (s): the reference, true and measured `v`,
    /// `a`, `j` of `state` against their limits, and the cross-track (m) and
    /// heading (rad) errors.
    pub fn write_signals(&mut self, t: f64, state: &RobotState, cross_track: f64, heading: f64) {
        let values = [
            [state.v_reference, state.v_true, state.v_measured],
            [state.a_reference, state.a_true, state.a_measured],
            [state.j_reference, state.j_true, state.j_measured],
        ];
        for ((signal, [r, tr, m]), (min, max)) in [Signal::V, Signal::A, Signal::J]
            .into_iter()
            .zip(values)
            .zip(self.bounds)
        {
            self.write_signal(signal, t, &[r, tr, m, max, min]);
        }
        self.write_signal(Signal::Tracking, t, &[cross_track, heading]);
    }

    /// The static clouds and the footprint, once: they never change, and
    /// Rerun and Foxglove both show a channel's latest message at any later
    /// time (unlike `/scene`, republished for viewers that only draw what
    /// they have seen since a seek).
    fn write_static(&mut self, t: f64) {
        for (cloud, points) in self.statics.take().unwrap_or_default() {
            self.write_cloud(cloud, t, &points);
        }
    }

    /// `/scene` and `/path` at `t`.
    pub fn write_world(&mut self, t: f64) {
        let (_, stamp) = timestamp(t);
        let mut update = self.scene.clone();
        for e in &mut update.entities {
            e.timestamp = Some(stamp);
        }
        self.write(Topic::Scene, t, &update);
        self.write_static(t);
        let path = PosesInFrame {
            timestamp: Some(stamp),
            frame_id: "world".into(),
            poses: self.path_poses.clone(),
        };
        self.write(Topic::Path, t, &path);
    }

    /// `/tf` and `/robot/pose`: `world_from_base_link` at `t`.
    pub fn write_robot_pose(&mut self, t: f64, x: f64, y: f64, theta: f64) {
        let (_, stamp) = timestamp(t);
        self.write(
            Topic::Tf,
            t,
            &FrameTransforms {
                transforms: vec![FrameTransform {
                    timestamp: Some(stamp),
                    parent_frame_id: "world".into(),
                    child_frame_id: "base_link".into(),
                    translation: Some(Vector3 { x, y, z: 0.0 }),
                    rotation: Some(yaw(theta)),
                }],
            },
        );
        self.write(
            Topic::RobotPose,
            t,
            &PoseInFrame {
                timestamp: Some(stamp),
                frame_id: "world".into(),
                pose: Some(pose(x, y, theta)),
            },
        );
        self.track.push(x, y);
        if t >= self.next_track {
            self.next_track = t + TRACK_PERIOD;
            self.write_track(t);
        }
    }

    fn write_track(&mut self, t: f64) {
        let points = self.track.points();
        self.write_cloud(Cloud::Track, t, &points);
    }

    /// `/plan/profile` and `/plan/trajectory` of a plan that starts at `t`
    /// (s), `kf_star` of its steps planned after a recovery.
    pub fn write_plan(&mut self, t: f64, trajectory: &Trajectory, kf_star: usize) {
        let Some(profile) = plan_profile(t, trajectory, kf_star) else {
            return;
        };
        self.write(Topic::PlanProfile, t, &profile);
        let (_, stamp) = timestamp(t);
        let ahead = plan_poses(&self.path, trajectory);
        let points: Vec<[f64; 2]> = ahead.iter().map(|&[x, y, _]| [x, y]).collect();
        self.write(
            Topic::PlanTrajectory,
            t,
            &PosesInFrame {
                timestamp: Some(stamp),
                frame_id: "world".into(),
                poses: ahead.iter().map(|&[x, y, h]| pose(x, y, h)).collect(),
            },
        );
        self.write_cloud(
            Cloud::Plan,
            t,
            &well_known::thin(well_known::sample(&points, false)),
        );
    }

    /// An `/events` line from `name` (`supervisor`, `planner`, `criteria`,
    /// `sim`, `run`).
    pub fn log(&mut self, t: f64, level: LogLevel, name: &str, message: String) {
        let (_, stamp) = timestamp(t);
        self.write(
            Topic::Events,
            t,
            &Log {
                timestamp: Some(stamp),
                level: level as i32,
                message,
                name: name.into(),
                file: String::new(),
                line: 0,
            },
        );
    }

    /// Writes the `summary` metadata (`stopped`, `verdict` and `entries`),
    /// then the summary section and indexes, and flushes.
    pub fn finish(
        mut self,
        stopped: &str,
        verdict: Verdict,
        entries: BTreeMap<String, String>,
    ) -> Result<W, RecordError> {
        // The track reaches the end of the run.
        self.write_track(self.last_time);
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        write_summary(&mut self.writer, stopped, verdict, entries, self.last_time)?;
        self.writer.finish()?;
        Ok(self.writer.into_inner())
    }
}

/// At most `n` sample indices of `0 .. len`, evenly strided, the last one
/// included.
fn picks(len: usize, n: usize) -> Vec<usize> {
    let last = len - 1;
    let stride = len.div_ceil(n - 1).max(1);
    let mut k: Vec<usize> = (0..len).step_by(stride).collect();
    if k.last() != Some(&last) {
        k.push(last);
    }
    k
}

/// `/plan/profile` of a plan that starts at `t` (s): at most
/// [`PROFILE_SAMPLES`] of its samples; `None` for an empty plan.
pub fn plan_profile(t: f64, trajectory: &Trajectory, kf_star: usize) -> Option<PlanProfile> {
    let states = trajectory.states();
    if states.is_empty() {
        return None;
    }
    let jerk = trajectory.jerk();
    let dt = trajectory.ts();
    let start = trajectory.start();
    let k = picks(states.len(), PROFILE_SAMPLES);
    Some(PlanProfile {
        t_start: t,
        kf_star: kf_star as u32,
        tf: trajectory.duration(),
        ts: dt,
        start_s: start.s,
        start_v: start.v,
        start_a: start.a,
        t: k.iter().map(|&i| i as f64 * dt).collect(),
        s: k.iter().map(|&i| states[i].s).collect(),
        v: k.iter().map(|&i| states[i].v).collect(),
        a: k.iter().map(|&i| states[i].a).collect(),
        j: k.iter()
            .map(|&i| jerk.get(i).copied().unwrap_or(0.0))
            .collect(),
    })
}

/// The planned path ahead: at most [`TRAJECTORY_POSES`] of the plan's arc
/// lengths on `path`, as `x`, `y` (m) and the path's heading (rad).
pub fn plan_poses(path: &crate::path::Path, trajectory: &Trajectory) -> Vec<[f64; 3]> {
    let states = trajectory.states();
    if states.is_empty() {
        return Vec::new();
    }
    picks(states.len(), TRAJECTORY_POSES)
        .into_iter()
        .map(|i| {
            let p = path.point(states[i].s);
            [p.x, p.y, path.heading(states[i].s)]
        })
        .collect()
}

/// The `summary` metadata: `entries` with `stopped`, `verdict` and the
/// end time `last_time` (s).
pub(crate) fn write_summary<W: Write + Seek>(
    writer: &mut mcap::Writer<W>,
    stopped: &str,
    verdict: Verdict,
    entries: BTreeMap<String, String>,
    last_time: f64,
) -> Result<(), RecordError> {
    let mut meta = entries;
    meta.insert("stopped".into(), stopped.into());
    meta.insert("verdict".into(), verdict.name().into());
    meta.insert("end_time_s".into(), format!("{last_time:.3}"));
    writer.write_metadata(&mcap::records::Metadata {
        name: "summary".into(),
        metadata: meta,
    })?;
    Ok(())
}

/// A spec section as JSON, for the metadata.
fn json<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_default()
}
