//! Path following by dynamic path inversion plus feedback.
//!
//! The nominal inputs come from the profile and the path: `v = v_ref(t)`
//! and `ω = κ(s) v` (the paper's dynamic path inversion). Feedback is a
//! Samson-type path-following law in the Frenet frame of the path, with the
//! lateral offset `d` (m, left positive) and heading error `e_θ` (rad):
//!
//! ```text
//! v = v_ref + k_along (s_ref − s)
//! ω = v ( κ cos e_θ / (1 − κ d) − k_lateral d sinc(e_θ) − k_heading e_θ )
//! ```
//!
//! `k_along` (1/s) pulls the robot back onto the profile's arc length;
//! `k_lateral` (1/m²) and `k_heading` (1/m) are per metre travelled, so the
//! convergence to the path is the same in distance at any speed (the
//! closed-loop lateral dynamics is `d'' + k_heading d' + k_lateral d = 0` in
//! arc length, for small errors). The wheel speeds are the unicycle's
//! inverse kinematics `(v ∓ ω track/2) / r`.

use crate::mtc::{Limits, State};
use crate::sim::WheelCommand;
use crate::world::GainsSpec;

/// Errors against the path and the active plan.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct TrackingErrors {
    /// Reference arc length minus measured arc length, m.
    pub along: f64,
    /// Signed lateral offset, m (left positive).
    pub lateral: f64,
    /// Heading minus the path's heading, rad.
    pub heading: f64,
}

/// What the controller asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingCommand {
    /// Forward velocity, m/s.
    pub v: f64,
    /// Yaw rate, rad/s.
    pub omega: f64,
    /// The wheel speeds, rad/s.
    pub wheels: WheelCommand,
}

/// The control law of the module docs. `reference` is the active plan's
/// state now; `curvature` is `κ` at the measured `s`; `v_bounds` clamps the
/// commanded velocity.
pub fn track(
    reference: State,
    errors: TrackingErrors,
    curvature: f64,
    gains: &GainsSpec,
    v_bounds: (f64, f64),
    track_width: f64,
    wheel_radius: f64,
) -> TrackingCommand {
    let v = (reference.v + gains.k_along * errors.along).clamp(v_bounds.0, v_bounds.1);
    let e = errors.heading;
    let sinc = if e.abs() < 1e-6 { 1.0 } else { e.sin() / e };
    let denom = (1.0 - curvature * errors.lateral).max(MIN_PATH_RATE_DENOMINATOR);
    let omega = v
        * (curvature * e.cos() / denom
            - gains.k_lateral * errors.lateral * sinc
            - gains.k_heading * e);
    TrackingCommand {
        v,
        omega,
        wheels: WheelCommand {
            left: (v - omega * track_width / 2.0) / wheel_radius,
            right: (v + omega * track_width / 2.0) / wheel_radius,
            accel: reference.a,
        },
    }
}

/// Shapes the forward command so that what reaches the drive keeps every
/// limit: its acceleration moves by at most `j_max·dt` per step, stays
/// within `[a_min, a_max]`, and never exceeds what the jerk limit can still
/// bring back to zero before the velocity crosses `v_max` (or `v_min`) — the
/// governor `−√(2 j (v − v_min)) ≤ a ≤ √(2 j (v_max − v))`, Proposition 1
/// of the planner applied to the command. The plan's acceleration is the
/// feedforward, the controller's velocity the target.
///
/// A replan restarts the reference from the measured state, which differs
/// from the old reference by tracking error and noise; without shaping,
/// that difference would reach the wheels as a force step, an unbounded
/// jerk.
///
/// # Timing
/// The velocity handed to the drive is the setpoint at the *start* of the
/// step and the acceleration the one to hold through it, so that the
/// drive's speed feedback `k (v_set − v)` sees zero error when the robot
/// follows the command exactly. Handing it the end-of-step velocity (as an
/// earlier version did) adds `k·a·dt` of acceleration the feedforward does
/// not know about; its settling after every change of the jerk put the
/// true jerk 5 % (at `j_max` = 1 m/s³) to 12 % (at 0.5 m/s³) above the
/// commanded one.
#[derive(Clone, Copy, Debug)]
pub struct CommandShaper {
    v: f64,
    a: f64,
    gain: f64,
    limits: Limits,
    ceiling: f64,
}

/// Floor of `1 − κ d` in the path-following law: a robot offset towards
/// the centre of curvature by more than 80 % of the radius would otherwise
/// turn without bound.
pub const MIN_PATH_RATE_DENOMINATOR: f64 = 0.2;

/// Gain of the shaped velocity towards the controller's, 1/s.
pub const SHAPER_GAIN: f64 = 8.0;

impl CommandShaper {
    /// Starts at velocity `v` (m/s) and acceleration `a` (m/s²), holding
    /// the command within `limits`.
    pub fn new(v: f64, a: f64, limits: Limits) -> Self {
        Self {
            v,
            a,
            gain: SHAPER_GAIN,
            limits,
            ceiling: limits.v_max,
        }
    }

    /// Sets the speed cap where the robot is (m/s; `v_max` until set, and
    /// never above it). The velocity target is held at or below it and the
    /// governor keeps the velocity from crossing it: the plan keeps the cap
    /// in *path* speed, but the robot off the path's outside of a bend must
    /// drive faster than the path speed to keep up, and the cap bounds its
    /// forward speed.
    pub fn set_ceiling(&mut self, v: f64) {
        self.ceiling = v.min(self.limits.v_max);
    }

    /// The shaped (commanded) acceleration now, m/s².
    pub fn acceleration(&self) -> f64 {
        self.a
    }

    /// The shaped (commanded) velocity now, m/s.
    pub fn velocity(&self) -> f64 {
        self.v
    }

    /// The acceleration bounds at velocity `v`: the limits and the governor
    /// of the type docs under the ceiling ([`CommandShaper::set_ceiling`]), m/s².
    fn acceleration_bounds(&self, v: f64) -> (f64, f64) {
        let l = &self.limits;
        let two_j = 2.0 * l.j_max;
        let hi = l.a_max.min((two_j * (self.ceiling - v).max(0.0)).sqrt());
        let lo = l.a_min.max(-(two_j * (v - l.v_min).max(0.0)).sqrt());
        (lo.min(hi), hi)
    }

    /// One step of `dt` towards `command` with feedforward `a_ff`; returns
    /// the shaped command.
    pub fn shape(
        &mut self,
        mut command: TrackingCommand,
        a_ff: f64,
        dt: f64,
        track_width: f64,
        wheel_radius: f64,
    ) -> TrackingCommand {
        let (lo, hi) = self.acceleration_bounds(self.v);
        let target = command.v.min(self.ceiling);
        let wanted = (a_ff + self.gain * (target - self.v)).clamp(lo, hi);
        let step = self.limits.j_max * dt;
        self.a += (wanted - self.a).clamp(-step, step);
        command.v = self.v;
        command.wheels = WheelCommand {
            left: (self.v - command.omega * track_width / 2.0) / wheel_radius,
            right: (self.v + command.omega * track_width / 2.0) / wheel_radius,
            accel: self.a,
        };
        self.v += self.a * dt;
        command
    }
}

/// How far ahead the command shaper holds the forward speed under the
/// braking ceiling, s of travel: its jerk ramp into the ceiling's
/// deceleration and its own lag.
pub fn ceiling_lead(limits: &Limits) -> f64 {
    crate::world::cap::CEILING_BRAKING * limits.a_min.abs() / limits.j_max + 1.0 / SHAPER_GAIN
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_path_and_on_profile_is_pure_path_inversion() {
        let gains = GainsSpec::default();
        let cmd = track(
            State::new(1.0, 0.5, 0.0),
            TrackingErrors::default(),
            0.4,
            &gains,
            (0.0, 1.0),
            0.4,
            0.1,
        );
        assert!((cmd.v - 0.5).abs() < 1e-12);
        assert!((cmd.omega - 0.2).abs() < 1e-12);
        assert!((cmd.wheels.right - cmd.wheels.left - 0.2 * 0.4 / 0.1).abs() < 1e-12);
    }

    #[test]
    fn left_offset_steers_right() {
        let gains = GainsSpec::default();
        let errors = TrackingErrors {
            lateral: 0.1,
            ..Default::default()
        };
        let cmd = track(
            State::new(1.0, 0.5, 0.0),
            errors,
            0.0,
            &gains,
            (0.0, 1.0),
            0.4,
            0.1,
        );
        assert!(cmd.omega < 0.0);
    }
}
