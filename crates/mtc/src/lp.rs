//! One feasibility test: is there a jerk sequence of `kf` steps that meets
//! the sampled limits and lands on the goal? Equations (28)–(47) of the
//! paper, posed as an *elastic* LP solved with Clarabel.
//!
//! # Why elastic
//! Posed as a plain feasibility problem, an interior-point solver answers
//! near the boundary `kf ≈ kf*` with statuses such as `AlmostSolved`,
//! `AlmostPrimalInfeasible` or `MaxIterations`, and the bisection would
//! depend on which one it happens to get. Here every velocity, acceleration
//! and terminal constraint is relaxed by one common slack `t ≥ 0` (in the
//! constraint's SI unit) and `t` is minimized. That LP is always feasible
//! and bounded, so the solver converges to its optimum `t*`, the smallest
//! achievable worst violation. The verdict is then a property of the
//! problem, not of the solver run: the horizon is feasible when the
//! returned jerk sequence, clipped to the jerk bound and simulated exactly,
//! violates nothing by more than the tolerance.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use serde::Serialize;

use super::dynamics::{free_response, impulse_response, integrate};
use super::{Formulation, PlanError, State};

/// The sampled problem one LP sees: boundary states and the bounds that are
/// imposed at samples `k = 1 .. kf-1` (already tightened when the
/// continuous-time velocity limit is asked for).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SampledProblem {
    /// State at sample 0.
    pub start: State,
    /// Required state at sample `kf`.
    pub goal: State,
    /// Velocity bounds at samples, m/s.
    pub v_lo: f64,
    /// Upper velocity bound at samples, m/s.
    pub v_hi: f64,
    /// Acceleration bounds at samples, m/s².
    pub a_lo: f64,
    /// Upper acceleration bound at samples, m/s².
    pub a_hi: f64,
    /// Jerk bound, m/s³.
    pub j_max: f64,
    /// Sampling period, s.
    pub ts: f64,
    /// How many times the goal position's elastic slack may exceed the
    /// other constraints' when the problem is infeasible: 1 in the
    /// feasibility test; a least-violation plan sets [`GOAL_WEIGHT`] so that
    /// it gives up the goal's position before a limit or the goal's velocity
    /// and acceleration. A violation of the goal position counts divided by
    /// it.
    pub goal_weight: f64,
}

/// The goal-position weight of a least-violation plan: a millimetre past
/// the goal weighs as much as 10 µm/s over the velocity limit.
pub const GOAL_WEIGHT: f64 = 100.0;

/// The outcome of one feasibility test. Not an error: an infeasible horizon
/// is an ordinary answer.
#[derive(Clone, Debug, PartialEq)]
pub enum Feasibility {
    /// A verified jerk sequence (m/s³ per step) and its worst violation.
    Feasible {
        /// The jerk held over each step.
        jerk: Vec<f64>,
        /// Its worst sampled-limit or terminal violation (≤ tolerance).
        violation: f64,
    },
    /// No jerk sequence gets within the tolerance.
    Infeasible {
        /// The smallest worst violation the elastic LP found.
        violation: f64,
        /// The elastic LP's jerk sequence, clipped and polished: the least
        /// violation at this horizon (empty for `kf = 0`).
        jerk: Vec<f64>,
    },
}

impl Feasibility {
    /// Whether the horizon is feasible.
    pub fn is_feasible(&self) -> bool {
        matches!(self, Feasibility::Feasible { .. })
    }
    /// The worst violation: achieved (feasible) or smallest possible.
    pub fn violation(&self) -> f64 {
        match self {
            Feasibility::Feasible { violation, .. } | Feasibility::Infeasible { violation, .. } => {
                *violation
            }
        }
    }
}

/// What proved a horizon's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Proof {
    /// A constructed jerk sequence, verified by exact simulation
    /// ([`certificate`](super::certificate)): feasible, no LP.
    Certificate,
    /// The horizon lies below the rigorous lower bound: infeasible, no LP.
    LowerBound,
    /// The elastic LP.
    Lp,
}

/// How the LP of a probe ended: Clarabel's status, or no LP at all. JSON
/// and text use Clarabel's names (`"Solved"`, `"PrimalInfeasible"`, …) and
/// `"none"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum LpStatus {
    /// No LP was solved: a certificate or a bound decided the horizon.
    #[serde(rename = "none")]
    NotSolved,
    /// The solver did not run to an end.
    Unsolved,
    /// A solution.
    Solved,
    /// A certificate of primal infeasibility.
    PrimalInfeasible,
    /// A certificate of dual infeasibility.
    DualInfeasible,
    /// A solution at reduced accuracy.
    AlmostSolved,
    /// Primal infeasibility at reduced accuracy.
    AlmostPrimalInfeasible,
    /// Dual infeasibility at reduced accuracy.
    AlmostDualInfeasible,
    /// The iteration limit.
    MaxIterations,
    /// The time limit.
    MaxTime,
    /// A numerical error.
    NumericalError,
    /// No progress.
    InsufficientProgress,
    /// Stopped by a callback.
    CallbackTerminated,
}

impl From<SolverStatus> for LpStatus {
    fn from(status: SolverStatus) -> LpStatus {
        match status {
            SolverStatus::Unsolved => LpStatus::Unsolved,
            SolverStatus::Solved => LpStatus::Solved,
            SolverStatus::PrimalInfeasible => LpStatus::PrimalInfeasible,
            SolverStatus::DualInfeasible => LpStatus::DualInfeasible,
            SolverStatus::AlmostSolved => LpStatus::AlmostSolved,
            SolverStatus::AlmostPrimalInfeasible => LpStatus::AlmostPrimalInfeasible,
            SolverStatus::AlmostDualInfeasible => LpStatus::AlmostDualInfeasible,
            SolverStatus::MaxIterations => LpStatus::MaxIterations,
            SolverStatus::MaxTime => LpStatus::MaxTime,
            SolverStatus::NumericalError => LpStatus::NumericalError,
            SolverStatus::InsufficientProgress => LpStatus::InsufficientProgress,
            SolverStatus::CallbackTerminated => LpStatus::CallbackTerminated,
        }
    }
}

impl std::fmt::Display for LpStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LpStatus::NotSolved => f.pad("none"),
            other => f.pad(&format!("{other:?}")),
        }
    }
}

/// What one feasibility test did, for statistics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LpProbe {
    /// Horizon tested, steps.
    pub kf: usize,
    /// What decided it: [`Proof::Certificate`] or [`Proof::Lp`].
    pub by: Proof,
    /// The verdict.
    pub feasible: bool,
    /// Worst violation (achieved, or the elastic optimum), SI units.
    pub violation: f64,
    /// Interior-point iterations, over all attempts.
    pub iterations: u32,
    /// Clarabel's final status ([`LpStatus::NotSolved`] when no LP was
    /// needed).
    pub status: LpStatus,
    /// Whether the solve was retried with more conservative settings.
    pub retried: bool,
}

/// Tests horizon `kf`: `Ok((verdict, statistics))`, or an error when the
/// solver produced nothing usable even on a retry.
pub fn test_horizon(
    problem: &SampledProblem,
    kf: usize,
    formulation: Formulation,
    tolerance: f64,
    max_iterations: u32,
) -> Result<(Feasibility, LpProbe), PlanError> {
    if kf == 0 {
        return Ok(empty_horizon(problem, tolerance));
    }
    let lp = match formulation {
        Formulation::Sparse => build_sparse(problem, kf),
        Formulation::Dense => build_dense(problem, kf),
    };
    let mut iterations = 0;
    let mut retried = false;
    let mut last_status = SolverStatus::Unsolved;
    for attempt in [Attempt::First, Attempt::Retry] {
        let solved = lp.solve(attempt, max_iterations);
        iterations += solved.iterations;
        last_status = solved.status;
        let trusted = matches!(
            solved.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        );
        if solved.x.iter().any(|x| !x.is_finite()) {
            retried = true;
            continue;
        }
        let jerk: Vec<f64> = lp.jerk_of(&solved.x, problem.j_max);
        let jerk = polish_terminal(problem, jerk);
        let violation = violation(problem, &jerk);
        let verdict = if violation <= tolerance {
            Some(Feasibility::Feasible { jerk, violation })
        } else if trusted {
            // The elastic optimum bounds every other jerk sequence's violation
            // from below; the verified one can only be worse.
            // When t* is within the tolerance but the verified sequence is
            // not, the verified figure is reported so that it stays above it.
            let violation = if solved.objective > tolerance {
                solved.objective
            } else {
                violation
            };
            Some(Feasibility::Infeasible { violation, jerk })
        } else {
            None
        };
        if let Some(verdict) = verdict {
            let probe = LpProbe {
                kf,
                by: Proof::Lp,
                feasible: verdict.is_feasible(),
                violation: verdict.violation(),
                iterations,
                status: solved.status.into(),
                retried,
            };
            return Ok((verdict, probe));
        }
        retried = true;
    }
    Err(PlanError::Solver {
        kf,
        status: last_status.into(),
    })
}

/// Horizon 0: feasible when the start already is the goal.
fn empty_horizon(problem: &SampledProblem, tolerance: f64) -> (Feasibility, LpProbe) {
    let violation = terminal_error(problem.start, problem.goal);
    let verdict = if violation <= tolerance {
        Feasibility::Feasible {
            jerk: Vec::new(),
            violation,
        }
    } else {
        Feasibility::Infeasible {
            violation,
            jerk: Vec::new(),
        }
    };
    let probe = LpProbe {
        kf: 0,
        by: Proof::Lp,
        feasible: verdict.is_feasible(),
        violation,
        iterations: 0,
        status: LpStatus::NotSolved,
        retried: false,
    };
    (verdict, probe)
}

/// Largest absolute difference of the three state components.
fn terminal_error(x: State, goal: State) -> f64 {
    (x.s - goal.s)
        .abs()
        .max((x.v - goal.v).abs())
        .max((x.a - goal.a).abs())
}

/// Simulates `jerk` exactly and returns its worst violation of the sampled
/// bounds (samples `1 .. kf-1`) and of the terminal state.
pub fn violation(problem: &SampledProblem, jerk: &[f64]) -> f64 {
    let Some((&last, inner)) = jerk.split_last() else {
        return terminal_violation(problem, problem.start);
    };
    // Extremes first, bounds after: `max(x) − c = max(x − c)` exactly
    // (rounding is monotone), and five independent running extremes keep
    // the loop from waiting on one chain of comparisons.
    let mut x = problem.start;
    let (mut v_top, mut v_bottom) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut a_top, mut a_bottom) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut j_top = last.abs();
    for &j in inner {
        j_top = j_top.max(j.abs());
        x = integrate(x, j, problem.ts);
        v_top = v_top.max(x.v);
        v_bottom = v_bottom.min(x.v);
        a_top = a_top.max(x.a);
        a_bottom = a_bottom.min(x.a);
    }
    let x = integrate(x, last, problem.ts);
    // A NaN jerk would drop out of every `max`; it reaches the end state.
    if !(x.s.is_finite() && x.v.is_finite() && x.a.is_finite()) {
        return f64::INFINITY;
    }
    (j_top - problem.j_max)
        .max(v_top - problem.v_hi)
        .max(problem.v_lo - v_bottom)
        .max(a_top - problem.a_hi)
        .max(problem.a_lo - a_bottom)
        .max(0.0)
        .max(terminal_violation(problem, x))
}

/// How far the end state `x` misses the goal (the position weighted by
/// [`SampledProblem::goal_weight`]).
fn terminal_violation(problem: &SampledProblem, x: State) -> f64 {
    let goal = problem.goal;
    ((x.s - goal.s).abs() / problem.goal_weight)
        .max((x.v - goal.v).abs())
        .max((x.a - goal.a).abs())
}

/// The interior-point result lands on the goal only to the solver's
/// accuracy, which for a long horizon is a relative 1e-8 of a large
/// position. A minimum-norm correction of the jerks that are not at their
/// bound removes that residual; it is kept only when it lowers the violation.
pub(super) fn polish_terminal(problem: &SampledProblem, mut jerk: Vec<f64>) -> Vec<f64> {
    let kf = jerk.len();
    let mut best = violation(problem, &jerk);
    for _ in 0..2 {
        let mut x = problem.start;
        for &j in &jerk {
            x = integrate(x, j, problem.ts);
        }
        let residual = [
            problem.goal.s - x.s,
            problem.goal.v - x.v,
            problem.goal.a - x.a,
        ];
        // Rows of G scaled to unit size so the 3x3 system is well conditioned.
        let g_end = impulse_response(kf - 1, problem.ts);
        let scale = [1.0 / g_end[0], 1.0 / g_end[1], 1.0 / g_end[2]];
        let mut normal = [[0.0; 3]; 3];
        let free: Vec<bool> = jerk
            .iter()
            .map(|j| j.abs() < problem.j_max * (1.0 - 1e-9))
            .collect();
        for (i, &is_free) in free.iter().enumerate() {
            if !is_free {
                continue;
            }
            let g = impulse_response(kf - 1 - i, problem.ts);
            let g = [g[0] * scale[0], g[1] * scale[1], g[2] * scale[2]];
            for r in 0..3 {
                for c in 0..3 {
                    normal[r][c] += g[r] * g[c];
                }
            }
        }
        let rhs = [
            residual[0] * scale[0],
            residual[1] * scale[1],
            residual[2] * scale[2],
        ];
        let Some(lambda) = solve3(normal, rhs) else {
            break;
        };
        let mut candidate = jerk.clone();
        for (i, u) in candidate.iter_mut().enumerate() {
            if !free[i] {
                continue;
            }
            let g = impulse_response(kf - 1 - i, problem.ts);
            let du = (g[0] * scale[0]) * lambda[0]
                + (g[1] * scale[1]) * lambda[1]
                + (g[2] * scale[2]) * lambda[2];
            *u = (*u + du).clamp(-problem.j_max, problem.j_max);
        }
        let v = violation(problem, &candidate);
        if v < best {
            best = v;
            jerk = candidate;
        } else {
            break;
        }
    }
    jerk
}

/// Solves a 3x3 system by Gaussian elimination with partial pivoting;
/// `None` when it is (numerically) singular.
fn solve3(mut m: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    let norm = m.iter().flatten().fold(0.0f64, |acc, x| acc.max(x.abs()));
    if norm == 0.0 {
        return None;
    }
    for col in 0..3 {
        let pivot = (col..3).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[pivot][col].abs() < 1e-13 * norm {
            return None;
        }
        m.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..3 {
            let f = m[row][col] / m[col][col];
            let pivot_row = m[col];
            for (value, p) in m[row].iter_mut().zip(pivot_row).skip(col) {
                *value -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let mut acc = b[row];
        for c in row + 1..3 {
            acc -= m[row][c] * x[c];
        }
        x[row] = acc / m[row][row];
    }
    Some(x)
}

/// An LP in Clarabel's form: minimize `t` subject to `A z + s = b`,
/// `s ∈ {0}^n_eq × R+^n_ineq`.
pub(super) struct ElasticLp {
    a: CscMatrix<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
    n_eq: usize,
    n_ineq: usize,
    /// How to read the jerks out of a solution.
    jerk: JerkLayout,
    kf: usize,
}

/// Where the jerks are in the solution vector.
#[derive(Clone, Copy)]
pub(super) enum JerkLayout {
    /// `z[k]` is the jerk of step `k`.
    Direct,
    /// `z[stride (k-1) + 1]` is `a(k)`; the jerk is its difference
    /// quotient.
    FromAcceleration { a0: f64, ts: f64, stride: usize },
}

pub(super) struct Solved {
    pub(super) x: Vec<f64>,
    pub(super) status: SolverStatus,
    pub(super) objective: f64,
    pub(super) iterations: u32,
}

impl Solved {
    /// The probe of this solve at horizon `kf`, before its answer is
    /// verified: not feasible, an infinite violation.
    pub(super) fn probe(&self, kf: usize) -> LpProbe {
        LpProbe {
            kf,
            by: Proof::Lp,
            feasible: false,
            violation: f64::INFINITY,
            iterations: self.iterations,
            status: self.status.into(),
            retried: false,
        }
    }
}

impl ElasticLp {
    pub(super) fn solve(&self, attempt: Attempt, max_iterations: u32) -> Solved {
        let n = self.q.len();
        let p = CscMatrix::<f64>::zeros((n, n));
        let mut builder = DefaultSettingsBuilder::<f64>::default();
        builder.verbose(false).max_iter(max_iterations);
        match attempt {
            Attempt::First => {}
            // The retry trades speed for robustness.
            Attempt::Retry => {
                builder
                    .max_iter(max_iterations.saturating_mul(3))
                    .equilibrate_max_iter(50)
                    .static_regularization_constant(1e-7)
                    .iterative_refinement_max_iter(50);
            }
            Attempt::Lean => {
                builder.iterative_refinement_max_iter(LEAN_REFINEMENT);
            }
        }
        let settings = builder.build().expect("static solver settings are valid");
        let cones = [
            SupportedConeT::ZeroConeT(self.n_eq),
            SupportedConeT::NonnegativeConeT(self.n_ineq),
        ];
        let cones: Vec<_> = cones
            .into_iter()
            .filter(|c| match c {
                SupportedConeT::ZeroConeT(n) | SupportedConeT::NonnegativeConeT(n) => *n > 0,
                _ => true,
            })
            .collect();
        match DefaultSolver::new(&p, &self.q, &self.a, &self.b, &cones, settings) {
            Ok(mut solver) => {
                solver.solve();
                let sol = &solver.solution;
                Solved {
                    x: sol.x.clone(),
                    status: sol.status,
                    objective: sol.obj_val,
                    iterations: sol.iterations,
                }
            }
            Err(_) => Solved {
                x: vec![f64::NAN; n],
                status: SolverStatus::NumericalError,
                objective: f64::NAN,
                iterations: 0,
            },
        }
    }

    pub(super) fn jerk_of(&self, x: &[f64], j_max: f64) -> Vec<f64> {
        match self.jerk {
            JerkLayout::Direct => (0..self.kf).map(|k| x[k].clamp(-j_max, j_max)).collect(),
            JerkLayout::FromAcceleration { a0, ts, stride } => {
                // Integrate the clipped jerks so the rounding of one step is
                // not carried into the next.
                let mut a = a0;
                (1..=self.kf)
                    .map(|k| {
                        let u = ((x[stride * (k - 1) + 1] - a) / ts).clamp(-j_max, j_max);
                        a += u * ts;
                        u
                    })
                    .collect()
            }
        }
    }
}

/// How [`ElasticLp::solve`] sets Clarabel up.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Attempt {
    /// Clarabel's defaults.
    First,
    /// More iterations, equilibration, regularization and refinement:
    /// slower, for a first attempt that gave nothing usable.
    Retry,
    /// Fewer refinement steps of each linear solve: the windowed LPs,
    /// whose answers are verified exactly and only steer the search.
    Lean,
}

/// Iterative-refinement steps of an [`Attempt::Lean`] solve (Clarabel's
/// default: 10).
const LEAN_REFINEMENT: u32 = 0;

/// Accumulates triplets row by row.
pub(super) struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    pub(super) fn with_capacity(nnz: usize, rows: usize) -> Self {
        Self {
            i: Vec::with_capacity(nnz),
            j: Vec::with_capacity(nnz),
            v: Vec::with_capacity(nnz),
            b: Vec::with_capacity(rows),
        }
    }
    /// Adds the row `sum(coef * z[col]) (=|<=) rhs`.
    pub(super) fn push(&mut self, entries: &[(usize, f64)], rhs: f64) {
        let row = self.b.len();
        for &(col, coef) in entries {
            if coef != 0.0 {
                self.i.push(row);
                self.j.push(col);
                self.v.push(coef);
            }
        }
        self.b.push(rhs);
    }
    fn len(&self) -> usize {
        self.b.len()
    }
}

/// Pushes the elastic pair `lo - t <= expr <= hi + t`, where `expr` is
/// `sum(coef * z) + offset`.
pub(super) fn push_elastic_pair(
    rows: &mut Rows,
    expr: &[(usize, f64)],
    offset: f64,
    lo: f64,
    hi: f64,
    t: usize,
) {
    push_weighted_pair(rows, expr, offset, (lo, hi), (t, 1.0));
}

/// [`push_elastic_pair`] with the slack `t` scaled by `weight`:
/// `lo − weight·t ≤ expr + offset ≤ hi + weight·t`.
fn push_weighted_pair(
    rows: &mut Rows,
    expr: &[(usize, f64)],
    offset: f64,
    (lo, hi): (f64, f64),
    (t, weight): (usize, f64),
) {
    let mut upper: Vec<(usize, f64)> = expr.to_vec();
    upper.push((t, -weight));
    rows.push(&upper, hi - offset);
    let mut lower: Vec<(usize, f64)> = expr.iter().map(|&(c, v)| (c, -v)).collect();
    lower.push((t, -weight));
    rows.push(&lower, offset - lo);
}

/// Velocities and accelerations at samples as variables:
/// `z = [v1, a1, v2, a2, …, v_kf, a_kf, t]`.
///
/// The jerk is eliminated: with a zero-order hold, `u(k) = (a(k+1) − a(k))/Ts`,
/// so the jerk bound is a bound on consecutive differences, the velocity
/// update is the trapezoid `v(k+1) = v(k) + Ts (a(k) + a(k+1))/2`, and the
/// position only matters at the end, where
/// `s(kf) = s0 + Σ Ts v(k) + Ts² (2 a(k) + a(k+1))/6` is one row. That is
/// `2 kf + 1` variables and `kf` banded equalities, half the size of
/// carrying `(u, s, v, a)` per step, and every row but the terminal one
/// touches two neighbouring samples, so one factorization costs `O(kf)`.
/// The sparse form's rows: `(equalities, inequalities, columns, slack
/// column)`.
fn sparse_rows(p: &SampledProblem, kf: usize) -> (Rows, Rows, usize, usize) {
    let ts = p.ts;
    let t2 = ts * ts;
    // Column of v(k), a(k) for k ≥ 1; sample 0 is the constant start.
    let v = |k: usize| 2 * (k - 1);
    let a = a_column;
    let t = 2 * kf;
    let n = 2 * kf + 1;
    let x0 = p.start;

    // Entries of "a(k)" or "v(k)" as (column, coefficient) or a constant for k = 0.
    let mut eq = Rows::with_capacity(4 * kf, kf);
    for k in 0..kf {
        // v(k+1) - v(k) - Ts/2 (a(k) + a(k+1)) = 0
        if k == 0 {
            eq.push(&[(v(1), 1.0), (a(1), -ts / 2.0)], x0.v + ts / 2.0 * x0.a);
        } else {
            eq.push(
                &[
                    (v(k + 1), 1.0),
                    (v(k), -1.0),
                    (a(k), -ts / 2.0),
                    (a(k + 1), -ts / 2.0),
                ],
                0.0,
            );
        }
    }

    let mut ineq = Rows::with_capacity(2 * kf * 4 + 4 * kf + 16, 6 * kf + 8);
    let du = p.j_max * ts;
    for k in 0..kf {
        // |a(k+1) - a(k)| <= j_max Ts
        if k == 0 {
            ineq.push(&[(a(1), 1.0)], du + x0.a);
            ineq.push(&[(a(1), -1.0)], du - x0.a);
        } else {
            ineq.push(&[(a(k + 1), 1.0), (a(k), -1.0)], du);
            ineq.push(&[(a(k + 1), -1.0), (a(k), 1.0)], du);
        }
    }
    for k in 1..kf {
        push_elastic_pair(&mut ineq, &[(v(k), 1.0)], 0.0, p.v_lo, p.v_hi, t);
        push_elastic_pair(&mut ineq, &[(a(k), 1.0)], 0.0, p.a_lo, p.a_hi, t);
    }
    // s(kf) = s0 + Ts v0 + Ts²/3 a0 + Σ_{k=1}^{kf-1} (Ts v(k) + Ts²/2 a(k)) + Ts²/6 a(kf):
    // each interior a(k) appears as a(k+1) of step k-1 (1/6) and a(k) of step k (2/6).
    let mut s_row: Vec<(usize, f64)> = Vec::with_capacity(2 * kf);
    let s_const = x0.s + ts * x0.v + t2 / 3.0 * x0.a;
    for k in 1..kf {
        s_row.push((v(k), ts));
        s_row.push((a(k), t2 / 2.0));
    }
    s_row.push((a(kf), t2 / 6.0));
    let w = (t, p.goal_weight);
    push_weighted_pair(&mut ineq, &s_row, s_const, (p.goal.s, p.goal.s), w);
    push_elastic_pair(&mut ineq, &[(v(kf), 1.0)], 0.0, p.goal.v, p.goal.v, t);
    push_elastic_pair(&mut ineq, &[(a(kf), 1.0)], 0.0, p.goal.a, p.goal.a, t);
    ineq.push(&[(t, -1.0)], 0.0);
    (eq, ineq, n, t)
}

/// The sparse form's column of `a(k)`, `k ≥ 1` (`a(0)` is the start's).
fn a_column(k: usize) -> usize {
    2 * (k - 1) + 1
}

fn build_sparse(p: &SampledProblem, kf: usize) -> ElasticLp {
    let (eq, ineq, n, t) = sparse_rows(p, kf);
    let layout = JerkLayout::FromAcceleration {
        a0: p.start.a,
        ts: p.ts,
        stride: 2,
    };
    assemble(eq, ineq, n, t, layout, kf)
}

/// The sparse form at `kf` with the slack held to `slack_cap` and the
/// objective `Σ d(k)`, `d(k) ≥ |u(k+1) − u(k)|`: the feasible sequence of
/// least total variation of the jerk. `u(k) = (a(k+1) − a(k))/Ts`, so each
/// difference is a second difference of the accelerations over `Ts`.
fn build_smoothing(p: &SampledProblem, kf: usize, slack_cap: f64) -> ElasticLp {
    let (eq, mut ineq, n, t) = sparse_rows(p, kf);
    ineq.push(&[(t, 1.0)], slack_cap);
    let a = a_column;
    let d = |k: usize| n + k;
    let inv = 1.0 / p.ts;
    for k in 0..kf.saturating_sub(1) {
        // (a(k+2) − 2 a(k+1) + a(k)) / Ts, with a(0) the start's.
        let mut expr = vec![(a(k + 2), inv), (a(k + 1), -2.0 * inv)];
        let constant = if k == 0 {
            p.start.a * inv
        } else {
            expr.push((a(k), inv));
            0.0
        };
        let mut upper = expr.clone();
        upper.push((d(k), -1.0));
        ineq.push(&upper, -constant);
        let mut lower: Vec<(usize, f64)> = expr.iter().map(|&(c, v)| (c, -v)).collect();
        lower.push((d(k), -1.0));
        ineq.push(&lower, constant);
    }
    let columns = n + kf.saturating_sub(1);
    let layout = JerkLayout::FromAcceleration {
        a0: p.start.a,
        ts: p.ts,
        stride: 2,
    };
    let mut lp = assemble(eq, ineq, columns, t, layout, kf);
    lp.q = (0..columns)
        .map(|c| if c >= n { 1.0 } else { 0.0 })
        .collect();
    lp
}

/// The feasible jerk sequence of least total variation at `kf` (the sparse
/// form with its slack capped at a quarter of the tolerance and the
/// objective `Σ |u(k+1) − u(k)|`), verified by exact simulation: `Some((jerk,
/// statistics))` when it meets `tolerance`, `None` when the solve or the
/// verification fails (the caller keeps the sequence it had).
pub fn smoothest(
    problem: &SampledProblem,
    kf: usize,
    tolerance: f64,
    max_iterations: u32,
) -> (Option<Vec<f64>>, LpProbe) {
    let lp = build_smoothing(problem, kf, 0.25 * tolerance);
    let solved = lp.solve(Attempt::First, max_iterations);
    let mut probe = solved.probe(kf);
    let usable = matches!(
        solved.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) && solved.x.iter().all(|x| x.is_finite());
    if !usable {
        return (None, probe);
    }
    let jerk = polish_terminal(problem, lp.jerk_of(&solved.x, problem.j_max));
    probe.violation = violation(problem, &jerk);
    probe.feasible = probe.violation <= tolerance;
    (probe.feasible.then_some(jerk), probe)
}

/// The paper's condensed form: `z = [u0 … u(kf-1), t]`, each sampled
/// velocity and acceleration an explicit (dense) combination of the jerks.
fn build_dense(p: &SampledProblem, kf: usize) -> ElasticLp {
    let ts = p.ts;
    let t = kf;
    let n = kf + 1;
    let g: Vec<[f64; 3]> = (0..kf).map(|m| impulse_response(m, ts)).collect();
    let eq = Rows::with_capacity(0, 0);
    let mut ineq = Rows::with_capacity(2 * kf * kf + 4 * kf + 16, 6 * kf + 8);
    for k in 0..kf {
        ineq.push(&[(k, 1.0)], p.j_max);
        ineq.push(&[(k, -1.0)], p.j_max);
    }
    let mut v_expr = Vec::with_capacity(kf);
    let mut a_expr = Vec::with_capacity(kf);
    for k in 1..kf {
        let free = free_response(p.start, k, ts);
        v_expr.clear();
        a_expr.clear();
        for i in 0..k {
            v_expr.push((i, g[k - 1 - i][1])); // row k of H1
            a_expr.push((i, g[k - 1 - i][2])); // row k of H2
        }
        push_elastic_pair(&mut ineq, &v_expr, free.v, p.v_lo, p.v_hi, t);
        push_elastic_pair(&mut ineq, &a_expr, free.a, p.a_lo, p.a_hi, t);
    }
    let free = free_response(p.start, kf, ts);
    let free = [free.s, free.v, free.a];
    let goal = [p.goal.s, p.goal.v, p.goal.a];
    for c in 0..3 {
        let heq: Vec<(usize, f64)> = (0..kf).map(|i| (i, g[kf - 1 - i][c])).collect();
        push_weighted_pair(
            &mut ineq,
            &heq,
            free[c],
            (goal[c], goal[c]),
            (t, p.goal_weight),
        );
    }
    ineq.push(&[(t, -1.0)], 0.0);
    assemble(eq, ineq, n, t, JerkLayout::Direct, kf)
}

pub(super) fn assemble(
    eq: Rows,
    ineq: Rows,
    n: usize,
    t: usize,
    jerk: JerkLayout,
    kf: usize,
) -> ElasticLp {
    let n_eq = eq.len();
    let n_ineq = ineq.len();
    let mut i = eq.i;
    let mut j = eq.j;
    let mut v = eq.v;
    let mut b = eq.b;
    i.extend(ineq.i.iter().map(|r| r + n_eq));
    j.extend(ineq.j);
    v.extend(ineq.v);
    b.extend(ineq.b);
    let a = CscMatrix::new_from_triplets(n_eq + n_ineq, n, i, j, v);
    let mut q = vec![0.0; n];
    q[t] = 1.0;
    ElasticLp {
        a,
        b,
        q,
        n_eq,
        n_ineq,
        jerk,
        kf,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem() -> SampledProblem {
        SampledProblem {
            start: State::new(0.0, 0.1, 0.0),
            goal: State::new(0.05, 0.1, 0.0),
            v_lo: 0.0,
            v_hi: 0.2,
            a_lo: -0.3,
            a_hi: 0.3,
            j_max: 1.0,
            ts: 0.1,
            goal_weight: 1.0,
        }
    }

    /// The worst violation sample by sample, as the definition reads.
    fn per_sample(p: &SampledProblem, jerk: &[f64]) -> f64 {
        let mut x = p.start;
        let mut worst: f64 = 0.0;
        for (k, &j) in jerk.iter().enumerate() {
            worst = worst.max(j.abs() - p.j_max);
            x = integrate(x, j, p.ts);
            if k + 1 < jerk.len() {
                worst = worst.max(x.v - p.v_hi).max(p.v_lo - x.v);
                worst = worst.max(x.a - p.a_hi).max(p.a_lo - x.a);
            }
        }
        worst.max(terminal_violation(p, x))
    }

    #[test]
    fn violation_is_the_worst_sample_of_the_definition() {
        let p = problem();
        // Jerks that push each bound in turn, and one past the jerk bound.
        let sequences: [&[f64]; 5] = [
            &[0.0; 5],
            &[1.0, 1.0, 1.0, 1.0, 1.0],
            &[-1.0, -1.0, -1.0, 0.5, 0.5],
            &[3.0, -3.0, 3.0, -3.0],
            &[0.2, -0.4, 0.1, 0.05, 0.0, -0.1, 0.3],
        ];
        for jerk in sequences {
            let expected = per_sample(&p, jerk);
            assert_eq!(violation(&p, jerk), expected, "{jerk:?}");
        }
        // The bounds do not apply at the last sample, only the goal does.
        assert_eq!(violation(&p, &[]), terminal_violation(&p, p.start));
    }

    #[test]
    fn violation_of_a_nan_jerk_is_infinite() {
        let p = problem();
        assert_eq!(violation(&p, &[0.0, f64::NAN, 0.0]), f64::INFINITY);
    }
}
