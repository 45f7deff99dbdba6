//! The readings as they come: the comparison baseline for [`super::Kalman`].

use super::{Actuation, ArcLength, Estimate, Estimator, Innovation};
use crate::path::{Path, Pose};
use crate::sim::Reading;
use crate::world::World;

/// Time constant of the raw estimator's velocity and acceleration filter, s.
pub const RAW_FILTER_TAU: f64 = 0.02;

/// The last pose fix as the pose, its projection as `s`; odometry velocity
/// and accelerometer through a first-order filter of time constant
/// [`RAW_FILTER_TAU`], the velocity's lag (the filter's `τ` plus half the
/// odometry window) added back with the filtered acceleration. No model,
/// no delay compensation, no bias estimate: what a supervisor sees that
/// reads its sensors directly. Its covariance is zero (unknown).
pub struct Raw<'a> {
    path: &'a Path,
    pose: Pose,
    s: ArcLength,
    v: f64,
    a: f64,
    alpha: f64,
    lag: f64,
}

impl<'a> Raw<'a> {
    /// The raw estimator of `world`, starting at its start state.
    pub fn new(world: &'a World) -> Self {
        let dt = world.spec.sim.dt;
        let window = crate::sim::sensors::SensorModel::of(world).odometry_window as f64 * dt;
        Raw {
            path: &world.path,
            pose: world.start_pose,
            s: ArcLength::new(&world.path, world.start_s),
            v: world.spec.start.v,
            a: world.spec.start.a,
            alpha: dt / (RAW_FILTER_TAU + dt),
            lag: RAW_FILTER_TAU + window / 2.0,
        }
    }
}

impl Estimator for Raw<'_> {
    fn estimate(&mut self, reading: &Reading) -> Estimate {
        if let Some(pose) = reading.pose {
            self.pose = pose;
            let projected = self.path.project_pose(pose, Some(self.s.get())).s;
            self.s.update(projected);
        }
        if let Some(a) = reading.accelerometer {
            self.a += self.alpha * (a - self.a);
        }
        if let Some(v) = reading.odometry {
            self.v += self.alpha * (v + self.lag * self.a - self.v);
        }
        Estimate {
            pose: self.pose,
            s: self.s.get(),
            v: self.v,
            a: self.a,
            covariance: [[0.0; 3]; 3],
            velocity_bias: 0.0,
            acceleration_bias: 0.0,
            innovation: Innovation::default(),
        }
    }

    fn actuated(&mut self, _actuation: Actuation) {}
}
