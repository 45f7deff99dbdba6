//! The robot's sensors: what the estimator gets from the true state.
//!
//! Each physics step the sensors take one [`Reading`]:
//! - **wheel odometry**: each wheel's angle is integrated from its true
//!   contact speed and counted in whole encoder ticks (`encoder_ticks` per
//!   revolution, or exactly when 0); the forward velocity is the mean of
//!   the two wheels' tick counts over the last [`ODOMETRY_WINDOW`] s times
//!   the wheel radius, plus Gaussian noise `velocity_std` and the constant
//!   `velocity_bias` (a wheel-radius error, say). It is the mean velocity
//!   over the window, so it lags the true one by half the window.
//! - **IMU**: the accelerometer reads the true forward acceleration plus
//!   a bias that starts at `acceleration_bias` and random-walks at
//!   `acceleration_bias_walk` m/s²/√s, plus noise `acceleration_std`; the
//!   gyro reads the true yaw rate plus `gyro_bias` and noise `gyro_std`.
//! - **pose fixes** (a localization system): the true pose plus noise
//!   `position_std` on x and y and `heading_std` on the heading, at
//!   `pose_rate` Hz (every step when 0).
//!
//! A sensor in one of its `dropouts` gives nothing. Every reading reaches
//! the estimator `delay` s after it was taken. The random draws are the
//! same in number and order every step whatever the sensors give, so one
//! seed gives one noise sequence.

use std::collections::VecDeque;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::TrueState;
use crate::path::Pose;
use crate::world::{SensorKind, World, ODOMETRY_WINDOW};

/// What the sensors gave for one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reading {
    /// The physics step at which it was taken (now minus the delay).
    pub taken: u64,
    /// A pose fix, world frame.
    pub pose: Option<Pose>,
    /// Forward velocity from the wheel encoders (mean over the odometry
    /// window), m/s.
    pub odometry: Option<f64>,
    /// Forward acceleration from the accelerometer, m/s².
    pub accelerometer: Option<f64>,
    /// Yaw rate from the gyro, rad/s.
    pub gyro: Option<f64>,
}

/// The world's sensor description, as numbers the sensors and the
/// estimator both use.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SensorModel {
    /// Pose-fix position noise, m.
    pub position_std: f64,
    /// Pose-fix heading noise, rad.
    pub heading_std: f64,
    /// Odometry velocity noise, m/s.
    pub velocity_std: f64,
    /// Odometry velocity bias, m/s.
    pub velocity_bias: f64,
    /// Accelerometer noise, m/s².
    pub acceleration_std: f64,
    /// Accelerometer bias at the start, m/s².
    pub acceleration_bias: f64,
    /// Accelerometer bias random walk, m/s² per √s.
    pub acceleration_bias_walk: f64,
    /// Gyro noise, rad/s.
    pub gyro_std: f64,
    /// Gyro bias, rad/s.
    pub gyro_bias: f64,
    /// Encoder ticks per revolution (0: exact).
    pub encoder_ticks: u32,
    /// Physics steps between pose fixes (1: every step).
    pub pose_every: u64,
    /// Delay, physics steps.
    pub delay_steps: usize,
    /// Steps of the odometry window.
    pub odometry_window: usize,
    /// Dropouts: the sensor and its interval `[start, end)`, s.
    pub dropouts: Vec<(SensorKind, f64, f64)>,
    /// Wheel radius, m.
    pub wheel_radius: f64,
    /// Physics step, s.
    pub dt: f64,
}

impl SensorModel {
    /// The sensors of `world`.
    pub fn of(world: &World) -> SensorModel {
        let dt = world.spec.sim.dt;
        let mut m = SensorModel {
            pose_every: 1,
            odometry_window: ((ODOMETRY_WINDOW / dt).round() as usize).max(1),
            wheel_radius: world.spec.robot.wheel_radius,
            dt,
            ..Default::default()
        };
        if let Some(spec) = world.spec.sensors() {
            m.position_std = spec.position_std;
            m.heading_std = spec.heading_std;
            m.velocity_std = spec.velocity_std;
            m.velocity_bias = spec.velocity_bias;
            m.acceleration_std = spec.acceleration_std;
            m.acceleration_bias = spec.acceleration_bias;
            m.acceleration_bias_walk = spec.acceleration_bias_walk;
            m.gyro_std = spec.gyro_std;
            m.gyro_bias = spec.gyro_bias;
            m.encoder_ticks = u32::try_from(spec.encoder_ticks).unwrap_or(0);
            m.delay_steps = (spec.delay / dt).round() as usize;
            if spec.pose_rate > 0.0 {
                m.pose_every = ((1.0 / (spec.pose_rate * dt)).round() as u64).max(1);
            }
            m.dropouts = spec
                .dropouts
                .iter()
                .filter_map(|d| {
                    SensorKind::named(&d.sensor).map(|k| (k, d.start, d.start + d.duration))
                })
                .collect();
        }
        m
    }

    /// The variance of the odometry velocity's tick quantization, (m/s)²:
    /// each wheel's count over the window is off by a difference of two
    /// roundings (variance of a tick²/6), and the two wheels are averaged.
    pub fn quantization_variance(&self) -> f64 {
        if self.encoder_ticks == 0 {
            return 0.0;
        }
        let tick = self.wheel_radius * std::f64::consts::TAU / self.encoder_ticks as f64;
        let window = self.odometry_window as f64 * self.dt;
        (tick / window).powi(2) / 12.0
    }

    /// Whether `sensor` gives nothing at physics step `step`.
    pub fn dropped(&self, sensor: SensorKind, step: u64) -> bool {
        let t = step as f64 * self.dt;
        self.dropouts
            .iter()
            .any(|&(k, start, end)| k == sensor && t >= start && t < end)
    }
}

/// Turns the true state into [`Reading`]s.
pub struct Sensors {
    model: SensorModel,
    rng: ChaCha8Rng,
    wheel_angles: [f64; 2],
    ticks: VecDeque<[f64; 2]>,
    acceleration_bias: f64,
    delayed: VecDeque<Reading>,
    step: u64,
    half_track: f64,
}

impl Sensors {
    /// The sensors of `world`, seeded with `seed`.
    pub fn new(world: &World, seed: u64) -> Sensors {
        let model = SensorModel::of(world);
        Sensors {
            acceleration_bias: model.acceleration_bias,
            ticks: VecDeque::with_capacity(model.odometry_window + 1),
            delayed: VecDeque::with_capacity(model.delay_steps + 1),
            model,
            rng: ChaCha8Rng::seed_from_u64(seed),
            wheel_angles: [0.0; 2],
            step: 0,
            half_track: world.spec.robot.wheel_track / 2.0,
        }
    }

    /// The step's seven unit Gaussian draws, always all of them.
    fn draw(&mut self) -> [f64; 7] {
        std::array::from_fn(|_| StandardNormal.sample(&mut self.rng))
    }

    /// Counts the wheels' ticks and returns the window's mean velocity.
    fn odometry(&mut self, truth: &TrueState) -> Option<f64> {
        let m = &self.model;
        let r = m.wheel_radius;
        let speeds = [
            (truth.v_forward - truth.omega * self.half_track) / r,
            (truth.v_forward + truth.omega * self.half_track) / r,
        ];
        for (angle, w) in self.wheel_angles.iter_mut().zip(speeds) {
            *angle += w * m.dt;
        }
        let counted = self.wheel_angles.map(|a| match m.encoder_ticks {
            0 => a,
            n => (a * n as f64 / std::f64::consts::TAU).floor() * std::f64::consts::TAU / n as f64,
        });
        self.ticks.push_back(counted);
        if self.ticks.len() > m.odometry_window + 1 {
            self.ticks.pop_front();
        }
        let n = self.ticks.len() - 1;
        if n == 0 {
            return None;
        }
        let (first, last) = (self.ticks[0], self.ticks[n]);
        let travelled = r * ((last[0] - first[0]) + (last[1] - first[1])) / 2.0;
        Some(travelled / (n as f64 * m.dt))
    }

    /// Takes one reading of `truth` and returns the one that reaches the
    /// estimator now (taken `delay` earlier; nothing before the first).
    pub fn read(&mut self, truth: &TrueState) -> Reading {
        let z = self.draw();
        let step = self.step;
        self.step += 1;
        self.acceleration_bias += z[6] * self.model.acceleration_bias_walk * self.model.dt.sqrt();
        let odometry = self.odometry(truth);
        let m = &self.model;
        let fix = step % m.pose_every == 0 && !m.dropped(SensorKind::Pose, step);
        let imu = !m.dropped(SensorKind::Imu, step);
        let now = Reading {
            taken: step,
            pose: fix.then_some(Pose {
                x: truth.pose.x + z[0] * m.position_std,
                y: truth.pose.y + z[1] * m.position_std,
                theta: truth.pose.theta + z[2] * m.heading_std,
            }),
            odometry: odometry
                .filter(|_| !m.dropped(SensorKind::Odometry, step))
                .map(|v| v + z[3] * m.velocity_std + m.velocity_bias),
            accelerometer: imu
                .then_some(truth.a_forward + self.acceleration_bias + z[4] * m.acceleration_std),
            gyro: imu.then_some(truth.omega + m.gyro_bias + z[5] * m.gyro_std),
        };
        let delay = m.delay_steps;
        self.delayed.push_back(now);
        if self.delayed.len() > delay {
            self.delayed.pop_front().unwrap_or_default()
        } else {
            Reading::default()
        }
    }
}
