//! The supported envelope: the sensing and replanning conditions under
//! which the closed loop is shown to keep its limits (the property test
//! `tests/it/loop_stability.rs` draws worlds from it and asserts true `|v|`,
//! `|a|`, `|j|` within 5 % of their limits; the shipped worlds and the
//! regression suite sit inside it). A world outside it still runs; `check`
//! and the run summary warn.
//!
//! | quantity | supported |
//! |---|---|
//! | `supervisor.replan_period` | 0.05 – 1 s |
//! | `position_std`, `heading_std` | ≤ 0.05 m, ≤ 0.05 rad |
//! | `velocity_std`, `|velocity_bias|` | ≤ 0.05 m/s, ≤ 0.02 m/s |
//! | `acceleration_std`, `|acceleration_bias|` | ≤ 0.2 m/s², ≤ 0.1 m/s² |
//! | `acceleration_bias_walk` | ≤ 0.02 m/s²/√s |
//! | `gyro_std`, `|gyro_bias|` | ≤ 0.02 rad/s, ≤ 0.01 rad/s |
//! | `delay` | ≤ 0.05 s |
//! | `pose_rate` | every step (0) or ≥ 5 Hz |
//! | `encoder_ticks` | exact (0) or ≥ 256 per revolution |
//! | each dropout | ≤ 2 s |
//! | `estimator.kind` | `kalman` whenever a world has sensor noise |

use std::fmt;

use super::{DisturbanceSpec, EstimatorKind, SensorSpec, WorldSpec};

/// One quantity of a world outside the supported envelope.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvelopeWarning {
    /// The field, as in the file (`disturbances[0].delay`).
    pub field: String,
    /// Its value, as text.
    pub value: String,
    /// What the envelope supports, as text (`at most 0.05 s`).
    pub supported: String,
}

impl fmt::Display for EnvelopeWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {}: outside the supported envelope ({}); limit compliance is not shown there",
            self.field, self.value, self.supported
        )
    }
}

/// Upper bounds of the sensor description: (field, bound, unit).
const SENSOR_BOUNDS: [(&str, f64, &str); 10] = [
    ("position_std", 0.05, "m"),
    ("heading_std", 0.05, "rad"),
    ("velocity_std", 0.05, "m/s"),
    ("velocity_bias", 0.02, "m/s"),
    ("acceleration_std", 0.2, "m/s²"),
    ("acceleration_bias", 0.1, "m/s²"),
    ("acceleration_bias_walk", 0.02, "m/s²/√s"),
    ("gyro_std", 0.02, "rad/s"),
    ("gyro_bias", 0.01, "rad/s"),
    ("delay", 0.05, "s"),
];
/// Replan periods supported, s.
pub const REPLAN_PERIOD_RANGE: (f64, f64) = (0.05, 1.0);
/// Slowest pose-fix rate supported, Hz.
pub const MIN_POSE_RATE: f64 = 5.0;
/// Coarsest encoder supported, ticks per revolution.
pub const MIN_ENCODER_TICKS: i64 = 256;
/// Longest dropout supported, s.
pub const MAX_DROPOUT: f64 = 2.0;

fn warning(field: String, value: impl fmt::Display, supported: String) -> EnvelopeWarning {
    EnvelopeWarning {
        field,
        value: value.to_string(),
        supported,
    }
}

/// Every quantity of `spec` outside the supported envelope.
pub fn outside_envelope(spec: &WorldSpec) -> Vec<EnvelopeWarning> {
    let mut out = Vec::new();
    let period = spec.supervisor.replan_period;
    let (lo, hi) = REPLAN_PERIOD_RANGE;
    if !(lo..=hi).contains(&period) {
        out.push(warning(
            "supervisor.replan_period".into(),
            period,
            format!("{lo} to {hi} s"),
        ));
    }
    for (k, d) in spec.disturbances.iter().enumerate() {
        let DisturbanceSpec::SensorNoise(sensors) = d else {
            continue;
        };
        out.extend(sensor_warnings(k, sensors));
        if spec.estimator.kind == EstimatorKind::Raw {
            out.push(warning(
                "estimator.kind".into(),
                "\"raw\"",
                "\"kalman\" with sensor noise".into(),
            ));
        }
    }
    out
}

fn sensor_warnings(k: usize, spec: &SensorSpec) -> Vec<EnvelopeWarning> {
    let f = |name: &str| format!("disturbances[{k}].{name}");
    let values = [
        spec.position_std,
        spec.heading_std,
        spec.velocity_std,
        spec.velocity_bias,
        spec.acceleration_std,
        spec.acceleration_bias,
        spec.acceleration_bias_walk,
        spec.gyro_std,
        spec.gyro_bias,
        spec.delay,
    ];
    let mut out: Vec<EnvelopeWarning> = SENSOR_BOUNDS
        .iter()
        .zip(values)
        .filter(|((_, bound, _), value)| value.abs() > *bound)
        .map(|((name, bound, unit), value)| {
            warning(f(name), value, format!("at most {bound} {unit}"))
        })
        .collect();
    if spec.pose_rate > 0.0 && spec.pose_rate < MIN_POSE_RATE {
        out.push(warning(
            f("pose_rate"),
            spec.pose_rate,
            format!("every step (0) or at least {MIN_POSE_RATE} Hz"),
        ));
    }
    if spec.encoder_ticks > 0 && spec.encoder_ticks < MIN_ENCODER_TICKS {
        out.push(warning(
            f("encoder_ticks"),
            spec.encoder_ticks,
            format!("exact (0) or at least {MIN_ENCODER_TICKS} per revolution"),
        ));
    }
    for (i, dropout) in spec.dropouts.iter().enumerate() {
        if dropout.duration > MAX_DROPOUT {
            out.push(warning(
                f(&format!("dropouts[{i}].duration")),
                dropout.duration,
                format!("at most {MAX_DROPOUT} s"),
            ));
        }
    }
    out
}
