//! The estimate stage: consistency of the Kalman filter, convergence from a
//! wrong start, and the Kalman and raw estimators side by side.

use std::path::Path;

use itersteer::estimate::{Actuation, Estimator, Kalman};
use itersteer::scenario::{nees2, run, MemoryRecorder, RunOptions, RunSummary};
use itersteer::sim::{Sensors, Sim, WheelCommand};
use itersteer::world::{Override, World};

fn world(file: &str, overrides: &[&str]) -> World {
    let overrides: Vec<Override> = overrides.iter().map(|o| o.parse().unwrap()).collect();
    World::load_with(Path::new(file), &overrides).unwrap()
}

fn run_kept(world: &World, seed: u64) -> (RunSummary, MemoryRecorder) {
    let mut rec = MemoryRecorder {
        keep_steps: true,
        ..Default::default()
    };
    let summary = run(world, RunOptions { seed: Some(seed) }, &mut rec);
    (summary, rec)
}

/// The `p` quantile of χ² with `k` degrees of freedom (Wilson–Hilferty),
/// for the standard normal quantile `z`.
fn chi_square_quantile(k: f64, z: f64) -> f64 {
    let c = 2.0 / (9.0 * k);
    k * (1.0 - c + z * c.sqrt()).powi(3)
}

/// The odometry velocity's noise std of the world: Gaussian and tick
/// quantization, m/s.
fn odometry_std(world: &World) -> f64 {
    let m = itersteer::sim::sensors::SensorModel::of(world);
    (m.velocity_std.powi(2) + m.quantization_variance()).sqrt()
}

/// The NEES of `(s, v)` every 0.5 s after the first second: far enough
/// apart to be nearly independent draws of a 2-dof χ²; their sum and the
/// two-sided 99 % interval of χ²(2n).
fn nees_sum(file: &str, seed: u64) -> (f64, f64, f64) {
    let w = world(file, &[]);
    let (summary, rec) = run_kept(&w, seed);
    assert!(summary.passed, "{:?}", summary.failed_checks);
    let samples: Vec<f64> = rec
        .steps
        .iter()
        .filter(|r| r.step >= 1000 && r.step % 500 == 0)
        .map(|r| {
            let e = &r.estimate;
            nees2(e.covariance, e.s - r.s_true, e.v - r.truth.v_forward)
        })
        .collect();
    let n = samples.len() as f64;
    assert!(n >= 30.0, "{n} samples");
    (
        samples.iter().sum(),
        chi_square_quantile(2.0 * n, -2.576),
        chi_square_quantile(2.0 * n, 2.576),
    )
}

#[test]
fn kalman_nees_stays_within_its_chi_square_bounds() {
    // Gaussian white noise as the filter models it: consistent.
    for seed in [7, 8, 9] {
        let (total, lo, hi) = nees_sum("worlds/noisy_sensors.toml", seed);
        assert!(
            (lo..=hi).contains(&total),
            "seed {seed}: NEES sum {total:.1} outside [{lo:.1}, {hi:.1}]"
        );
    }
}

#[test]
fn kalman_is_never_overconfident_with_real_sensors() {
    // Encoder ticks and 10 Hz fixes: the filter takes the tick quantization
    // for white noise, which it is not (it averages out faster), so its
    // covariance is conservative — but never too small.
    for seed in [3, 4] {
        let (total, _, hi) = nees_sum("worlds/realistic_robot.toml", seed);
        assert!(
            total <= hi,
            "seed {seed}: NEES sum {total:.1} above {hi:.1}"
        );
    }
}

#[test]
fn kalman_converges_from_a_wrong_initial_state() {
    let w = world("worlds/realistic_robot.toml", &[]);
    let mut sim = Sim::new(&w);
    let mut sensors = Sensors::new(&w, 11);
    // Believes it is 0.3 m further, 0.2 m/s faster and 0.1 m/s² harder,
    // with a prior that allows for errors of that size.
    let mut kalman =
        Kalman::starting_at(&w, w.start_s + 0.3, 0.2, 0.1).with_start_std([0.3, 0.2, 0.1]);
    let (a, dt, r) = (0.2, w.spec.sim.dt, w.spec.robot.wheel_radius);
    let mut last = None;
    for k in 0..3000u64 {
        let truth = sim.true_state();
        let e = kalman.estimate(&sensors.read(&truth));
        let v = a * k as f64 * dt;
        kalman.actuated(Actuation { v, a, omega: 0.0 });
        let wheel = v / r;
        sim.step(WheelCommand {
            left: wheel,
            right: wheel,
            accel: a,
        });
        last = Some((e, truth));
    }
    let (e, truth) = last.unwrap();
    let s_true = w.path.project_pose(truth.pose, Some(e.s)).s;
    let [std_s, std_v, _] = e.std();
    assert!((e.s - s_true).abs() < 0.02, "s {} vs {}", e.s, s_true);
    assert!(
        (e.v - truth.v_forward).abs() < 0.01,
        "v {} vs {}",
        e.v,
        truth.v_forward
    );
    assert!(
        (e.a - truth.a_forward).abs() < 0.03,
        "a {} vs {}",
        e.a,
        truth.a_forward
    );
    assert!((e.s - s_true).abs() < 3.0 * std_s && (e.v - truth.v_forward).abs() < 3.0 * std_v);
}

#[test]
fn kalman_beats_raw_on_the_same_seed_and_meets_its_targets() {
    let kalman = world("worlds/realistic_robot.toml", &[]);
    let raw = world("worlds/realistic_robot.toml", &["estimator.kind=\"raw\""]);
    let (k, _) = run_kept(&kalman, 3);
    let (r, _) = run_kept(&raw, 3);
    let m = itersteer::sim::sensors::SensorModel::of(&kalman);
    let (ke, re) = (k.estimation, r.estimation);
    assert!(
        ke.rms_v < 0.5 * re.rms_v,
        "kalman {} raw {}",
        ke.rms_v,
        re.rms_v
    );
    assert!(ke.rms_a < re.rms_a, "kalman {} raw {}", ke.rms_a, re.rms_a);
    assert!(ke.rms_s < re.rms_s, "kalman {} raw {}", ke.rms_s, re.rms_s);
    // The targets: 30 % of the raw noise of each sensor.
    assert!(ke.rms_v <= 0.3 * odometry_std(&kalman), "{}", ke.rms_v);
    assert!(ke.rms_a <= 0.3 * m.acceleration_std, "{}", ke.rms_a);
    // The raw estimator gives no covariance.
    assert_eq!(re.nees_mean, 0.0);
    assert!(k.envelope_warnings.is_empty());
    assert_eq!(
        r.envelope_warnings,
        ["estimator.kind = \"raw\": outside the supported envelope (\"kalman\" with sensor noise); limit compliance is not shown there"]
    );
}

#[test]
fn delay_is_compensated_by_prediction() {
    // The same world with a 50 ms delay: the estimate for now stays as good
    // as without delay, because the filter predicts through the commands.
    let w = world(
        "worlds/realistic_robot.toml",
        &["disturbances[0].delay=0.05"],
    );
    let (s, _) = run_kept(&w, 3);
    let e = s.estimation;
    assert!(e.rms_v <= 0.3 * odometry_std(&w), "{}", e.rms_v);
    assert!(e.rms_s < 0.01, "{}", e.rms_s);
    assert!(s.passed, "{:?}", s.failed_checks);
}

/// A pose `lateral(s)` m to the left of the path at `s` and parallel to the
/// offset curve, with that curve's `ds/dt` per m/s of forward speed.
fn offset_pose(w: &World, s: f64, lateral: impl Fn(f64) -> f64) -> (itersteer::path::Pose, f64) {
    let (d, h) = (lateral(s), 1e-6);
    let slope = (lateral(s + h) - lateral(s - h)) / (2.0 * h);
    let along = 1.0 - w.path.curvature(s) * d;
    let (p, n) = (w.path.point(s), w.path.normal(s));
    let pose = itersteer::path::Pose {
        x: p.x + d * n.x,
        y: p.y + d * n.y,
        theta: w.path.heading(s) + slope.atan2(along),
    };
    (pose, 1.0 / along.hypot(slope))
}

#[test]
fn kalman_velocity_is_the_forward_speed_when_off_the_path_in_a_bend() {
    // A robot that drifts to 9 cm left of the path over the first metre and
    // stays there at a constant 0.6 m/s forward: in the left bend its
    // projection gains arc length faster than it drives, in the right bend
    // slower. The filter's v is the forward speed that the odometry
    // measures and the limits bound, not that path rate.
    let w = world("worlds/s_curve.toml", &[]);
    let (v, dt) = (0.6, w.spec.sim.dt);
    let lateral = |s: f64| {
        let x = ((s - w.start_s) / 1.0).clamp(0.0, 1.0);
        0.09 * x * x * (3.0 - 2.0 * x)
    };
    let mut kalman = Kalman::starting_at(&w, w.start_s, v, 0.0);
    let mut s = w.start_s;
    let (mut fastest, mut slowest, mut worst): (f64, f64, f64) = (1.0, 1.0, 0.0);
    for step in 0..((w.goal_s - 1.0 - s) / (v * dt)) as u64 {
        let (pose, rate) = offset_pose(&w, s, lateral);
        let next = s + rate * v * dt;
        let omega =
            itersteer::path::wrap_angle(offset_pose(&w, next, lateral).0.theta - pose.theta) / dt;
        let reading = itersteer::sim::Reading {
            taken: step,
            pose: Some(pose),
            odometry: Some(v),
            accelerometer: Some(0.0),
            gyro: Some(omega),
        };
        let e = kalman.estimate(&reading);
        kalman.actuated(Actuation { v, a: 0.0, omega });
        if s > w.start_s + 1.5 {
            (fastest, slowest) = (fastest.max(rate), slowest.min(rate));
            worst = worst.max((e.v - v).abs() / v);
        }
        s = next;
    }
    assert!(
        fastest > 1.03 && slowest < 0.97,
        "rates {slowest} .. {fastest}"
    );
    assert!(
        worst < 0.002,
        "v off the forward speed by {:.2} % where the path rate is {:+.2} % .. {:+.2} %",
        100.0 * worst,
        100.0 * (slowest - 1.0),
        100.0 * (fastest - 1.0)
    );
}
