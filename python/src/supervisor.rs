//! A supervisor written in Python, in the closed loop.
//!
//! The object has a `replan(t, state)` method and either a `period` in
//! seconds or a `due(t, state)` method. With a period, the harness asks
//! for a replan every period, but not on the final approach (closer to the
//! goal than the world's `min_replan_distance`, or with less time left in
//! the active plan than a change from `v_max` to the goal's velocity
//! takes), as the shipped supervisors do: there a state a hair off a plan
//! at the limits has no replan that still stops on time. `replan` returns
//! the profile to track from now on: a `Plan`, a `Profile`, or `None` to
//! keep the active one. Profiles are relative to now: time from now, arc
//! length from the state's `s`.

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use numpy::PyArray2;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;

use itersteer::estimate::Estimate;
use itersteer::mtc::{CapProfile, Limits, State, Trajectory};
use itersteer::steer::{
    ActivePlan, ActiveView, Replan, ReplanOutcome, Supervisor as LibSupervisor,
};
use itersteer::world::{cap, World};

use crate::arrays::{frozen, frozen_pairs};
use crate::errors::value_error;
use crate::plan::Plan;

/// A velocity profile given by its samples: `t` (s from now, from 0 in
/// equal steps), `v` (m/s) and `a` (m/s²). The arc length and the jerk
/// follow by the planner's own integration: the jerk held over each step
/// is the acceleration's difference quotient.
#[pyclass(frozen, module = "itersteer")]
pub struct Profile {
    /// The profile from arc length 0.
    pub(crate) trajectory: Trajectory,
    /// Sample times, s.
    #[pyo3(get)]
    t: Py<numpy::PyArray1<f64>>,
    /// Arc length from the start, m.
    #[pyo3(get)]
    s: Py<numpy::PyArray1<f64>>,
    /// Velocity, m/s.
    #[pyo3(get)]
    v: Py<numpy::PyArray1<f64>>,
    /// Acceleration, m/s².
    #[pyo3(get)]
    a: Py<numpy::PyArray1<f64>>,
    /// Jerk held over each step, m/s³ (0 after the end).
    #[pyo3(get)]
    j: Py<numpy::PyArray1<f64>>,
}

#[pymethods]
impl Profile {
    #[new]
    #[pyo3(signature = (*, t, v, a))]
    fn new(py: Python<'_>, t: Vec<f64>, v: Vec<f64>, a: Vec<f64>) -> PyResult<Profile> {
        let ts = sample_period(&t, &v, &a).map_err(value_error)?;
        let trajectory = Trajectory::from_samples(0.0, &v, &a, ts);
        let states = trajectory.states();
        let mut j = trajectory.jerk().to_vec();
        j.push(0.0);
        Ok(Profile {
            t: frozen(py, t)?,
            s: frozen(py, states.iter().map(|x| x.s).collect())?,
            v: frozen(py, v)?,
            a: frozen(py, a)?,
            j: frozen(py, j)?,
            trajectory,
        })
    }

    fn __len__(&self) -> usize {
        self.trajectory.states().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Profile(samples={}, ts={}, duration={})",
            self.trajectory.states().len(),
            self.trajectory.ts(),
            self.trajectory.duration()
        )
    }
}

/// The step of `t`, after checking that `t, v, a` make a profile: the
/// same length (two samples or more), finite, `t` from 0 in equal steps.
fn sample_period(t: &[f64], v: &[f64], a: &[f64]) -> Result<f64, String> {
    if t.len() != v.len() || t.len() != a.len() {
        return Err(format!(
            "profile: t, v and a must have the same length, got {}, {} and {}",
            t.len(),
            v.len(),
            a.len()
        ));
    }
    if t.len() < 2 {
        return Err(format!(
            "profile: needs at least two samples, got {}",
            t.len()
        ));
    }
    for (name, values) in [("t", t), ("v", v), ("a", a)] {
        if let Some(k) = values.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "profile.{name}[{k}] = {}: must be finite",
                values[k]
            ));
        }
    }
    if t[0] != 0.0 {
        return Err(format!(
            "profile.t[0] = {}: must be 0 (time from now)",
            t[0]
        ));
    }
    let ts = t[1] - t[0];
    for k in 1..t.len() {
        let step = t[k] - t[k - 1];
        if step <= 0.0 {
            return Err(format!(
                "profile.t[{k}] = {}: must be above t[{}] = {}",
                t[k],
                k - 1,
                t[k - 1]
            ));
        }
        if (step - ts).abs() > 1e-9 * ts.max(1.0) {
            return Err(format!(
                "profile.t: must be uniformly spaced, but t[{k}] - t[{}] = {step} s against t[1] - t[0] = {ts} s",
                k - 1
            ));
        }
    }
    Ok(ts)
}

/// What a Python supervisor sees at a replan: the estimated state along
/// the path and what it needs to plan from it.
#[pyclass(frozen, module = "itersteer", name = "State")]
pub struct SupervisorState {
    /// Simulated time, s.
    #[pyo3(get)]
    t: f64,
    /// Estimated arc length, m.
    #[pyo3(get)]
    s: f64,
    /// Estimated velocity, m/s.
    #[pyo3(get)]
    v: f64,
    /// Estimated acceleration, m/s².
    #[pyo3(get)]
    a: f64,
    /// Standard deviations of the estimated `s, v, a` (0 when unknown).
    #[pyo3(get)]
    sigma: (f64, f64, f64),
    /// Estimated pose `(x, y, theta)`: m, m, rad, world frame.
    #[pyo3(get)]
    pose: (f64, f64, f64),
    /// Metres of path left to the goal.
    #[pyo3(get)]
    remaining: f64,
    /// The goal's velocity, m/s, and acceleration, m/s².
    #[pyo3(get)]
    vf: f64,
    #[pyo3(get)]
    af: f64,
    /// The world's planner sampling period, s.
    #[pyo3(get)]
    ts: f64,
    /// The world's limits: `v_max, v_min, a_max, a_min, j_max`.
    #[pyo3(get)]
    limits: Py<PyAny>,
    /// The speed caps ahead as an `(n, 2)` array of `s, v_cap`
    /// rows, `s` in metres from here; each cap holds to the next row's `s`.
    #[pyo3(get)]
    caps: Py<PyArray2<f64>>,
}

#[pymethods]
impl SupervisorState {
    fn __repr__(&self) -> String {
        format!(
            "State(t={}, s={}, v={}, a={}, remaining={})",
            self.t, self.s, self.v, self.a, self.remaining
        )
    }
}

/// A Python object as the loop's [`LibSupervisor`].
pub struct PySupervisor {
    object: Py<PyAny>,
    has_due: bool,
    period_steps: u64,
    goal: State,
    limits: Limits,
    caps: CapProfile,
    ts: f64,
    dt: f64,
    min_replan_distance: f64,
    estimate: Option<Estimate>,
    active: Option<ActivePlan>,
    fault: RefCell<Option<String>>,
    /// Set when Ctrl-C arrived inside the supervisor's own code.
    interrupted: Arc<AtomicBool>,
}

impl PySupervisor {
    /// `object` supervising runs of `world`, or why it cannot.
    pub fn new(
        py: Python<'_>,
        object: &Py<PyAny>,
        world: &World,
        interrupted: Arc<AtomicBool>,
    ) -> PyResult<PySupervisor> {
        let bound = object.bind(py);
        if !bound.hasattr("replan")? {
            return Err(value_error("supervisor: needs a replan(t, state) method"));
        }
        let has_due = bound.hasattr("due")?;
        let spec = &world.spec;
        let period_steps = if has_due {
            1
        } else {
            let period: f64 = bound
                .getattr("period")
                .and_then(|p| p.extract())
                .map_err(|_| {
                    value_error("supervisor: needs a period (s) or a due(t, state) method")
                })?;
            if !(period.is_finite() && period > 0.0) {
                return Err(value_error(format!(
                    "supervisor.period = {period}: must be a positive number of seconds"
                )));
            }
            ((period / spec.sim.dt).round() as u64).max(1)
        };
        Ok(PySupervisor {
            object: object.clone_ref(py),
            has_due,
            period_steps,
            goal: State::new(world.goal_s, spec.goal.v, spec.goal.a),
            limits: world.limits(),
            caps: cap::cap_profile(world),
            ts: spec.supervisor.ts,
            dt: spec.sim.dt,
            min_replan_distance: spec.supervisor.min_replan_distance,
            estimate: None,
            active: None,
            fault: RefCell::new(None),
            interrupted,
        })
    }

    fn state(
        &self,
        py: Python<'_>,
        step: u64,
        x: State,
        sigma: State,
    ) -> PyResult<SupervisorState> {
        let pose = self
            .estimate
            .as_ref()
            .map_or((0.0, 0.0, 0.0), |e| (e.pose.x, e.pose.y, e.pose.theta));
        let rows: Vec<[f64; 2]> = self
            .caps
            .pieces(x.s, self.goal.s.max(x.s), self.limits.v_max)
            .iter()
            .map(|p| [p.s_start - x.s, p.v_cap])
            .collect();
        Ok(SupervisorState {
            t: step as f64 * self.dt,
            s: x.s,
            v: x.v,
            a: x.a,
            sigma: (sigma.s, sigma.v, sigma.a),
            pose,
            remaining: self.goal.s - x.s,
            vf: self.goal.v,
            af: self.goal.a,
            ts: self.ts,
            limits: limits_namespace(py, &self.limits)?.unbind(),
            caps: frozen_pairs(py, &rows)?,
        })
    }

    /// Keeps the first failure (an exception, or a value that is not a
    /// profile) as the run's fault; Ctrl-C interrupts instead.
    fn fail(&self, py: Python<'_>, method: &str, e: PyErr) {
        if e.is_instance_of::<PyKeyboardInterrupt>(py) {
            self.interrupted.store(true, Ordering::SeqCst);
            return;
        }
        let mut fault = self.fault.borrow_mut();
        if fault.is_none() {
            *fault = Some(format!("{method}: {}", last_line(py, &e)));
        }
    }

    /// On the final approach, where the shipped supervisors keep their plan.
    fn final_approach(&self, step: u64, x: State) -> bool {
        let goal = (self.goal, &self.limits);
        self.active.as_ref().is_some_and(|active| {
            active.final_approach(step, self.dt, x, goal, self.min_replan_distance)
        })
    }

    /// The profile `value` gives, placed at arc length `s`.
    fn profile_of(value: &Bound<'_, PyAny>, s: f64) -> Result<Option<(Trajectory, usize)>, String> {
        if value.is_none() {
            return Ok(None);
        }
        let (relative, lp_solves) = if let Ok(plan) = value.cast::<Plan>() {
            let plan = plan.get();
            (plan.trajectory.clone(), plan.lp_solves_of())
        } else if let Ok(profile) = value.cast::<Profile>() {
            (profile.get().trajectory.clone(), 0)
        } else {
            let kind = value
                .get_type()
                .name()
                .map_or("?".to_string(), |n| n.to_string());
            return Err(format!(
                "returned a {kind}: expected an itersteer.Plan, an itersteer.Profile or None"
            ));
        };
        let placed = relative.moved_to(s);
        Ok(Some((placed, lp_solves)))
    }
}

/// The limits as `state.limits.v_max`, ...: a `types.SimpleNamespace`.
fn limits_namespace<'py>(py: Python<'py>, limits: &Limits) -> PyResult<Bound<'py, PyAny>> {
    let fields = crate::arrays::to_python(py, limits)?;
    let fields = fields.cast::<pyo3::types::PyDict>()?;
    py.import("types")?
        .getattr("SimpleNamespace")?
        .call((), Some(fields))
}

/// The last line of the exception's traceback, `ValueError: ...`, with
/// where it was raised.
fn last_line(py: Python<'_>, e: &PyErr) -> String {
    let place = e
        .traceback(py)
        .and_then(|tb| tb.format().ok())
        .and_then(|text| {
            text.lines()
                .rev()
                .find(|l| l.trim_start().starts_with("File "))
                .map(|l| l.trim().to_string())
        });
    match place {
        Some(place) => format!("{e} ({place})"),
        None => e.to_string(),
    }
}

impl LibSupervisor for PySupervisor {
    fn sense(&mut self, estimate: &Estimate) {
        self.estimate = Some(*estimate);
    }

    fn due(&self, step: u64, estimated: State) -> bool {
        if self.fault.borrow().is_some() || self.interrupted.load(Ordering::SeqCst) {
            return false;
        }
        if !self.has_due {
            return step % self.period_steps == 0 && !self.final_approach(step, estimated);
        }
        Python::attach(|py| {
            let asked = self
                .state(py, step, estimated, State::new(0.0, 0.0, 0.0))
                .and_then(|state| {
                    let t = step as f64 * self.dt;
                    self.object
                        .bind(py)
                        .call_method1("due", (t, state))?
                        .is_truthy()
                });
            asked.unwrap_or_else(|e| {
                self.fail(py, "due", e);
                false
            })
        })
    }

    fn replan(&mut self, step: u64, estimated: State, sigma: State) -> Replan {
        let answer = Python::attach(|py| {
            let called = self.state(py, step, estimated, sigma).and_then(|state| {
                let t = step as f64 * self.dt;
                self.object.bind(py).call_method1("replan", (t, state))
            });
            match called {
                Ok(value) => Self::profile_of(&value, estimated.s).map_err(|reason| {
                    let mut fault = self.fault.borrow_mut();
                    fault.get_or_insert(format!("replan {reason}"));
                }),
                Err(e) => {
                    self.fail(py, "replan", e);
                    Err(())
                }
            }
        });
        let outcome = match answer {
            Ok(Some((trajectory, lp_solves))) => {
                let outcome = ReplanOutcome::planned(&trajectory, lp_solves);
                self.active = Some(ActivePlan {
                    trajectory,
                    start_step: step,
                });
                outcome
            }
            Ok(None) | Err(()) => ReplanOutcome::Kept,
        };
        let v_max = self.caps.at(estimated.s).min(self.limits.v_max);
        Replan::from_measured(step, estimated, v_max, self.ts, outcome)
    }

    fn reference(&self, step: u64) -> Option<(State, f64)> {
        Some(self.active.as_ref()?.reference(step, self.dt))
    }

    fn active(&self) -> Option<ActiveView<'_>> {
        Some(self.active.as_ref()?.view())
    }

    fn fault(&self) -> Option<String> {
        self.fault.borrow().clone()
    }
}
