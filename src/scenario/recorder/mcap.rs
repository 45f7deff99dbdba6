//! What a run records into its MCAP file and when: the [`Recorder`] that
//! turns the loop's records into [`McapWriter`] messages.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use super::{Event, Recorder, ReplanRecord, StepRecord};
use crate::mtc::SearchStats;
use crate::record::messages::{
    EstimatorState, LimitCheck, LimitChecks, PlannerStats, PlannerTiming, ReplanKind, RobotState,
    TrackingErrors, VelocityCommand,
};
use crate::record::{LogLevel, McapWriter, Mirror, RecordError, RecordSettings, Topic};
use crate::scenario::{RunSummary, Verdict};
use crate::steer::{Replan, ReplanOutcome};
use crate::world::World;

/// Records a run into an MCAP file.
pub struct McapRecorder<W: Write + Seek> {
    writer: McapWriter<W>,
    sample_steps: u64,
    scene_steps: u64,
    limits: crate::mtc::Limits,
}

/// The snake-case name serde gives a unit enum variant.
fn variant_name<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

impl<W: Write + Seek> McapRecorder<W> {
    /// Starts a recording of `world` run with `seed` into `sink`.
    pub fn new(
        sink: W,
        world: &World,
        seed: u64,
        settings: RecordSettings,
    ) -> Result<Self, RecordError> {
        let dt = world.spec.sim.dt;
        let steps = |period: f64| ((period / dt).round() as u64).max(1);
        Ok(Self {
            writer: McapWriter::new(sink, world, seed, settings)?,
            sample_steps: steps(settings.sample_period),
            scene_steps: steps(settings.scene_period),
            limits: world.limits(),
        })
    }

    /// Hands every message from now on to `mirror` as well (the live
    /// server), with the bytes the file gets.
    pub fn with_mirror(mut self, mirror: Box<dyn Mirror>) -> Self {
        self.writer.set_mirror(mirror);
        self
    }

    /// Simulated time of the latest message, s.
    pub fn last_time(&self) -> f64 {
        self.writer.last_time()
    }

    /// Finishes the file of a run that ended: its summary, verdict and why
    /// it stopped go into the `summary` metadata.
    pub fn finish(self, summary: &RunSummary) -> Result<W, RecordError> {
        let entries = metadata_entries(summary, &self.writer.settings());
        self.writer
            .finish(summary.outcome.reason(), summary.verdict(), entries)
    }

    /// Finishes the file of a run that failed part-way with `reason`: what
    /// was recorded stays, the verdict is `ERROR`.
    pub fn abort(mut self, reason: &str) -> Result<W, RecordError> {
        let t = self.writer.last_time();
        self.writer
            .log(t, LogLevel::Error, "run", format!("run aborted: {reason}"));
        let stopped = format!("error: {reason}");
        self.writer
            .finish(&stopped, Verdict::Error, BTreeMap::new())
    }
}

impl<W: Write + Seek> Recorder for McapRecorder<W> {
    fn step(&mut self, r: &StepRecord) {
        if r.step % self.scene_steps == 0 {
            self.writer.write_world(r.t);
        }
        if r.step % self.sample_steps != 0 {
            return;
        }
        let p = r.truth.pose;
        self.writer.write_robot_pose(r.t, p.x, p.y, p.theta);
        let m = StepMessages::of(r, &self.limits);
        self.writer.write(Topic::State, r.t, &m.state);
        self.writer
            .write_signals(r.t, &m.state, r.true_errors.lateral, r.true_errors.heading);
        self.writer.write(Topic::Limits, r.t, &m.limits);
        self.writer.write(Topic::Estimate, r.t, &m.estimate);
        self.writer.write(Topic::Tracking, r.t, &m.tracking);
        self.writer.write(Topic::CmdVel, r.t, &m.command);
    }

    fn replan(&mut self, r: &ReplanRecord) {
        let rp = r.replan;
        let search = r.active.as_ref().and_then(|a| a.search);
        if let Some((level, text)) = replan_log(rp) {
            self.writer.log(r.t, level, "supervisor", text);
        }
        let stats = planner_stats(r.t, rp, search);
        self.writer.write(Topic::PlannerStats, r.t, &stats);
        self.writer.write(
            Topic::PlannerTiming,
            r.t,
            &PlannerTiming {
                t: r.t,
                solve_time_ms: r.solve_time.as_secs_f64() * 1e3,
            },
        );
        if let (ReplanOutcome::Planned { .. } | ReplanOutcome::Degraded { .. }, Some(active)) =
            (&rp.outcome, &r.active)
        {
            // The whole active plan to the goal: the head and what it runs
            // on into.
            let (to_goal, kf_star) = active.to_goal();
            self.writer.write_plan(r.t, &to_goal, kf_star);
        }
    }

    fn event(&mut self, e: &Event) {
        let (level, name, message) = event_line(e);
        self.writer.log(e.time(), level, name, message);
    }
}

/// The `summary` metadata's entries of a run that ended, the same in both
/// formats: the summary as JSON and, when recorded, the solve times.
pub(super) fn metadata_entries(
    summary: &RunSummary,
    settings: &RecordSettings,
) -> BTreeMap<String, String> {
    let mut entries = BTreeMap::new();
    entries.insert(
        "summary".into(),
        serde_json::to_string(summary).unwrap_or_default(),
    );
    if settings.solve_times {
        entries.insert("timing".into(), summary.timing.to_json().to_string());
    }
    entries
}

/// The log line of an event: its level, its source (`planner`, `sim`,
/// ...) and its text; the same in both formats.
pub(super) fn event_line(e: &Event) -> (LogLevel, &'static str, String) {
    match e {
        Event::Recovery {
            cause,
            excess_v,
            excess_a,
            ..
        } => (
            LogLevel::Warning,
            "planner",
            format!(
                "recovery: the measured state broke {cause}; excess {excess_v:.4} m/s, {excess_a:.4} m/s²"
            ),
        ),
        Event::DegradedPlan {
            constraint,
            amount,
            ..
        } => (
            LogLevel::Warning,
            "planner",
            format!(
                "degraded plan: no horizon meets every limit; the least-violation plan gives up the {} by {amount:.4} {}",
                constraint.name(),
                constraint.unit()
            ),
        ),
        Event::PlannerFailure { error, .. } => (
            LogLevel::Error,
            "planner",
            format!("planner failure, the previous plan stays: {error}"),
        ),
        Event::LimitViolation {
            quantity,
            value,
            limit,
            bound,
            ..
        } => (
            LogLevel::Warning,
            "criteria",
            format!(
                "{quantity} limit violated: true {quantity} {value:.4} beyond {bound:.4} (limit {limit} + tolerance)"
            ),
        ),
        Event::Collision { .. } => (LogLevel::Error, "sim", "collision with an obstacle".into()),
        Event::GoalReached { .. } => (LogLevel::Info, "run", "goal reached".into()),
        Event::Timeout { .. } => (LogLevel::Error, "run", "time-out".into()),
        Event::Interrupted { .. } => (LogLevel::Error, "run", "interrupted".into()),
        Event::SupervisorFailed { reason, .. } => (
            LogLevel::Error,
            "supervisor",
            format!("supervisor failed: {reason}"),
        ),
    }
}

/// The messages of one sampled step, the same in both formats: `/cmd_vel`,
/// `/state`, `/limits` (the true `v`, `a`, `j` against `limits`),
/// `/estimate` and `/tracking`.
pub(super) struct StepMessages {
    pub command: VelocityCommand,
    pub state: RobotState,
    pub limits: LimitChecks,
    pub estimate: EstimatorState,
    pub tracking: TrackingErrors,
}

impl StepMessages {
    pub(super) fn of(r: &StepRecord, l: &crate::mtc::Limits) -> Self {
        let check = |value: f64, limit: f64| LimitCheck {
            value,
            limit,
            ratio: value.abs() / limit,
            violated: value.abs() > limit,
        };
        Self {
            command: VelocityCommand {
                t: r.t,
                v: r.command.v,
                omega: r.command.omega,
                left_wheel: r.command.wheels.left,
                right_wheel: r.command.wheels.right,
            },
            state: RobotState {
                t: r.t,
                s_measured: r.estimate.s,
                v_measured: r.estimate.v,
                a_measured: r.estimate.a,
                j_measured: r.j_estimated,
                s_true: r.s_true,
                v_true: r.truth.v_forward,
                a_true: r.a_true,
                j_true: r.j_true,
                s_reference: r.reference.s,
                v_reference: r.reference.v,
                a_reference: r.reference.a,
                j_reference: r.reference_jerk,
            },
            limits: LimitChecks {
                t: r.t,
                velocity: check(r.truth.v_forward, l.v_max.max(-l.v_min)),
                acceleration: check(r.a_true, l.a_abs_max()),
                jerk: check(r.j_true, l.j_max),
            },
            estimate: estimator_state(r),
            tracking: TrackingErrors {
                t: r.t,
                cross_track: r.true_errors.lateral,
                heading: r.true_errors.heading,
                along_track: r.true_errors.along,
                slip_velocity: r.truth.v_lateral,
            },
        }
    }
}

/// The `/estimate` message of one step.
fn estimator_state(r: &StepRecord) -> EstimatorState {
    let e = &r.estimate;
    let [std_s, std_v, std_a] = e.std();
    EstimatorState {
        t: r.t,
        s: e.s,
        v: e.v,
        a: e.a,
        std_s,
        std_v,
        std_a,
        cov_sv: e.covariance[0][1],
        cov_sa: e.covariance[0][2],
        cov_va: e.covariance[1][2],
        error_s: e.s - r.s_true,
        error_v: e.v - r.truth.v_forward,
        error_a: e.a - r.truth.a_forward,
        velocity_bias: e.velocity_bias,
        acceleration_bias: e.acceleration_bias,
        innovation_s: e.innovation.s.unwrap_or(0.0),
        innovation_v: e.innovation.v.unwrap_or(0.0),
        innovation_a: e.innovation.a.unwrap_or(0.0),
        pose_fix: r.reading.pose.is_some(),
        odometry: r.reading.odometry.is_some(),
        imu: r.reading.accelerometer.is_some(),
    }
}

/// What decided the plan's `kf*` and `kf* − 1`, into its statistics.
/// `/planner/stats` of the replan `rp` at `t` (s), with the MTC search
/// behind its plan when there is one.
pub(super) fn planner_stats(t: f64, rp: &Replan, search: Option<&SearchStats>) -> PlannerStats {
    let mut stats = PlannerStats {
        t,
        ts: rp.ts,
        v_max: rp.v_max,
        hint: rp.hint.map_or(-1, |h| h as i64),
        proposition1_holds: true,
        clamped: rp.clamped,
        full_limits: rp.relaxed,
        ..PlannerStats::default()
    };
    match &rp.outcome {
        ReplanOutcome::Planned {
            kf_star,
            tf,
            lp_solves,
            recovery,
            slowdown,
            proposition1_holds,
        } => {
            stats.outcome = ReplanKind::Planned.name().into();
            stats.slowdown = *slowdown;
            stats.kf_star = *kf_star as u32;
            stats.tf = *tf;
            stats.lp_solves = *lp_solves as u32;
            stats.proposition1_holds = *proposition1_holds;
            if let Some(rec) = recovery {
                stats.recovery = rec.cause.condition.to_string();
                stats.recovery_steps = rec.steps as u32;
            }
            if let Some(search) = search {
                searched(&mut stats, search, *kf_star);
            }
        }
        ReplanOutcome::Degraded {
            kf_star,
            tf,
            lp_solves,
            degradation,
        } => {
            stats.outcome = ReplanKind::Degraded.name().into();
            stats.kf_star = *kf_star as u32;
            stats.tf = *tf;
            stats.lp_solves = *lp_solves as u32;
            stats.given_up = degradation.constraint.name().into();
            stats.given_up_amount = degradation.amount;
        }
        ReplanOutcome::FinalApproach => stats.outcome = ReplanKind::FinalApproach.name().into(),
        ReplanOutcome::OnPlan => stats.outcome = ReplanKind::OnPlan.name().into(),
        ReplanOutcome::Kept => stats.outcome = ReplanKind::Kept.name().into(),
        ReplanOutcome::Failed { error } => {
            stats.outcome = ReplanKind::Failed.name().into();
            stats.error = error.to_string();
        }
    }
    stats
}

/// The log line of a replan that planned or was skipped, with its level;
/// the other outcomes have their own events.
pub(super) fn replan_log(rp: &Replan) -> Option<(LogLevel, String)> {
    let level = match rp.outcome {
        ReplanOutcome::FinalApproach | ReplanOutcome::OnPlan | ReplanOutcome::Kept => {
            LogLevel::Debug
        }
        _ => LogLevel::Info,
    };
    replan_text(rp).map(|text| (level, text))
}

fn replan_text(rp: &Replan) -> Option<String> {
    let m = rp.measured;
    match &rp.outcome {
        ReplanOutcome::Planned {
            kf_star,
            tf,
            lp_solves,
            ..
        } => Some(format!(
            "replan from s = {:.3} m, v = {:.3} m/s, a = {:.3} m/s²: kf* = {kf_star} at Ts = {} s, tf = {tf:.3} s, {lp_solves} LP solves{}",
            m.s,
            m.v,
            m.a,
            rp.ts,
            rp.hint.map_or(String::new(), |h| format!(", bracket hint {h}")),
        )),
        ReplanOutcome::FinalApproach => Some("replan skipped on the final approach".into()),
        ReplanOutcome::OnPlan => Some("replan skipped: on the plan of a leg of varying cap".into()),
        ReplanOutcome::Kept => Some("replan kept the active plan".into()),
        _ => None,
    }
}

/// The search figures of a plan of `kf_star` steps.
fn searched(stats: &mut PlannerStats, search: &SearchStats, kf_star: usize) {
    stats.iterations = search.iterations();
    stats.first_guess = search.first_guess as u32;
    stats.guess_source = variant_name(&search.guess_source);
    stats.lower_bound = search.lower_bound as u32;
    stats.minimality = variant_name(&search.minimality);
    let name = |p: Option<crate::mtc::Proof>| p.map(|p| variant_name(&p)).unwrap_or_default();
    stats.kf_star_by = name(search.feasible_by(kf_star));
    stats.kf_star_minus_one_by = name(search.infeasible_by());
    stats.certificates = search.certificates() as u32;
}
