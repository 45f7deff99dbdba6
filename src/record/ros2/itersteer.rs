//! The `itersteer_msgs` package: the messages no standard ROS 2 type fits,
//! with the fields of the default format's protobuf messages
//! ([`crate::record::messages`]) after a `std_msgs/Header` whose stamp is
//! their `t`. The package's `.msg` files (`ros2/itersteer_msgs/msg/`) are
//! these definitions with comments; a test keeps the two equal.

use super::cdr::CdrWriter;
use super::schema::{MessageType, Primitive, Type};
use super::types::{Header, RosMessage, HEADER};
use crate::record::messages as pb;
use crate::record::timestamp;

/// The frame of every `itersteer_msgs` header: the values are along the
/// path, in no spatial frame.
pub const FRAME: &str = "";

/// Encodes one field of a [`ros_type!`] message.
trait Field {
    const TYPE: Type;
    fn put(&self, w: &mut CdrWriter);
}

impl Field for f64 {
    const TYPE: Type = Type::Primitive(Primitive::F64);
    fn put(&self, w: &mut CdrWriter) {
        w.f64(*self);
    }
}
impl Field for u32 {
    const TYPE: Type = Type::Primitive(Primitive::U32);
    fn put(&self, w: &mut CdrWriter) {
        w.u32(*self);
    }
}
impl Field for i64 {
    const TYPE: Type = Type::Primitive(Primitive::I64);
    fn put(&self, w: &mut CdrWriter) {
        w.i64(*self);
    }
}
impl Field for bool {
    const TYPE: Type = Type::Primitive(Primitive::Bool);
    fn put(&self, w: &mut CdrWriter) {
        w.bool(*self);
    }
}
impl Field for String {
    const TYPE: Type = Type::Primitive(Primitive::String);
    fn put(&self, w: &mut CdrWriter) {
        w.string(self);
    }
}
impl Field for Vec<f64> {
    const TYPE: Type = Type::Sequence(Primitive::F64);
    fn put(&self, w: &mut CdrWriter) {
        w.f64_sequence(self);
    }
}
impl Field for pb::LimitCheck {
    const TYPE: Type = Type::Message(&LIMIT_CHECK);
    fn put(&self, w: &mut CdrWriter) {
        w.f64(self.value);
        w.f64(self.limit);
        w.f64(self.ratio);
        w.bool(self.violated);
    }
}

/// `LimitCheck`: a nested type, with no header.
pub static LIMIT_CHECK: MessageType = MessageType {
    name: "itersteer_msgs/msg/LimitCheck",
    fields: &[
        ("value", Type::Primitive(Primitive::F64)),
        ("limit", Type::Primitive(Primitive::F64)),
        ("ratio", Type::Primitive(Primitive::F64)),
        ("violated", Type::Primitive(Primitive::Bool)),
    ],
    constants: &[],
};

/// The type `$static` named `$name` with a header stamped by the field
/// `$stamp` (s) and the fields of the protobuf struct `$struct` (each
/// field's type is its Rust type's [`Field::TYPE`]), and its encoder.
macro_rules! ros_type {
    ($static:ident, $struct:ident, $name:literal, $stamp:ident, [$($field:ident: $ty:ty),* $(,)?]) => {
        #[doc = concat!("`", $name, "`.")]
        pub static $static: MessageType = MessageType {
            name: $name,
            fields: &[
                ("header", Type::Message(&HEADER)),
                $((stringify!($field), <$ty as Field>::TYPE)),*
            ],
            constants: &[],
        };

        impl RosMessage for pb::$struct {
            const TYPE: &'static MessageType = &$static;
            fn encode(&self, w: &mut CdrWriter) {
                let (ns, _) = timestamp(self.$stamp);
                Header::new(ns, FRAME).encode(w);
                $(self.$field.put(w);)*
            }
        }
    };
}

ros_type!(ROBOT_STATE, RobotState, "itersteer_msgs/msg/RobotState", t, [
    t: f64, s_measured: f64, v_measured: f64, a_measured: f64, j_measured: f64,
    s_true: f64, v_true: f64, a_true: f64, j_true: f64,
    s_reference: f64, v_reference: f64, a_reference: f64, j_reference: f64,
]);
ros_type!(LIMIT_CHECKS, LimitChecks, "itersteer_msgs/msg/LimitChecks", t, [
    t: f64, velocity: pb::LimitCheck, acceleration: pb::LimitCheck, jerk: pb::LimitCheck,
]);
ros_type!(PLAN_PROFILE, PlanProfile, "itersteer_msgs/msg/PlanProfile", t_start, [
    t_start: f64, kf_star: u32, tf: f64, ts: f64, start_s: f64, start_v: f64, start_a: f64,
    t: Vec<f64>, s: Vec<f64>, v: Vec<f64>, a: Vec<f64>, j: Vec<f64>,
]);
ros_type!(TRACKING_ERRORS, TrackingErrors, "itersteer_msgs/msg/TrackingErrors", t, [
    t: f64, cross_track: f64, heading: f64, along_track: f64, slip_velocity: f64,
]);
ros_type!(ESTIMATOR_STATE, EstimatorState, "itersteer_msgs/msg/EstimatorState", t, [
    t: f64, s: f64, v: f64, a: f64, std_s: f64, std_v: f64, std_a: f64,
    cov_sv: f64, cov_sa: f64, cov_va: f64, error_s: f64, error_v: f64, error_a: f64,
    velocity_bias: f64, acceleration_bias: f64,
    innovation_s: f64, innovation_v: f64, innovation_a: f64,
    pose_fix: bool, odometry: bool, imu: bool,
]);
ros_type!(PLANNER_STATS, PlannerStats, "itersteer_msgs/msg/PlannerStats", t, [
    t: f64, outcome: String, error: String, kf_star: u32, tf: f64, lp_solves: u32,
    iterations: u32, ts: f64, v_max: f64, hint: i64, first_guess: u32,
    guess_source: String, lower_bound: u32, minimality: String, recovery: String,
    recovery_steps: u32, proposition1_holds: bool, clamped: bool, full_limits: bool,
    slowdown: bool, given_up: String, given_up_amount: f64, kf_star_by: String,
    kf_star_minus_one_by: String, certificates: u32,
]);
ros_type!(PLANNER_TIMING, PlannerTiming, "itersteer_msgs/msg/PlannerTiming", t, [
    t: f64, solve_time_ms: f64,
]);

/// Every `itersteer_msgs` type, nested ones first.
pub const PACKAGE: [&MessageType; 8] = [
    &LIMIT_CHECK,
    &ROBOT_STATE,
    &LIMIT_CHECKS,
    &PLAN_PROFILE,
    &TRACKING_ERRORS,
    &ESTIMATOR_STATE,
    &PLANNER_STATS,
    &PLANNER_TIMING,
];

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::Encode;
    use prost_reflect::DescriptorPool;

    /// The ROS 2 fields of `ty` after its header.
    fn fields(ty: &MessageType) -> Vec<&str> {
        ty.fields[1..].iter().map(|(name, _)| *name).collect()
    }

    /// The protobuf message's fields, in field-number order.
    fn protobuf_fields(schema: foxglove::Schema) -> Vec<String> {
        let pool = DescriptorPool::decode(schema.data.as_ref()).unwrap();
        let message = pool.get_message_by_name(&schema.name).unwrap();
        let mut fields: Vec<_> = message.fields().collect();
        fields.sort_by_key(|f| f.number());
        fields.iter().map(|f| f.name().to_string()).collect()
    }

    #[test]
    fn every_message_has_the_fields_of_its_protobuf_twin_in_order() {
        let pairs = [
            (&ROBOT_STATE, pb::RobotState::get_schema()),
            (&LIMIT_CHECKS, pb::LimitChecks::get_schema()),
            (&PLAN_PROFILE, pb::PlanProfile::get_schema()),
            (&TRACKING_ERRORS, pb::TrackingErrors::get_schema()),
            (&ESTIMATOR_STATE, pb::EstimatorState::get_schema()),
            (&PLANNER_STATS, pb::PlannerStats::get_schema()),
            (&PLANNER_TIMING, pb::PlannerTiming::get_schema()),
        ];
        for (ty, schema) in pairs {
            assert_eq!(fields(ty), protobuf_fields(schema.unwrap()), "{}", ty.name);
            assert_eq!(ty.fields[0].0, "header");
        }
    }

    #[test]
    fn the_header_stamp_is_the_messages_own_time() {
        let timing = pb::PlannerTiming {
            t: 1.25,
            solve_time_ms: 3.0,
        };
        let d = timing.to_cdr();
        assert_eq!(&d[4..8], &1i32.to_le_bytes());
        assert_eq!(&d[8..12], &250_000_000u32.to_le_bytes());
        assert_eq!(&d[12..16], &1u32.to_le_bytes(), "frame_id: the NUL alone");
    }
}
