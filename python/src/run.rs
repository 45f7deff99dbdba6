//! `itersteer.run`: one closed-loop run, judged and optionally recorded,
//! the same as `itersteer run`'s.

use std::cell::Cell;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use itersteer::record::RecordSettings;
use itersteer::scenario::{
    self, Recorder, RecordingError, ReplanRecord, RunOptions, RunSummary, StepRecord,
};
use itersteer::steer::ReplanOutcome;

use crate::arrays::{frozen, to_python};
use crate::errors::{os_error, world_error};
use crate::supervisor::PySupervisor;
use crate::world::World;

/// Per-step signals, a column each: what `Run.series()` returns.
#[derive(Default)]
struct Series {
    columns: BTreeMap<&'static str, Vec<f64>>,
    replans: Vec<(f64, &'static str, usize, f64)>,
}

impl Series {
    fn push(&mut self, name: &'static str, value: f64) {
        self.columns.entry(name).or_default().push(value);
    }
}

impl Recorder for Series {
    fn step(&mut self, r: &StepRecord) {
        let e = &r.estimate;
        for (name, value) in [
            ("t", r.t),
            ("s", r.s_true),
            ("v", r.truth.v_forward),
            ("a", r.a_true),
            ("j", r.j_true),
            ("s_est", e.s),
            ("v_est", e.v),
            ("a_est", e.a),
            ("j_est", r.j_estimated),
            ("s_ref", r.reference.s),
            ("v_ref", r.reference.v),
            ("a_ref", r.reference.a),
            ("j_ref", r.reference_jerk),
            ("x", r.truth.pose.x),
            ("y", r.truth.pose.y),
            ("theta", r.truth.pose.theta),
            ("cross_track", r.true_errors.lateral),
            ("heading_error", r.true_errors.heading),
            ("along_track", r.true_errors.along),
            ("v_command", r.command.v),
            ("omega_command", r.command.omega),
        ] {
            self.push(name, value);
        }
    }

    fn replan(&mut self, r: &ReplanRecord) {
        let (kind, kf_star, tf) = match &r.replan.outcome {
            ReplanOutcome::Planned { kf_star, tf, .. } => ("planned", *kf_star, *tf),
            ReplanOutcome::Degraded { kf_star, tf, .. } => ("degraded", *kf_star, *tf),
            ReplanOutcome::FinalApproach => ("final_approach", 0, 0.0),
            ReplanOutcome::OnPlan => ("on_plan", 0, 0.0),
            ReplanOutcome::Kept => ("kept", 0, 0.0),
            ReplanOutcome::Failed { .. } => ("failed", 0, 0.0),
        };
        self.replans.push((r.t, kind, kf_star, tf));
    }
}

/// One check of a run against its world's criteria.
#[pyclass(frozen, module = "itersteer", name = "Check")]
pub struct CheckRow {
    /// The criterion's name, e.g. `jerk_limit`.
    #[pyo3(get)]
    name: String,
    /// What it asks, as text.
    #[pyo3(get)]
    expected: String,
    /// What the run did, as text.
    #[pyo3(get)]
    actual: String,
    /// Its robustness margin: positive when it holds, in the check's unit.
    #[pyo3(get)]
    margin: f64,
    /// Whether it holds.
    #[pyo3(get)]
    passed: bool,
    /// Reported only: it does not decide the verdict.
    #[pyo3(get)]
    optional: bool,
}

#[pymethods]
impl CheckRow {
    fn __repr__(&self) -> String {
        format!(
            "Check(name={:?}, passed={}, margin={}, actual={:?})",
            self.name, self.passed, self.margin, self.actual
        )
    }
}

/// A finished run: its verdict, its checks, its summary and its signals.
#[pyclass(frozen, module = "itersteer")]
pub struct Run {
    summary: RunSummary,
    series: Series,
    /// The MCAP file it was recorded to, if any.
    #[pyo3(get)]
    out: Option<PathBuf>,
}

#[pymethods]
impl Run {
    /// The verdict, an `itersteer.Verdict` (`PASS`, `FAIL`, `EXPECTED_FAIL`,
    /// `UNEXPECTED_PASS`, `INTERRUPTED`, `ERROR`).
    #[getter]
    fn verdict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let name = self.summary.verdict().name();
        py.import("itersteer")?.getattr("Verdict")?.call1((name,))
    }

    /// Whether the run did what its world expects (`PASS` or `EXPECTED_FAIL`).
    #[getter]
    fn passed(&self) -> bool {
        self.summary.verdict().as_expected()
    }

    /// Every check, in the order `itersteer run` prints them.
    #[getter]
    fn checks(&self) -> Vec<CheckRow> {
        self.summary
            .checks
            .iter()
            .map(|c| CheckRow {
                name: c.name.name().to_string(),
                expected: c.expected.clone(),
                actual: c.actual.clone(),
                margin: c.margin,
                passed: c.passed,
                optional: c.optional,
            })
            .collect()
    }

    /// The summary, as `itersteer run --json` prints it without its
    /// wall-clock `timing`.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.summary)
    }

    /// Why the supervisor failed, for an `ERROR` run; else `None`.
    #[getter]
    fn error(&self) -> Option<String> {
        self.summary.supervisor_error.clone()
    }

    /// Wall-clock figures (solve-time quantiles in ms, planner total and
    /// whole run in s): they differ from one run to the next.
    #[getter]
    fn timing<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.summary.timing.to_json())
    }

    /// The replans, in order: dicts of `t` (s), `outcome`, `kf_star` and `tf` (s).
    #[getter]
    fn replans<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.series
            .replans
            .iter()
            .map(|&(t, outcome, kf_star, tf)| {
                let d = PyDict::new(py);
                d.set_item("t", t)?;
                d.set_item("outcome", outcome)?;
                d.set_item("kf_star", kf_star)?;
                d.set_item("tf", tf)?;
                Ok(d)
            })
            .collect()
    }

    /// The per-step signals as a dict of read-only NumPy arrays, one value
    /// per physics step: `t`; the true `s, v, a, j`; the estimated
    /// `s_est, v_est, a_est, j_est`; the reference `s_ref, v_ref, a_ref,
    /// j_ref`; the true pose `x, y, theta`; the true `cross_track`,
    /// `heading_error` and `along_track` errors; and the commanded
    /// `v_command, omega_command`. SI units.
    fn series<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, values) in &self.series.columns {
            d.set_item(*name, frozen(py, values.clone())?)?;
        }
        Ok(d)
    }

    /// `series()` as a pandas DataFrame (imports pandas only).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("pandas")?
            .call_method1("DataFrame", (self.series(py)?,))
    }

    /// `series()` as a polars DataFrame (imports polars only).
    fn to_polars<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("polars")?
            .call_method1("DataFrame", (self.series(py)?,))
    }

    fn __repr__(&self) -> String {
        format!(
            "Run(world={:?}, seed={}, verdict={}, {})",
            self.summary.world,
            self.summary.seed,
            self.summary.verdict(),
            self.summary.outcome.describe()
        )
    }
}

/// Polls Python's signal handlers every this many physics steps.
const SIGNAL_EVERY: u32 = 64;

/// A `stop` for the loop: true once Ctrl-C arrived, whether Python saw it
/// (polled here) or the supervisor's own code did.
fn stop_on_ctrl_c(interrupted: &AtomicBool) -> impl Fn() -> bool + '_ {
    let calls = Cell::new(0u32);
    move || {
        calls.set(calls.get().wrapping_add(1));
        if calls.get() % SIGNAL_EVERY == 0 && Python::attach(|py| py.check_signals().is_err()) {
            interrupted.store(true, Ordering::SeqCst);
        }
        interrupted.load(Ordering::SeqCst)
    }
}

fn recording_error(e: RecordingError) -> PyErr {
    match e {
        RecordingError::Aborted { .. } => PyRuntimeError::new_err(e.to_string()),
        e => os_error(e),
    }
}

/// Runs `world` in closed loop; see the stub file.
#[pyfunction]
#[pyo3(signature = (world, *, seed = None, supervisor = None, out = None))]
pub fn run(
    py: Python<'_>,
    world: &World,
    seed: Option<u64>,
    supervisor: Option<Py<PyAny>>,
    out: Option<PathBuf>,
) -> PyResult<Run> {
    let seed = seed.unwrap_or(world.world.spec.sim.seed);
    let drawn = world.world.at_seed(seed).map_err(|e| world_error(&e))?;
    let drawn = &*drawn;
    let options = RunOptions { seed: Some(seed) };
    let interrupted = Arc::new(AtomicBool::new(false));
    let mut python = supervisor
        .map(|s| PySupervisor::new(py, &s, drawn, interrupted.clone()))
        .transpose()?;
    let mut series = Series::default();
    let settings = RecordSettings::default();
    let summary = py.detach(|| {
        let stop = stop_on_ctrl_c(&interrupted);
        match (&out, python.as_mut()) {
            (None, None) => Ok(scenario::run_until(drawn, options, &mut series, &stop)),
            (None, Some(s)) => Ok(scenario::run_with_until(
                drawn,
                options,
                s,
                &mut series,
                &stop,
            )),
            (Some(path), None) => {
                scenario::run_to_file(drawn, options, path, settings, &mut series, &stop)
            }
            (Some(path), Some(s)) => {
                scenario::run_to_file_with(drawn, options, s, path, settings, &mut series, &stop)
            }
        }
    });
    let summary = summary.map_err(recording_error)?;
    Ok(Run {
        summary,
        series,
        out,
    })
}
