//! `itersteer.plan`: one minimum-time plan, the same as `itersteer plan`'s
//! for the same input, to the bit.

use numpy::{PyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use itersteer::mtc::{
    self, CapProfile, Formulation, Limits, Method, PlanRequest, PlannerSettings, RecoveryPolicy,
    State, Trajectory,
};
use itersteer::world::cap;

use crate::arrays::{frozen, to_python};
use crate::errors::{plan_error, value_error};

/// A planned velocity profile and how the planner found it.
///
/// `t, s, v, a, j` are read-only NumPy arrays of the sampled profile
/// (s, m, m/s, m/s², m/s³); `j[k]` is the jerk held over `[t[k], t[k+1])`,
/// and 0 after the end. The other fields are named as in
/// `itersteer plan --format json`.
#[pyclass(frozen, module = "itersteer")]
pub struct Plan {
    pub(crate) trajectory: Trajectory,
    /// Sample times from the start, s.
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// Arc length, m.
    #[pyo3(get)]
    s: Py<PyArray1<f64>>,
    /// Velocity, m/s.
    #[pyo3(get)]
    v: Py<PyArray1<f64>>,
    /// Acceleration, m/s².
    #[pyo3(get)]
    a: Py<PyArray1<f64>>,
    /// Jerk, m/s³.
    #[pyo3(get)]
    j: Py<PyArray1<f64>>,
    /// The minimum number of steps after any recovery (for a plan under
    /// caps, all steps).
    #[pyo3(get)]
    kf_star: usize,
    /// Steps in all, recovery included.
    #[pyo3(get)]
    steps: usize,
    /// Duration, s.
    #[pyo3(get)]
    tf: f64,
    /// LP solves the search took.
    #[pyo3(get)]
    lp_solves: usize,
    /// `None`, or what the recovery from a start outside the limits did
    /// (its `cause`, `steps`, `duration`, `handover` and `excess`).
    #[pyo3(get)]
    recovery: Py<PyAny>,
}

#[pymethods]
impl Plan {
    fn __repr__(&self) -> String {
        format!(
            "Plan(kf_star={}, steps={}, tf={}, lp_solves={})",
            self.kf_star, self.steps, self.tf, self.lp_solves
        )
    }

    fn __len__(&self) -> usize {
        self.trajectory.states().len()
    }
}

impl Plan {
    fn new(py: Python<'_>, plan: &mtc::Plan, lp_solves: usize) -> PyResult<Plan> {
        let traj = &plan.trajectory;
        let states = traj.states();
        let column = |f: fn(&State) -> f64| states.iter().map(f).collect::<Vec<f64>>();
        let jerk: Vec<f64> = (0..states.len())
            .map(|k| traj.jerk().get(k).copied().unwrap_or(0.0))
            .collect();
        let times = (0..states.len()).map(|k| k as f64 * traj.ts()).collect();
        Ok(Plan {
            trajectory: traj.clone(),
            t: frozen(py, times)?,
            s: frozen(py, column(|x| x.s))?,
            v: frozen(py, column(|x| x.v))?,
            a: frozen(py, column(|x| x.a))?,
            j: frozen(py, jerk)?,
            kf_star: plan.kf_star,
            steps: plan.steps(),
            tf: plan.tf(),
            lp_solves,
            recovery: to_python(py, &plan.recovery)?.unbind(),
        })
    }
}

/// The planner's settings from the keyword arguments, as the CLI's flags
/// give them.
#[allow(clippy::too_many_arguments)]
fn settings(
    method: &str,
    formulation: &str,
    continuous_limit: bool,
    step_gap: usize,
    max_steps: Option<usize>,
    tolerance: Option<f64>,
    recovery: bool,
) -> PyResult<PlannerSettings> {
    let method = match method {
        "certified" => Method::Certified,
        "lp" => Method::Lp,
        other => {
            return Err(value_error(format!(
                "method = '{other}': must be 'certified' or 'lp'"
            )))
        }
    };
    let formulation = match formulation {
        "sparse" => Formulation::Sparse,
        "dense" => Formulation::Dense,
        other => {
            return Err(value_error(format!(
                "formulation = '{other}': must be 'sparse' or 'dense'"
            )))
        }
    };
    let mut settings = PlannerSettings::default()
        .method(method)
        .formulation(formulation)
        .continuous_velocity_limit(continuous_limit)
        .step_gap(step_gap)
        .recovery(if recovery {
            RecoveryPolicy::BrakeToLimits
        } else {
            RecoveryPolicy::Reject
        });
    if let Some(steps) = max_steps {
        settings = settings.max_steps(steps);
    }
    if let Some(tolerance) = tolerance {
        settings = settings.tolerance(tolerance);
    }
    Ok(settings)
}

/// The cap profile of an `(n, 2)` array of `s, v_cap` rows.
fn cap_profile(caps: PyReadonlyArray2<'_, f64>) -> PyResult<CapProfile> {
    let view = caps.as_array();
    if view.ncols() != 2 {
        return Err(value_error(format!(
            "caps: expected an (n, 2) array of s, v_cap rows, got shape ({}, {})",
            view.nrows(),
            view.ncols()
        )));
    }
    let steps: Vec<(f64, f64)> = view.rows().into_iter().map(|r| (r[0], r[1])).collect();
    CapProfile::from_steps(&steps).map_err(|e| plan_error(&e))
}

/// Plans the minimum-time profile over `distance` metres; see the stub
/// file for every argument.
#[pyfunction]
#[pyo3(signature = (
    distance, *, v_max, a_max, j_max, ts, v0 = 0.0, a0 = 0.0, vf = 0.0, af = 0.0,
    v_min = None, a_min = None, caps = None, method = "certified", formulation = "sparse",
    continuous_limit = false, step_gap = 0, max_steps = None, tolerance = None, recovery = true,
    join = true
))]
#[allow(clippy::too_many_arguments)]
pub fn plan(
    py: Python<'_>,
    distance: f64,
    v_max: f64,
    a_max: f64,
    j_max: f64,
    ts: f64,
    v0: f64,
    a0: f64,
    vf: f64,
    af: f64,
    v_min: Option<f64>,
    a_min: Option<f64>,
    caps: Option<PyReadonlyArray2<'_, f64>>,
    method: &str,
    formulation: &str,
    continuous_limit: bool,
    step_gap: usize,
    max_steps: Option<usize>,
    tolerance: Option<f64>,
    recovery: bool,
    join: bool,
) -> PyResult<Plan> {
    let mut limits = Limits::symmetric(v_max, a_max, j_max);
    if let Some(v_min) = v_min {
        limits = limits.with_v_min(v_min);
    }
    if let Some(a_min) = a_min {
        limits = limits.with_a_min(a_min);
    }
    let request = PlanRequest::new(
        State::new(0.0, v0, a0),
        State::new(distance, vf, af),
        limits,
        ts,
    );
    let settings = settings(
        method,
        formulation,
        continuous_limit,
        step_gap,
        max_steps,
        tolerance,
        recovery,
    )?;
    let caps = caps.map(cap_profile).transpose()?;
    match caps {
        None => {
            let planned = py.detach(|| mtc::plan(&request, &settings));
            let planned = planned.map_err(|e| plan_error(&e))?;
            Plan::new(py, &planned, planned.lp_solves())
        }
        Some(caps) => {
            let road = py.detach(|| cap::plan_under(&request, &caps, &settings, join));
            let road = road.map_err(|e| plan_error(&e))?;
            Plan::new(py, &road.joined(), road.lp_solves())
        }
    }
}

impl Plan {
    /// LP solves the search took.
    pub(crate) fn lp_solves_of(&self) -> usize {
        self.lp_solves
    }
}
