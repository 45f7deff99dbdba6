//! Running a world: the closed loop, its metrics, and the verdict against
//! the world's criteria.
//!
//! # The loop
//! One physics step is the stages in order, each a type with a small
//! interface ([`run_until`] reads like this list):
//! 1. **sense** — [`Sensors::read`]: the true state becomes a [`Reading`]
//!    (encoders, IMU, pose fixes, with noise, dropouts and delay);
//! 2. **estimate** — an [`Estimator`](crate::estimate::Estimator): the state along the path and the pose
//!    from the readings and the commands (Kalman filter or raw);
//! 3. **supervise** — a [`Supervisor`]: replans from the estimated
//!    `(s, v, a)` when due, and gives the reference now; the world's
//!    `supervisor.kind` picks it ([`crate::steer::for_world`]), or
//!    [`run_with`] takes yours;
//! 4. **control** — [`track`] then the [`CommandShaper`]: wheel commands
//!    that keep the limits;
//! 5. **actuate** — the command goes to the drive and, as the model's
//!    input, back to the estimator;
//! 6. **step** — [`Sim::step`]: rapier advances one `dt`;
//! 7. **judge** — [`Judge`]: the true state against the path, the limits and
//!    the criteria, and whether the run has ended;
//! 8. **record** — the [`Recorder`] gets every step, replan and event.
//!
//! Simulated time is the physics step counter `k` (`t = k dt`); nothing in
//! the loop reads the wall clock except around each replan, to measure the
//! planner's solve time, which is kept apart in [`Timing`] and out of
//! everything compared for determinism.
//!
//! True acceleration and jerk are finite differences of the true velocity
//! over [`DIFF_WINDOW`] steps (10 ms): rapier's per-step velocities carry the
//! solver's quantization, and differencing them at 1 ms would report that
//! noise as jerk. The estimated jerk is differenced the same way from the
//! estimated acceleration.
//!
//! # Beyond one run
//! [`sweep`] runs worlds × overrides × seeds in parallel and judges each;
//! a world file with distributions draws another world at each seed
//! ([`World::at_seed`]). [`falsify`] searches such a file's distributions
//! for a failing world and shrinks it to a minimal one.

pub mod compare;
pub mod dashboard;
pub mod falsify;
mod judge;
pub mod rate;
pub mod recorder;
pub mod results;
pub mod risk;
pub mod search_page;
pub mod store;
mod summary;
pub mod sweep;

use std::time::{Duration, Instant};

/// The verdict lives with the criteria it judges by; re-exported here,
/// where runs are judged.
pub use crate::world::Verdict;
pub use judge::{Differ, Judge, Sample};
pub use recorder::{
    run_mirrored, run_mirrored_bag, run_to_bag, run_to_bag_with, run_to_file, run_to_file_with,
    Event, McapRecorder, MemoryRecorder, NullRecorder, Recorder, RecordingError, ReplanRecord,
    Ros2Recorder, StepRecord, Tee,
};
pub use summary::{
    nees2, CheckResult, EstimationStats, LimitStat, Outcome, RunSummary, Timing, PUSH_EXCLUSION,
};

use crate::estimate::{Actuation, Estimate};
use crate::mtc::State;
use crate::sim::{Reading, Sensors, Sim};
use crate::steer::controller::ceiling_lead;
use crate::steer::{
    track, CommandShaper, ReplanOutcome, Supervisor, TrackingCommand, TrackingErrors,
};
use crate::world::cap::BrakingCeiling;
use crate::world::World;

/// Window of the finite differences that give acceleration and jerk, steps.
pub const DIFF_WINDOW: usize = 10;
/// A goal at rest counts as reached below this speed, m/s.
pub const STOPPED_SPEED: f64 = 0.02;
/// The commanded velocity is clamped to `[v_min − V_COMMAND_SLACK,
/// v_max + V_COMMAND_SLACK]` before shaping, m/s; the shaper then holds it
/// within the limits.
pub const V_COMMAND_SLACK: f64 = 0.2;

/// Options of one run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Overrides the world's seed, which draws the sensor noise. A world
    /// file with distributions is drawn by [`World::at_seed`]: the CLI and
    /// sweeps draw it with this same seed first.
    pub seed: Option<u64>,
}

/// Runs `world` to the goal, a time-out or a collision, handing every
/// quantity to `recorder`.
pub fn run(world: &World, options: RunOptions, recorder: &mut dyn Recorder) -> RunSummary {
    run_until(world, options, recorder, &|| false)
}

/// [`run`] with `supervisor` in the loop instead of the one the world
/// selects: how a user's own [`Supervisor`] or
/// [`Planner`](crate::steer::Planner) meets the world's criteria.
pub fn run_with(
    world: &World,
    options: RunOptions,
    supervisor: &mut dyn Supervisor,
    recorder: &mut dyn Recorder,
) -> RunSummary {
    run_loop(world, options, supervisor, recorder, &|| false)
}

/// The control stage: the tracking law and the command shaper.
struct Control<'a> {
    world: &'a World,
    shaper: CommandShaper,
    v_bounds: (f64, f64),
    ceiling: BrakingCeiling,
    /// How far ahead the ceiling is looked up, s of travel: the shaper's
    /// jerk ramp into the ceiling's deceleration and its own lag.
    ceiling_lead: f64,
}

impl<'a> Control<'a> {
    fn new(world: &'a World) -> Self {
        let limits = world.limits();
        let start = &world.spec.start;
        Control {
            world,
            shaper: CommandShaper::new(start.v, start.a, limits),
            v_bounds: (
                limits.v_min - V_COMMAND_SLACK,
                limits.v_max + V_COMMAND_SLACK,
            ),
            ceiling: BrakingCeiling::of(world),
            ceiling_lead: ceiling_lead(&limits),
        }
    }

    /// The errors of the estimate against the path and `reference`, and
    /// the shaped command that corrects them.
    fn command(
        &mut self,
        estimate: &Estimate,
        reference: State,
    ) -> (TrackingErrors, TrackingCommand) {
        let path = &self.world.path;
        let robot = &self.world.spec.robot;
        let proj = path.project_pose(estimate.pose, Some(estimate.s));
        let errors = TrackingErrors {
            along: reference.s - estimate.s,
            lateral: proj.lateral,
            heading: proj.heading_error,
        };
        let command = track(
            reference,
            errors,
            path.curvature(estimate.s),
            &self.world.spec.supervisor.gains,
            self.v_bounds,
            robot.wheel_track,
            robot.wheel_radius,
        );
        let dt = self.world.spec.sim.dt;
        let lead = self.shaper.velocity().max(0.0) * self.ceiling_lead;
        let ceiling = self
            .ceiling
            .at(estimate.s)
            .min(self.ceiling.at(estimate.s + lead));
        self.shaper.set_ceiling(ceiling);
        let command = self.shaper.shape(
            command,
            reference.a,
            dt,
            robot.wheel_track,
            robot.wheel_radius,
        );
        (errors, command)
    }
}

/// [`run_with`], also stopping as [`Outcome::Interrupted`] as soon as
/// `stop` returns true (see [`run_until`]).
pub fn run_with_until(
    world: &World,
    options: RunOptions,
    supervisor: &mut dyn Supervisor,
    recorder: &mut dyn Recorder,
    stop: &dyn Fn() -> bool,
) -> RunSummary {
    run_loop(world, options, supervisor, recorder, stop)
}

/// The supervise stage: replans when due, records them, and gives the
/// reference now.
fn supervise(
    supervisor: &mut dyn Supervisor,
    step: u64,
    dt: f64,
    estimate: &Estimate,
    summary: &mut RunSummary,
    timing: &mut Timing,
    recorder: &mut dyn Recorder,
) -> (State, f64) {
    let t = step as f64 * dt;
    let start = State::new(estimate.s, estimate.v, estimate.a);
    supervisor.sense(estimate);
    if supervisor.due(step, start) {
        let t0 = Instant::now();
        let [_, sigma_v, sigma_a] = estimate.std();
        let replan = supervisor.replan(step, start, State::new(0.0, sigma_v, sigma_a));
        let solve_time = t0.elapsed();
        // A skipped replan solved nothing: it stays out of the solve times.
        if !matches!(
            replan.outcome,
            ReplanOutcome::FinalApproach | ReplanOutcome::OnPlan | ReplanOutcome::Kept
        ) {
            timing.add_solve(solve_time);
        }
        summary.count_replan(&replan);
        recorder.replan(&ReplanRecord {
            t,
            replan: &replan,
            active: supervisor.active(),
            solve_time,
        });
        if let Some(event) = Event::of_replan(t, &replan.outcome) {
            recorder.event(&event);
        }
    }
    supervisor
        .reference(step)
        .unwrap_or((State::new(estimate.s, 0.0, 0.0), 0.0))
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
    let mut supervisor = crate::steer::for_world(world);
    run_loop(world, options, supervisor.as_mut(), recorder, stop)
}

/// The closed loop, stage by stage (see the module docs).
fn run_loop(
    world: &World,
    options: RunOptions,
    supervisor: &mut dyn Supervisor,
    recorder: &mut dyn Recorder,
    stop: &dyn Fn() -> bool,
) -> RunSummary {
    let seed = options.seed.unwrap_or(world.spec.sim.seed);
    let mut sim = Sim::new(world);
    let mut sensors = Sensors::new(world, seed);
    let mut estimator = crate::estimate::for_world(world);
    let mut control = Control::new(world);
    let mut judge = Judge::new(world, seed);
    let mut timing = Timing::default();
    let started = Instant::now();

    let outcome = loop {
        let step = sim.step_index();
        let truth = sim.true_state();
        let reading: Reading = sensors.read(&truth);
        let estimate = estimator.estimate(&reading);
        let (reference, reference_jerk) = supervise(
            supervisor,
            step,
            world.spec.sim.dt,
            &estimate,
            judge.summary_mut(),
            &mut timing,
            recorder,
        );
        let (errors, command) = control.command(&estimate, reference);
        estimator.actuated(Actuation {
            v: command.v,
            a: command.wheels.accel,
            omega: command.omega,
        });
        let record = judge.step(Sample {
            step,
            truth,
            reading,
            estimate,
            reference,
            reference_jerk,
            errors,
            command,
        });
        recorder.step(&record);
        for event in judge.events(&record) {
            recorder.event(&event);
        }
        let fault = supervisor.fault();
        let ended = match fault {
            Some(_) => Some(Outcome::SupervisorFailed { time: record.t }),
            None => judge.ended(&record, stop),
        };
        if let Some(outcome) = ended {
            recorder.event(&Event::of_outcome(&outcome, fault.as_deref()));
            break outcome;
        }
        sim.step(command.wheels);
        judge.contact(sim.in_contact());
    };
    timing.wall = started.elapsed();
    let mut summary = judge.finish(outcome, world, timing);
    summary.supervisor_error = supervisor.fault();
    summary
}

/// Wall-clock time as seconds, for the summary.
pub(crate) fn seconds(d: Duration) -> f64 {
    d.as_secs_f64()
}
