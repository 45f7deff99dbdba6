//! `itersteer.sweep`: worlds × overrides × seeds, in parallel in Rust as
//! `itersteer sweep` runs them, and the runs table as DataFrames.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::{PyList, PyString};

use itersteer::record::atomic::write_atomically;
use itersteer::scenario::results::{SweepResults, FORMAT};
use itersteer::scenario::store::{columns, to_parquet, Provenance, Values};
use itersteer::scenario::sweep::{
    parse_seeds, parse_set, run_case_with, run_cases, world_files, Case, CaseResult, Format,
    RecordPolicy, Sweep,
};
use itersteer::steer::Supervisor;
use itersteer::world::World as LibWorld;

use crate::arrays::to_python;
use crate::errors::{os_error, value_error};
use crate::supervisor::PySupervisor;

/// A sweep's results: a row per run.
#[pyclass(frozen, module = "itersteer")]
pub struct Results {
    results: SweepResults,
    /// The directory the sweep wrote into, if any.
    #[pyo3(get)]
    out: Option<PathBuf>,
}

#[pymethods]
impl Results {
    /// Whether every run did what its world expects.
    #[getter]
    fn passed(&self) -> bool {
        self.results.ok()
    }

    /// Number of runs.
    fn __len__(&self) -> usize {
        self.results.cases.len()
    }

    /// The runs that did not do what their world expects, each as in
    /// `results.json`.
    fn failed_runs<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let failed: Vec<&CaseResult> = self.results.cases.iter().filter(|c| !c.ok).collect();
        failed.iter().map(|c| to_python(py, c)).collect()
    }

    /// The results as `results.json` holds them, as text.
    fn to_json(&self) -> String {
        self.results.to_json()
    }

    /// The runs table (the columns of `runs.parquet`) as a pandas DataFrame.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.frame(py, "to_pandas")
    }

    /// The runs table as a polars DataFrame.
    fn to_polars<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.frame(py, "to_polars")
    }

    /// The runs table as a pyarrow Table.
    fn to_arrow<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.frame(py, "to_arrow")
    }

    fn __repr__(&self) -> String {
        let failed = self.results.cases.iter().filter(|c| !c.ok).count();
        format!(
            "Results(runs={}, not_as_expected={failed})",
            self.results.cases.len()
        )
    }
}

impl Results {
    /// The table's columns as `(name, kind, values)`, made into a frame by
    /// `itersteer._frames.<how>`, which imports only its own library.
    fn frame<'py>(&self, py: Python<'py>, how: &str) -> PyResult<Bound<'py, PyAny>> {
        let list = PyList::empty(py);
        for column in columns(&self.results, &Provenance::this_version()) {
            let (kind, values) = match column.values {
                Values::Text(v) => ("text", v.into_pyobject(py)?.into_any()),
                Values::Integer(v) => ("integer", v.into_pyobject(py)?.into_any()),
                Values::Real(v) => ("real", v.into_pyobject(py)?.into_any()),
                Values::Flag(v) => ("flag", v.into_pyobject(py)?.into_any()),
            };
            list.append((column.name, kind, values))?;
        }
        py.import("itersteer._frames")?.call_method1(how, (list,))
    }
}

/// The world files `worlds` names: a path, or a list of them; a directory
/// stands for its `*.toml` files.
fn files_of(worlds: &Bound<'_, PyAny>) -> PyResult<Vec<PathBuf>> {
    let paths: Vec<PathBuf> = if worlds.is_instance_of::<PyString>() {
        vec![worlds.extract()?]
    } else if let Ok(one) = worlds.extract::<PathBuf>() {
        vec![one]
    } else {
        worlds
            .extract()
            .map_err(|_| value_error("worlds: give a world file, a directory, or a list of them"))?
    };
    let mut files = Vec::new();
    for path in &paths {
        files.extend(world_files(path).map_err(value_error)?);
    }
    Ok(files)
}

/// `seeds`: `None` (each world's own), a CLI range like `"1..50"`, or
/// an iterable of integers.
fn seeds_of(seeds: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<u64>>> {
    let Some(seeds) = seeds else {
        return Ok(None);
    };
    if let Ok(text) = seeds.cast::<PyString>() {
        return parse_seeds(&text.to_string())
            .map(Some)
            .map_err(value_error);
    }
    let list: Vec<u64> = seeds
        .try_iter()
        .and_then(|it| it.map(|x| x?.extract()).collect())
        .map_err(|_| value_error("seeds: give a range like \"1..50\" or integers"))?;
    Ok(Some(list))
}

/// `sets`: `{field: value or [values]}` or `["field=v1,v2", ...]`, as
/// the CLI's `--set`.
fn sets_of(sets: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, Vec<String>)>> {
    let Some(sets) = sets else {
        return Ok(Vec::new());
    };
    if let Ok(dict) = sets.cast::<pyo3::types::PyDict>() {
        let mut out = Vec::new();
        for (field, values) in dict.iter() {
            let field: String = field.extract()?;
            let values: Vec<Bound<'_, PyAny>> = if values.is_instance_of::<PyList>()
                || values.is_instance_of::<pyo3::types::PyTuple>()
            {
                values.extract()?
            } else {
                vec![values]
            };
            let values = values
                .iter()
                .map(crate::world::toml_value)
                .collect::<Result<Vec<_>, _>>()
                .map_err(|reason| value_error(format!("sets[{field:?}]: {reason}")))?;
            out.push((field, values));
        }
        return Ok(out);
    }
    let texts: Vec<String> = sets
        .extract()
        .map_err(|_| value_error("sets: give a dict or a list of \"field=v1,v2\" strings"))?;
    texts
        .iter()
        .map(|t| parse_set(t).map_err(value_error))
        .collect()
}

fn policy_of(record: &str) -> PyResult<RecordPolicy> {
    match record {
        "none" => Ok(RecordPolicy::None),
        "failed" => Ok(RecordPolicy::Failed),
        "all" => Ok(RecordPolicy::All),
        other => Err(value_error(format!(
            "record = '{other}': must be 'none', 'failed' or 'all'"
        ))),
    }
}

/// Runs `cases` on a pool of `jobs` threads while this thread polls for
/// Ctrl-C, which lets the runs under way end as `INTERRUPTED`.
fn in_parallel(
    py: Python<'_>,
    sweep: &Sweep,
    cases: &[&Case],
    policy: RecordPolicy,
    out: &Path,
    jobs: Option<usize>,
) -> PyResult<Vec<CaseResult>> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(jobs) = jobs {
        pool = pool.num_threads(jobs);
    }
    let pool = pool.build().map_err(value_error)?;
    let (stop, done) = (AtomicBool::new(false), AtomicBool::new(false));
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let stop = || stop.load(Ordering::SeqCst);
            let results = pool
                .install(|| run_cases(sweep, cases, (policy, Format::Mcap), out, &stop, &|_| {}));
            done.store(true, Ordering::SeqCst);
            results
        });
        while !done.load(Ordering::SeqCst) {
            if py.check_signals().is_err() {
                stop.store(true, Ordering::SeqCst);
            }
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(20)));
        }
        Ok(worker.join().expect("the sweep's thread ends"))
    })
}

/// One case at a time on this thread, each with a fresh Python supervisor.
fn one_by_one(
    py: Python<'_>,
    sweep: &Sweep,
    cases: &[&Case],
    policy: RecordPolicy,
    out: &Path,
    supervisor: &Py<PyAny>,
) -> PyResult<Vec<CaseResult>> {
    let interrupted = Arc::new(AtomicBool::new(false));
    let mut results = Vec::new();
    for case in cases {
        if interrupted.load(Ordering::SeqCst) || py.check_signals().is_err() {
            break;
        }
        // Checked before the case, so that a bad supervisor is an error.
        PySupervisor::new(
            py,
            supervisor,
            &sweep.worlds[case.variant],
            interrupted.clone(),
        )?;
        let mut make = |world: &LibWorld| -> Box<dyn Supervisor> {
            let made = PySupervisor::new(py, supervisor, world, interrupted.clone());
            Box::new(made.expect("checked above for this case's world"))
        };
        let stop = || interrupted.load(Ordering::SeqCst);
        let world = &sweep.worlds[case.variant];
        results.push(run_case_with(
            world,
            case,
            (policy, Format::Mcap),
            out,
            &stop,
            &mut make,
        ));
    }
    Ok(results)
}

/// Runs a sweep; see the stub file.
#[pyfunction]
#[pyo3(signature = (worlds, *, seeds = None, sets = None, jobs = None, out = None, record = "failed", supervisor = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    py: Python<'_>,
    worlds: &Bound<'_, PyAny>,
    seeds: Option<&Bound<'_, PyAny>>,
    sets: Option<&Bound<'_, PyAny>>,
    jobs: Option<usize>,
    out: Option<PathBuf>,
    record: &str,
    supervisor: Option<Py<PyAny>>,
) -> PyResult<Results> {
    if jobs == Some(0) {
        return Err(value_error("jobs = 0: needs at least one job"));
    }
    let files = files_of(worlds)?;
    let (seeds, sets) = (seeds_of(seeds)?, sets_of(sets)?);
    let policy = match &out {
        Some(_) => policy_of(record)?,
        None => RecordPolicy::None,
    };
    let sweep = Sweep::new(&files, &sets, seeds.as_deref()).map_err(value_error)?;
    let dir = out.clone().unwrap_or_else(|| PathBuf::from("."));
    if out.is_some() {
        std::fs::create_dir_all(&dir)
            .map_err(|e| os_error(format!("cannot create {}: {e}", dir.display())))?;
    }
    let cases: Vec<&Case> = sweep.cases.iter().collect();
    let results = match &supervisor {
        None => in_parallel(py, &sweep, &cases, policy, &dir, jobs)?,
        Some(object) => one_by_one(py, &sweep, &cases, policy, &dir, object)?,
    };
    let results = SweepResults {
        format: FORMAT.into(),
        total_cases: sweep.cases.len(),
        shards: Vec::new(),
        cases: results,
    };
    if out.is_some() {
        write_atomically(&dir.join("results.json"), results.to_json().as_bytes())
            .map_err(os_error)?;
        let table = to_parquet(&results, &Provenance::this_version()).map_err(os_error)?;
        write_atomically(&dir.join("runs.parquet"), &table).map_err(os_error)?;
    }
    Ok(Results { results, out })
}
