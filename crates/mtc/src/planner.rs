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

use super::continuous::min_time;
use super::lp::{smoothest, test_horizon, Feasibility, LpProbe, LpStatus, Proof, SampledProblem};
use super::outside_limits::{
    proposition1, recover, start_violations, Proposition1, Recovery, RecoveryBounds,
};
use super::trajectory::{Extremes, Trajectory};
use super::{Limits, Method, PlanError, PlanRequest, PlannerSettings, RecoveryPolicy, State};

pub use super::least_violation::{plan_least_violation, Degradation, GivenUp};
use super::search::{search, Prober, SearchError};
pub use super::validate::validate;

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

pub(crate) fn sampled_problem(
    start: State,
    request: &PlanRequest,
    limits: &Limits,
) -> SampledProblem {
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
pub(crate) fn lower_bound(p: &SampledProblem, tolerance: f64) -> usize {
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

pub(crate) fn no_feasible_horizon(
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

/// The start the search plans from: the request's, or the handover state
/// of a recovery from outside the limits.
pub(crate) struct Prepared {
    pub(crate) verdict: Proposition1,
    pub(crate) limits: Limits,
    pub(crate) recovery: Option<Recovery>,
    pub(crate) prefix: Option<Trajectory>,
    pub(crate) start: State,
}

pub(crate) fn prepare(
    request: &PlanRequest,
    settings: &PlannerSettings,
) -> Result<Prepared, PlanError> {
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
            let (trajectory, recovery) = recover(request.start, cause, &bounds, &request.limits);
            prepared.start = recovery.handover;
            prepared.prefix = Some(trajectory);
            prepared.recovery = Some(recovery);
            Ok(prepared)
        }
    }
}

impl Prepared {
    /// The plan of `jerk` from the prepared start, the recovery before it.
    pub(crate) fn assemble(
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
pub(crate) fn first_guess(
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
