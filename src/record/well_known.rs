//! The channels written for viewers that map only well-known schemas
//! (Rerun): the scene, the robot, its track and the plan as
//! `foxglove.PointCloud` (Rerun: `Points3D`), and each plotted signal as a
//! one-value ROS 2 `std_msgs/msg/Float64MultiArray` (Rerun: `Scalars`).
//!
//! They repeat what `/scene`, `/state`, `/limits` and `/tracking` carry, in
//! shapes Rerun draws without setup; Foxglove and Lichtblick read them too.

use foxglove::messages::{
    packed_element_field::NumericType, CubePrimitive, PackedElementField, PointCloud, Pose,
    SceneUpdate,
};

use super::{pose, read, timestamp};
use crate::world::spec::Footprint;

/// A point-cloud channel: outlines sampled every [`POINT_SPACING`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Cloud {
    /// The fixed path.
    Path,
    /// Obstacle outlines.
    Obstacles,
    /// Friction-zone outlines.
    FrictionZones,
    /// Speed-zone outlines and bands.
    SpeedZones,
    /// A ring around the goal.
    Goal,
    /// The robot's footprint and heading, in `base_link`.
    Footprint,
    /// The driven track so far.
    Track,
    /// The active plan's path ahead.
    Plan,
}

impl Cloud {
    /// Every cloud, in channel order.
    pub const ALL: [Cloud; 8] = [
        Cloud::Path,
        Cloud::Obstacles,
        Cloud::FrictionZones,
        Cloud::SpeedZones,
        Cloud::Goal,
        Cloud::Footprint,
        Cloud::Track,
        Cloud::Plan,
    ];

    /// The channel's topic.
    pub fn name(self) -> &'static str {
        match self {
            Cloud::Path => "/world/path",
            Cloud::Obstacles => "/world/obstacles",
            Cloud::FrictionZones => "/world/friction_zones",
            Cloud::SpeedZones => "/world/speed_zones",
            Cloud::Goal => "/world/goal",
            Cloud::Footprint => "/robot/footprint",
            Cloud::Track => "/robot/track",
            Cloud::Plan => "/plan/path",
        }
    }

    /// Its colour, RGBA.
    pub fn color(self) -> [u8; 4] {
        match self {
            Cloud::Path => [150, 150, 150, 255],
            Cloud::Obstacles => [200, 60, 60, 255],
            Cloud::FrictionZones => [60, 120, 220, 255],
            Cloud::SpeedZones => [230, 150, 30, 255],
            Cloud::Goal => [40, 170, 80, 255],
            Cloud::Footprint => [240, 240, 240, 255],
            Cloud::Track => [120, 60, 200, 255],
            Cloud::Plan => [40, 170, 80, 255],
        }
    }

    fn frame(self) -> &'static str {
        match self {
            Cloud::Footprint => "base_link",
            _ => "world",
        }
    }
}

/// A scalar channel: one `Float64MultiArray` of several series per
/// message, so that Rerun plots each channel in one view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Signal {
    /// Velocity, m/s.
    V,
    /// Acceleration, m/s².
    A,
    /// Jerk, m/s³.
    J,
    /// Cross-track (m) and heading (rad) errors.
    Tracking,
}

impl Signal {
    /// Every signal, in channel order.
    pub const ALL: [Signal; 4] = [Signal::V, Signal::A, Signal::J, Signal::Tracking];

    /// The channel's topic.
    pub fn name(self) -> &'static str {
        match self {
            Signal::V => "/signals/v",
            Signal::A => "/signals/a",
            Signal::J => "/signals/j",
            Signal::Tracking => "/signals/tracking",
        }
    }

    /// The series of each message, in order.
    pub fn series(self) -> &'static [&'static str] {
        match self {
            Signal::Tracking => &["cross_track", "heading"],
            // The measurement last, so that a viewer draws it on top.
            _ => &["reference", "true", "measured", "max", "min"],
        }
    }
}

/// Spacing of the points along an outline, m.
pub const POINT_SPACING: f64 = 0.02;
/// Most points in one `/robot/track` message: older points are thinned to
/// every other one when it fills.
pub const TRACK_POINTS: usize = 500;
/// Most points in one `/plan/path` message.
pub const PLAN_POINTS: usize = 500;

/// `points` thinned by a whole stride to at most [`PLAN_POINTS`], the last
/// point kept.
pub fn thin(points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let stride = points.len().div_ceil(PLAN_POINTS).max(1);
    if stride == 1 {
        return points;
    }
    let last = points.last().copied();
    let mut kept: Vec<[f64; 2]> = points.into_iter().step_by(stride).collect();
    if kept.last().copied() != last {
        kept.extend(last);
    }
    kept
}

/// The ROS 2 name and `ros2msg` text of the signals' schema.
pub const FLOAT64_MULTI_ARRAY: (&str, &str) = (
    "std_msgs/msg/Float64MultiArray",
    "std_msgs/MultiArrayLayout layout\nfloat64[] data\n\
================================================================================\n\
MSG: std_msgs/MultiArrayLayout\nstd_msgs/MultiArrayDimension[] dim\nuint32 data_offset\n\
================================================================================\n\
MSG: std_msgs/MultiArrayDimension\nstring label\nuint32 size\nuint32 stride\n",
);

/// `values` as a CDR-encoded (little endian) `Float64MultiArray` with one
/// dimension, labelled `series`.
pub fn float64_array(values: &[f64]) -> Vec<u8> {
    let n = values.len() as u32;
    let mut data = vec![0x00, 0x01, 0x00, 0x00]; // CDR, little endian
    let mut body = Vec::new();
    body.extend_from_slice(&1u32.to_le_bytes()); // layout.dim: one
    body.extend_from_slice(&7u32.to_le_bytes()); // label: 6 bytes and NUL
    body.extend_from_slice(b"series\0");
    body.push(0); // align the uint32s to 4
    body.extend_from_slice(&n.to_le_bytes()); // size
    body.extend_from_slice(&n.to_le_bytes()); // stride
    body.extend_from_slice(&0u32.to_le_bytes()); // layout.data_offset
    body.extend_from_slice(&n.to_le_bytes()); // data's length
    while body.len() % 8 != 0 {
        body.push(0); // CDR aligns a float64 to 8 bytes
    }
    for v in values {
        body.extend_from_slice(&v.to_le_bytes());
    }
    data.extend_from_slice(&body);
    data
}

/// The points every [`POINT_SPACING`] along the polyline `points` (closed
/// back to its first point when `closed`).
pub fn sample(points: &[[f64; 2]], closed: bool) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    let back = closed.then(|| points.first()).flatten();
    let ends: Vec<[f64; 2]> = points.iter().chain(back).copied().collect();
    for w in ends.windows(2) {
        let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
        let n = ((dx.hypot(dy) / POINT_SPACING).ceil() as usize).max(1);
        out.extend((0..n).map(|i| {
            let u = i as f64 / n as f64;
            [w[0][0] + u * dx, w[0][1] + u * dy]
        }));
    }
    out.extend(ends.last().filter(|_| !closed));
    out
}

/// A circle of `radius` about `centre`, sampled every [`POINT_SPACING`].
pub(crate) fn circle(centre: [f64; 2], radius: f64) -> Vec<[f64; 2]> {
    let n = ((std::f64::consts::TAU * radius / POINT_SPACING).ceil() as usize).max(8);
    (0..n)
        .map(|i| {
            let phi = std::f64::consts::TAU * i as f64 / n as f64;
            [
                centre[0] + radius * phi.cos(),
                centre[1] + radius * phi.sin(),
            ]
        })
        .collect()
}

/// `points` (m, in the cloud's frame, z = 0) as a PointCloud at `t` (s):
/// x, y, z as float32 and the cloud's colour as four uint8 fields.
pub fn point_cloud(cloud: Cloud, t: f64, points: &[[f64; 2]]) -> PointCloud {
    const STRIDE: u32 = 16;
    let field = |name: &str, offset: u32, kind: NumericType| PackedElementField {
        name: name.into(),
        offset,
        r#type: kind as i32,
    };
    let mut data = Vec::with_capacity(points.len() * STRIDE as usize);
    for p in points {
        data.extend_from_slice(&(p[0] as f32).to_le_bytes());
        data.extend_from_slice(&(p[1] as f32).to_le_bytes());
        data.extend_from_slice(&0f32.to_le_bytes());
        data.extend_from_slice(&cloud.color());
    }
    PointCloud {
        timestamp: Some(timestamp(t).1),
        frame_id: cloud.frame().into(),
        pose: Some(pose(0.0, 0.0, 0.0)),
        point_stride: STRIDE,
        fields: vec![
            field("x", 0, NumericType::Float32),
            field("y", 4, NumericType::Float32),
            field("z", 8, NumericType::Float32),
            field("red", 12, NumericType::Uint8),
            field("green", 13, NumericType::Uint8),
            field("blue", 14, NumericType::Uint8),
            field("alpha", 15, NumericType::Uint8),
        ],
        data: data.into(),
    }
}

/// The driven track, thinned as it grows: a point is kept when it is at
/// least [`POINT_SPACING`] from the last, and the older half is thinned to
/// every other point when [`TRACK_POINTS`] is reached. The latest pose
/// always ends it.
#[derive(Clone, Debug, Default)]
pub struct Track {
    points: Vec<[f64; 2]>,
    head: Option<[f64; 2]>,
}

impl Track {
    /// Adds the pose `(x, y)`, m.
    pub fn push(&mut self, x: f64, y: f64) {
        self.head = Some([x, y]);
        if let Some(last) = self.points.last() {
            if (x - last[0]).hypot(y - last[1]) < POINT_SPACING {
                return;
            }
        }
        if self.points.len() >= TRACK_POINTS {
            let half = self.points.len() / 2;
            let thinned: Vec<[f64; 2]> = self.points[..half]
                .iter()
                .step_by(2)
                .chain(&self.points[half..])
                .copied()
                .collect();
            self.points = thinned;
        }
        self.points.push([x, y]);
    }

    /// The points so far, m, ending at the latest pose.
    pub fn points(&self) -> Vec<[f64; 2]> {
        let mut points = self.points.clone();
        if self.head != points.last().copied() {
            points.extend(self.head);
        }
        points
    }
}

/// The static clouds of a scene: what `/scene` draws, as outlines.
pub fn scene_clouds(update: &SceneUpdate) -> Vec<(Cloud, Vec<[f64; 2]>)> {
    let mut clouds: Vec<(Cloud, Vec<[f64; 2]>)> = [
        Cloud::Path,
        Cloud::Obstacles,
        Cloud::FrictionZones,
        Cloud::SpeedZones,
        Cloud::Goal,
    ]
    .into_iter()
    .map(|c| (c, Vec::new()))
    .collect();
    for e in &update.entities {
        let Some(cloud) = entity_cloud(&e.id) else {
            continue;
        };
        let points = &mut clouds[cloud as usize].1;
        for cube in &e.cubes {
            points.extend(sample(&rectangle(cube), true));
        }
        for c in &e.cylinders {
            let r = c.size.as_ref().map_or(0.0, |s| s.x / 2.0);
            points.extend(circle(centre(c.pose.as_ref()), r));
        }
        for line in &e.lines {
            let polyline: Vec<[f64; 2]> = line.points.iter().map(|p| [p.x, p.y]).collect();
            points.extend(sample(&polyline, false));
        }
        for sphere in &e.spheres {
            let r = sphere.size.as_ref().map_or(0.1, |s| s.x);
            points.extend(circle(centre(sphere.pose.as_ref()), r));
        }
    }
    clouds
}

fn entity_cloud(id: &str) -> Option<Cloud> {
    let prefix = id.split('/').next().unwrap_or(id);
    match prefix {
        "path" => Some(Cloud::Path),
        "obstacle" => Some(Cloud::Obstacles),
        "friction_zone" => Some(Cloud::FrictionZones),
        "speed_zone" => Some(Cloud::SpeedZones),
        "goal" => Some(Cloud::Goal),
        _ => None,
    }
}

fn centre(pose: Option<&Pose>) -> [f64; 2] {
    pose.and_then(|p| p.position.as_ref())
        .map_or([0.0, 0.0], |p| [p.x, p.y])
}

fn yaw_of(pose: Option<&Pose>) -> f64 {
    pose.and_then(|p| p.orientation.as_ref())
        .map_or(0.0, |q| 2.0 * q.z.atan2(q.w))
}

/// The corners of a cube's footprint, m.
fn rectangle(cube: &CubePrimitive) -> Vec<[f64; 2]> {
    let [x, y] = centre(cube.pose.as_ref());
    let (l, w) = cube.size.as_ref().map_or((0.0, 0.0), |s| (s.x, s.y));
    read::rectangle((x, y, yaw_of(cube.pose.as_ref())), l, w)
}

/// The robot's outline and a heading line from its centre, in `base_link`.
pub fn footprint(footprint: &Footprint) -> Vec<[f64; 2]> {
    let (mut points, nose) = match *footprint {
        Footprint::Box { length, width } => (
            sample(&read::rectangle((0.0, 0.0, 0.0), length, width), true),
            length / 2.0,
        ),
        Footprint::Circle { radius } => (circle([0.0, 0.0], radius), radius),
    };
    points.extend(sample(&[[0.0, 0.0], [nose, 0.0]], false));
    points
}
