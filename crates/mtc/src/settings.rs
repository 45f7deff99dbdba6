//! How the planner searches: horizon bound, tolerance, LP formulation.

use serde::{Deserialize, Serialize};

/// How the feasibility LP for one horizon `kf` is written down.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Formulation {
    /// States as variables, the dynamics as banded equality constraints:
    /// `4 kf + 1` variables and `O(kf)` non-zeros, so the cost of one solve
    /// grows linearly with `kf`.
    #[default]
    Sparse,
    /// The paper's condensed form: jerks only, with the dense
    /// lower-triangular `H1`, `H2` and the `3 × kf` `Heq`. `O(kf²)`
    /// non-zeros; kept to compare with the paper and to cross-check.
    Dense,
}

/// How the search decides each horizon it tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// A feasibility certificate first
    /// ([`certificate`](crate::certificate)), the LP only where the
    /// certificate finds nothing. Same `kf*` as [`Method::Lp`]; a plan that
    /// a certificate decides has a clean bang–zero–bang jerk.
    #[default]
    Certified,
    /// The LP for every horizon, as in the paper; kept to compare.
    Lp,
}

/// What the planner does with a start state from which a limit violation can
/// no longer be avoided (outside the limits, or failing Proposition 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RecoveryPolicy {
    /// Bring the state back inside the limits as fast as the jerk limit
    /// allows, then plan from there; the plan reports the recovery and the
    /// excess over each limit.
    #[default]
    BrakeToLimits,
    /// Refuse with [`PlanError::StartOutsideLimits`](crate::PlanError).
    Reject,
}

/// Planner settings, builder style: `PlannerSettings::default().max_steps(20_000)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannerSettings {
    /// Largest horizon tried, in steps. Default 100 000. Past it the planner
    /// fails with `NoFeasibleHorizon` instead of doubling for ever. It also
    /// bounds how long an infeasible request takes to be refused: the walk
    /// up solves LPs of about `2 max_steps` steps in all (some 15 s at the
    /// default), so a closed loop sets it to a few times its nominal `kf*`.
    pub max_steps: usize,
    /// Largest violation of a sampled limit or of the terminal state that
    /// still counts as feasible, in the constraint's own SI unit (m, m/s,
    /// m/s²). Default 1e-6.
    pub tolerance: f64,
    /// LP formulation. Default [`Formulation::Sparse`].
    pub formulation: Formulation,
    /// How each horizon is decided. Default [`Method::Certified`].
    pub method: Method,
    /// Keep `v_min ≤ v(t) ≤ v_max` between samples too, by tightening the
    /// sampled velocity bounds by `j_max·Ts²/8`, the largest amount a
    /// zero-order-hold jerk can overshoot between two samples. Costs about
    /// `j_max·Ts²/8 · L / v_max²` seconds on a cruise of length `L` (m),
    /// at most one extra step in practice. Default `false` (the paper's
    /// sampled limits).
    pub continuous_velocity_limit: bool,
    /// What to do with a start state whose violation is unavoidable.
    /// Default [`RecoveryPolicy::BrakeToLimits`].
    pub recovery: RecoveryPolicy,
    /// Start the search at the continuous-time minimum time (when it can be
    /// computed) instead of the trivial lower bound. Default `true`.
    pub continuous_time_hint: bool,
    /// Iteration limit of one interior-point solve. Default 200.
    pub max_solver_iterations: u32,
    /// Solve the two LPs of a bracket (`g − 1` and `g`) at the same time on
    /// rayon's pool. The answer is the same either way. Default `true`.
    pub parallel_probes: bool,
    /// When an LP decided that `kf*` is feasible, solve one more LP at `kf*`
    /// that picks, of the feasible jerk sequences, one of least total
    /// variation `Σ |u(k+1) − u(k)|`: an interior-point feasibility answer
    /// otherwise chatters between the bounds. Kept only when its exact
    /// simulation meets the tolerance. Default `true`.
    pub smooth_lp_jerk: bool,
    /// Largest gap, in steps, left between the returned horizon and the
    /// proven minimum: with `n > 0` the certified search first tries
    /// certificates at `lb, …, lb + n` (`lb` the lower bound) and returns
    /// the first one found without proving the horizons below it
    /// infeasible ([`Minimality::WithinGap`](crate::Minimality)).
    /// The plan then lasts at most `n Ts` longer than the minimum; in
    /// exchange the LP that would prove `kf* − 1` infeasible (on a long
    /// cruise the bound is a step short) is not solved. Default 0: `kf*`
    /// is the proven minimum.
    pub step_gap: usize,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            max_steps: 100_000,
            tolerance: 1e-6,
            formulation: Formulation::Sparse,
            method: Method::Certified,
            continuous_velocity_limit: false,
            recovery: RecoveryPolicy::BrakeToLimits,
            continuous_time_hint: true,
            max_solver_iterations: 200,
            parallel_probes: true,
            smooth_lp_jerk: true,
            step_gap: 0,
        }
    }
}

impl PlannerSettings {
    /// Sets [`max_steps`](Self::max_steps).
    pub fn max_steps(mut self, steps: usize) -> Self {
        self.max_steps = steps;
        self
    }
    /// Sets [`step_gap`](Self::step_gap).
    pub fn step_gap(mut self, steps: usize) -> Self {
        self.step_gap = steps;
        self
    }
    /// Sets [`smooth_lp_jerk`](Self::smooth_lp_jerk).
    pub fn smooth_lp_jerk(mut self, on: bool) -> Self {
        self.smooth_lp_jerk = on;
        self
    }
    /// Sets [`tolerance`](Self::tolerance).
    pub fn tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }
    /// Sets [`formulation`](Self::formulation).
    pub fn formulation(mut self, formulation: Formulation) -> Self {
        self.formulation = formulation;
        self
    }
    /// Sets [`method`](Self::method).
    pub fn method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }
    /// Sets [`continuous_velocity_limit`](Self::continuous_velocity_limit).
    pub fn continuous_velocity_limit(mut self, on: bool) -> Self {
        self.continuous_velocity_limit = on;
        self
    }
    /// Sets [`recovery`](Self::recovery).
    pub fn recovery(mut self, policy: RecoveryPolicy) -> Self {
        self.recovery = policy;
        self
    }
    /// Sets [`continuous_time_hint`](Self::continuous_time_hint).
    pub fn continuous_time_hint(mut self, on: bool) -> Self {
        self.continuous_time_hint = on;
        self
    }
    /// Sets [`parallel_probes`](Self::parallel_probes).
    pub fn parallel_probes(mut self, on: bool) -> Self {
        self.parallel_probes = on;
        self
    }
    /// Sets [`max_solver_iterations`](Self::max_solver_iterations).
    pub fn max_solver_iterations(mut self, iterations: u32) -> Self {
        self.max_solver_iterations = iterations;
        self
    }
}
