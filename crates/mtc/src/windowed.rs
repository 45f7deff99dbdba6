//! A leg under a cap that varies within it: `v_k ≤ cap(s_k)` at every
//! sample, with the sample's arc length `s_k` a decision variable.
//!
//! # The method: a sequential LP in arc-length windows
//! `v_k ≤ cap(s_k)` is not linear in the jerks, because `s_k` is not known
//! before the plan is. Given a *reference* arc length `ŝ_k` per sample, the
//! LP holds `s_k` within the window `[ŝ_k − δ, ŝ_k + δ]` and `v_k` below the
//! cap's lowest value over that window. That is linear, and any solution
//! meets `v_k ≤ cap(s_k)`, since its `s_k` lies in its window. The LP is
//! the sparse form of [`lp`](super::lp) with the positions as variables
//! too, so each row touches two neighbouring samples and a solve costs
//! `O(kf)`; like the feasibility test, it is elastic (every bound relaxed
//! by one slack that is minimized), so it always has an answer.
//!
//! A horizon of `kf` steps takes as reference a plan that meets the caps,
//! compressed in time to `kf` steps. An answer that is not feasible but
//! within [`RECENTRE_BELOW`] of it becomes the next reference with a
//! narrower window ([`WINDOWS`]), so that the windows follow the solution
//! and the cap they impose approaches the cap at the solution's own
//! samples. A horizon is feasible when a
//! jerk sequence, simulated exactly, meets every limit, the goal and
//! `cap(s_k)` itself at every sample (not the windows) within the
//! tolerance. The search starts from a plan that already meets the caps
//! (the seed: the legs of constant cap that the new leg replaces) and
//! lowers `kf`, by doubling jumps while the horizons are feasible and then
//! by bisection, each horizon's reference compressed from the best plan so
//! far.
//!
//! # What it guarantees
//! - **Caps**: every sample of the plan meets `v_k ≤ cap(s_k) − j_max
//!   Ts²/8` (the tightening that keeps the velocity between samples under
//!   the sample's bound) and every other limit, by exact simulation.
//! - **Never slower than the seed**: the seed is the fallback.
//! - **Minimum time, in this sense**: `kf*` is feasible and `kf* − 1` is not
//!   in any of the windows tried around the `kf*` plan compressed to `kf* −
//!   1` steps ([`Minimality::Windowed`]): a local minimum over plans near
//!   the best one, not a global one, since the windows exclude plans that
//!   pass a sample elsewhere. `kf* − 1` below the continuous-time minimum
//!   under the highest cap is proved infeasible.

use clarabel::solver::SolverStatus;

use super::continuous::min_time;
use super::lp::{
    assemble, polish_terminal, push_elastic_pair, violation, Attempt, JerkLayout, LpProbe, Rows,
    SampledProblem,
};
use super::outside_limits::proposition1;
use super::planner::{GuessSource, Minimality, Plan, SearchStats};
use super::{CapProfile, Limits, PlanRequest, PlannerSettings, Trajectory};

/// Half-widths of the arc-length windows of one horizon's LPs, m: each LP
/// recentres the next on its answer.
pub const WINDOWS: [f64; 2] = [0.06, 0.02];

/// Largest violation (SI units) of a horizon's LP whose answer recentres
/// the next window: a larger one is far from feasible, not held back by
/// its window.
pub const RECENTRE_BELOW: f64 = 1e-3;

/// The windowed problem of one horizon: the sampled bounds of `base`
/// (its `v_hi` the highest cap), and per interior sample `k = 1 .. kf − 1`
/// the window `(s_lo, s_hi)` (m) and the velocity bound in it (m/s).
struct Windows {
    base: SampledProblem,
    bounds: Vec<(f64, f64, f64)>,
}

/// What one horizon's LPs found.
struct Probe {
    /// The verified plan, when the horizon is feasible.
    feasible: Option<Trajectory>,
    /// Its LP solves.
    probes: Vec<LpProbe>,
}

/// The cap a plan's samples must meet at `s` (m/s): `caps` and the request's
/// `v_max`, tightened for the velocity between samples.
fn sample_cap(caps: &CapProfile, s: f64, v_max: f64, shrink: f64) -> f64 {
    caps.at(s).min(v_max) - shrink
}

/// The worst violation of `trajectory` (simulated from `base.start`):
/// every limit and the goal of `base`, and `cap(s_k)` at every interior
/// sample.
fn cap_violation(
    base: &SampledProblem,
    caps: &CapProfile,
    trajectory: &Trajectory,
    shrink: f64,
) -> f64 {
    let states = trajectory.states();
    let interior = &states[1..states.len().saturating_sub(1).max(1)];
    let v_max = base.v_hi + shrink;
    interior
        .iter()
        .map(|x| x.v - sample_cap(caps, x.s, v_max, shrink))
        .fold(violation(base, trajectory.jerk()), f64::max)
}

impl Windows {
    /// Windows of half-width `delta` around the reference `s_ref` (its
    /// samples `0 ..= kf`).
    fn around(
        base: SampledProblem,
        caps: &CapProfile,
        s_ref: &[f64],
        delta: f64,
        shrink: f64,
    ) -> Self {
        let kf = s_ref.len() - 1;
        let bounds = (1..kf)
            .map(|k| {
                let (lo, hi) = (s_ref[k] - delta, s_ref[k] + delta);
                let cap = caps.lowest(lo, hi).min(base.v_hi + shrink) - shrink;
                (lo, hi, cap.max(base.v_lo))
            })
            .collect();
        Windows { base, bounds }
    }

    /// The elastic LP: `z = [v1, a1, s1, …, v_kf, a_kf, s_kf, t]`.
    fn lp(&self) -> super::lp::ElasticLp {
        let p = &self.base;
        let kf = self.bounds.len() + 1;
        let (ts, t2) = (p.ts, p.ts * p.ts);
        let (v, a, s) = (
            |k: usize| 3 * (k - 1),
            |k: usize| 3 * (k - 1) + 1,
            |k: usize| 3 * (k - 1) + 2,
        );
        let t = 3 * kf;
        let x0 = p.start;
        let mut eq = Rows::with_capacity(10 * kf, 2 * kf);
        for k in 0..kf {
            // v(k+1) = v(k) + Ts (a(k) + a(k+1))/2 and
            // s(k+1) = s(k) + Ts v(k) + Ts² (2 a(k) + a(k+1))/6: the exact
            // zero-order-hold update with u = (a(k+1) − a(k))/Ts.
            if k == 0 {
                eq.push(&[(v(1), 1.0), (a(1), -ts / 2.0)], x0.v + ts / 2.0 * x0.a);
                let rhs = x0.s + ts * x0.v + t2 / 3.0 * x0.a;
                eq.push(&[(s(1), 1.0), (a(1), -t2 / 6.0)], rhs);
            } else {
                let dv = [
                    (v(k + 1), 1.0),
                    (v(k), -1.0),
                    (a(k), -ts / 2.0),
                    (a(k + 1), -ts / 2.0),
                ];
                eq.push(&dv, 0.0);
                let ds = [
                    (s(k + 1), 1.0),
                    (s(k), -1.0),
                    (v(k), -ts),
                    (a(k), -t2 / 3.0),
                    (a(k + 1), -t2 / 6.0),
                ];
                eq.push(&ds, 0.0);
            }
        }
        let mut ineq = Rows::with_capacity(20 * kf, 10 * kf);
        let du = p.j_max * ts;
        ineq.push(&[(a(1), 1.0)], du + x0.a);
        ineq.push(&[(a(1), -1.0)], du - x0.a);
        for k in 1..kf {
            ineq.push(&[(a(k + 1), 1.0), (a(k), -1.0)], du);
            ineq.push(&[(a(k + 1), -1.0), (a(k), 1.0)], du);
        }
        for (k, &(lo, hi, cap)) in (1..kf).zip(&self.bounds) {
            push_elastic_pair(&mut ineq, &[(v(k), 1.0)], 0.0, p.v_lo, cap, t);
            push_elastic_pair(&mut ineq, &[(a(k), 1.0)], 0.0, p.a_lo, p.a_hi, t);
            push_elastic_pair(&mut ineq, &[(s(k), 1.0)], 0.0, lo, hi, t);
        }
        let goal = p.goal;
        push_elastic_pair(&mut ineq, &[(s(kf), 1.0)], 0.0, goal.s, goal.s, t);
        push_elastic_pair(&mut ineq, &[(v(kf), 1.0)], 0.0, goal.v, goal.v, t);
        push_elastic_pair(&mut ineq, &[(a(kf), 1.0)], 0.0, goal.a, goal.a, t);
        ineq.push(&[(t, -1.0)], 0.0);
        let layout = JerkLayout::FromAcceleration {
            a0: x0.a,
            ts,
            stride: 3,
        };
        assemble(eq, ineq, t + 1, t, layout, kf)
    }
}

/// The search's fixed inputs.
struct Search<'a> {
    base: SampledProblem,
    caps: &'a CapProfile,
    shrink: f64,
    tolerance: f64,
    max_iterations: u32,
    /// The limits with `v_max` the highest cap.
    bound_limits: Limits,
    /// The continuous-time minimum under them, s.
    continuous: Option<f64>,
    /// The largest horizon that lower bound proves infeasible, steps.
    lower: usize,
}

impl Search<'_> {
    /// The search of `request` under `caps` (its `v_max` bounding them),
    /// with the continuous-time lower bound under the highest cap.
    fn of<'a>(
        request: &PlanRequest,
        caps: &'a CapProfile,
        settings: &PlannerSettings,
    ) -> Search<'a> {
        let limits = request.limits;
        let shrink = limits.j_max * request.ts * request.ts / 8.0;
        let highest = caps
            .highest(request.start.s, request.goal.s)
            .min(limits.v_max);
        let bound_limits = Limits {
            v_max: highest,
            ..limits
        };
        let continuous = min_time(request.start, request.goal, &bound_limits);
        // Every horizon shorter than the continuous-time minimum is infeasible.
        let lower = continuous.map_or(0, |t| ((t / request.ts).ceil() as usize).saturating_sub(1));
        Search {
            base: SampledProblem {
                start: request.start,
                goal: request.goal,
                v_lo: limits.v_min,
                v_hi: highest - shrink,
                a_lo: limits.a_min,
                a_hi: limits.a_max,
                j_max: limits.j_max,
                ts: request.ts,
                goal_weight: 1.0,
            },
            caps,
            shrink,
            tolerance: settings.tolerance,
            max_iterations: settings.max_solver_iterations,
            bound_limits,
            continuous,
            lower,
        }
    }

    /// Tests horizon `kf` in windows around `s_ref` (m, samples `0 ..= kf`).
    fn probe(&self, kf: usize, mut s_ref: Vec<f64>) -> Probe {
        let ts = self.base.ts;
        let mut probes = Vec::with_capacity(WINDOWS.len());
        for delta in WINDOWS {
            let lp = Windows::around(self.base, self.caps, &s_ref, delta, self.shrink).lp();
            let solved = lp.solve(Attempt::Lean, self.max_iterations);
            let usable = !matches!(solved.status, SolverStatus::NumericalError)
                && solved.x.iter().all(|x| x.is_finite());
            let mut probe = solved.probe(kf);
            if !usable {
                probes.push(probe);
                break;
            }
            let jerk = polish_terminal(&self.base, lp.jerk_of(&solved.x, self.base.j_max));
            let trajectory = Trajectory::from_jerk(self.base.start, jerk, ts);
            probe.violation = cap_violation(&self.base, self.caps, &trajectory, self.shrink);
            probe.feasible = probe.violation <= self.tolerance;
            let (feasible, violation) = (probe.feasible, probe.violation);
            probes.push(probe);
            if feasible {
                return Probe {
                    feasible: Some(trajectory),
                    probes,
                };
            }
            if violation > RECENTRE_BELOW {
                break;
            }
            s_ref = trajectory.states().iter().map(|x| x.s).collect();
        }
        Probe {
            feasible: None,
            probes,
        }
    }

    /// Lowers the horizon from `best`: doubling jumps while feasible, then
    /// bisection. The plan of the shortest horizon found, its LP solves
    /// after `probes`.
    fn descend(&self, mut best: Trajectory, mut probes: Vec<LpProbe>) -> Plan {
        let mut jump = (best.steps() / 64).max(1);
        let mut below = self.lower;
        loop {
            let kf = best.steps().saturating_sub(jump);
            if kf <= self.lower {
                break;
            }
            let found = self.probe(kf, compressed(&best, kf));
            probes.extend(found.probes);
            match found.feasible {
                Some(t) => {
                    best = t;
                    jump *= 2;
                }
                None => {
                    below = kf;
                    break;
                }
            }
        }
        let best = self.bisect(best, below, &mut probes);
        let minimality = if below > self.lower {
            Minimality::Windowed
        } else {
            Minimality::BelowLowerBound
        };
        self.plan(best, minimality, probes)
    }

    /// The shortest feasible horizon above `below` (infeasible) found by
    /// bisection from `best` (feasible), its LP solves added to `probes`.
    fn bisect(
        &self,
        mut best: Trajectory,
        mut below: usize,
        probes: &mut Vec<LpProbe>,
    ) -> Trajectory {
        while best.steps() > below + 1 {
            let kf = (best.steps() + below) / 2;
            let found = self.probe(kf, compressed(&best, kf));
            probes.extend(found.probes);
            match found.feasible {
                Some(t) => best = t,
                None => below = kf,
            }
        }
        best
    }

    /// The plan of `best`.
    fn plan(&self, best: Trajectory, minimality: Minimality, probes: Vec<LpProbe>) -> Plan {
        let kf_star = best.steps();
        let first_guess = probes.first().map_or(kf_star, |p| p.kf);
        Plan {
            trajectory: best,
            kf_star,
            proposition1: proposition1(self.base.start, self.base.goal, &self.bound_limits),
            recovery: None,
            degradation: None,
            stats: SearchStats {
                probes,
                lower_bound: self.lower,
                first_guess,
                guess_source: GuessSource::Hint,
                continuous_time: self.continuous,
                minimality,
                smoothing: None,
            },
        }
    }
}

/// The arc lengths of `reference` compressed (or stretched) in time to
/// `kf` samples, m: samples `0 ..= kf`.
fn compressed(reference: &Trajectory, kf: usize) -> Vec<f64> {
    let dt = reference.duration() / kf as f64;
    (0..=kf)
        .map(|k| reference.evaluate(k as f64 * dt).0.s)
        .collect()
}

/// The fastest plan of `request` under `caps` that the sequential LP finds
/// from `seed`, a trajectory from the request's start to its goal that
/// meets the caps and every limit (see the module docs); `None` when it
/// finds none faster than the seed.
pub fn plan_windowed(
    request: &PlanRequest,
    caps: &CapProfile,
    seed: &Trajectory,
    settings: &PlannerSettings,
) -> Option<Plan> {
    let plan = Search::of(request, caps, settings).descend(seed.clone(), Vec::new());
    (plan.steps() < seed.steps()).then_some(plan)
}

/// Horizons a replan tries, as shares of the time the replaced plan had
/// left: the same arrival, then later ones.
pub const REPLAN_STRETCH: [f64; 5] = [1.0, 1.03, 1.06, 1.125, 1.25];

/// Replans a leg of varying cap from `request.start`: `reference(t)` (m) is
/// where the plan it replaces is `t` seconds after the start, `left` (s)
/// the time it has left to the goal. The horizons of [`REPLAN_STRETCH`]
/// are tried in windows around it stretched to each, and the first
/// feasible one is the plan ([`Minimality::NotSearched`]): not lowered to
/// the limits, so that the tracking has room. `None` when none is
/// feasible.
pub fn replan_windowed(
    request: &PlanRequest,
    caps: &CapProfile,
    reference: &dyn Fn(f64) -> f64,
    left: f64,
    settings: &PlannerSettings,
) -> Option<Plan> {
    let search = Search::of(request, caps, settings);
    let mut probes = Vec::new();
    for stretch in REPLAN_STRETCH {
        let kf = ((left * stretch / request.ts).round() as usize)
            .max(search.lower + 1)
            .max(1);
        let dt = left / kf as f64;
        let mut s_ref: Vec<f64> = (0..=kf).map(|k| reference(k as f64 * dt)).collect();
        s_ref[0] = request.start.s;
        let found = search.probe(kf, s_ref);
        probes.extend(found.probes);
        if let Some(plan) = found.feasible {
            return Some(search.plan(plan, Minimality::NotSearched, probes));
        }
    }
    None
}
