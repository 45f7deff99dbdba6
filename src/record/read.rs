//! Reading a recorded run back: every message decoded with the schema the
//! file carries (prost-reflect), gathered into the series a report draws.
//! Works on any finished itersteer recording, not only the last one.

use std::collections::BTreeMap;

use prost_reflect::{DescriptorPool, DynamicMessage, MessageDescriptor, Value};
use thiserror::Error;

use super::inspect::{self, InspectError};
use super::messages::ReplanKind;
use super::scene::SceneId;
use super::Topic;

/// Why a recording could not be read.
#[derive(Debug, Error)]
pub enum ReadError {
    /// Not a finished MCAP file.
    #[error(transparent)]
    File(#[from] InspectError),
    /// A channel's schema or message does not decode.
    #[error("{topic}: {reason}")]
    Decode {
        /// The channel.
        topic: String,
        /// Why.
        reason: String,
    },
    /// A channel a report needs is missing.
    #[error("not an itersteer run: no {0} channel")]
    Missing(&'static str),
}

/// A polygon in the world frame, m.
pub type Polygon = Vec<[f64; 2]>;

/// What `/scene` shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// Obstacle outlines (boxes and wall segments as rectangles), m.
    pub obstacles: Vec<Polygon>,
    /// Circular obstacles: centre and radius, m.
    pub discs: Vec<([f64; 2], f64)>,
    /// Friction zones: outline and friction coefficient.
    pub zones: Vec<(Polygon, String)>,
    /// Speed zones.
    pub speed_zones: Vec<SpeedZoneShape>,
    /// The fixed path, m.
    pub path: Vec<[f64; 2]>,
    /// The goal, m.
    pub goal: Option<[f64; 2]>,
}

/// A speed zone as `/scene` draws it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpeedZoneShape {
    /// Its label, `≤ v_max m/s`.
    pub label: String,
    /// A polygon zone's outline, m.
    pub area: Option<Polygon>,
    /// A stretch zone's bands along the path, m.
    pub bands: Vec<Vec<[f64; 2]>>,
}

/// One sample of `/state`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StateSample {
    /// Time, s.
    pub t: f64,
    /// Measured, true and reference velocity, m/s.
    pub v: [f64; 3],
    /// Measured, true and reference acceleration, m/s².
    pub a: [f64; 3],
    /// Measured, true and reference jerk, m/s³.
    pub j: [f64; 3],
}

/// One sample of `/estimate`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EstimateSample {
    /// Time, s.
    pub t: f64,
    /// Estimate minus truth of `s`, `v`, `a` (m, m/s, m/s²).
    pub error: [f64; 3],
    /// Standard deviations of `s`, `v`, `a`.
    pub std: [f64; 3],
    /// Innovation of the pose fix's arc length, m, when a fix arrived.
    pub fix_innovation: Option<f64>,
}

/// One replan from `/planner/stats`.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplanSample {
    /// Time, s.
    pub t: f64,
    /// What it did; `None` for a name this version does not know (a
    /// recording of a newer one).
    pub outcome: Option<ReplanKind>,
    /// The plan's `kf*`, steps (0 without a plan).
    pub kf_star: u32,
    /// The plan's time to goal, s (0 without a plan).
    pub tf: f64,
    /// Whether the plan starts with a recovery from outside the limits.
    pub recovery: bool,
}

/// A recorded run, as series.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunLog {
    /// The scene.
    pub scene: Scene,
    /// The true pose: time (s), x, y (m).
    pub poses: Vec<(f64, f64, f64)>,
    /// `/state`.
    pub states: Vec<StateSample>,
    /// Limits of `v`, `a`, `j` (from `/limits`).
    pub limits: [f64; 3],
    /// `/tracking`: time (s), cross-track (m), heading (rad), along-track (m).
    pub tracking: Vec<(f64, f64, f64, f64)>,
    /// `/estimate` (empty in recordings made before it existed).
    pub estimates: Vec<EstimateSample>,
    /// `/planner/stats`.
    pub replans: Vec<ReplanSample>,
    /// `/planner/timing` solve times, ms (empty when not recorded).
    pub solve_times_ms: Vec<f64>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

impl RunLog {
    /// The name of the world the run ran (its `run` metadata), or "".
    pub fn world(&self) -> &str {
        self.metadata
            .get("run")
            .and_then(|m| m.get("world"))
            .map_or("", String::as_str)
    }

    /// The planned replans: when a new plan took over (degraded plans
    /// included).
    pub fn planned(&self) -> impl Iterator<Item = &ReplanSample> {
        self.replans
            .iter()
            .filter(|r| r.outcome.is_some_and(ReplanKind::took_over))
    }
}

fn field<'a>(m: &'a DynamicMessage, name: &str) -> Option<std::borrow::Cow<'a, Value>> {
    m.get_field_by_name(name)
}

fn f(m: &DynamicMessage, name: &str) -> f64 {
    field(m, name).and_then(|v| v.as_f64()).unwrap_or(0.0)
}

fn text(m: &DynamicMessage, name: &str) -> String {
    field(m, name)
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

fn sub(m: &DynamicMessage, name: &str) -> Option<DynamicMessage> {
    field(m, name).and_then(|v| v.as_message().cloned())
}

fn list(m: &DynamicMessage, name: &str) -> Vec<DynamicMessage> {
    match field(m, name).as_deref() {
        Some(Value::List(items)) => items
            .iter()
            .filter_map(|v| v.as_message().cloned())
            .collect(),
        _ => Vec::new(),
    }
}

/// `(x, y, yaw)` of a foxglove Pose.
fn pose(m: &DynamicMessage) -> (f64, f64, f64) {
    let p = sub(m, "position");
    let o = sub(m, "orientation");
    let (x, y) = p.map_or((0.0, 0.0), |p| (f(&p, "x"), f(&p, "y")));
    let yaw = o.map_or(0.0, |o| 2.0 * f(&o, "z").atan2(f(&o, "w")));
    (x, y, yaw)
}

/// The corners of a `length` × `width` rectangle (m) centred at `(x, y)`
/// and turned by `yaw` (rad), counter-clockwise from the front left.
pub(crate) fn rectangle(centre: (f64, f64, f64), length: f64, width: f64) -> Polygon {
    let (x, y, yaw) = centre;
    let (c, s) = (yaw.cos(), yaw.sin());
    [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
        .iter()
        .map(|(u, v)| {
            let (dx, dy) = (u * length / 2.0, v * width / 2.0);
            [x + c * dx - s * dy, y + s * dx + c * dy]
        })
        .collect()
}

fn points(m: &DynamicMessage) -> Polygon {
    list(m, "points")
        .iter()
        .map(|p| [f(p, "x"), f(p, "y")])
        .collect()
}

fn scene(update: &DynamicMessage) -> Scene {
    let mut scene = Scene::default();
    for e in list(update, "entities") {
        // Entities of another tool's, or of a newer version's, are skipped.
        let Ok(id) = text(&e, "id").parse::<SceneId>() else {
            continue;
        };
        match id {
            SceneId::Obstacle(_) => {
                for cube in list(&e, "cubes") {
                    let size = sub(&cube, "size");
                    let (l, w) = size.map_or((0.0, 0.0), |s| (f(&s, "x"), f(&s, "y")));
                    let centre = sub(&cube, "pose").map_or((0.0, 0.0, 0.0), |p| pose(&p));
                    scene.obstacles.push(rectangle(centre, l, w));
                }
                for cylinder in list(&e, "cylinders") {
                    let r = sub(&cylinder, "size").map_or(0.0, |s| f(&s, "x") / 2.0);
                    let (x, y, _) = sub(&cylinder, "pose").map_or((0.0, 0.0, 0.0), |p| pose(&p));
                    scene.discs.push(([x, y], r));
                }
            }
            SceneId::FrictionZone(_) => {
                let outline = list(&e, "lines").first().map(points).unwrap_or_default();
                scene.zones.push((outline, first_text(&e)));
            }
            SceneId::SpeedZone(_) => {
                let lines: Vec<Vec<[f64; 2]>> = list(&e, "lines").iter().map(points).collect();
                let filled = !list(&e, "triangles").is_empty();
                scene.speed_zones.push(SpeedZoneShape {
                    label: first_text(&e),
                    area: filled.then(|| lines.first().cloned().unwrap_or_default()),
                    bands: if filled { Vec::new() } else { lines },
                });
            }
            SceneId::Path => {
                scene.path = list(&e, "lines").first().map(points).unwrap_or_default();
            }
            SceneId::Goal => {
                scene.goal = list(&e, "spheres")
                    .first()
                    .and_then(|s| sub(s, "pose"))
                    .map(|p| {
                        let (x, y, _) = pose(&p);
                        [x, y]
                    });
            }
        }
    }
    scene
}

/// The text of an entity's first text primitive, or "".
fn first_text(e: &DynamicMessage) -> String {
    list(e, "texts")
        .first()
        .map(|t| text(t, "text"))
        .unwrap_or_default()
}

/// Reads a finished recording.
pub fn read(bytes: &[u8]) -> Result<RunLog, ReadError> {
    inspect::guarded(|| read_unguarded(bytes))
}

fn read_unguarded(bytes: &[u8]) -> Result<RunLog, ReadError> {
    let info = inspect::inspect(bytes)?;
    let mut log = RunLog {
        metadata: info.metadata,
        ..Default::default()
    };
    let mut descriptors: BTreeMap<u16, MessageDescriptor> = BTreeMap::new();
    let mut seen_scene = false;
    let stream =
        mcap::MessageStream::new(bytes).map_err(|e| InspectError::Corrupt(e.to_string()))?;
    for message in stream {
        let message = message.map_err(|e| InspectError::Corrupt(e.to_string()))?;
        let Some(topic) = Topic::of_name(&message.channel.topic) else {
            continue;
        };
        if !READ_TOPICS.contains(&topic) || (topic == Topic::Scene && seen_scene) {
            continue;
        }
        let decode_error = |reason: String| ReadError::Decode {
            topic: topic.name().to_string(),
            reason,
        };
        let descriptor = descriptor(&mut descriptors, &message.channel).map_err(decode_error)?;
        let m = DynamicMessage::decode(descriptor, message.data.as_ref())
            .map_err(|e| decode_error(e.to_string()))?;
        seen_scene |= topic == Topic::Scene;
        add(&mut log, topic, message.log_time as f64 * 1e-9, &m);
    }
    if log.poses.is_empty() {
        return Err(ReadError::Missing(Topic::RobotPose.name()));
    }
    if log.states.is_empty() {
        return Err(ReadError::Missing(Topic::State.name()));
    }
    Ok(log)
}

/// The channels a [`RunLog`] is read from.
const READ_TOPICS: [Topic; 8] = [
    Topic::Scene,
    Topic::RobotPose,
    Topic::State,
    Topic::Limits,
    Topic::Tracking,
    Topic::Estimate,
    Topic::PlannerStats,
    Topic::PlannerTiming,
];

/// The message descriptor of `channel`'s schema, decoded once per channel.
fn descriptor(
    descriptors: &mut BTreeMap<u16, MessageDescriptor>,
    channel: &mcap::Channel,
) -> Result<MessageDescriptor, String> {
    if let Some(d) = descriptors.get(&channel.id) {
        return Ok(d.clone());
    }
    let schema = channel.schema.as_ref().ok_or("no schema")?;
    let pool =
        DescriptorPool::decode(schema.data.as_ref()).map_err(|e| format!("bad schema: {e}"))?;
    let d = pool
        .get_message_by_name(&schema.name)
        .ok_or_else(|| format!("schema lacks {}", schema.name))?;
    descriptors.insert(channel.id, d.clone());
    Ok(d)
}

/// Adds the message `m` of `topic`, logged at `t` (s), to `log`.
fn add(log: &mut RunLog, topic: Topic, t: f64, m: &DynamicMessage) {
    match topic {
        Topic::Scene => {
            log.scene = scene(m);
        }
        Topic::RobotPose => {
            let (x, y, _) = sub(m, "pose").map_or((0.0, 0.0, 0.0), |p| pose(&p));
            log.poses.push((t, x, y));
        }
        Topic::State => log.states.push(StateSample {
            t,
            v: [f(m, "v_measured"), f(m, "v_true"), f(m, "v_reference")],
            a: [f(m, "a_measured"), f(m, "a_true"), f(m, "a_reference")],
            j: [f(m, "j_measured"), f(m, "j_true"), f(m, "j_reference")],
        }),
        Topic::Limits if log.limits == [0.0; 3] => {
            for (i, name) in ["velocity", "acceleration", "jerk"].iter().enumerate() {
                log.limits[i] = sub(m, name).map_or(0.0, |l| f(&l, "limit"));
            }
        }
        Topic::Tracking => {
            log.tracking
                .push((t, f(m, "cross_track"), f(m, "heading"), f(m, "along_track")))
        }
        Topic::Estimate => log.estimates.push(EstimateSample {
            t,
            error: [f(m, "error_s"), f(m, "error_v"), f(m, "error_a")],
            std: [f(m, "std_s"), f(m, "std_v"), f(m, "std_a")],
            fix_innovation: field(m, "pose_fix")
                .and_then(|v| v.as_bool())
                .filter(|&fix| fix)
                .map(|_| f(m, "innovation_s")),
        }),
        Topic::PlannerStats => log.replans.push(ReplanSample {
            t,
            outcome: text(m, "outcome").parse().ok(),
            kf_star: field(m, "kf_star").and_then(|v| v.as_u32()).unwrap_or(0),
            tf: f(m, "tf"),
            recovery: !text(m, "recovery").is_empty(),
        }),
        Topic::PlannerTiming => log.solve_times_ms.push(f(m, "solve_time_ms")),
        _ => {}
    }
}
