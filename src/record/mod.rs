//! MCAP recording of a run, for Foxglove, Lichtblick, PlotJuggler and Rerun.
//!
//! Protobuf on every channel: the Foxglove well-known schemas where one fits
//! (`/tf`, `/robot/pose`, `/path`, `/events`), custom messages with
//! generated `FileDescriptorSet` schemas for the rest. Chunked, zstd on one
//! thread (so the same run gives the same bytes), with statistics, chunk,
//! message, attachment and metadata indexes. Times are simulated: `log_time`
//! = `publish_time` = the step's time in nanoseconds from the epoch 0
//! (1970-01-01, which viewers show as such); never the wall clock. Root
//! frame `world`, robot frame `base_link`. The planner's wall-clock solve
//! time goes to its own channel, `/planner/timing`, so every other channel
//! is deterministic.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use foxglove::messages::{
    FrameTransform, FrameTransforms, Log, Pose, PoseInFrame, PosesInFrame, Quaternion, Timestamp,
    Vector3,
};
use foxglove::Encode;
use thiserror::Error;

use crate::scenario::{Event, Recorder, ReplanRecord, RunSummary, StepRecord};
use crate::steer::ReplanOutcome;
use crate::world::World;

/// Steps between two samples of the per-step channels (10 ms at 1 ms steps).
pub const STEP_DECIMATION: u64 = 10;

/// Why a recording failed.
#[derive(Debug, Error)]
#[error("MCAP recording failed: {0}")]
pub struct RecordError(String);

/// Measured and true state next to the active plan's reference.
#[derive(Encode)]
struct StateMsg {
    t: f64,
    s_measured: f64,
    v_measured: f64,
    a_measured: f64,
    j_measured: f64,
    s_true: f64,
    v_true: f64,
    a_true: f64,
    j_true: f64,
    s_reference: f64,
    v_reference: f64,
    a_reference: f64,
    j_reference: f64,
}

/// One of `v`, `a`, `j` against its limit.
#[derive(Encode)]
struct LimitMsg {
    value: f64,
    limit: f64,
    ratio: f64,
    violated: bool,
}

/// The true `|v|`, `|a|`, `|j|` against their limits.
#[derive(Encode)]
struct LimitsMsg {
    t: f64,
    velocity: LimitMsg,
    acceleration: LimitMsg,
    jerk: LimitMsg,
}

/// The new plan's profile, decimated to at most 500 samples.
#[derive(Encode)]
struct PlanProfileMsg {
    t_start: f64,
    kf_star: u32,
    tf: f64,
    ts: f64,
    start_s: f64,
    start_v: f64,
    start_a: f64,
    t: Vec<f64>,
    s: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    j: Vec<f64>,
}

/// Tracking errors of the true pose.
#[derive(Encode)]
struct TrackingMsg {
    t: f64,
    cross_track: f64,
    heading: f64,
    along_track: f64,
    slip_velocity: f64,
}

/// One replan, without wall-clock time.
#[derive(Encode)]
struct PlannerStatsMsg {
    t: f64,
    outcome: String,
    kf_star: u32,
    tf: f64,
    lp_solves: u32,
    ts: f64,
    v_max: f64,
    hint: i64,
    recovery: String,
    clamped: bool,
    full_limits: bool,
}

/// The wall-clock solve time of one replan: nondeterministic by nature.
#[derive(Encode)]
struct PlannerTimingMsg {
    t: f64,
    solve_time_ms: f64,
}

fn timestamp(t: f64) -> (u64, Timestamp) {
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

fn pose(x: f64, y: f64, theta: f64) -> Pose {
    Pose {
        position: Some(Vector3 { x, y, z: 0.0 }),
        orientation: Some(yaw(theta)),
    }
}

struct Channel {
    id: u16,
    sequence: u32,
}

/// Writes a run into an MCAP file.
pub struct McapRecorder<W: Write + Seek> {
    writer: mcap::Writer<W>,
    channels: BTreeMap<&'static str, Channel>,
    error: Option<String>,
    path_poses: Vec<Pose>,
    path_written: bool,
    path: crate::path::Path,
    limits: crate::mtc::Limits,
}

impl<W: Write + Seek> McapRecorder<W> {
    /// Starts a recording of `world` into `sink`.
    pub fn new(sink: W, world: &World, seed: u64) -> Result<Self, RecordError> {
        let options = mcap::WriteOptions::new()
            .profile("itersteer")
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0);
        let mut writer = options
            .create(sink)
            .map_err(|e| RecordError(e.to_string()))?;
        let mut channels = BTreeMap::new();
        let mut add = |writer: &mut mcap::Writer<W>,
                       topic: &'static str,
                       schema: Option<foxglove::Schema>|
         -> Result<(), RecordError> {
            let schema = schema.ok_or_else(|| RecordError(format!("no schema for {topic}")))?;
            let sid = writer
                .add_schema(&schema.name, &schema.encoding, &schema.data)
                .map_err(|e| RecordError(e.to_string()))?;
            let id = writer
                .add_channel(sid, topic, "protobuf", &BTreeMap::new())
                .map_err(|e| RecordError(e.to_string()))?;
            channels.insert(topic, Channel { id, sequence: 0 });
            Ok(())
        };
        add(&mut writer, "/tf", FrameTransforms::get_schema())?;
        add(&mut writer, "/robot/pose", PoseInFrame::get_schema())?;
        add(&mut writer, "/path", PosesInFrame::get_schema())?;
        add(&mut writer, "/plan/trajectory", PosesInFrame::get_schema())?;
        add(&mut writer, "/state", StateMsg::get_schema())?;
        add(&mut writer, "/tracking", TrackingMsg::get_schema())?;
        add(&mut writer, "/limits", LimitsMsg::get_schema())?;
        add(&mut writer, "/plan/profile", PlanProfileMsg::get_schema())?;
        add(&mut writer, "/planner/stats", PlannerStatsMsg::get_schema())?;
        add(
            &mut writer,
            "/planner/timing",
            PlannerTimingMsg::get_schema(),
        )?;
        add(&mut writer, "/events", Log::get_schema())?;
        writer
            .attach(&mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: world.file.clone(),
                media_type: "application/toml".into(),
                data: std::borrow::Cow::Borrowed(world.source.as_bytes()),
            })
            .map_err(|e| RecordError(e.to_string()))?;
        let mut meta = BTreeMap::new();
        meta.insert("world".to_string(), world.spec.name.clone());
        meta.insert("seed".to_string(), seed.to_string());
        meta.insert(
            "itersteer_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        );
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "run".into(),
                metadata: meta,
            })
            .map_err(|e| RecordError(e.to_string()))?;
        let path_poses = world
            .path
            .samples(0.05)
            .into_iter()
            .map(|(s, p)| pose(p.x, p.y, world.path.heading(s)))
            .collect();
        Ok(Self {
            writer,
            channels,
            error: None,
            path_poses,
            path_written: false,
            path: world.path.clone(),
            limits: world.limits(),
        })
    }

    fn write<M: Encode>(&mut self, topic: &'static str, t: f64, message: &M) {
        if self.error.is_some() {
            return;
        }
        let mut data = Vec::new();
        if let Err(e) = message.encode(&mut data) {
            self.error = Some(e.to_string());
            return;
        }
        let channel = self
            .channels
            .get_mut(topic)
            .expect("every topic is registered");
        let (ns, _) = timestamp(t);
        let header = mcap::records::MessageHeader {
            channel_id: channel.id,
            sequence: channel.sequence,
            log_time: ns,
            publish_time: ns,
        };
        channel.sequence += 1;
        if let Err(e) = self.writer.write_to_known_channel(&header, &data) {
            self.error = Some(e.to_string());
        }
    }

    /// Writes the summary and closes the file; `stopped` says why the run ended.
    pub fn finish(mut self, summary: &RunSummary, stopped: &str) -> Result<(), RecordError> {
        let mut meta = BTreeMap::new();
        meta.insert("stopped".to_string(), stopped.to_string());
        meta.insert(
            "verdict".to_string(),
            if summary.passed { "PASS" } else { "FAIL" }.to_string(),
        );
        meta.insert(
            "summary".to_string(),
            serde_json::to_string(summary).unwrap_or_default(),
        );
        self.writer
            .write_metadata(&mcap::records::Metadata {
                name: "summary".into(),
                metadata: meta,
            })
            .map_err(|e| RecordError(e.to_string()))?;
        if let Some(e) = self.error.take() {
            return Err(RecordError(e));
        }
        self.writer
            .finish()
            .map_err(|e| RecordError(e.to_string()))?;
        Ok(())
    }
}

impl<W: Write + Seek> Recorder for McapRecorder<W> {
    fn step(&mut self, r: &StepRecord) {
        if !self.path_written {
            self.path_written = true;
            let (_, stamp) = timestamp(r.t);
            let poses = std::mem::take(&mut self.path_poses);
            self.write(
                "/path",
                r.t,
                &PosesInFrame {
                    timestamp: Some(stamp),
                    frame_id: "world".into(),
                    poses,
                },
            );
        }
        if r.step % STEP_DECIMATION != 0 {
            return;
        }
        let (_, stamp) = timestamp(r.t);
        let p = r.truth.pose;
        self.write(
            "/tf",
            r.t,
            &FrameTransforms {
                transforms: vec![FrameTransform {
                    timestamp: Some(stamp),
                    parent_frame_id: "world".into(),
                    child_frame_id: "base_link".into(),
                    translation: Some(Vector3 {
                        x: p.x,
                        y: p.y,
                        z: 0.0,
                    }),
                    rotation: Some(yaw(p.theta)),
                }],
            },
        );
        self.write(
            "/robot/pose",
            r.t,
            &PoseInFrame {
                timestamp: Some(stamp),
                frame_id: "world".into(),
                pose: Some(pose(p.x, p.y, p.theta)),
            },
        );
        self.write(
            "/state",
            r.t,
            &StateMsg {
                t: r.t,
                s_measured: r.s_measured,
                v_measured: r.measurement.v,
                a_measured: r.measurement.a,
                j_measured: r.j_measured,
                s_true: r.s_true,
                v_true: r.truth.v_forward,
                a_true: r.a_true,
                j_true: r.j_true,
                s_reference: r.reference.s,
                v_reference: r.reference.v,
                a_reference: r.reference.a,
                j_reference: r.reference_jerk,
            },
        );
        let limit = |value: f64, limit: f64| LimitMsg {
            value,
            limit,
            ratio: value.abs() / limit,
            violated: value.abs() > limit,
        };
        let l = self.limits;
        self.write(
            "/limits",
            r.t,
            &LimitsMsg {
                t: r.t,
                velocity: limit(r.truth.v_forward, l.v_max.max(-l.v_min)),
                acceleration: limit(r.a_true, l.a_abs_max()),
                jerk: limit(r.j_true, l.j_max),
            },
        );
        self.write(
            "/tracking",
            r.t,
            &TrackingMsg {
                t: r.t,
                cross_track: r.true_errors.lateral,
                heading: r.true_errors.heading,
                along_track: r.true_errors.along,
                slip_velocity: r.truth.v_lateral,
            },
        );
    }

    fn replan(&mut self, r: &ReplanRecord) {
        let rp = r.replan;
        let (outcome, kf_star, tf, lp_solves, recovery) = match &rp.outcome {
            ReplanOutcome::Planned {
                kf_star,
                tf,
                lp_solves,
                recovery,
                ..
            } => (
                "planned",
                *kf_star as u32,
                *tf,
                *lp_solves as u32,
                recovery
                    .as_ref()
                    .map(|x| x.cause.condition.to_string())
                    .unwrap_or_default(),
            ),
            ReplanOutcome::FinalApproach => ("final_approach", 0, 0.0, 0, String::new()),
            ReplanOutcome::Failed { .. } => ("failed", 0, 0.0, 0, String::new()),
        };
        self.write(
            "/planner/stats",
            r.t,
            &PlannerStatsMsg {
                t: r.t,
                outcome: outcome.into(),
                kf_star,
                tf,
                lp_solves,
                ts: rp.ts,
                v_max: rp.v_max,
                hint: rp.hint.map_or(-1, |h| h as i64),
                recovery,
                clamped: rp.clamped,
                full_limits: rp.relaxed,
            },
        );
        self.write(
            "/planner/timing",
            r.t,
            &PlannerTimingMsg {
                t: r.t,
                solve_time_ms: r.solve_time.as_secs_f64() * 1e3,
            },
        );
        if let (ReplanOutcome::Planned { .. }, Some(plan)) = (&rp.outcome, r.plan) {
            // The planned future path: the plan's arc lengths mapped onto the
            // fixed path, at most 200 poses.
            let (_, stamp) = timestamp(r.t);
            let states = plan.trajectory.states();
            let stride = states.len().div_ceil(200).max(1);
            let poses: Vec<Pose> = states
                .iter()
                .step_by(stride)
                .chain(states.last())
                .map(|x| {
                    let p = self.path.point(x.s);
                    pose(p.x, p.y, self.path.heading(x.s))
                })
                .collect();
            let jerk = plan.trajectory.jerk();
            let step = states.len().div_ceil(500).max(1);
            let picks: Vec<usize> = (0..states.len())
                .step_by(step)
                .chain([states.len() - 1])
                .collect();
            let dt = plan.trajectory.ts();
            let start = plan.trajectory.start();
            self.write(
                "/plan/profile",
                r.t,
                &PlanProfileMsg {
                    t_start: r.t,
                    kf_star: plan.kf_star as u32,
                    tf: plan.tf(),
                    ts: dt,
                    start_s: start.s,
                    start_v: start.v,
                    start_a: start.a,
                    t: picks.iter().map(|&k| k as f64 * dt).collect(),
                    s: picks.iter().map(|&k| states[k].s).collect(),
                    v: picks.iter().map(|&k| states[k].v).collect(),
                    a: picks.iter().map(|&k| states[k].a).collect(),
                    j: picks
                        .iter()
                        .map(|&k| jerk.get(k).copied().unwrap_or(0.0))
                        .collect(),
                },
            );
            self.write(
                "/plan/trajectory",
                r.t,
                &PosesInFrame {
                    timestamp: Some(stamp),
                    frame_id: "world".into(),
                    poses,
                },
            );
        }
    }

    fn event(&mut self, e: &Event) {
        let (t, level, message) = match e {
            Event::Recovery {
                t,
                cause,
                excess_v,
                excess_a,
            } => (
                *t,
                3,
                format!("recovery after {cause}: excess v {excess_v:.4} m/s, a {excess_a:.4} m/s²"),
            ),
            Event::PlannerFailure { t, error } => (*t, 4, format!("planner failure: {error}")),
            Event::Collision { t } => (*t, 4, "collision".to_string()),
            Event::GoalReached { t } => (*t, 2, "goal reached".to_string()),
            Event::Timeout { t } => (*t, 4, "time-out".to_string()),
        };
        let (_, stamp) = timestamp(t);
        self.write(
            "/events",
            t,
            &Log {
                timestamp: Some(stamp),
                level,
                message,
                name: "itersteer".into(),
                file: String::new(),
                line: 0,
            },
        );
    }
}
