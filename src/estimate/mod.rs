//! The estimate stage of the loop: from the sensors' [`Reading`]s and the
//! commands sent to the drive, the state along the path `(s, v, a)` the
//! supervisor plans from and the pose the tracking controller steers by.
//!
//! Two estimators implement [`Estimator`]:
//! - [`Kalman`] (the default): a Kalman filter along the path driven by the
//!   commanded jerk, with the measurement delay compensated by prediction,
//!   and a pose filter dead-reckoning on odometry and gyro between pose
//!   fixes (see [`kalman`]).
//! - [`Raw`]: the readings as they come, first-order filtered, for
//!   comparison.
//!
//! World files choose one with `[estimator] kind = "kalman" | "raw"`.

pub mod kalman;
pub mod raw;

pub use kalman::Kalman;
pub use raw::Raw;

use crate::path::{Path, Pose};
use crate::sim::Reading;
use crate::world::{EstimatorKind, World};

/// What the drive was told in one physics step: the estimator's input.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Actuation {
    /// Commanded forward velocity at the start of the step, m/s.
    pub v: f64,
    /// Commanded forward acceleration through the step, m/s².
    pub a: f64,
    /// Commanded yaw rate, rad/s.
    pub omega: f64,
}

/// Innovations of the last measurement updates (measurement minus its
/// prediction); `None` where that sensor gave nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Innovation {
    /// Arc length of the pose fix, m.
    pub s: Option<f64>,
    /// Odometry velocity, m/s.
    pub v: Option<f64>,
    /// Accelerometer, m/s².
    pub a: Option<f64>,
}

/// The estimated state now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Estimated pose, world frame (`world_from_robot`).
    pub pose: Pose,
    /// Arc length along the path, m.
    pub s: f64,
    /// Forward velocity, m/s.
    pub v: f64,
    /// Forward acceleration, m/s².
    pub a: f64,
    /// Covariance of `(s, v, a)`, in m, m/s, m/s² squared and crossed.
    pub covariance: [[f64; 3]; 3],
    /// Estimated odometry velocity bias, m/s.
    pub velocity_bias: f64,
    /// Estimated accelerometer bias, m/s².
    pub acceleration_bias: f64,
    /// The innovations of this step's updates.
    pub innovation: Innovation,
}

impl Estimate {
    /// Standard deviations of `s`, `v` and `a` (m, m/s, m/s²).
    pub fn std(&self) -> [f64; 3] {
        std::array::from_fn(|i| self.covariance[i][i].max(0.0).sqrt())
    }
}

/// The estimate stage.
pub trait Estimator {
    /// Takes the reading that reaches the estimator at the current step and
    /// returns the estimate for now.
    fn estimate(&mut self, reading: &Reading) -> Estimate;
    /// Takes what the drive is told for the step about to be simulated.
    fn actuated(&mut self, actuation: Actuation);
}

/// The estimator `world` asks for.
pub fn for_world<'a>(world: &'a World) -> Box<dyn Estimator + 'a> {
    match world.spec.estimator.kind {
        EstimatorKind::Kalman => Box::new(Kalman::new(world)),
        EstimatorKind::Raw => Box::new(Raw::new(world)),
    }
}

/// Keeps an arc length continuous across laps of a closed path: of the
/// projection and its lap-shifted copies, the one nearest the last value.
#[derive(Clone, Copy, Debug)]
pub struct ArcLength {
    length: f64,
    closed: bool,
    s: f64,
}

impl ArcLength {
    /// Starts at `s` (m) on `path`.
    pub fn new(path: &Path, s: f64) -> Self {
        Self {
            length: path.length(),
            closed: path.is_closed(),
            s,
        }
    }

    /// The last value, m.
    pub fn get(&self) -> f64 {
        self.s
    }

    /// Moves to the projection `projected` (m, within one lap).
    pub fn update(&mut self, projected: f64) -> f64 {
        self.s = self.nearest(projected);
        self.s
    }

    /// The lap-shifted copy of `projected` nearest the last value, m.
    pub fn nearest(&self, projected: f64) -> f64 {
        if !self.closed {
            return projected;
        }
        let lap = (self.s / self.length).round();
        [lap - 1.0, lap, lap + 1.0]
            .map(|l| projected + l * self.length)
            .into_iter()
            .min_by(|a, b| (a - self.s).abs().total_cmp(&(b - self.s).abs()))
            .unwrap_or(projected)
    }

    /// Sets the value, m.
    pub fn set(&mut self, s: f64) {
        self.s = s;
    }
}
