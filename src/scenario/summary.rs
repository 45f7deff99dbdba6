//! The run's figures and its verdict against the world's criteria.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::{seconds, StepRecord};
use crate::steer::{Replan, ReplanOutcome};
use crate::world::{Check, CriteriaSpec, Verdict, World};

fn is_zero(n: &u32) -> bool {
    *n == 0
}

/// Time after an impulse disturbance left out of the limit statistics, s.
pub const PUSH_EXCLUSION: f64 = 0.5;

/// How the run ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Outcome {
    /// At the goal.
    GoalReached {
        /// Simulated time, s.
        time: f64,
    },
    /// Touched an obstacle.
    Collision {
        /// Simulated time, s.
        time: f64,
    },
    /// Out of time.
    Timeout {
        /// Simulated time, s.
        time: f64,
    },
    /// Stopped from outside (Ctrl-C) before any other end.
    Interrupted {
        /// Simulated time, s.
        time: f64,
    },
    /// The supervisor could not go on (a Python supervisor raised): an
    /// error, not a verdict on it. [`RunSummary::supervisor_error`] says why.
    SupervisorFailed {
        /// Simulated time, s.
        time: f64,
    },
}

impl Outcome {
    /// Simulated time of the end, s.
    pub fn time(&self) -> f64 {
        match *self {
            Outcome::GoalReached { time }
            | Outcome::Collision { time }
            | Outcome::Timeout { time }
            | Outcome::Interrupted { time }
            | Outcome::SupervisorFailed { time } => time,
        }
    }

    /// Why the run stopped, in words: `goal reached`, `collision`,
    /// `time-out`, `interrupted` or `supervisor failed`.
    pub fn reason(&self) -> &'static str {
        match self {
            Outcome::GoalReached { .. } => "goal reached",
            Outcome::Collision { .. } => "collision",
            Outcome::Timeout { .. } => "time-out",
            Outcome::Interrupted { .. } => "interrupted",
            Outcome::SupervisorFailed { .. } => "supervisor failed",
        }
    }

    /// The reason with its time, e.g. `goal reached at 18.652 s`.
    pub fn describe(&self) -> String {
        format!("{} at {:.3} s", self.reason(), self.time())
    }
}

/// One quantity against its limit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct LimitStat {
    /// The limit.
    pub limit: f64,
    /// Largest measured magnitude.
    pub measured_max: f64,
    /// Largest true magnitude.
    pub true_max: f64,
    /// Share of steps with the true magnitude above the limit.
    pub share_above: f64,
    #[serde(skip)]
    above: u64,
}

impl LimitStat {
    fn add(&mut self, measured: f64, truth: f64) {
        self.measured_max = self.measured_max.max(measured.abs());
        self.true_max = self.true_max.max(truth.abs());
        if truth.abs() > self.limit {
            self.above += 1;
        }
    }
}

/// How well the estimator did, over the judged steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct EstimationStats {
    /// RMS error of the estimated arc length, m.
    pub rms_s: f64,
    /// RMS error of the estimated velocity, m/s.
    pub rms_v: f64,
    /// RMS error of the estimated acceleration against the true one over
    /// the last physics step, m/s².
    pub rms_a: f64,
    /// Mean normalized estimation error squared of `(s, v)` (2 degrees of
    /// freedom: 2 for a consistent filter); 0 when the estimator gives no
    /// covariance.
    pub nees_mean: f64,
    #[serde(skip)]
    sums: [f64; 4],
    #[serde(skip)]
    count: u64,
}

impl EstimationStats {
    fn add(&mut self, r: &StepRecord) {
        let e = &r.estimate;
        let errors = [
            e.s - r.s_true,
            e.v - r.truth.v_forward,
            e.a - r.truth.a_forward,
        ];
        for (sum, x) in self.sums.iter_mut().zip(errors) {
            *sum += x * x;
        }
        self.sums[3] += nees2(e.covariance, errors[0], errors[1]);
        self.count += 1;
    }

    fn finish(&mut self) {
        let n = self.count.max(1) as f64;
        self.rms_s = (self.sums[0] / n).sqrt();
        self.rms_v = (self.sums[1] / n).sqrt();
        self.rms_a = (self.sums[2] / n).sqrt();
        self.nees_mean = self.sums[3] / n;
    }
}

/// `(ds, dv) P⁻¹ (ds, dv)ᵀ` with `P` the `(s, v)` block of `covariance`;
/// 0 when that block is singular (no covariance).
pub fn nees2(covariance: [[f64; 3]; 3], ds: f64, dv: f64) -> f64 {
    let (pss, psv, pvv) = (covariance[0][0], covariance[0][1], covariance[1][1]);
    let det = pss * pvv - psv * psv;
    if det <= 0.0 {
        return 0.0;
    }
    (pvv * ds * ds - 2.0 * psv * ds * dv + pss * dv * dv) / det
}

/// The checks of a run as they are made, each marked optional when the
/// criteria say so.
struct Checks<'a> {
    optional: &'a [Check],
    list: Vec<CheckResult>,
}

impl Checks<'_> {
    /// A check that holds when its `margin` is `≥ 0`.
    fn add(&mut self, name: Check, expected: String, actual: String, margin: f64) {
        let optional = self.optional.contains(&name);
        self.list.push(CheckResult {
            name,
            expected,
            actual,
            passed: margin >= 0.0,
            optional,
            margin,
        });
    }
}

/// The margin of `value ≤ bound`: `(bound − value) / bound`, the share of
/// the bound left; `bound − value` for a bound of 0.
fn below(value: f64, bound: f64) -> f64 {
    if bound > 0.0 {
        (bound - value) / bound
    } else {
        bound - value
    }
}

/// The margin of `count ≤ allowed`: `allowed − count + ½`, so that one
/// more than allowed is `−½`.
fn at_most(count: u32, allowed: u32) -> f64 {
    f64::from(allowed) - f64::from(count) + 0.5
}

/// One criterion's check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckResult {
    /// The criterion.
    pub name: Check,
    /// What it asks, as text.
    pub expected: String,
    /// What the run did.
    pub actual: String,
    /// Whether it holds.
    pub passed: bool,
    /// Reported only: it does not decide the verdict.
    #[serde(default)]
    pub optional: bool,
    /// Its robustness margin, in the manner of STL robustness: positive
    /// when the check passes, negative when it fails, and continuous in
    /// the run's figures where the check is (see [`Check`] for each one's
    /// unit). It holds exactly when the margin is `≥ 0`.
    #[serde(default)]
    pub margin: f64,
}

impl CheckResult {
    /// One line: `pass name  actual (expected …)`, marked `[optional]` for
    /// a check that does not decide the verdict.
    pub fn line(&self) -> String {
        format!(
            "{} {:<25} {} (expected {}){}",
            if self.passed { "pass" } else { "FAIL" },
            self.name,
            self.actual,
            self.expected,
            if self.optional { " [optional]" } else { "" }
        )
    }
}

/// Wall-clock figures: never part of a determinism comparison.
#[derive(Clone, Debug, Default)]
pub struct Timing {
    /// Each replan's solve time, s.
    pub solve_times: Vec<f64>,
    /// The whole run.
    pub wall: Duration,
}

impl Timing {
    pub(super) fn add_solve(&mut self, d: Duration) {
        self.solve_times.push(seconds(d));
    }
    /// Quantile `q` of the solve times, s.
    pub fn solve_quantile(&self, q: f64) -> f64 {
        if self.solve_times.is_empty() {
            return 0.0;
        }
        let mut v = self.solve_times.clone();
        v.sort_by(f64::total_cmp);
        v[((v.len() - 1) as f64 * q).round() as usize]
    }
    /// Total planner time, s.
    pub fn planner_total(&self) -> f64 {
        self.solve_times.iter().sum()
    }
    /// The wall-clock figures as JSON: solve-time quantiles (ms), planner
    /// total and whole run (s).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "solve_time_p50_ms": self.solve_quantile(0.5) * 1e3,
            "solve_time_p99_ms": self.solve_quantile(0.99) * 1e3,
            "solve_time_max_ms": self.solve_quantile(1.0) * 1e3,
            "planner_total_s": self.planner_total(),
            "wall_s": self.wall.as_secs_f64(),
        })
    }
}

/// Everything `itersteer run` reports.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// World name.
    pub world: String,
    /// The seed used.
    pub seed: u64,
    /// The values the seed drew for the world file's distributions, in
    /// document order; absent for a world without any.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub parameters: Vec<crate::world::Sampled>,
    /// How it ended.
    pub outcome: Outcome,
    /// Why the supervisor failed, when it did
    /// ([`Outcome::SupervisorFailed`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub supervisor_error: Option<String>,
    /// The first plan's `tf`, s.
    pub first_plan_tf: Option<f64>,
    /// The world's no-jerk time-optimal bound on the time to goal
    /// ([`World::no_jerk_bound`]), s.
    pub no_jerk_bound: f64,
    /// Simulated time at the end, s.
    pub duration: f64,
    /// The true distance along the path left to the goal at the end, m.
    pub goal_distance: f64,
    /// Largest true cross-track error, m.
    pub cross_track_max: f64,
    /// RMS true cross-track error, m.
    pub cross_track_rms: f64,
    /// Largest true heading error against the path's tangent, rad.
    pub heading_error_max: f64,
    /// Largest true lateral slip velocity, m/s.
    pub slip_max: f64,
    /// The estimator's errors.
    pub estimation: EstimationStats,
    /// Where the world is outside the supported envelope
    /// ([`crate::world::envelope`]), one line each.
    pub envelope_warnings: Vec<String>,
    /// Velocity against its limit.
    pub velocity: LimitStat,
    /// Acceleration against its limit.
    pub acceleration: LimitStat,
    /// Jerk against its limit.
    pub jerk: LimitStat,
    /// Replans that produced a plan.
    pub replans: u32,
    /// Replans that needed a recovery.
    pub recoveries: u32,
    /// Replans that failed.
    pub planner_failures: u32,
    /// Replans that found no horizon within every limit and used the
    /// least-violation plan.
    pub degraded_plans: u32,
    /// Replans that brake to their leg's speed cap (a curve's lateral cap
    /// or a speed zone) from a state inside the world's limits.
    pub slowdowns: u32,
    /// Replans skipped near the end of their leg (the goal or a change of
    /// the speed cap).
    pub final_approach_skips: u32,
    /// Replans skipped in a leg of varying cap while on its plan.
    pub on_plan_skips: u32,
    /// Replans where the supervisor kept its active plan (a Python
    /// supervisor's `replan` returned `None`); absent when none did.
    #[serde(skip_serializing_if = "is_zero")]
    pub kept_plans: u32,
    /// The largest true `|v| / cap(s) − 1` over the judged steps, with
    /// `cap` the world's speed cap at the true arc length
    /// ([`World::speed_cap`]): 0.02 is 2 % over the cap, negative is
    /// always below it.
    pub speed_cap_excess: f64,
    /// LP solves per replan: mean.
    pub lp_solves_mean: f64,
    /// LP solves per replan: largest.
    pub lp_solves_max: usize,
    /// Replans whose plan needed no LP (certificate and lower bound).
    pub replans_without_lp: u32,
    /// Steps in contact with an obstacle.
    pub contact_steps: u64,
    /// Each criterion.
    pub checks: Vec<CheckResult>,
    /// Whether every criterion holds.
    pub passed: bool,
    /// The non-optional checks that failed.
    pub failed_checks: Vec<Check>,
    /// Whether the run did what the world expects: every check passed, or
    /// exactly the world's `expected_failures` failed.
    pub as_expected: bool,
    /// Wall-clock figures: not serialized with the rest, so that the
    /// summary stays deterministic.
    #[serde(skip)]
    pub timing: Timing,
    #[serde(skip)]
    steps: u64,
    #[serde(skip)]
    cross_track_sq: f64,
    #[serde(skip)]
    lp_solves_total: usize,
}

impl RunSummary {
    /// The smallest margin of the checks that decide the verdict: how far
    /// the run is from failing (negative: how far it failed); `+inf`
    /// without such a check.
    pub fn margin(&self) -> f64 {
        self.checks
            .iter()
            .filter(|c| !c.optional)
            .map(|c| c.margin)
            .fold(f64::INFINITY, f64::min)
    }

    /// The verdict: the one every output (text, JSON, JUnit, MCAP
    /// metadata, the HTML report, the exit code) reads.
    /// [`Verdict::Interrupted`] for a run stopped from outside before it
    /// could be judged; else from whether every deciding check passed and
    /// whether exactly the world's `expected_failures` failed.
    pub fn verdict(&self) -> Verdict {
        match (&self.outcome, self.passed, self.as_expected) {
            (Outcome::Interrupted { .. }, _, _) => Verdict::Interrupted,
            (Outcome::SupervisorFailed { .. }, _, _) => Verdict::Error,
            (_, true, true) => Verdict::Pass,
            (_, true, false) => Verdict::UnexpectedPass,
            (_, false, true) => Verdict::ExpectedFail,
            (_, false, false) => Verdict::Fail,
        }
    }

    pub(super) fn new(world: &World, seed: u64) -> Self {
        let l = world.limits();
        let stat = |limit| LimitStat {
            limit,
            ..Default::default()
        };
        RunSummary {
            world: world.spec.name.clone(),
            seed,
            parameters: world.sampled.clone(),
            // Set by `finish`: a summary is handed out only once its run
            // has ended (`Judge::finish`).
            outcome: Outcome::Interrupted { time: 0.0 },
            supervisor_error: None,
            first_plan_tf: None,
            no_jerk_bound: world.no_jerk_bound(),
            duration: 0.0,
            goal_distance: 0.0,
            cross_track_max: 0.0,
            cross_track_rms: 0.0,
            heading_error_max: 0.0,
            slip_max: 0.0,
            estimation: EstimationStats::default(),
            envelope_warnings: crate::world::envelope::outside_envelope(&world.spec)
                .iter()
                .map(ToString::to_string)
                .collect(),
            velocity: stat(l.v_max.max(-l.v_min)),
            acceleration: stat(l.a_abs_max()),
            jerk: stat(l.j_max),
            replans: 0,
            recoveries: 0,
            planner_failures: 0,
            degraded_plans: 0,
            slowdowns: 0,
            final_approach_skips: 0,
            on_plan_skips: 0,
            kept_plans: 0,
            speed_cap_excess: -1.0,
            lp_solves_mean: 0.0,
            lp_solves_max: 0,
            replans_without_lp: 0,
            contact_steps: 0,
            checks: Vec::new(),
            passed: false,
            failed_checks: Vec::new(),
            as_expected: false,
            timing: Timing::default(),
            steps: 0,
            cross_track_sq: 0.0,
            lp_solves_total: 0,
        }
    }

    pub(super) fn count_replan(&mut self, replan: &Replan) {
        match &replan.outcome {
            ReplanOutcome::Planned {
                tf,
                lp_solves,
                recovery,
                slowdown,
                ..
            } => {
                self.count_plan(*tf, *lp_solves);
                self.recoveries += u32::from(recovery.is_some());
                self.slowdowns += u32::from(*slowdown);
            }
            ReplanOutcome::Degraded { tf, lp_solves, .. } => {
                self.count_plan(*tf, *lp_solves);
                self.degraded_plans += 1;
            }
            ReplanOutcome::FinalApproach => self.final_approach_skips += 1,
            ReplanOutcome::OnPlan => self.on_plan_skips += 1,
            ReplanOutcome::Kept => self.kept_plans += 1,
            ReplanOutcome::Failed { .. } => self.planner_failures += 1,
        }
    }

    fn count_plan(&mut self, tf: f64, lp_solves: usize) {
        if self.first_plan_tf.is_none() {
            self.first_plan_tf = Some(tf);
        }
        self.replans += 1;
        self.lp_solves_total += lp_solves;
        self.lp_solves_max = self.lp_solves_max.max(lp_solves);
        if lp_solves == 0 {
            self.replans_without_lp += 1;
        }
    }

    /// `judged`: the step counts for limit compliance (the 10 ms differences
    /// have a full window, and no impulse happened in the last
    /// [`PUSH_EXCLUSION`] s).
    pub(super) fn add_step(&mut self, r: &StepRecord) {
        self.steps += 1;
        let d = r.true_errors.lateral.abs();
        self.cross_track_max = self.cross_track_max.max(d);
        self.cross_track_sq += d * d;
        self.slip_max = self.slip_max.max(r.truth.v_lateral.abs());
        self.heading_error_max = self.heading_error_max.max(r.true_errors.heading.abs());
        if r.judged {
            self.estimation.add(r);
            self.velocity.add(r.estimate.v, r.truth.v_forward);
            self.acceleration.add(r.estimate.a, r.a_true);
            self.jerk.add(r.j_estimated, r.j_true);
        }
        if r.in_contact {
            self.contact_steps += 1;
        }
    }

    pub(super) fn finish(&mut self, outcome: Outcome, world: &World, timing: Timing) {
        self.close_statistics(outcome, timing);
        let c = &world.spec.criteria;
        let mut check = Checks {
            optional: &c.optional,
            list: Vec::new(),
        };
        self.goal_check(c, &mut check, outcome, world);
        self.tracking_checks(c, &mut check);
        self.limit_checks(c, &mut check);
        self.collision_and_planner_checks(c, &mut check, outcome);
        self.first_plan_check(c, &mut check, outcome, world);
        self.decide(check.list, c);
    }

    /// The statistics that need the whole run: RMS, shares, means.
    fn close_statistics(&mut self, outcome: Outcome, timing: Timing) {
        let time = outcome.time();
        self.outcome = outcome;
        self.duration = time;
        let n = self.steps.max(1) as f64;
        self.cross_track_rms = (self.cross_track_sq / n).sqrt();
        self.estimation.finish();
        for s in [&mut self.velocity, &mut self.acceleration, &mut self.jerk] {
            s.share_above = s.above as f64 / n;
        }
        let attempts = (self.replans + self.planner_failures).max(1) as f64;
        self.lp_solves_mean = self.lp_solves_total as f64 / attempts;
        self.timing = timing;
    }

    /// Whether the goal was reached in time.
    fn goal_check(&self, c: &CriteriaSpec, check: &mut Checks, outcome: Outcome, world: &World) {
        if c.reach_goal {
            check.add(
                Check::ReachGoal,
                format!(
                    "goal reached within {} m before {} s",
                    world.spec.goal.tolerance, world.spec.goal.timeout
                ),
                outcome.describe(),
                self.goal_margin(outcome, world),
            );
        }
    }

    /// Reached: the share of the time-out left, `(timeout − t)/timeout`.
    /// Not reached: minus the share of the route left (at least a
    /// nanometre's worth, so that it is negative).
    fn goal_margin(&self, outcome: Outcome, world: &World) -> f64 {
        match outcome {
            Outcome::GoalReached { time } => below(time, world.spec.goal.timeout),
            _ => {
                let route = (world.goal_s - world.start_s).abs().max(1e-9);
                -(self.goal_distance / route).max(1e-9)
            }
        }
    }

    /// Cross-track and heading errors.
    fn tracking_checks(&self, c: &CriteriaSpec, check: &mut Checks) {
        check.add(
            Check::MaxCrossTrackError,
            format!("<= {} m", c.max_cross_track_error),
            format!("{:.4} m", self.cross_track_max),
            below(self.cross_track_max, c.max_cross_track_error),
        );
        if let Some(bound) = c.max_rms_cross_track_error {
            check.add(
                Check::MaxRmsCrossTrackError,
                format!("<= {bound} m"),
                format!("{:.4} m", self.cross_track_rms),
                below(self.cross_track_rms, bound),
            );
        }
        if let Some(bound) = c.max_heading_error {
            check.add(
                Check::MaxHeadingError,
                format!("<= {bound} rad"),
                format!("{:.4} rad", self.heading_error_max),
                below(self.heading_error_max, bound),
            );
        }
    }

    /// The true v, a and j against their limits, and the time above them.
    fn limit_checks(&self, c: &CriteriaSpec, check: &mut Checks) {
        for (name, s) in [
            (Check::VelocityLimit, &self.velocity),
            (Check::AccelerationLimit, &self.acceleration),
            (Check::JerkLimit, &self.jerk),
        ] {
            let bound = s.limit * (1.0 + c.limit_tolerance);
            check.add(
                name,
                format!(
                    "true max <= {bound:.4} ({} + {:.0} %)",
                    s.limit,
                    c.limit_tolerance * 100.0
                ),
                format!(
                    "{:.4} ({:+.1} % of the limit; above it {:.2} % of the time)",
                    s.true_max,
                    (s.true_max / s.limit - 1.0) * 100.0,
                    s.share_above * 100.0
                ),
                below(s.true_max, bound),
            );
        }
        if let Some(bound) = c.max_time_over_limit {
            let (name, worst) = [
                ("v", &self.velocity),
                ("a", &self.acceleration),
                ("j", &self.jerk),
            ]
            .into_iter()
            .map(|(n, s)| (n, s.share_above))
            .max_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap_or(("v", 0.0));
            check.add(
                Check::MaxTimeOverLimit,
                format!("<= {:.2} % of the time above a limit", bound * 100.0),
                format!("{:.2} % ({name})", worst * 100.0),
                below(worst, bound),
            );
        }
    }

    /// Contact, planner failures, degraded plans and recoveries.
    fn collision_and_planner_checks(&self, c: &CriteriaSpec, check: &mut Checks, outcome: Outcome) {
        if c.no_collision {
            // Without contact +1 (no clearance is measured yet); with it,
            // minus the steps in contact (at least one for a collision).
            let touched = self.contact_steps > 0 || matches!(outcome, Outcome::Collision { .. });
            let margin = match touched {
                false => 1.0,
                true => -(self.contact_steps.max(1) as f64),
            };
            check.add(
                Check::NoCollision,
                "no contact".into(),
                format!("{} steps in contact", self.contact_steps),
                margin,
            );
        }
        check.add(
            Check::MaxPlannerFailures,
            format!("<= {}", c.max_planner_failures),
            self.planner_failures.to_string(),
            at_most(self.planner_failures, c.max_planner_failures),
        );
        check.add(
            Check::MaxDegradedPlans,
            format!("<= {}", c.max_degraded_plans),
            self.degraded_plans.to_string(),
            at_most(self.degraded_plans, c.max_degraded_plans),
        );
        if let Some(bound) = c.max_recoveries {
            check.add(
                Check::MaxRecoveries,
                format!("<= {bound}"),
                self.recoveries.to_string(),
                at_most(self.recoveries, bound),
            );
        }
    }

    /// The time to goal against the first plan's `tf`.
    fn first_plan_check(
        &self,
        c: &CriteriaSpec,
        check: &mut Checks,
        outcome: Outcome,
        world: &World,
    ) {
        if let Some(margin) = c.max_time_over_first_plan {
            let (expected, actual, passed) = match (outcome, self.first_plan_tf) {
                (Outcome::GoalReached { time }, Some(tf)) => (
                    format!(
                        "goal within {:.3} s (first plan's tf {tf:.3} s + {:.0} %)",
                        tf * (1.0 + margin),
                        margin * 100.0
                    ),
                    format!("{time:.3} s ({:+.1} %)", (time / tf - 1.0) * 100.0),
                    below(time, tf * (1.0 + margin)),
                ),
                (_, tf) => (
                    format!("goal within the first plan's tf + {:.0} %", margin * 100.0),
                    match tf {
                        Some(_) => format!("goal not reached ({})", outcome.describe()),
                        None => "no plan".into(),
                    },
                    self.goal_margin(outcome, world).min(-1e-9),
                ),
            };
            check.add(Check::MaxTimeOverFirstPlan, expected, actual, passed);
        }
    }

    /// The verdict from `checks`: passed, the failed checks, and whether
    /// exactly the expected ones failed.
    fn decide(&mut self, checks: Vec<CheckResult>, c: &CriteriaSpec) {
        self.passed = checks.iter().all(|c| c.passed || c.optional);
        self.failed_checks = checks
            .iter()
            .filter(|c| !c.passed && !c.optional)
            .map(|c| c.name)
            .collect();
        let mut expected = c.expected_failures.clone();
        expected.sort();
        let mut failed = self.failed_checks.clone();
        failed.sort();
        self.as_expected = failed == expected;
        self.checks = checks;
    }
}
