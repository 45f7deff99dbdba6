//! The Kalman estimator: a linear filter along the path and a pose filter.
//!
//! # Along the path
//! State `x = (s, v, a, b_v, b_a)`: arc length (m), forward velocity (m/s),
//! forward acceleration (m/s²), the odometry's velocity bias (m/s) and the
//! accelerometer's bias (m/s²). The process is a triple integrator driven by
//! the **commanded jerk** `u = (a_cmd,k − a_cmd,k−1)/dt` — the command is
//! the model's input, never the estimate fed back:
//!
//! ```text
//! s' = s + g (v dt + a dt²/2 + u dt³/6),   v' = v + a dt + u dt²/2,   a' = a + u dt
//! ```
//!
//! with the biases constant. `g = cos θₑ / (1 − κ d)` (`path_rate`) is
//! the arc length gained per metre of forward travel at the pose filter's
//! pose, `d` its lateral offset and `θₑ` its heading error: a robot 9 cm
//! inside a 2 m bend gains 4.7 % more arc length than it drives, and with
//! `g = 1` that excess would show up in `v`, which is the forward speed
//! that the odometry measures and the limits bound. What the command does not explain (the drive's
//! speed feedback, friction, a push) is white jerk of density
//! `q = acceleration_walk²` (`[estimator]`, default 0.1 m/s²/√s), giving the
//! usual `Q = q [dt⁵/20 dt⁴/8 dt³/6; dt⁴/8 dt³/3 dt²/2; dt³/6 dt²/2 dt]`; the
//! accelerometer bias walks at the sensor's `acceleration_bias_walk`.
//!
//! Measurements, each a scalar update with its variance from the world's
//! sensor description:
//! - odometry `z = v − a W/2 + b_v` (the tick count is the mean over the
//!   window `W`), `R = velocity_std² +` the tick quantization variance;
//! - accelerometer `z = a + b_a`, `R = acceleration_std²`;
//! - a pose fix's projection on the path `z = s`, `R = position_std²`.
//!
//! Every variance has a floor ([`MIN_STD`]) so that a noise-free sensor
//! does not make the filter singular. The biases start at zero with the
//! sensor's own bias magnitude as their prior standard deviation.
//!
//! # Delay
//! Readings arrive `d` steps after they were taken. The filter runs at the
//! time of the readings, `d` steps behind, and keeps the last `d` commands;
//! the estimate for now is the filter's state predicted through them
//! (`x_now = Fᵈ x + Σ F^(d−1−i) B u_i`, `P_now = Fᵈ P Fᵈᵀ + Q_d`, the
//! powers precomputed and refreshed when the path rate moves by more than
//! [`POWERS_RATE_TOLERANCE`]; the rate itself is evaluated every
//! [`PATH_RATE_STEPS`] steps).
//!
//! # Pose
//! A four-state EKF `(x, y, θ, b_g)` dead-reckons on the odometry velocity
//! and the gyro (minus its estimated bias) and is corrected by every pose
//! fix; it runs at the readings' time too and is carried to now by
//! integrating the commanded velocity and yaw rate. Its process noise is
//! the odometry and gyro noise over a step.

use std::collections::VecDeque;

use nalgebra::{SMatrix, SVector};

use super::{Actuation, ArcLength, Estimate, Estimator, Innovation};
use crate::path::{wrap_angle, Path, Pose};
use crate::sim::sensors::SensorModel;
use crate::sim::Reading;
use crate::world::World;

type Vec5 = SVector<f64, 5>;
type Mat5 = SMatrix<f64, 5, 5>;
type Vec4 = SVector<f64, 4>;
type Mat4 = SMatrix<f64, 4, 4>;

/// Floor of every measurement standard deviation, in the measurement's
/// unit (m, m/s, m/s², rad).
pub const MIN_STD: f64 = 1e-3;
/// Prior standard deviation of `s`, `v` and `a` at the start (m, m/s, m/s²).
pub const START_STD: f64 = 0.01;
/// Random walk of the odometry velocity bias, m/s per √s.
pub const VELOCITY_BIAS_WALK: f64 = 1e-4;
/// Random walk of the gyro bias, rad/s per √s.
pub const GYRO_BIAS_WALK: f64 = 1e-4;

/// One step's command, kept until the filter reaches its time.
#[derive(Clone, Copy, Debug)]
struct Input {
    jerk: f64,
    actuation: Actuation,
}

/// The Kalman estimator of the module docs.
pub struct Kalman<'a> {
    path: &'a Path,
    dt: f64,
    x: Vec5,
    p: Mat5,
    f: Mat5,
    b: Vec5,
    q: Mat5,
    inputs: VecDeque<Input>,
    delay: usize,
    /// `Fⁿ` and `Q_n` for `n = 0..=d` at the path rate `powers_rate`.
    powers: Vec<(Mat5, Mat5)>,
    powers_rate: f64,
    /// Steps since the path rate was last evaluated.
    rate_age: usize,
    last_a: f64,
    r_s: f64,
    r_v: f64,
    r_a: f64,
    half_window: f64,
    s: ArcLength,
    pose: PoseFilter,
}

fn var(std: f64) -> f64 {
    std.max(MIN_STD).powi(2)
}

impl<'a> Kalman<'a> {
    /// The filter of `world`, starting at its start state.
    pub fn new(world: &'a World) -> Self {
        let spec = &world.spec;
        Self::starting_at(world, world.start_s, spec.start.v, spec.start.a)
    }

    /// The filter of `world`, believing it starts at arc length `s` (m),
    /// velocity `v` (m/s) and acceleration `a` (m/s²).
    pub fn starting_at(world: &'a World, s: f64, v: f64, a: f64) -> Self {
        let m = SensorModel::of(world);
        let dt = m.dt;
        let walk = world.spec.estimator.acceleration_walk;
        let (f, b) = transition(dt, 1.0);
        let q = process_noise(dt, walk * walk, &m);
        let prior = Vec5::new(
            START_STD,
            START_STD,
            START_STD,
            m.velocity_bias.abs().max(MIN_STD),
            m.acceleration_bias.abs().max(MIN_STD),
        );
        Kalman {
            path: &world.path,
            dt,
            x: Vec5::new(s, v, a, 0.0, 0.0),
            p: Mat5::from_diagonal(&prior.component_mul(&prior)),
            f,
            b,
            q,
            inputs: VecDeque::with_capacity(m.delay_steps + 1),
            powers: powers(f, q, m.delay_steps),
            powers_rate: 1.0,
            rate_age: 0,
            delay: m.delay_steps,
            last_a: world.spec.start.a,
            r_s: var(m.position_std),
            r_v: var(m.velocity_std) + m.quantization_variance(),
            r_a: var(m.acceleration_std),
            half_window: m.odometry_window as f64 * dt / 2.0,
            s: ArcLength::new(&world.path, s),
            pose: PoseFilter::new(world.start_pose, &m),
        }
    }

    /// Sets the prior standard deviations of `s`, `v` and `a` (m, m/s,
    /// m/s²; default [`START_STD`] each) — how wrong the start may be.
    pub fn with_start_std(mut self, std: [f64; 3]) -> Self {
        for (i, sd) in std.into_iter().enumerate() {
            for j in 0..5 {
                self.p[(i, j)] = 0.0;
                self.p[(j, i)] = 0.0;
            }
            self.p[(i, i)] = sd * sd;
        }
        self
    }

    /// One scalar measurement `z = h·x + noise(r)`; returns the innovation.
    fn update(&mut self, h: Vec5, z: f64, r: f64) -> f64 {
        let y = z - h.dot(&self.x);
        let ph = self.p * h;
        let s = h.dot(&ph) + r;
        let k = ph / s;
        self.x += k * y;
        self.p -= k * ph.transpose();
        self.p = (self.p + self.p.transpose()) * 0.5;
        y
    }

    fn measure(&mut self, reading: &Reading) -> Innovation {
        let mut innovation = Innovation::default();
        if let Some(a) = reading.accelerometer {
            let h = Vec5::new(0.0, 0.0, 1.0, 0.0, 1.0);
            innovation.a = Some(self.update(h, a, self.r_a));
        }
        if let Some(v) = reading.odometry {
            let h = Vec5::new(0.0, 1.0, -self.half_window, 1.0, 0.0);
            innovation.v = Some(self.update(h, v, self.r_v));
        }
        if let Some(fix) = reading.pose {
            self.s.set(self.x[0]);
            let projected = self.path.project_pose(fix, Some(self.x[0])).s;
            let z = self.s.nearest(projected);
            let h = Vec5::new(1.0, 0.0, 0.0, 0.0, 0.0);
            innovation.s = Some(self.update(h, z, self.r_s));
        }
        innovation
    }

    /// The filter's state carried from the readings' time to now: the mean
    /// through the kept commands at the latest path rate, the covariance
    /// with the powers of `F` at a rate within [`POWERS_RATE_TOLERANCE`]
    /// of it.
    fn now(&self) -> (Vec5, Mat5) {
        let mut x = self.x;
        for input in &self.inputs {
            x = self.f * x + self.b * input.jerk;
        }
        let (fd, qd) = &self.powers[self.inputs.len()];
        (x, fd * self.p * fd.transpose() + qd)
    }

    /// Sets the transition to the path rate at the pose filter's pose,
    /// evaluated every [`PATH_RATE_STEPS`] steps.
    fn follow_path_rate(&mut self) {
        if self.rate_age > 0 && self.rate_age < PATH_RATE_STEPS {
            self.rate_age += 1;
            return;
        }
        self.rate_age = 1;
        let rate = path_rate(self.path, self.pose.pose(), self.x[0]);
        (self.f, self.b) = transition(self.dt, rate);
        if (rate - self.powers_rate).abs() > POWERS_RATE_TOLERANCE {
            self.powers = powers(self.f, self.q, self.delay);
            self.powers_rate = rate;
        }
    }
}

/// Steps between evaluations of the path rate: it changes with the
/// curvature and the offset, over centimetres, not over one step's
/// millimetre, and a projection costs as much as the rest of the filter.
pub const PATH_RATE_STEPS: usize = 10;
/// Change of the path rate that recomputes the powers of `F` behind the
/// covariance carried through the delay.
pub const POWERS_RATE_TOLERANCE: f64 = 1e-3;

/// `Fⁿ` and `Q_n = F Q_{n−1} Fᵀ + Q` for `n = 0..=delay`.
fn powers(f: Mat5, q: Mat5, delay: usize) -> Vec<(Mat5, Mat5)> {
    let mut out = vec![(Mat5::identity(), Mat5::zeros())];
    for n in 0..delay {
        let (fp, qp) = out[n];
        out.push((f * fp, f * qp * f.transpose() + q));
    }
    out
}

/// The transition `F` and the jerk input `B` over `dt` when the arc length
/// grows at `rate` m per m of forward travel.
fn transition(dt: f64, rate: f64) -> (Mat5, Vec5) {
    let mut f = Mat5::identity();
    f[(0, 1)] = rate * dt;
    f[(0, 2)] = rate * dt * dt / 2.0;
    f[(1, 2)] = dt;
    let b = Vec5::new(rate * dt.powi(3) / 6.0, dt * dt / 2.0, dt, 0.0, 0.0);
    (f, b)
}

/// `ds/dt` per m/s of forward speed at `pose`: `cos θₑ / (1 − κ d)`, with
/// `d` the lateral offset (left positive) and `θₑ` the heading error at
/// the projection nearest `hint`; within [`PATH_RATE_RANGE`].
pub(crate) fn path_rate(path: &Path, pose: Pose, hint: f64) -> f64 {
    let p = path.project_pose(pose, Some(hint));
    let inside = 1.0 - path.curvature(p.s) * p.lateral;
    let (lo, hi) = PATH_RATE_RANGE;
    (p.heading_error.cos() / inside.max(1.0 / hi)).clamp(lo, hi)
}

/// The path rate's range: a pose far off the path (past the centre of
/// curvature, or across it) must not stall or run away the arc length.
pub const PATH_RATE_RANGE: (f64, f64) = (0.5, 2.0);

fn process_noise(dt: f64, q: f64, m: &SensorModel) -> Mat5 {
    let mut qm = Mat5::zeros();
    let block = [
        [dt.powi(5) / 20.0, dt.powi(4) / 8.0, dt.powi(3) / 6.0],
        [dt.powi(4) / 8.0, dt.powi(3) / 3.0, dt * dt / 2.0],
        [dt.powi(3) / 6.0, dt * dt / 2.0, dt],
    ];
    for (i, row) in block.iter().enumerate() {
        for (j, value) in row.iter().enumerate() {
            qm[(i, j)] = q * value;
        }
    }
    qm[(3, 3)] = VELOCITY_BIAS_WALK.powi(2) * dt;
    qm[(4, 4)] = m.acceleration_bias_walk.max(VELOCITY_BIAS_WALK).powi(2) * dt;
    qm
}

impl Estimator for Kalman<'_> {
    fn estimate(&mut self, reading: &Reading) -> Estimate {
        if self.inputs.len() > self.delay {
            if let Some(input) = self.inputs.pop_front() {
                self.follow_path_rate();
                self.x = self.f * self.x + self.b * input.jerk;
                self.p = self.f * self.p * self.f.transpose() + self.q;
                let v = reading.odometry.unwrap_or(self.x[1]) - self.x[3];
                let omega = reading
                    .gyro
                    .map_or(input.actuation.omega, |g| g - self.pose.bias());
                self.pose.predict(v, omega, self.dt);
            }
        }
        let innovation = self.measure(reading);
        if let Some(fix) = reading.pose {
            self.pose.correct(fix);
        }
        let (x, p) = self.now();
        let pose = self.inputs.iter().fold(self.pose.pose(), |pose, i| {
            unicycle(pose, i.actuation.v, i.actuation.omega, self.dt)
        });
        Estimate {
            pose,
            s: x[0],
            v: x[1],
            a: x[2],
            covariance: std::array::from_fn(|i| std::array::from_fn(|j| p[(i, j)])),
            velocity_bias: x[3],
            acceleration_bias: x[4],
            innovation,
        }
    }

    fn actuated(&mut self, actuation: Actuation) {
        let jerk = (actuation.a - self.last_a) / self.dt;
        self.last_a = actuation.a;
        self.inputs.push_back(Input { jerk, actuation });
    }
}

fn unicycle(pose: Pose, v: f64, omega: f64, dt: f64) -> Pose {
    Pose {
        x: pose.x + v * pose.theta.cos() * dt,
        y: pose.y + v * pose.theta.sin() * dt,
        theta: pose.theta + omega * dt,
    }
}

/// The pose EKF `(x, y, θ, b_g)` of the module docs.
struct PoseFilter {
    x: Vec4,
    p: Mat4,
    q_position: f64,
    q_heading: f64,
    r: [f64; 3],
}

impl PoseFilter {
    fn new(start: Pose, m: &SensorModel) -> Self {
        let prior = Vec4::new(
            START_STD,
            START_STD,
            START_STD,
            m.gyro_bias.abs().max(MIN_STD),
        );
        PoseFilter {
            x: Vec4::new(start.x, start.y, start.theta, 0.0),
            p: Mat4::from_diagonal(&prior.component_mul(&prior)),
            q_position: (var(m.velocity_std) + m.quantization_variance()) * m.dt * m.dt,
            q_heading: var(m.gyro_std) * m.dt * m.dt,
            r: [var(m.position_std), var(m.position_std), var(m.heading_std)],
        }
    }

    fn bias(&self) -> f64 {
        self.x[3]
    }

    fn pose(&self) -> Pose {
        Pose {
            x: self.x[0],
            y: self.x[1],
            theta: self.x[2],
        }
    }

    fn predict(&mut self, v: f64, omega: f64, dt: f64) {
        let theta = self.x[2];
        let (c, s) = (theta.cos(), theta.sin());
        self.x[0] += v * c * dt;
        self.x[1] += v * s * dt;
        self.x[2] += omega * dt;
        let mut f = Mat4::identity();
        f[(0, 2)] = -v * s * dt;
        f[(1, 2)] = v * c * dt;
        f[(2, 3)] = -dt;
        let q = Mat4::from_diagonal(&Vec4::new(
            self.q_position,
            self.q_position,
            self.q_heading,
            GYRO_BIAS_WALK.powi(2) * dt,
        ));
        self.p = f * self.p * f.transpose() + q;
    }

    fn correct(&mut self, fix: Pose) {
        let z = [fix.x, fix.y, fix.theta];
        for (i, (zi, ri)) in z.into_iter().zip(self.r).enumerate() {
            let mut y = zi - self.x[i];
            if i == 2 {
                y = wrap_angle(y);
            }
            let ph = self.p.column(i).into_owned();
            let k = ph / (self.p[(i, i)] + ri);
            self.x += k * y;
            self.p -= k * ph.transpose();
            self.p = (self.p + self.p.transpose()) * 0.5;
        }
    }
}
