//! Reading a recorded run back: every message decoded with the schema the
//! file carries (prost-reflect), gathered into the series a report draws.
//! Works on any finished itersteer recording, not only the last one.

use std::collections::BTreeMap;

use prost_reflect::{DescriptorPool, DynamicMessage, MessageDescriptor, Value};
use thiserror::Error;

use super::inspect::{self, InspectError};
use super::messages::ReplanKind;
use super::ros2::decode as cdr;
use super::ros2::types::MarkerShape;
use super::ros2::BagTopic;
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

/// A decoded message of either format: protobuf (prost-reflect) or CDR.
pub(crate) trait Fields: Sized {
    /// A number field, 0 when absent.
    fn f64(&self, name: &str) -> f64;
    /// A text field, "" when absent.
    fn text(&self, name: &str) -> String;
    /// An unsigned field, 0 when absent.
    fn u32(&self, name: &str) -> u32;
    /// A boolean field, false when absent.
    fn bool(&self, name: &str) -> bool;
    /// A nested message.
    fn sub(&self, name: &str) -> Option<Self>;
    /// A list of messages, empty when absent.
    fn list(&self, name: &str) -> Vec<Self>;
}

impl Fields for DynamicMessage {
    fn f64(&self, name: &str) -> f64 {
        self.get_field_by_name(name)
            .and_then(|v| v.as_f64())
            .unwrap_or(0.0)
    }
    fn text(&self, name: &str) -> String {
        self.get_field_by_name(name)
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default()
    }
    fn u32(&self, name: &str) -> u32 {
        self.get_field_by_name(name)
            .and_then(|v| v.as_u32())
            .unwrap_or(0)
    }
    fn bool(&self, name: &str) -> bool {
        self.get_field_by_name(name)
            .and_then(|v| v.as_bool())
            .unwrap_or(false)
    }
    fn sub(&self, name: &str) -> Option<Self> {
        self.get_field_by_name(name)
            .and_then(|v| v.as_message().cloned())
    }
    fn list(&self, name: &str) -> Vec<Self> {
        match self.get_field_by_name(name).as_deref() {
            Some(Value::List(items)) => items
                .iter()
                .filter_map(|v| v.as_message().cloned())
                .collect(),
            _ => Vec::new(),
        }
    }
}

impl Fields for cdr::Message {
    fn f64(&self, name: &str) -> f64 {
        match self.get(name) {
            Some(cdr::Value::Float(v)) => *v,
            Some(cdr::Value::Int(v)) => *v as f64,
            _ => 0.0,
        }
    }
    fn text(&self, name: &str) -> String {
        match self.get(name) {
            Some(cdr::Value::Text(t)) => t.clone(),
            _ => String::new(),
        }
    }
    fn u32(&self, name: &str) -> u32 {
        match self.get(name) {
            Some(cdr::Value::Int(v)) => u32::try_from(*v).unwrap_or(0),
            _ => 0,
        }
    }
    fn bool(&self, name: &str) -> bool {
        matches!(self.get(name), Some(cdr::Value::Bool(true)))
    }
    fn sub(&self, name: &str) -> Option<Self> {
        match self.get(name) {
            Some(cdr::Value::Message(m)) => Some(m.clone()),
            _ => None,
        }
    }
    fn list(&self, name: &str) -> Vec<Self> {
        match self.get(name) {
            Some(cdr::Value::List(items)) => items
                .iter()
                .filter_map(|v| match v {
                    cdr::Value::Message(m) => Some(m.clone()),
                    _ => None,
                })
                .collect(),
            _ => Vec::new(),
        }
    }
}

fn f<M: Fields>(m: &M, name: &str) -> f64 {
    m.f64(name)
}

fn text<M: Fields>(m: &M, name: &str) -> String {
    m.text(name)
}

fn sub<M: Fields>(m: &M, name: &str) -> Option<M> {
    m.sub(name)
}

fn list<M: Fields>(m: &M, name: &str) -> Vec<M> {
    m.list(name)
}

/// `(x, y, yaw)` of a pose (`position`, `orientation`) of either format.
fn pose<M: Fields>(m: &M) -> (f64, f64, f64) {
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

fn points<M: Fields>(m: &M) -> Polygon {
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
    if info.profile == "ros2" {
        return read_bag(bytes, info);
    }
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
        if topic == Topic::Scene {
            log.scene = scene(&m);
        } else {
            add(&mut log, topic, message.log_time as f64 * 1e-9, &m);
        }
    }
    if log.poses.is_empty() {
        return Err(ReadError::Missing(Topic::RobotPose.name()));
    }
    if log.states.is_empty() {
        return Err(ReadError::Missing(Topic::State.name()));
    }
    Ok(log)
}

/// Reads the MCAP file of a ROS 2 bag of this crate's (see
/// [`super::ros2`]): the same series from the same messages, the true pose
/// from `/tf` and the scene from `/markers`.
fn read_bag(bytes: &[u8], info: inspect::Inspection) -> Result<RunLog, ReadError> {
    let mut log = RunLog {
        metadata: info.metadata,
        ..Default::default()
    };
    let mut seen_markers = false;
    let stream =
        mcap::MessageStream::new(bytes).map_err(|e| InspectError::Corrupt(e.to_string()))?;
    for message in stream {
        let message = message.map_err(|e| InspectError::Corrupt(e.to_string()))?;
        let name = message.channel.topic.as_str();
        let Some(topic) = BagTopic::ALL.into_iter().find(|t| t.name() == name) else {
            continue;
        };
        let (t, ty) = (message.log_time as f64 * 1e-9, topic.message_type());
        let ours = message
            .channel
            .schema
            .as_ref()
            .is_some_and(|s| s.name == ty.name);
        let decode_error = |reason: String| ReadError::Decode {
            topic: name.to_string(),
            reason,
        };
        if !ours {
            return Err(decode_error(format!("not of type {}", ty.name)));
        }
        let decode = || cdr::decode(ty, &message.data).map_err(decode_error);
        match topic {
            BagTopic::Tf => {
                let m = decode()?;
                let transform = list(&m, "transforms")
                    .first()
                    .and_then(|tf| sub(tf, "transform"));
                let at = transform.and_then(|tf| sub(&tf, "translation"));
                let (x, y) = at.map_or((0.0, 0.0), |p| (f(&p, "x"), f(&p, "y")));
                log.poses.push((t, x, y));
            }
            BagTopic::Markers if !seen_markers => {
                seen_markers = true;
                log.scene = scene_of_markers(&decode()?);
            }
            _ => {
                if let Some(ours) = bag_topic(topic) {
                    add(&mut log, ours, t, &decode()?);
                }
            }
        }
    }
    if log.poses.is_empty() {
        return Err(ReadError::Missing(BagTopic::Tf.name()));
    }
    if log.states.is_empty() {
        return Err(ReadError::Missing(BagTopic::State.name()));
    }
    Ok(log)
}

/// The default format's topic of a bag's `itersteer_msgs` topic.
fn bag_topic(topic: BagTopic) -> Option<Topic> {
    Some(match topic {
        BagTopic::State => Topic::State,
        BagTopic::Limits => Topic::Limits,
        BagTopic::Tracking => Topic::Tracking,
        BagTopic::Estimate => Topic::Estimate,
        BagTopic::PlannerStats => Topic::PlannerStats,
        BagTopic::PlannerTiming => Topic::PlannerTiming,
        _ => return None,
    })
}

/// The scene of a bag's `/markers`: each marker back in its `/scene`
/// entity (namespace `obstacle`, id `3 × 100 + k` → `obstacle/3`), as
/// [`scene`] reads the entities.
fn scene_of_markers(array: &cdr::Message) -> Scene {
    let mut scene = Scene::default();
    for (id, group) in marker_entities(array) {
        add_marker_entity(&mut scene, id, &group);
    }
    scene
}

/// The markers of `array` grouped by the scene entity they draw, in order.
fn marker_entities(array: &cdr::Message) -> Vec<(SceneId, Vec<cdr::Message>)> {
    let mut entities: Vec<(SceneId, Vec<cdr::Message>)> = Vec::new();
    for m in list(array, "markers") {
        let ns = text(&m, "ns");
        let index = m.f64("id") as usize / 100;
        let name = if matches!(ns.as_str(), "path" | "goal") {
            ns
        } else {
            format!("{ns}/{index}")
        };
        // The footprint and markers of another tool's are no entity.
        let Ok(id) = name.parse::<SceneId>() else {
            continue;
        };
        match entities.last_mut() {
            Some((last, group)) if *last == id => group.push(m),
            _ => entities.push((id, vec![m])),
        }
    }
    entities
}

/// Adds the entity `id` drawn by the markers `group` to `scene`.
fn add_marker_entity(scene: &mut Scene, id: SceneId, group: &[cdr::Message]) {
    let of = |kind: MarkerShape| {
        group
            .iter()
            .filter(move |m| m.f64("type") as i32 == kind as i32)
    };
    let label = of(MarkerShape::Text)
        .next()
        .map(|m| text(m, "text"))
        .unwrap_or_default();
    let filled = of(MarkerShape::Triangles).next().is_some();
    // A loop is written as a strip back to its first point.
    let lines: Vec<Polygon> = of(MarkerShape::LineStrip)
        .chain(of(MarkerShape::LineList))
        .map(|m| {
            let mut p = points(m);
            if filled && p.len() > 1 && p.first() == p.last() {
                p.pop();
            }
            p
        })
        .collect();
    let centre = |m: &cdr::Message| sub(m, "pose").map_or((0.0, 0.0, 0.0), |p| pose(&p));
    let scale = |m: &cdr::Message, axis: &str| sub(m, "scale").map_or(0.0, |s| f(&s, axis));
    let first_line = || lines.first().cloned().unwrap_or_default();
    match id {
        SceneId::Obstacle(_) => {
            for m in of(MarkerShape::Cube) {
                let (l, w) = (scale(m, "x"), scale(m, "y"));
                scene.obstacles.push(rectangle(centre(m), l, w));
            }
            for m in of(MarkerShape::Cylinder) {
                let (x, y, _) = centre(m);
                scene.discs.push(([x, y], scale(m, "x") / 2.0));
            }
        }
        SceneId::FrictionZone(_) => scene.zones.push((first_line(), label)),
        SceneId::SpeedZone(_) => scene.speed_zones.push(SpeedZoneShape {
            label,
            area: filled.then(first_line),
            bands: if filled { Vec::new() } else { lines.clone() },
        }),
        SceneId::Path => scene.path = first_line(),
        SceneId::Goal => {
            scene.goal = of(MarkerShape::Sphere).next().map(|m| {
                let (x, y, _) = centre(m);
                [x, y]
            });
        }
    }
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
fn add<M: Fields>(log: &mut RunLog, topic: Topic, t: f64, m: &M) {
    match topic {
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
            fix_innovation: m.bool("pose_fix").then(|| f(m, "innovation_s")),
        }),
        Topic::PlannerStats => log.replans.push(ReplanSample {
            t,
            outcome: text(m, "outcome").parse().ok(),
            kf_star: m.u32("kf_star"),
            tf: f(m, "tf"),
            recovery: !text(m, "recovery").is_empty(),
        }),
        Topic::PlannerTiming => log.solve_times_ms.push(f(m, "solve_time_ms")),
        _ => {}
    }
}
