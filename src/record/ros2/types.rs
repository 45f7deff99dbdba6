//! The standard ROS 2 messages a bag uses, as types ([`MessageType`]) and
//! as Rust values that encode themselves in CDR ([`RosMessage`]). Field
//! names and types are those of Humble and Jazzy, which agree on all of
//! them (the integration test `ros2_bags` compares each with rosbags'
//! type stores of both distributions, and each hash with Jazzy's).

use super::cdr::CdrWriter;
use super::schema::{MessageType, Primitive as P, Type::*};

/// A message that a bag can carry.
pub trait RosMessage {
    /// Its type.
    const TYPE: &'static MessageType;
    /// Appends its fields to `w`.
    fn encode(&self, w: &mut CdrWriter);
    /// The whole CDR message, header included.
    fn to_cdr(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        self.encode(&mut w);
        w.finish()
    }
}

/// `builtin_interfaces/msg/Time`.
pub static TIME: MessageType = MessageType {
    name: "builtin_interfaces/msg/Time",
    fields: &[("sec", Primitive(P::I32)), ("nanosec", Primitive(P::U32))],
    constants: &[],
};
/// `builtin_interfaces/msg/Duration`.
pub static DURATION: MessageType = MessageType {
    name: "builtin_interfaces/msg/Duration",
    fields: &[("sec", Primitive(P::I32)), ("nanosec", Primitive(P::U32))],
    constants: &[],
};
/// `std_msgs/msg/Header`.
pub static HEADER: MessageType = MessageType {
    name: "std_msgs/msg/Header",
    fields: &[
        ("stamp", Message(&TIME)),
        ("frame_id", Primitive(P::String)),
    ],
    constants: &[],
};
/// `std_msgs/msg/ColorRGBA`.
pub static COLOR_RGBA: MessageType = MessageType {
    name: "std_msgs/msg/ColorRGBA",
    fields: &[
        ("r", Primitive(P::F32)),
        ("g", Primitive(P::F32)),
        ("b", Primitive(P::F32)),
        ("a", Primitive(P::F32)),
    ],
    constants: &[],
};
/// The fields of `Point` and `Vector3`.
const XYZ: &[(&str, super::schema::Type)] = &[
    ("x", Primitive(P::F64)),
    ("y", Primitive(P::F64)),
    ("z", Primitive(P::F64)),
];
/// `geometry_msgs/msg/Point`.
pub static POINT: MessageType = MessageType {
    name: "geometry_msgs/msg/Point",
    fields: XYZ,
    constants: &[],
};
/// `geometry_msgs/msg/Vector3`.
pub static VECTOR3: MessageType = MessageType {
    name: "geometry_msgs/msg/Vector3",
    fields: XYZ,
    constants: &[],
};
/// `geometry_msgs/msg/Quaternion`.
pub static QUATERNION: MessageType = MessageType {
    name: "geometry_msgs/msg/Quaternion",
    fields: &[
        ("x", Primitive(P::F64)),
        ("y", Primitive(P::F64)),
        ("z", Primitive(P::F64)),
        ("w", Primitive(P::F64)),
    ],
    constants: &[],
};
/// `geometry_msgs/msg/Pose`.
pub static POSE: MessageType = MessageType {
    name: "geometry_msgs/msg/Pose",
    fields: &[
        ("position", Message(&POINT)),
        ("orientation", Message(&QUATERNION)),
    ],
    constants: &[],
};
/// `geometry_msgs/msg/PoseStamped`.
pub static POSE_STAMPED: MessageType = MessageType {
    name: "geometry_msgs/msg/PoseStamped",
    fields: &[("header", Message(&HEADER)), ("pose", Message(&POSE))],
    constants: &[],
};
/// `geometry_msgs/msg/Twist`.
pub static TWIST: MessageType = MessageType {
    name: "geometry_msgs/msg/Twist",
    fields: &[
        ("linear", Message(&VECTOR3)),
        ("angular", Message(&VECTOR3)),
    ],
    constants: &[],
};
/// `geometry_msgs/msg/TwistStamped`.
pub static TWIST_STAMPED: MessageType = MessageType {
    name: "geometry_msgs/msg/TwistStamped",
    fields: &[("header", Message(&HEADER)), ("twist", Message(&TWIST))],
    constants: &[],
};
/// `geometry_msgs/msg/Transform`.
pub static TRANSFORM: MessageType = MessageType {
    name: "geometry_msgs/msg/Transform",
    fields: &[
        ("translation", Message(&VECTOR3)),
        ("rotation", Message(&QUATERNION)),
    ],
    constants: &[],
};
/// `geometry_msgs/msg/TransformStamped`.
pub static TRANSFORM_STAMPED: MessageType = MessageType {
    name: "geometry_msgs/msg/TransformStamped",
    fields: &[
        ("header", Message(&HEADER)),
        ("child_frame_id", Primitive(P::String)),
        ("transform", Message(&TRANSFORM)),
    ],
    constants: &[],
};
/// `geometry_msgs/msg/PoseWithCovariance`.
pub static POSE_WITH_COVARIANCE: MessageType = MessageType {
    name: "geometry_msgs/msg/PoseWithCovariance",
    fields: &[("pose", Message(&POSE)), ("covariance", Array(P::F64, 36))],
    constants: &[],
};
/// `geometry_msgs/msg/TwistWithCovariance`.
pub static TWIST_WITH_COVARIANCE: MessageType = MessageType {
    name: "geometry_msgs/msg/TwistWithCovariance",
    fields: &[
        ("twist", Message(&TWIST)),
        ("covariance", Array(P::F64, 36)),
    ],
    constants: &[],
};
/// `nav_msgs/msg/Odometry`.
pub static ODOMETRY: MessageType = MessageType {
    name: "nav_msgs/msg/Odometry",
    fields: &[
        ("header", Message(&HEADER)),
        ("child_frame_id", Primitive(P::String)),
        ("pose", Message(&POSE_WITH_COVARIANCE)),
        ("twist", Message(&TWIST_WITH_COVARIANCE)),
    ],
    constants: &[],
};
/// `nav_msgs/msg/Path`.
pub static PATH: MessageType = MessageType {
    name: "nav_msgs/msg/Path",
    fields: &[
        ("header", Message(&HEADER)),
        ("poses", Messages(&POSE_STAMPED)),
    ],
    constants: &[],
};
/// `tf2_msgs/msg/TFMessage`.
pub static TF_MESSAGE: MessageType = MessageType {
    name: "tf2_msgs/msg/TFMessage",
    fields: &[("transforms", Messages(&TRANSFORM_STAMPED))],
    constants: &[],
};
/// `rosgraph_msgs/msg/Clock`.
pub static CLOCK: MessageType = MessageType {
    name: "rosgraph_msgs/msg/Clock",
    fields: &[("clock", Message(&TIME))],
    constants: &[],
};
/// `rcl_interfaces/msg/Log`.
pub static LOG: MessageType = MessageType {
    name: "rcl_interfaces/msg/Log",
    fields: &[
        ("stamp", Message(&TIME)),
        ("level", Primitive(P::U8)),
        ("name", Primitive(P::String)),
        ("msg", Primitive(P::String)),
        ("file", Primitive(P::String)),
        ("function", Primitive(P::String)),
        ("line", Primitive(P::U32)),
    ],
    constants: &[
        "uint8 DEBUG=10",
        "uint8 INFO=20",
        "uint8 WARN=30",
        "uint8 ERROR=40",
        "uint8 FATAL=50",
    ],
};
/// `sensor_msgs/msg/CompressedImage`.
pub static COMPRESSED_IMAGE: MessageType = MessageType {
    name: "sensor_msgs/msg/CompressedImage",
    fields: &[
        ("header", Message(&HEADER)),
        ("format", Primitive(P::String)),
        ("data", Sequence(P::U8)),
    ],
    constants: &[],
};
/// `visualization_msgs/msg/UVCoordinate`.
pub static UV_COORDINATE: MessageType = MessageType {
    name: "visualization_msgs/msg/UVCoordinate",
    fields: &[("u", Primitive(P::F32)), ("v", Primitive(P::F32))],
    constants: &[],
};
/// `visualization_msgs/msg/MeshFile`.
pub static MESH_FILE: MessageType = MessageType {
    name: "visualization_msgs/msg/MeshFile",
    fields: &[
        ("filename", Primitive(P::String)),
        ("data", Sequence(P::U8)),
    ],
    constants: &[],
};
/// `visualization_msgs/msg/Marker`.
pub static MARKER: MessageType = MessageType {
    name: "visualization_msgs/msg/Marker",
    fields: &[
        ("header", Message(&HEADER)),
        ("ns", Primitive(P::String)),
        ("id", Primitive(P::I32)),
        ("type", Primitive(P::I32)),
        ("action", Primitive(P::I32)),
        ("pose", Message(&POSE)),
        ("scale", Message(&VECTOR3)),
        ("color", Message(&COLOR_RGBA)),
        ("lifetime", Message(&DURATION)),
        ("frame_locked", Primitive(P::Bool)),
        ("points", Messages(&POINT)),
        ("colors", Messages(&COLOR_RGBA)),
        ("texture_resource", Primitive(P::String)),
        ("texture", Message(&COMPRESSED_IMAGE)),
        ("uv_coordinates", Messages(&UV_COORDINATE)),
        ("text", Primitive(P::String)),
        ("mesh_resource", Primitive(P::String)),
        ("mesh_file", Message(&MESH_FILE)),
        ("mesh_use_embedded_materials", Primitive(P::Bool)),
    ],
    constants: &[
        "int32 ARROW=0",
        "int32 CUBE=1",
        "int32 SPHERE=2",
        "int32 CYLINDER=3",
        "int32 LINE_STRIP=4",
        "int32 LINE_LIST=5",
        "int32 CUBE_LIST=6",
        "int32 SPHERE_LIST=7",
        "int32 POINTS=8",
        "int32 TEXT_VIEW_FACING=9",
        "int32 MESH_RESOURCE=10",
        "int32 TRIANGLE_LIST=11",
        "int32 ADD=0",
        "int32 MODIFY=0",
        "int32 DELETE=2",
        "int32 DELETEALL=3",
    ],
};
/// `visualization_msgs/msg/MarkerArray`.
pub static MARKER_ARRAY: MessageType = MessageType {
    name: "visualization_msgs/msg/MarkerArray",
    fields: &[("markers", Messages(&MARKER))],
    constants: &[],
};

/// Every standard type a bag may use.
pub const STANDARD: [&MessageType; 25] = [
    &TIME,
    &DURATION,
    &HEADER,
    &COLOR_RGBA,
    &POINT,
    &VECTOR3,
    &QUATERNION,
    &POSE,
    &POSE_STAMPED,
    &TWIST,
    &TWIST_STAMPED,
    &TRANSFORM,
    &TRANSFORM_STAMPED,
    &POSE_WITH_COVARIANCE,
    &TWIST_WITH_COVARIANCE,
    &ODOMETRY,
    &PATH,
    &TF_MESSAGE,
    &CLOCK,
    &LOG,
    &COMPRESSED_IMAGE,
    &UV_COORDINATE,
    &MESH_FILE,
    &MARKER,
    &MARKER_ARRAY,
];

/// `builtin_interfaces/msg/Time` (and `Duration`): whole seconds and
/// nanoseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, below 1e9.
    pub nanosec: u32,
}

impl Time {
    /// `ns` nanoseconds.
    pub fn from_ns(ns: u64) -> Self {
        Self {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }
    pub(crate) fn encode(&self, w: &mut CdrWriter) {
        w.i32(self.sec);
        w.u32(self.nanosec);
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    /// When.
    pub stamp: Time,
    /// The frame of the data.
    pub frame_id: &'static str,
}

impl Header {
    /// At `ns` in `frame_id`.
    pub fn new(ns: u64, frame_id: &'static str) -> Self {
        Self {
            stamp: Time::from_ns(ns),
            frame_id,
        }
    }
    pub(crate) fn encode(&self, w: &mut CdrWriter) {
        self.stamp.encode(w);
        w.string(self.frame_id);
    }
}

/// `geometry_msgs/msg/Point` and `Vector3`, m (or per second).
fn xyz(w: &mut CdrWriter, [x, y, z]: [f64; 3]) {
    w.f64(x);
    w.f64(y);
    w.f64(z);
}

/// A planar pose: `x`, `y` (m) and heading `theta` (rad) about z.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// m.
    pub x: f64,
    /// m.
    pub y: f64,
    /// rad.
    pub theta: f64,
}

impl Pose {
    /// `geometry_msgs/msg/Pose`, or the translation and rotation of a
    /// `Transform` (the same fields).
    pub(crate) fn encode(&self, w: &mut CdrWriter) {
        xyz(w, [self.x, self.y, 0.0]);
        let half = self.theta / 2.0;
        [0.0, 0.0, half.sin(), half.cos()]
            .into_iter()
            .for_each(|q| w.f64(q));
    }
}

/// `geometry_msgs/msg/TwistStamped` of a planar body: forward `v` (m/s),
/// lateral `v_y` (m/s) and yaw rate `omega` (rad/s).
#[derive(Clone, Debug, PartialEq)]
pub struct TwistStamped {
    /// Stamp and frame (`base_link`).
    pub header: Header,
    /// m/s, m/s, rad/s.
    pub twist: [f64; 3],
}

fn twist(w: &mut CdrWriter, [v, v_y, omega]: [f64; 3]) {
    xyz(w, [v, v_y, 0.0]);
    xyz(w, [0.0, 0.0, omega]);
}

impl RosMessage for TwistStamped {
    const TYPE: &'static MessageType = &TWIST_STAMPED;
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        twist(w, self.twist);
    }
}

/// `tf2_msgs/msg/TFMessage` of planar transforms `(header, child, pose)`.
#[derive(Clone, Debug, PartialEq)]
pub struct TfMessage(pub Vec<(Header, &'static str, Pose)>);

impl RosMessage for TfMessage {
    const TYPE: &'static MessageType = &TF_MESSAGE;
    fn encode(&self, w: &mut CdrWriter) {
        w.sequence(self.0.len());
        for (header, child, pose) in &self.0 {
            header.encode(w);
            w.string(child);
            pose.encode(w);
        }
    }
}

/// `nav_msgs/msg/Odometry` of a planar body, with the diagonal of each
/// covariance (x, y, z, roll, pitch, yaw; 0 where not known).
#[derive(Clone, Debug, PartialEq)]
pub struct Odometry {
    /// Stamp and the pose's frame (`odom`).
    pub header: Header,
    /// The twist's frame (`base_link`).
    pub child_frame_id: &'static str,
    /// The pose.
    pub pose: Pose,
    /// Pose variances on the diagonal, m² and rad².
    pub pose_variance: [f64; 6],
    /// Forward, lateral (m/s) and yaw rate (rad/s), in `base_link`.
    pub twist: [f64; 3],
    /// Twist variances on the diagonal.
    pub twist_variance: [f64; 6],
}

fn covariance(w: &mut CdrWriter, diagonal: [f64; 6]) {
    for i in 0..36 {
        w.f64(if i % 7 == 0 { diagonal[i / 7] } else { 0.0 });
    }
}

impl RosMessage for Odometry {
    const TYPE: &'static MessageType = &ODOMETRY;
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        w.string(self.child_frame_id);
        self.pose.encode(w);
        covariance(w, self.pose_variance);
        twist(w, self.twist);
        covariance(w, self.twist_variance);
    }
}

/// `nav_msgs/msg/Path`: poses sharing the path's header.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// Stamp and frame (`map`).
    pub header: Header,
    /// The poses in order.
    pub poses: Vec<Pose>,
}

impl RosMessage for Path {
    const TYPE: &'static MessageType = &PATH;
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        w.sequence(self.poses.len());
        for pose in &self.poses {
            self.header.encode(w);
            pose.encode(w);
        }
    }
}

/// `rosgraph_msgs/msg/Clock`: the simulated time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock(pub Time);

impl RosMessage for Clock {
    const TYPE: &'static MessageType = &CLOCK;
    fn encode(&self, w: &mut CdrWriter) {
        self.0.encode(w);
    }
}

/// `rcl_interfaces/msg/Log`: one `/rosout` line.
#[derive(Clone, Debug, PartialEq)]
pub struct Log {
    /// When.
    pub stamp: Time,
    /// `DEBUG` 10, `INFO` 20, `WARN` 30, `ERROR` 40.
    pub level: u8,
    /// The logger: `itersteer.supervisor`, `itersteer.planner`, ...
    pub name: String,
    /// The line.
    pub msg: String,
}

impl RosMessage for Log {
    const TYPE: &'static MessageType = &LOG;
    fn encode(&self, w: &mut CdrWriter) {
        self.stamp.encode(w);
        w.u8(self.level);
        w.string(&self.name);
        w.string(&self.msg);
        w.string("");
        w.string("");
        w.u32(0);
    }
}

/// The shape of a [`Marker`] (`visualization_msgs/msg/Marker`'s `type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerShape {
    /// `CUBE`: a box, `scale` its size.
    Cube = 1,
    /// `SPHERE`: `scale` its diameters.
    Sphere = 2,
    /// `CYLINDER`: `scale` its diameters and height.
    Cylinder = 3,
    /// `LINE_STRIP`: `points` joined, `scale.x` the line width.
    LineStrip = 4,
    /// `LINE_LIST`: `points` joined in pairs, `scale.x` the line width.
    LineList = 5,
    /// `TEXT_VIEW_FACING`: `text` facing the viewer, `scale.z` its height.
    Text = 9,
    /// `TRIANGLE_LIST`: `points` three by three, filled.
    Triangles = 11,
}

/// `visualization_msgs/msg/Marker` with what itersteer draws: a shape, its
/// pose, scale and colour, its points or its text.
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// Stamp and frame.
    pub header: Header,
    /// Its namespace (`obstacle`, `friction_zone`, ...).
    pub ns: String,
    /// Its id within the namespace.
    pub id: i32,
    /// Its shape.
    pub shape: MarkerShape,
    /// Its position, m.
    pub position: [f64; 3],
    /// Its orientation, quaternion `x, y, z, w`.
    pub orientation: [f64; 4],
    /// Size along x, y, z, m.
    pub scale: [f64; 3],
    /// RGBA in 0 ..= 1.
    pub color: [f32; 4],
    /// A line's or the triangles' points, m, in the marker's pose.
    pub points: Vec<[f64; 3]>,
    /// A text marker's text.
    pub text: String,
}

impl Marker {
    fn encode(&self, w: &mut CdrWriter) {
        self.header.encode(w);
        w.string(&self.ns);
        w.i32(self.id);
        w.i32(self.shape as i32);
        w.i32(0); // ADD
        xyz(w, self.position);
        self.orientation.iter().for_each(|&q| w.f64(q));
        xyz(w, self.scale);
        self.color.iter().for_each(|&c| w.f32(c));
        Time::default().encode(w); // lifetime 0: forever
        w.bool(false); // frame_locked
        w.sequence(self.points.len());
        self.points.iter().for_each(|&p| xyz(w, p));
        w.sequence(0); // colors: `color` for all
        w.string(""); // texture_resource
        Header::default().encode(w); // texture: none
        w.string("");
        w.u8_sequence(&[]);
        w.sequence(0); // uv_coordinates
        w.string(&self.text);
        w.string(""); // mesh_resource
        w.string(""); // mesh_file: none
        w.u8_sequence(&[]);
        w.bool(false); // mesh_use_embedded_materials
    }
}

/// `visualization_msgs/msg/MarkerArray`.
#[derive(Clone, Debug, PartialEq)]
pub struct MarkerArray(pub Vec<Marker>);

impl RosMessage for MarkerArray {
    const TYPE: &'static MessageType = &MARKER_ARRAY;
    fn encode(&self, w: &mut CdrWriter) {
        w.sequence(self.0.len());
        self.0.iter().for_each(|m| m.encode(w));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::ros2::itersteer::PACKAGE;
    use crate::record::ros2::BagTopic;

    #[test]
    fn every_type_a_bag_uses_is_a_standard_one_or_the_packages_and_each_is_listed_once() {
        let listed: Vec<&str> = STANDARD.iter().chain(&PACKAGE).map(|m| m.name).collect();
        let mut unique = listed.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), listed.len(), "{listed:?}");
        for topic in BagTopic::ALL {
            let ty = topic.message_type();
            for m in std::iter::once(ty).chain(ty.dependencies()) {
                assert!(listed.contains(&m.name), "{}: {}", topic.name(), m.name);
            }
        }
        for m in STANDARD {
            assert!(!m.name.starts_with("itersteer_msgs/"), "{}", m.name);
        }
    }
}
