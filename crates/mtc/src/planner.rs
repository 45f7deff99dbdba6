//! The MTC search over the number of steps: validation, bounds, the first
//! guess, galloping and bisection, and the assembled plan.
//!
//! The search needs two facts: `kf*` is feasible, and `kf* − 1` is not.
//! With [`Method::Certified`] (the default) most of the time both are
//! proved without an LP: a [certificate](super::certificate) shows `kf*`
//! feasible, and the continuous-time lower bound below shows `kf* − 1`
//! infeasible. The LP decides only what they leave open.
//!
//! # The continuous-time lower bound
//! Take a jerk sequence feasible at `kf` (its sampled velocities within
//! `[v_lo, v_hi]` and accelerations within `[a_lo, a_hi]` up to the
//! tolerance `ε`, `|u| ≤ J`, the goal reached) and hold each jerk over its
//! step. The continuous trajectory it defines then
//! - has `|j(t)| ≤ J` everywhere (the jerk is the sequence itself);
//! - keeps `a(t)` within `[a_lo − ε, a_hi + ε]` everywhere: `a` is linear
//!   between samples, so its extremes are samples (or the boundary states,
//!   which are within the limits);
//! - keeps `v(t)` within `[v_lo − ε − J Ts²/8, v_hi + ε + J Ts²/8]`: within a
//!   step `v` is a parabola of curvature `|u| ≤ J`, which rises above the
//!   larger of its two end values by at most `J Ts²/8` (the largest gap
//!   between a parabola and its chord over a length `Ts`);
//! - reaches the goal at `t = kf Ts`.
//!
//! So it is a feasible motion of the continuous problem with the limits
//! widened by those margins, and `kf Ts ≥ T*`, that problem's minimum time
//! ([`min_time`]). Hence `kf* ≥ ⌈T*/Ts⌉` (computed with a relative slack
//! of 1e-9 against rounding): every horizon below is infeasible without a
//! test. The bound is only as good as `T*`, which is checked against Ruckig
//! (see [`continuous`](super::continuous)). It leaves a gap where the
//! widening costs more than the slack `⌈T*/Ts⌉ Ts − T*`: on a long cruise at
//! the velocity limit, about `L (J Ts²/8) / v²` seconds for a cruise of `L`
//! metres; there the LP must show `lb` infeasible.
//!
//! # Search
//! Feasibility is taken to be monotone in `kf`, as in the paper. The
//! search keeps the largest horizon known infeasible (`lo`) and the
//! smallest known feasible (`hi`):
//! 1. `lo` starts at `lb − 1`, where `lb` is the larger of the
//!    continuous-time bound ([`Method::Certified`] only) and a trivial one
//!    (a horizon below it cannot change `a`, `v` or `s` by enough).
//! 2. The first guess `g` is the caller's bracket hint when it lies above
//!    `lb` (the hint knows the gap between the bound and the sampled
//!    optimum, which grows with `Ts`), else `lb`. The LP-only method
//!    ([`Method::Lp`]) takes the hint, else the continuous-time minimum
//!    time over `Ts`, else the trivial bound.
//! 3. `g − 1` and `g` are tested together (on two threads when
//!    [`PlannerSettings::parallel_probes`] is on). If `g − 1` is feasible too
//!    the search walks down `g − 2, g − 3, g − 5, …` until a horizon is
//!    infeasible; if `g` is not, it walks up in pairs `(g + 1, g + 2)`,
//!    `(g + 4, g + 8)`, … (capped at `max_steps`) until one is feasible.
//!    Each test tries a certificate first, then the LP.
//! 4. Bisection closes the bracket: `kf* = hi`, and `kf* − 1` was tested
//!    infeasible or lies below `lb`. [`SearchStats::feasible_by`] and
//!    [`SearchStats::infeasible_by`] say which proof decided.
//!
//! With the certified method and a certificate at `lb`, a plan needs no
//! LP at all; the LP-only search takes two LP solves with an exact guess,
//! and the paper's doubling-then-bisection about `2 log2 kf*`.

use serde::Serialize;

use super::certificate::{certify, Certificate};
use super::continuous::min_time;
use super::lp::{
    smoothest, test_horizon, Feasibility, LpProbe, LpStatus, Proof, SampledProblem, GOAL_WEIGHT,
};
use super::outside_limits::{
    proposition1, recover, start_violations, Proposition1, Recovery, RecoveryBounds,
};
use super::trajectory::{Extremes, Trajectory};
use super::{Limits, Method, PlanError, PlanRequest, PlannerSettings, RecoveryPolicy, State};

/// Where the search's first guess came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GuessSource {
    /// The request's `kf_hint`.
    Hint,
    /// The continuous-time minimum time.
    ContinuousTime,
    /// The trivial lower bound.
    LowerBound,
}

/// How `kf* − 1` is known to be infeasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Minimality {
    /// The LP at `kf* − 1` was solved and is infeasible.
    Tested,
    /// `kf* − 1` lies below the rigorous lower bound.
    BelowLowerBound,
    /// `kf* = 0`: the start already is the goal.
    ZeroSteps,
    /// Not proved: a certificate showed `kf*` feasible within
    /// [`PlannerSettings::step_gap`] steps of the lower bound, and the
    /// horizons between were not tested. The minimum lies in
    /// `[lower_bound, kf*]`.
    WithinGap,
    /// A leg under a cap that varies within it
    /// ([`windowed`](super::windowed)): the LPs at `kf* − 1` were
    /// infeasible in every arc-length window tried around the `kf*` plan.
    /// A local minimum.
    Windowed,
    /// A replan of a leg of varying cap that keeps the arrival of the
    /// plan it replaces ([`replan_windowed`](super::windowed::replan_windowed)):
    /// `kf*` is the first horizon tried that is feasible, not lowered.
    NotSearched,
}

/// What the search did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SearchStats {
    /// Every LP solved, in order.
    pub probes: Vec<LpProbe>,
    /// The rigorous lower bound on `kf*`, steps.
    pub lower_bound: usize,
    /// The first horizon tested, steps.
    pub first_guess: usize,
    /// Where it came from.
    pub guess_source: GuessSource,
    /// The continuous-time estimate of the minimum time, s, when computed.
    pub continuous_time: Option<f64>,
    /// How `kf* − 1` is known to be infeasible.
    pub minimality: Minimality,
    /// The total-variation LP that smoothed an LP's sequence at `kf*`
    /// ([`PlannerSettings::smooth_lp_jerk`]), when one ran; `feasible`
    /// says whether its sequence was kept.
    pub smoothing: Option<LpProbe>,
}

impl SearchStats {
    /// Number of LP solves.
    pub fn lp_solves(&self) -> usize {
        self.probes
            .iter()
            .chain(&self.smoothing)
            .filter(|p| p.by == Proof::Lp && p.status != LpStatus::NotSolved)
            .count()
    }
    /// Number of horizons proved feasible by a certificate.
    pub fn certificates(&self) -> usize {
        self.probes
            .iter()
            .filter(|p| p.by == Proof::Certificate)
            .count()
    }
    /// What proved `kf*` feasible (`None` when `kf* = 0`).
    pub fn feasible_by(&self, kf_star: usize) -> Option<Proof> {
        self.probes
            .iter()
            .find(|p| p.kf == kf_star && p.feasible)
            .map(|p| p.by)
    }
    /// What proved `kf* − 1` infeasible (`None` when `kf* = 0`, or when it
    /// was left within the step gap).
    pub fn infeasible_by(&self) -> Option<Proof> {
        match self.minimality {
            Minimality::Tested | Minimality::Windowed => Some(Proof::Lp),
            Minimality::BelowLowerBound => Some(Proof::LowerBound),
            Minimality::ZeroSteps | Minimality::WithinGap | Minimality::NotSearched => None,
        }
    }
    /// Interior-point iterations over all solves.
    pub fn iterations(&self) -> u32 {
        self.probes
            .iter()
            .chain(&self.smoothing)
            .map(|p| p.iterations)
            .sum()
    }
}

/// A minimum-time plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plan {
    /// The whole motion from the request's start: recovery steps, if any,
    /// followed by the `kf*` planned steps.
    pub trajectory: Trajectory,
    /// The minimum number of steps from the (recovered) start to the goal.
    pub kf_star: usize,
    /// Proposition 1's verdict for the request as given.
    pub proposition1: Proposition1,
    /// The recovery, when the start was outside the limits.
    pub recovery: Option<Recovery>,
    /// Set on a least-violation plan ([`plan_least_violation`]): the
    /// constraint it gives up and by how much. `None` on every plan that
    /// meets all its constraints.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub degradation: Option<Degradation>,
    /// The search.
    pub stats: SearchStats,
}

impl Plan {
    /// Total duration `tf`, s (recovery included).
    pub fn tf(&self) -> f64 {
        self.trajectory.duration()
    }
    /// Total number of steps (recovery included).
    pub fn steps(&self) -> usize {
        self.trajectory.steps()
    }
    /// Number of LP solves.
    pub fn lp_solves(&self) -> usize {
        self.stats.lp_solves()
    }
    /// The exact state and jerk at time `t`, s.
    pub fn evaluate(&self, t: f64) -> (State, f64) {
        self.trajectory.evaluate(t)
    }
    /// Extremes at samples.
    pub fn sampled_extremes(&self) -> Extremes {
        self.trajectory.sampled_extremes()
    }
    /// Extremes over continuous time (velocity peaks between samples included).
    pub fn continuous_extremes(&self) -> Extremes {
        self.trajectory.continuous_extremes()
    }
}

fn invalid(field: &'static str, value: f64, reason: impl Into<String>) -> PlanError {
    PlanError::InvalidInput {
        field,
        value,
        reason: reason.into(),
    }
}

/// Checks every field of the request and the settings.
pub fn validate(request: &PlanRequest, settings: &PlannerSettings) -> Result<(), PlanError> {
    let ts = request.ts;
    finite("ts", ts)?;
    if ts <= 0.0 {
        return Err(invalid("ts", ts, "must be positive"));
    }
    validate_limits(&request.limits)?;
    validate_states(request)?;
    validate_settings(settings, &request.limits, ts)
}

/// `Ok` for a finite `value`, else the error naming `field`.
fn finite(field: &'static str, value: f64) -> Result<(), PlanError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, value, "must be a finite number"))
    }
}

/// The limits: finite, a velocity range, and accelerations both ways.
fn validate_limits(l: &Limits) -> Result<(), PlanError> {
    finite("limits.v_max", l.v_max)?;
    finite("limits.v_min", l.v_min)?;
    finite("limits.a_max", l.a_max)?;
    finite("limits.a_min", l.a_min)?;
    finite("limits.j_max", l.j_max)?;
    if l.v_max <= 0.0 {
        return Err(invalid("limits.v_max", l.v_max, "must be positive"));
    }
    if l.v_min >= l.v_max {
        return Err(invalid(
            "limits.v_min",
            l.v_min,
            format!("must be below limits.v_max = {}", l.v_max),
        ));
    }
    if l.a_max <= 0.0 {
        return Err(invalid("limits.a_max", l.a_max, "must be positive"));
    }
    if l.a_min >= 0.0 {
        return Err(invalid(
            "limits.a_min",
            l.a_min,
            "must be negative (the motion must be able to slow down)",
        ));
    }
    if l.j_max <= 0.0 {
        return Err(invalid("limits.j_max", l.j_max, "must be positive"));
    }
    Ok(())
}

/// The start and the goal: finite, and a goal within the limits and
/// reachable without reversing when reversing is forbidden.
fn validate_states(request: &PlanRequest) -> Result<(), PlanError> {
    let (start, goal, l) = (request.start, request.goal, &request.limits);
    finite("start.s", start.s)?;
    finite("start.v", start.v)?;
    finite("start.a", start.a)?;
    finite("goal.s", goal.s)?;
    finite("goal.v", goal.v)?;
    finite("goal.a", goal.a)?;
    if goal.v > l.v_max {
        return Err(invalid(
            "goal.v",
            goal.v,
            format!("is above limits.v_max = {}", l.v_max),
        ));
    }
    if goal.v < l.v_min {
        return Err(invalid(
            "goal.v",
            goal.v,
            format!("is below limits.v_min = {}", l.v_min),
        ));
    }
    if goal.a > l.a_max {
        return Err(invalid(
            "goal.a",
            goal.a,
            format!("is above limits.a_max = {}", l.a_max),
        ));
    }
    if goal.a < l.a_min {
        return Err(invalid(
            "goal.a",
            goal.a,
            format!("is below limits.a_min = {}", l.a_min),
        ));
    }
    if l.v_min >= 0.0 && goal.s < start.s {
        return Err(invalid(
            "goal.s",
            goal.s,
            format!(
                "lies behind start.s = {} while limits.v_min = {} forbids reversing",
                start.s, l.v_min
            ),
        ));
    }
    Ok(())
}

/// The settings, and the sampling period against the continuous-time
/// velocity limit.
fn validate_settings(settings: &PlannerSettings, l: &Limits, ts: f64) -> Result<(), PlanError> {
    if !(settings.tolerance.is_finite() && settings.tolerance > 0.0) {
        return Err(invalid(
            "settings.tolerance",
            settings.tolerance,
            "must be a positive finite number",
        ));
    }
    if settings.max_steps == 0 {
        return Err(invalid("settings.max_steps", 0.0, "must be at least 1"));
    }
    if settings.continuous_velocity_limit {
        let shrink = l.j_max * ts * ts / 8.0;
        if l.v_max - shrink <= l.v_min + shrink {
            return Err(invalid(
                "ts",
                ts,
                format!(
                    "is too long for settings.continuous_velocity_limit: j_max Ts^2/8 = {shrink} \
                     leaves no velocity range"
                ),
            ));
        }
    }
    Ok(())
}

/// The limits imposed at samples: the request's, tightened by `j_max Ts²/8`
/// when the continuous-time velocity limit is asked for.
fn sampled_limits(request: &PlanRequest, settings: &PlannerSettings) -> Limits {
    let mut l = request.limits;
    if settings.continuous_velocity_limit {
        let shrink = l.j_max * request.ts * request.ts / 8.0;
        l.v_max -= shrink;
        l.v_min += shrink;
    }
    l
}

fn sampled_problem(start: State, request: &PlanRequest, limits: &Limits) -> SampledProblem {
    SampledProblem {
        start,
        goal: request.goal,
        v_lo: limits.v_min,
        v_hi: limits.v_max,
        a_lo: limits.a_min,
        a_hi: limits.a_max,
        j_max: limits.j_max,
        ts: request.ts,
        goal_weight: 1.0,
    }
}

/// Tests one horizon of the request as given (no recovery): the building
/// block of the search, public so that minimality can be checked.
pub fn feasibility(
    request: &PlanRequest,
    kf: usize,
    settings: &PlannerSettings,
) -> Result<Feasibility, PlanError> {
    validate(request, settings)?;
    let limits = sampled_limits(request, settings);
    let problem = sampled_problem(request.start, request, &limits);
    test_horizon(
        &problem,
        kf,
        settings.formulation,
        settings.tolerance,
        settings.max_solver_iterations,
    )
    .map(|(verdict, _)| verdict)
}

/// A rigorous lower bound on the sampled problem's `kf*`.
fn lower_bound(p: &SampledProblem, tolerance: f64) -> usize {
    let (x0, xf, ts) = (p.start, p.goal, p.ts);
    let err = (xf.s - x0.s)
        .abs()
        .max((xf.v - x0.v).abs())
        .max((xf.a - x0.a).abs());
    if err <= tolerance {
        return 0;
    }
    let steps = |x: f64| (x - 1e-9).ceil().max(0.0) as usize;
    let mut lb = 1;
    // The acceleration changes by at most j_max Ts a step.
    lb = lb.max(steps(
        ((xf.a - x0.a).abs() - 2.0 * tolerance) / (p.j_max * ts),
    ));
    // A step's velocity change is Ts times its mean acceleration, and the
    // acceleration is linear within the step.
    let a_hi = p.a_hi.max(x0.a).max(xf.a);
    let a_lo = p.a_lo.min(x0.a).min(xf.a);
    let dv = xf.v - x0.v;
    let dv_cap = if dv >= 0.0 { a_hi } else { -a_lo };
    if dv_cap > 0.0 {
        lb = lb.max(steps((dv.abs() - 2.0 * tolerance) / (dv_cap * ts)));
    }
    // A step covers Ts times its mean velocity, which exceeds the larger end
    // velocity by at most j_max Ts²/8.
    let bump = p.j_max * ts * ts / 8.0;
    let v_hi = p.v_hi.max(x0.v).max(xf.v) + bump + 2.0 * tolerance;
    let v_lo = p.v_lo.min(x0.v).min(xf.v) - bump - 2.0 * tolerance;
    let ds = xf.s - x0.s;
    let ds_cap = if ds >= 0.0 { v_hi } else { -v_lo };
    if ds_cap > 0.0 {
        lb = lb.max(steps((ds.abs() - 2.0 * tolerance) / (ds_cap * ts)));
    }
    lb
}

/// The continuous-time lower bound on `kf*` (see the module docs) and the
/// minimum time it comes from, s; `None` when the continuous problem has
/// no profile (the bound of [`lower_bound`] then stands alone).
fn continuous_lower_bound(p: &SampledProblem, tolerance: f64) -> Option<(usize, f64)> {
    let bump = p.j_max * p.ts * p.ts / 8.0;
    let widened = Limits {
        v_max: p.v_hi + bump + tolerance,
        v_min: p.v_lo - bump - tolerance,
        a_max: p.a_hi + tolerance,
        a_min: p.a_lo - tolerance,
        j_max: p.j_max + tolerance,
    };
    let t = min_time(p.start, p.goal, &widened)?;
    let steps = t / p.ts;
    Some((
        (steps - BOUND_SLACK * (1.0 + steps)).ceil().max(1.0) as usize,
        t,
    ))
}

/// Relative slack of the continuous-time bound against rounding in the
/// minimum time (computed to about 1e-12).
const BOUND_SLACK: f64 = 1e-9;

fn no_feasible_horizon(
    settings: &PlannerSettings,
    ts: f64,
    violation: f64,
    lp_solves: usize,
) -> PlanError {
    PlanError::NoFeasibleHorizon {
        max_steps: settings.max_steps,
        horizon: settings.max_steps as f64 * ts,
        ts,
        violation,
        tolerance: settings.tolerance,
        lp_solves,
    }
}

/// Runs feasibility tests and keeps their statistics in order of `kf`
/// within each batch, so that the record does not depend on thread timing.
struct Prober<'a> {
    problem: &'a SampledProblem,
    settings: &'a PlannerSettings,
    probes: Vec<LpProbe>,
    /// Horizons whose certificate already failed (within the step gap):
    /// the search does not build it again.
    uncertified: Vec<usize>,
}

enum SearchError {
    Plan(PlanError),
    /// Every horizon up to the largest is infeasible; the violation there.
    Exhausted(f64),
}

impl Prober<'_> {
    fn run(&self, kf: usize) -> Result<(Feasibility, LpProbe), PlanError> {
        if self.settings.method == Method::Certified && !self.uncertified.contains(&kf) {
            if let Some(Certificate { jerk, violation }) =
                certify(self.problem, kf, self.settings.tolerance)
            {
                let probe = certified_probe(kf, violation);
                return Ok((Feasibility::Feasible { jerk, violation }, probe));
            }
        }
        test_horizon(
            self.problem,
            kf,
            self.settings.formulation,
            self.settings.tolerance,
            self.settings.max_solver_iterations,
        )
    }

    /// The first horizon of `lb ..= lb + gap` a certificate shows
    /// feasible, with its jerk; LPs are left to the search.
    fn within_gap(&mut self, lb: usize, gap: usize, max_steps: usize) -> Option<(usize, Vec<f64>)> {
        for kf in lb..=(lb + gap).min(max_steps) {
            if let Some(certificate) = certify(self.problem, kf, self.settings.tolerance) {
                self.probes.push(certified_probe(kf, certificate.violation));
                return Some((kf, certificate.jerk));
            }
            self.uncertified.push(kf);
        }
        None
    }

    /// The LPs solved so far.
    fn lp_solves(&self) -> usize {
        self.probes.iter().filter(|p| p.by == Proof::Lp).count()
    }

    fn one(&mut self, kf: usize) -> Result<Feasibility, SearchError> {
        let (verdict, probe) = self.run(kf).map_err(SearchError::Plan)?;
        self.probes.push(probe);
        Ok(verdict)
    }

    /// Tests `a < b` together, on two threads when the settings allow.
    fn two(&mut self, a: usize, b: usize) -> Result<(Feasibility, Feasibility), SearchError> {
        let (ra, rb) = if self.settings.parallel_probes {
            rayon::join(|| self.run(a), || self.run(b))
        } else {
            (self.run(a), self.run(b))
        };
        let (fa, pa) = ra.map_err(SearchError::Plan)?;
        let (fb, pb) = rb.map_err(SearchError::Plan)?;
        self.probes.push(pa);
        self.probes.push(pb);
        Ok((fa, fb))
    }
}

/// The record of a horizon a certificate showed feasible.
fn certified_probe(kf: usize, violation: f64) -> LpProbe {
    LpProbe {
        kf,
        by: Proof::Certificate,
        feasible: true,
        violation,
        iterations: 0,
        status: LpStatus::NotSolved,
        retried: false,
    }
}

/// The search of the module docs. `lb ≥ 1`, `lb ≤ g ≤ max_steps`.
fn search(
    prober: &mut Prober,
    lb: usize,
    g: usize,
    max_steps: usize,
) -> Result<(usize, Vec<f64>, Minimality), SearchError> {
    let mut bracket = Bracket {
        lo: lb - 1,
        lo_tested: false,
        hi: None,
        violation_at_lo: f64::INFINITY,
    };
    match bracket.guess(prober, lb, g)? {
        Walk::Down(from) => bracket.walk_down(prober, from)?,
        Walk::Up => bracket.walk_up(prober, g, max_steps)?,
        Walk::Bracketed => {}
    }
    bracket.bisect(prober)
}

/// What the search knows: `lo`, the largest horizon known infeasible (by
/// test, or by the lower bound), and `hi`, the smallest known feasible
/// with its jerk.
struct Bracket {
    lo: usize,
    /// Whether `lo` was tested, not only bounded.
    lo_tested: bool,
    hi: Option<(usize, Vec<f64>)>,
    /// The least violation at `lo`, for a search that runs out of steps.
    violation_at_lo: f64,
}

/// Where the search goes after its first guess.
enum Walk {
    /// `kf*` is below the feasible guess `from`.
    Down(usize),
    /// `kf*` is above the guess.
    Up,
    /// The guess is `kf*`, the step below it tested infeasible.
    Bracketed,
}

impl Bracket {
    fn feasible(&mut self, kf: usize, jerk: Vec<f64>) {
        self.hi = Some((kf, jerk));
    }

    fn infeasible(&mut self, kf: usize, violation: f64) {
        self.lo = kf;
        self.lo_tested = true;
        self.violation_at_lo = violation;
    }

    /// Tests the guess `g` and the step below it together: with a good
    /// guess that is the whole search.
    fn guess(&mut self, prober: &mut Prober, lb: usize, g: usize) -> Result<Walk, SearchError> {
        use Feasibility::{Feasible, Infeasible};
        if g <= lb {
            return Ok(match prober.one(g)? {
                Feasible { jerk, .. } => {
                    self.feasible(g, jerk);
                    Walk::Bracketed
                }
                Infeasible { violation, .. } => {
                    self.infeasible(g, violation);
                    Walk::Up
                }
            });
        }
        Ok(match prober.two(g - 1, g)? {
            (Infeasible { violation, .. }, Feasible { jerk, .. }) => {
                self.infeasible(g - 1, violation);
                self.feasible(g, jerk);
                Walk::Bracketed
            }
            (Feasible { jerk, .. }, _) => {
                self.feasible(g - 1, jerk);
                Walk::Down(g - 1)
            }
            (Infeasible { .. }, Infeasible { violation, .. }) => {
                self.infeasible(g, violation);
                Walk::Up
            }
        })
    }

    /// Below a feasible `from`: steps of 1, 2, 4, … down to the first
    /// infeasible horizon.
    fn walk_down(&mut self, prober: &mut Prober, from: usize) -> Result<(), SearchError> {
        let mut step = 1;
        while from > self.lo + step {
            let c = from - step;
            match prober.one(c)? {
                Feasibility::Feasible { jerk, .. } => {
                    self.feasible(c, jerk);
                    step *= 2;
                }
                Feasibility::Infeasible { violation, .. } => {
                    self.infeasible(c, violation);
                    break;
                }
            }
        }
        Ok(())
    }

    /// Above an infeasible guess `g`: pairs at `g + step`, `g + 2 step`,
    /// with `step` growing fourfold, up to the first feasible horizon.
    fn walk_up(
        &mut self,
        prober: &mut Prober,
        g: usize,
        max_steps: usize,
    ) -> Result<(), SearchError> {
        let mut step = 1;
        while self.hi.is_none() {
            if self.lo >= max_steps {
                return Err(SearchError::Exhausted(self.violation_at_lo));
            }
            let a = (g + step).min(max_steps);
            let b = (g + 2 * step).min(max_steps);
            let verdicts = if a < b {
                let (fa, fb) = prober.two(a, b)?;
                vec![(a, fa), (b, fb)]
            } else {
                vec![(a, prober.one(a)?)]
            };
            for (kf, verdict) in verdicts {
                match verdict {
                    Feasibility::Feasible { jerk, .. } => {
                        self.feasible(kf, jerk);
                        break;
                    }
                    Feasibility::Infeasible { violation, .. } => self.infeasible(kf, violation),
                }
            }
            step *= 4;
        }
        Ok(())
    }

    /// Bisects between `lo` and `hi` to `kf*`, and says how its
    /// minimality is known.
    fn bisect(mut self, prober: &mut Prober) -> Result<(usize, Vec<f64>, Minimality), SearchError> {
        let (mut hi_kf, mut hi_jerk) = self
            .hi
            .take()
            .expect("the search ends with a feasible horizon");
        while hi_kf - self.lo > 1 {
            let m = self.lo + (hi_kf - self.lo) / 2;
            match prober.one(m)? {
                Feasibility::Feasible { jerk, .. } => {
                    hi_kf = m;
                    hi_jerk = jerk;
                }
                Feasibility::Infeasible { violation, .. } => self.infeasible(m, violation),
            }
        }
        let minimality = if self.lo_tested && self.lo + 1 == hi_kf {
            Minimality::Tested
        } else {
            Minimality::BelowLowerBound
        };
        Ok((hi_kf, hi_jerk, minimality))
    }
}

/// The start the search plans from: the request's, or the handover state
/// of a recovery from outside the limits.
struct Prepared {
    verdict: Proposition1,
    limits: Limits,
    recovery: Option<Recovery>,
    prefix: Option<Trajectory>,
    start: State,
}

fn prepare(request: &PlanRequest, settings: &PlannerSettings) -> Result<Prepared, PlanError> {
    validate(request, settings)?;
    let verdict = proposition1(request.start, request.goal, &request.limits);
    let limits = sampled_limits(request, settings);
    let mut prepared = Prepared {
        verdict,
        limits,
        recovery: None,
        prefix: None,
        start: request.start,
    };
    let Some(cause) = start_violations(request.start, &request.limits, &limits, settings.tolerance)
        .into_iter()
        .next()
    else {
        return Ok(prepared);
    };
    match settings.recovery {
        RecoveryPolicy::Reject => Err(PlanError::StartOutsideLimits {
            condition: cause.condition,
            quantity: cause.quantity,
            value: cause.value,
            bound: cause.bound,
        }),
        RecoveryPolicy::BrakeToLimits => {
            let bounds = RecoveryBounds {
                limits,
                ts: request.ts,
            };
            let (trajectory, report) = recover(request.start, cause, &bounds, &request.limits);
            prepared.start = report.handover;
            prepared.prefix = Some(trajectory);
            prepared.recovery = Some(report);
            Ok(prepared)
        }
    }
}

impl Prepared {
    /// The plan of `jerk` from the prepared start, the recovery before it.
    fn assemble(
        self,
        request: &PlanRequest,
        jerk: Vec<f64>,
        kf_star: usize,
        stats: SearchStats,
    ) -> Plan {
        let planned = Trajectory::from_jerk(self.start, jerk, request.ts);
        let trajectory = match self.prefix {
            Some(mut t) => {
                t.append(planned);
                t
            }
            None => planned,
        };
        Plan {
            trajectory,
            kf_star,
            proposition1: self.verdict,
            recovery: self.recovery,
            degradation: None,
            stats,
        }
    }
}

/// Plans the minimum-time motion for `request`.
pub fn plan(request: &PlanRequest, settings: &PlannerSettings) -> Result<Plan, PlanError> {
    let prepared = prepare(request, settings)?;
    let prefix_steps = prepared.prefix.as_ref().map_or(0, Trajectory::steps);
    let start = prepared.start;
    let limits = prepared.limits;
    let problem = sampled_problem(start, request, &limits);
    let max_steps = settings.max_steps.saturating_sub(prefix_steps).max(1);

    let trivial = lower_bound(&problem, settings.tolerance);
    let (lb, continuous_time, (guess, guess_source)) =
        bounds_and_guess(request, settings, &problem, start, &limits, trivial);
    let mut prober = Prober {
        problem: &problem,
        settings,
        probes: Vec::new(),
        uncertified: Vec::new(),
    };
    let (kf_star, mut jerk, minimality, first_guess) = if lb == 0 {
        (0, Vec::new(), Minimality::ZeroSteps, 0)
    } else {
        if lb > max_steps {
            return Err(beyond_max_steps(
                &mut prober,
                request,
                lb,
                trivial,
                prefix_steps,
            ));
        }
        let g = guess.clamp(lb, max_steps);
        let (kf, jerk, minimality) = decide(&mut prober, lb, g, max_steps)?;
        (kf, jerk, minimality, g)
    };
    let mut stats = SearchStats {
        probes: prober.probes,
        lower_bound: lb,
        first_guess,
        guess_source,
        continuous_time,
        minimality,
        smoothing: None,
    };
    if settings.smooth_lp_jerk && stats.feasible_by(kf_star) == Some(Proof::Lp) {
        let (smooth, probe) = smoothest(
            &problem,
            kf_star,
            settings.tolerance,
            settings.max_solver_iterations,
        );
        jerk = smooth.unwrap_or(jerk);
        stats.smoothing = Some(probe);
    }
    Ok(prepared.assemble(request, jerk, kf_star, stats))
}

/// The lower bound on `kf*`, the continuous-time minimum when known, and
/// the first guess with where it came from.
fn bounds_and_guess(
    request: &PlanRequest,
    settings: &PlannerSettings,
    problem: &SampledProblem,
    start: State,
    limits: &Limits,
    trivial: usize,
) -> (usize, Option<f64>, (usize, GuessSource)) {
    match settings.method {
        // The continuous-time bound is rigorous, so the search starts there.
        Method::Certified => match continuous_lower_bound(problem, settings.tolerance) {
            Some((bound, t)) if trivial > 0 => {
                let lb = bound.max(trivial);
                // A hint (the previous plan's steps left) knows the gap
                // between the bound and the sampled optimum, which grows
                // with Ts.
                let guess = match request.kf_hint {
                    Some(h) if h > lb => (h, GuessSource::Hint),
                    _ => (lb, GuessSource::LowerBound),
                };
                (lb, Some(t), guess)
            }
            _ => (trivial, None, first_guess(request, None, trivial)),
        },
        Method::Lp => {
            let t = if settings.continuous_time_hint && request.kf_hint.is_none() {
                min_time(start, request.goal, limits)
            } else {
                None
            };
            (trivial, t, first_guess(request, t, trivial))
        }
    }
}

/// The error for a lower bound `lb` beyond the `max_steps` the settings
/// leave after a recovery's `prefix_steps`: where only the continuous-time
/// bound rules the horizons out, the least violation at the cap, as the
/// LP search would say it.
fn beyond_max_steps(
    prober: &mut Prober,
    request: &PlanRequest,
    lb: usize,
    trivial: usize,
    prefix_steps: usize,
) -> PlanError {
    let settings = prober.settings;
    let max_steps = settings.max_steps.saturating_sub(prefix_steps).max(1);
    if trivial > max_steps {
        return PlanError::HorizonTooShort {
            max_steps: settings.max_steps,
            horizon: settings.max_steps as f64 * request.ts,
            ts: request.ts,
            lower_bound: lb + prefix_steps,
        };
    }
    match prober.one(max_steps) {
        Ok(Feasibility::Infeasible { violation, .. }) => {
            no_feasible_horizon(settings, request.ts, violation, prober.lp_solves())
        }
        Ok(Feasibility::Feasible { .. }) => PlanError::BoundContradicted {
            kf: max_steps,
            lower_bound: lb,
        },
        Err(SearchError::Plan(e)) => e,
        Err(SearchError::Exhausted(v)) => {
            no_feasible_horizon(settings, request.ts, v, prober.lp_solves())
        }
    }
}

/// `kf*`, its jerk and how `kf* − 1` is known infeasible: the first
/// certified horizon within the step gap, else the search.
fn decide(
    prober: &mut Prober,
    lb: usize,
    g: usize,
    max_steps: usize,
) -> Result<(usize, Vec<f64>, Minimality), PlanError> {
    let settings = prober.settings;
    let gap = match settings.method {
        Method::Certified => settings.step_gap,
        Method::Lp => 0,
    };
    if gap > 0 {
        if let Some((kf, jerk)) = prober.within_gap(lb, gap, max_steps) {
            let minimality = if kf == lb {
                Minimality::BelowLowerBound
            } else {
                Minimality::WithinGap
            };
            return Ok((kf, jerk, minimality));
        }
    }
    search(prober, lb, g, max_steps).map_err(|e| match e {
        SearchError::Plan(e) => e,
        SearchError::Exhausted(violation) => {
            no_feasible_horizon(settings, prober.problem.ts, violation, prober.lp_solves())
        }
    })
}

/// The search's first guess and where it came from.
fn first_guess(
    request: &PlanRequest,
    continuous_time: Option<f64>,
    lb: usize,
) -> (usize, GuessSource) {
    match (request.kf_hint, continuous_time) {
        (Some(h), _) => (h, GuessSource::Hint),
        (None, Some(t)) => (
            ((t / request.ts) - 1e-9).ceil().max(0.0) as usize,
            GuessSource::ContinuousTime,
        ),
        (None, None) => (lb, GuessSource::LowerBound),
    }
}

/// The constraint a least-violation plan gives up.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GivenUp {
    /// A velocity bound at some sample.
    Velocity,
    /// An acceleration bound at some sample.
    Acceleration,
    /// The goal's position.
    GoalPosition,
    /// The goal's velocity.
    GoalVelocity,
    /// The goal's acceleration.
    GoalAcceleration,
}

impl GivenUp {
    /// The name used in messages and recordings.
    pub fn name(self) -> &'static str {
        match self {
            GivenUp::Velocity => "velocity",
            GivenUp::Acceleration => "acceleration",
            GivenUp::GoalPosition => "goal position",
            GivenUp::GoalVelocity => "goal velocity",
            GivenUp::GoalAcceleration => "goal acceleration",
        }
    }

    /// The unit of the amount given up.
    pub fn unit(self) -> &'static str {
        match self {
            GivenUp::Velocity | GivenUp::GoalVelocity => "m/s",
            GivenUp::Acceleration | GivenUp::GoalAcceleration => "m/s²",
            GivenUp::GoalPosition => "m",
        }
    }
}

/// What a least-violation plan gives up, and by how much.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Degradation {
    /// The constraint with the largest violation.
    pub constraint: GivenUp,
    /// Its violation, in the constraint's unit.
    pub amount: f64,
    /// The worst violation over every constraint (the elastic optimum's
    /// verified figure), SI units.
    pub violation: f64,
}

/// Horizons a least-violation plan tries, as multiples of the first guess.
const LEAST_VIOLATION_HORIZONS: [usize; 2] = [1, 2];
/// A longer horizon replaces a shorter one only when it lowers the
/// violation below this share of the shorter one's.
const LONGER_HORIZON_GAIN: f64 = 0.5;

/// [`plan`], and when no horizon meets every limit
/// ([`PlanError::NoFeasibleHorizon`]), the plan of least violation instead.
/// The elastic LP runs at the first guess (at least the time the velocity
/// and acceleration change into the goal's takes), or at twice it when that
/// halves the violation, with the goal position's slack weighted by
/// [`GOAL_WEIGHT`], so that the goal's position is given up before a limit.
/// When the goal position is what it gives up, the result is the
/// minimum-time plan to where that sequence stops — every limit met, the
/// goal missed by the amount reported; otherwise the elastic sequence
/// itself, with the constraint it violates most. Its [`Plan::degradation`] says which constraint it gives up and by
/// how much. Every other error stays an error.
pub fn plan_least_violation(
    request: &PlanRequest,
    settings: &PlannerSettings,
) -> Result<Plan, PlanError> {
    match plan(request, settings) {
        Err(PlanError::NoFeasibleHorizon { .. }) => least_violation(request, settings),
        other => other,
    }
}

fn least_violation(request: &PlanRequest, settings: &PlannerSettings) -> Result<Plan, PlanError> {
    let prepared = prepare(request, settings)?;
    let problem = SampledProblem {
        goal_weight: GOAL_WEIGHT,
        ..sampled_problem(prepared.start, request, &prepared.limits)
    };
    let lb = lower_bound(&problem, settings.tolerance).max(1);
    let continuous_time = min_time(prepared.start, request.goal, &prepared.limits);
    let (guess, guess_source) = first_guess(request, continuous_time, lb);
    // Long enough at least to change the velocity and acceleration into
    // the goal's, wherever that leaves the position.
    let transition =
        velocity_change_steps(prepared.start, request.goal, &prepared.limits, request.ts);
    let guess = guess.max(transition).clamp(lb, settings.max_steps.max(lb));
    let mut probes = Vec::new();
    let mut best: Option<(f64, usize, Vec<f64>)> = None;
    for factor in LEAST_VIOLATION_HORIZONS {
        let kf = guess * factor;
        let (verdict, probe) = test_horizon(
            &problem,
            kf,
            settings.formulation,
            settings.tolerance,
            settings.max_solver_iterations,
        )?;
        probes.push(probe);
        let (violation, jerk) = match verdict {
            Feasibility::Feasible { jerk, violation }
            | Feasibility::Infeasible { violation, jerk } => (violation, jerk),
        };
        if jerk.len() == kf
            && best
                .as_ref()
                .is_none_or(|b| violation < LONGER_HORIZON_GAIN * b.0)
        {
            best = Some((violation, kf, jerk));
        }
    }
    let Some((violation, kf, jerk)) = best else {
        return Err(no_feasible_horizon(
            settings,
            request.ts,
            f64::INFINITY,
            probes.len(),
        ));
    };
    let (constraint, amount) = given_up(&problem, &jerk);
    if constraint == GivenUp::GoalPosition {
        if let Some(p) = to_reachable_goal(request, settings, &problem, &jerk) {
            return Ok(p);
        }
    }
    let stats = SearchStats {
        probes,
        lower_bound: lb,
        first_guess: guess,
        guess_source,
        continuous_time,
        minimality: Minimality::Tested,
        smoothing: None,
    };
    let mut plan = prepared.assemble(request, jerk, kf, stats);
    plan.degradation = Some(Degradation {
        constraint,
        amount,
        violation,
    });
    Ok(plan)
}

/// Tries of [`to_reachable_goal`], each a step further past the stop.
const REACHABLE_TRIES: usize = 4;

/// When only the goal's position is out of reach: the minimum-time plan
/// to the nearest position where the goal's velocity and acceleration can
/// be met within every limit — the end of the time-optimal change of
/// `(v, a)` into the goal's, moved a little further (a sample's travel at
/// a time) if the sampled plan needs it; `None` if none is found.
fn to_reachable_goal(
    request: &PlanRequest,
    settings: &PlannerSettings,
    problem: &SampledProblem,
    jerk: &[f64],
) -> Option<Plan> {
    let start = problem.start;
    let limits = Limits {
        v_min: problem.v_lo,
        v_max: problem.v_hi,
        a_min: problem.a_lo,
        a_max: problem.a_hi,
        j_max: problem.j_max,
    };
    let phases = super::continuous::velocity_transition(
        (start.v, start.a.clamp(limits.a_min, limits.a_max)),
        (request.goal.v, request.goal.a),
        limits.a_min,
        limits.a_max,
        limits.j_max,
    );
    let (stop, _, _) = super::continuous::run_phases(start, &phases);
    let elastic_end = jerk
        .iter()
        .fold(start, |x, &j| super::dynamics::integrate(x, j, problem.ts));
    let past = (elastic_end.s - request.goal.s).signum();
    let step = (start.v.abs() * problem.ts).max(1e-3) * past;
    (0..REACHABLE_TRIES).find_map(|k| {
        let s = stop.s + k as f64 * step;
        let reachable = PlanRequest {
            goal: State::new(s, request.goal.v, request.goal.a),
            kf_hint: Some(jerk.len()),
            ..*request
        };
        let mut p = plan(&reachable, settings).ok()?;
        let amount = (s - request.goal.s).abs();
        p.degradation = Some(Degradation {
            constraint: GivenUp::GoalPosition,
            amount,
            violation: amount,
        });
        Some(p)
    })
}

/// Steps of the time-optimal change of `(v, a)` from `start` into the
/// goal's, position left free.
fn velocity_change_steps(start: State, goal: State, limits: &Limits, ts: f64) -> usize {
    let a0 = start.a.clamp(limits.a_min, limits.a_max);
    let a1 = goal.a.clamp(limits.a_min, limits.a_max);
    let phases = super::continuous::velocity_transition(
        (start.v, a0),
        (goal.v, a1),
        limits.a_min,
        limits.a_max,
        limits.j_max,
    );
    let t: f64 = phases.iter().map(|p| p.0.max(0.0)).sum();
    (t / ts).ceil() as usize
}

/// The constraint `jerk` violates most from the problem's start, and by
/// how much.
fn given_up(problem: &SampledProblem, jerk: &[f64]) -> (GivenUp, f64) {
    let mut x = problem.start;
    let (mut v_excess, mut a_excess) = (0.0_f64, 0.0_f64);
    let kf = jerk.len();
    for (k, &j) in jerk.iter().enumerate() {
        x = super::dynamics::integrate(x, j, problem.ts);
        if k + 1 < kf {
            v_excess = v_excess.max(x.v - problem.v_hi).max(problem.v_lo - x.v);
            a_excess = a_excess.max(x.a - problem.a_hi).max(problem.a_lo - x.a);
        }
    }
    let goal = problem.goal;
    [
        (GivenUp::Velocity, v_excess),
        (GivenUp::Acceleration, a_excess),
        (GivenUp::GoalPosition, (x.s - goal.s).abs()),
        (GivenUp::GoalVelocity, (x.v - goal.v).abs()),
        (GivenUp::GoalAcceleration, (x.a - goal.a).abs()),
    ]
    .into_iter()
    .max_by(|a, b| a.1.total_cmp(&b.1))
    .unwrap_or((GivenUp::GoalPosition, 0.0))
}
