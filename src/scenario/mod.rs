//! Running a world: the closed loop of physics, sensors, supervisor and
//! controller, its metrics, and the verdict against the world's criteria.
//!
//! Simulated time is the physics step counter `k` (`t = k dt`); nothing in
//! the loop reads the wall clock except around each replan, to measure the
//! planner's solve time, which is kept apart in [`Timing`] and out of
//! everything compared for determinism.
//!
//! The state a replan starts from is the measured arc length and velocity
//! and the drive's commanded acceleration, which the drive knows exactly.
//! The accelerometer reading is the noisiest of the three, and fed back into
//! a minimum-time planner every replan period it keeps each plan's first,
//! still-accelerating stretch in force: on the `noisy_sensors` world, at its
//! own `Ts`, that drove the true velocity 26 % above `v_max`; from the
//! commanded acceleration the same world stayed within 4 %.
//!
//! True acceleration and jerk are finite differences of the true velocity
//! over [`DIFF_WINDOW`] steps (10 ms): rapier's per-step velocities carry the
//! solver's quantization, and differencing them at 1 ms would report that
//! noise as jerk. The measured jerk is differenced the same way from the
//! measured acceleration.

mod mcap;
mod recorder;
mod recording;
pub mod report;
mod summary;
pub mod sweep;

use std::collections::VecDeque;
use std::time::{Duration, Instant};

pub use self::mcap::McapRecorder;
pub use recorder::{Event, MemoryRecorder, NullRecorder, Recorder, ReplanRecord, StepRecord, Tee};
pub use recording::{run_to_file, RecordingError};
pub use summary::{CheckResult, LimitStat, Outcome, RunSummary, Timing, PUSH_EXCLUSION};

use crate::mtc::State;
use crate::sim::{Sensors, Sim};
use crate::steer::{track, CommandShaper, ReplanOutcome, Supervisor, TrackingErrors};
use crate::world::{DisturbanceSpec, World};

/// Window of the finite differences that give acceleration and jerk, steps.
pub const DIFF_WINDOW: usize = 10;
/// A goal at rest counts as reached below this speed, m/s.
pub const STOPPED_SPEED: f64 = 0.02;

/// Options of one run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Overrides the world's seed.
    pub seed: Option<u64>,
}

/// Keeps an arc length continuous across laps of a closed path.
struct Odometer {
    length: f64,
    closed: bool,
    s: f64,
}

impl Odometer {
    fn update(&mut self, projected: f64) -> f64 {
        if self.closed {
            let lap = (self.s / self.length).round();
            let candidates = [lap - 1.0, lap, lap + 1.0].map(|l| projected + l * self.length);
            self.s = candidates
                .into_iter()
                .min_by(|a, b| (a - self.s).abs().total_cmp(&(b - self.s).abs()))
                .unwrap_or(projected);
        } else {
            self.s = projected;
        }
        self.s
    }
}

/// Finite differences over a fixed window.
struct Differ {
    window: VecDeque<f64>,
    dt: f64,
}

impl Differ {
    fn new(dt: f64) -> Self {
        Self {
            window: VecDeque::with_capacity(DIFF_WINDOW + 1),
            dt,
        }
    }
    fn push(&mut self, x: f64) -> f64 {
        self.window.push_back(x);
        if self.window.len() > DIFF_WINDOW + 1 {
            self.window.pop_front();
        }
        let n = self.window.len() - 1;
        if n == 0 {
            0.0
        } else {
            (self.window[n] - self.window[0]) / (n as f64 * self.dt)
        }
    }
}

/// Runs `world` to the goal, a time-out or a collision, handing every
/// quantity to `recorder`.
pub fn run(world: &World, options: RunOptions, recorder: &mut dyn Recorder) -> RunSummary {
    run_until(world, options, recorder, &|| false)
}

/// Watches one true quantity for excursions above its criterion bound.
struct ViolationWatch {
    quantity: &'static str,
    limit: f64,
    bound: f64,
    above: bool,
}

impl ViolationWatch {
    fn new(quantity: &'static str, limit: f64, tolerance: f64) -> Self {
        Self {
            quantity,
            limit,
            bound: limit * (1.0 + tolerance),
            above: false,
        }
    }

    /// The event of a new excursion above the bound, once per excursion.
    fn check(&mut self, t: f64, value: f64) -> Option<Event> {
        let above = value.abs() > self.bound;
        let rose = above && !self.above;
        self.above = above;
        rose.then_some(Event::LimitViolation {
            t,
            quantity: self.quantity,
            value,
            limit: self.limit,
            bound: self.bound,
        })
    }
}

/// [`run`], also stopping as [`Outcome::Interrupted`] as soon as `stop`
/// returns true; it is asked once per physics step, after the step has been
/// recorded, so everything simulated up to then reaches the recorder.
pub fn run_until(
    world: &World,
    options: RunOptions,
    recorder: &mut dyn Recorder,
    stop: &dyn Fn() -> bool,
) -> RunSummary {
    let spec = &world.spec;
    let dt = spec.sim.dt;
    let seed = options.seed.unwrap_or(spec.sim.seed);
    let mut sim = Sim::new(world);
    let mut sensors = Sensors::new(world, seed);
    let mut supervisor = Supervisor::new(world);
    let limits = world.limits();
    let path = &world.path;
    let mut summary = RunSummary::new(world, seed);
    let mut timing = Timing::default();
    let started = Instant::now();

    let mut measured_odo = Odometer {
        length: path.length(),
        closed: path.is_closed(),
        s: world.start_s,
    };
    let mut true_odo = Odometer {
        length: path.length(),
        closed: path.is_closed(),
        s: world.start_s,
    };
    let mut true_acc = Differ::new(dt);
    let mut true_jerk = Differ::new(dt);
    let mut meas_jerk = Differ::new(dt);
    let mut in_contact = false;
    let max_steps = (spec.goal.timeout / dt).round() as u64;
    let robot = &spec.robot;
    let v_bounds = (limits.v_min.min(0.0) - 0.2, limits.v_max * 1.5);
    let pushes: Vec<f64> = spec
        .disturbances
        .iter()
        .filter_map(|d| match d {
            DisturbanceSpec::Impulse { time, .. } => Some(*time),
            _ => None,
        })
        .collect();
    let tolerance = spec.criteria.limit_tolerance;
    let mut watches = [
        ViolationWatch::new("velocity", limits.v_max.max(-limits.v_min), tolerance),
        ViolationWatch::new("acceleration", limits.a_abs_max(), tolerance),
        ViolationWatch::new("jerk", limits.j_max, tolerance),
    ];
    let mut shaper = CommandShaper::new(spec.start.v, spec.start.a, limits);

    let outcome = loop {
        let step = sim.step_index();
        let truth = sim.true_state();
        let measurement = sensors.read(&truth);
        let proj = path.project_pose(measurement.pose, Some(measured_odo.s));
        let s_meas = measured_odo.update(proj.s);
        let true_proj = path.project_pose(truth.pose, Some(true_odo.s));
        let s_true = true_odo.update(true_proj.s);

        // Plan from the measured arc length and velocity and the drive's own
        // commanded acceleration (see the module docs).
        let start = State::new(s_meas, measurement.v, shaper.acceleration());
        if supervisor.due(step, start) {
            let t0 = Instant::now();
            let replan = supervisor.replan(step, start);
            let solve_time = t0.elapsed();
            timing.add_solve(solve_time);
            summary.count_replan(&replan);
            recorder.replan(&ReplanRecord {
                t: step as f64 * dt,
                replan: &replan,
                plan: supervisor.active().map(|a| &a.plan),
                solve_time,
            });
            match &replan.outcome {
                ReplanOutcome::Planned {
                    recovery: Some(r), ..
                } => recorder.event(&Event::Recovery {
                    t: step as f64 * dt,
                    cause: r.cause.condition.to_string(),
                    excess_v: r.excess.v_above_max.max(r.excess.v_below_min),
                    excess_a: r.excess.a_above_max.max(r.excess.a_below_min),
                }),
                ReplanOutcome::Failed { error } => recorder.event(&Event::PlannerFailure {
                    t: step as f64 * dt,
                    error: error.clone(),
                }),
                _ => {}
            }
        }

        let (reference, ref_jerk) = supervisor
            .reference(step)
            .unwrap_or((State::new(s_meas, 0.0, 0.0), 0.0));
        let errors = TrackingErrors {
            along: reference.s - s_meas,
            lateral: proj.lateral,
            heading: proj.heading_error,
        };
        let command = track(
            reference,
            errors,
            path.curvature(s_meas),
            &spec.supervisor.gains,
            v_bounds,
            robot.wheel_track,
            robot.wheel_radius,
        );
        let command = shaper.shape(
            command,
            reference.a,
            dt,
            robot.wheel_track,
            robot.wheel_radius,
        );

        let a_true = true_acc.push(truth.v_forward);
        let j_true = true_jerk.push(a_true);
        let j_meas = meas_jerk.push(measurement.a);
        let record = StepRecord {
            step,
            t: step as f64 * dt,
            truth,
            s_true,
            true_errors: TrackingErrors {
                along: reference.s - s_true,
                lateral: true_proj.lateral,
                heading: true_proj.heading_error,
            },
            a_true,
            j_true,
            measurement,
            s_measured: s_meas,
            j_measured: j_meas,
            reference,
            reference_jerk: ref_jerk,
            errors,
            command,
            in_contact,
        };
        let t_now = step as f64 * dt;
        let pushed = pushes
            .iter()
            .any(|&p| t_now >= p && t_now < p + PUSH_EXCLUSION);
        let judged = step as usize > 2 * DIFF_WINDOW && !pushed;
        summary.add_step(&record, judged);
        recorder.step(&record);
        if judged {
            for (watch, value) in watches.iter_mut().zip([truth.v_forward, a_true, j_true]) {
                if let Some(event) = watch.check(t_now, value) {
                    recorder.event(&event);
                }
            }
        }

        // Ends: goal, collision, time-out.
        let t = step as f64 * dt;
        let reached = if spec.goal.v.abs() < 1e-9 {
            (s_true - world.goal_s).abs() <= spec.goal.tolerance
                && truth.v_forward.abs() < STOPPED_SPEED
        } else {
            s_true >= world.goal_s - spec.goal.tolerance
        };
        if reached {
            recorder.event(&Event::GoalReached { t });
            break Outcome::GoalReached { time: t };
        }
        if in_contact {
            recorder.event(&Event::Collision { t });
            break Outcome::Collision { time: t };
        }
        if step >= max_steps {
            recorder.event(&Event::Timeout { t });
            break Outcome::Timeout { time: t };
        }
        if stop() {
            recorder.event(&Event::Interrupted { t });
            break Outcome::Interrupted { time: t };
        }
        sim.step(command.wheels);
        in_contact = sim.in_contact();
    };
    timing.wall = started.elapsed();
    summary.finish(outcome, world, timing);
    summary
}

/// Wall-clock time as seconds, for the summary.
pub(crate) fn seconds(d: Duration) -> f64 {
    d.as_secs_f64()
}
