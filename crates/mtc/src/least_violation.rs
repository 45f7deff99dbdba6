//! The least-violation plan: where no horizon meets every limit, the
//! plan that gives up least, and what it gives up.

use serde::Serialize;

use super::continuous::min_time;
use super::lp::{test_horizon, Feasibility, SampledProblem, GOAL_WEIGHT};
use super::planner::{
    first_guess, lower_bound, no_feasible_horizon, plan, prepare, sampled_problem, Minimality,
    Plan, SearchStats,
};
use super::{Limits, PlanError, PlanRequest, PlannerSettings, State};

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

pub(crate) fn least_violation(
    request: &PlanRequest,
    settings: &PlannerSettings,
) -> Result<Plan, PlanError> {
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
