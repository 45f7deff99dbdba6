//! `itersteer.read`: a recording as NumPy arrays per channel, for
//! analysis notebooks.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use itersteer::record::read::{read as read_log, RunLog};

use crate::arrays::frozen;
use crate::errors::{os_error, value_error};

/// A recorded run: its channels as columns of read-only arrays, its
/// replans and its metadata.
#[pyclass(frozen, module = "itersteer")]
pub struct Recording {
    log: RunLog,
    /// The file it was read from.
    #[pyo3(get)]
    path: PathBuf,
}

type Columns = Vec<(&'static str, Vec<f64>)>;

/// Columns out of samples: `at(sample)` gives each column's value.
fn columns<T, const N: usize>(
    samples: &[T],
    names: [&'static str; N],
    at: impl Fn(&T) -> [f64; N],
) -> Columns {
    let rows: Vec<[f64; N]> = samples.iter().map(at).collect();
    names
        .iter()
        .enumerate()
        .map(|(i, &name)| (name, rows.iter().map(|r| r[i]).collect()))
        .collect()
}

impl Recording {
    fn channel(&self, topic: &str) -> Option<Columns> {
        let log = &self.log;
        Some(match topic {
            "/robot/pose" => columns(&log.poses, ["t", "x", "y"], |p| [p.0, p.1, p.2]),
            "/state" => columns(
                &log.states,
                [
                    "t",
                    "v_measured",
                    "v_true",
                    "v_reference",
                    "a_measured",
                    "a_true",
                    "a_reference",
                    "j_measured",
                    "j_true",
                    "j_reference",
                ],
                |x| {
                    [
                        x.t, x.v[0], x.v[1], x.v[2], x.a[0], x.a[1], x.a[2], x.j[0], x.j[1], x.j[2],
                    ]
                },
            ),
            "/tracking" => columns(
                &log.tracking,
                ["t", "cross_track", "heading_error", "along_track"],
                |x| [x.0, x.1, x.2, x.3],
            ),
            "/estimate" => columns(
                &log.estimates,
                [
                    "t",
                    "error_s",
                    "error_v",
                    "error_a",
                    "std_s",
                    "std_v",
                    "std_a",
                    "fix_innovation",
                ],
                |x| {
                    let fix = x.fix_innovation.unwrap_or(f64::NAN);
                    [
                        x.t, x.error[0], x.error[1], x.error[2], x.std[0], x.std[1], x.std[2], fix,
                    ]
                },
            ),
            "/planner/timing" => vec![("solve_time_ms", log.solve_times_ms.clone())],
            _ => return None,
        })
    }
}

/// The channels `Recording.channels` holds, in order.
const CHANNELS: [&str; 5] = [
    "/robot/pose",
    "/state",
    "/tracking",
    "/estimate",
    "/planner/timing",
];

#[pymethods]
impl Recording {
    /// Every channel read, by topic: a dict of column name to array.
    /// `/robot/pose`: `t, x, y`; `/state`: `t` and the measured, true and
    /// reference `v, a, j`; `/tracking`: `t, cross_track, heading_error,
    /// along_track`; `/estimate`: `t`, the errors and standard deviations
    /// of `s, v, a`, `fix_innovation` (NaN without a fix);
    /// `/planner/timing`: `solve_time_ms` (empty unless recorded). SI units.
    #[getter]
    fn channels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let all = PyDict::new(py);
        for topic in CHANNELS {
            all.set_item(topic, self.__getitem__(py, topic)?)?;
        }
        Ok(all)
    }

    /// One channel, e.g. `recording["/state"]["v_true"]`.
    fn __getitem__<'py>(&self, py: Python<'py>, topic: &str) -> PyResult<Bound<'py, PyDict>> {
        let columns = self.channel(topic).ok_or_else(|| {
            pyo3::exceptions::PyKeyError::new_err(format!(
                "{topic}: not a channel of this reader; it reads {}",
                CHANNELS.join(", ")
            ))
        })?;
        let d = PyDict::new(py);
        for (name, values) in columns {
            let array: Py<PyArray1<f64>> = frozen(py, values)?;
            d.set_item(name, array)?;
        }
        Ok(d)
    }

    /// The replans of `/planner/stats`, in order: dicts of `t` (s),
    /// `outcome` (e.g. `planned`; `None` for a name this version does not
    /// know), `kf_star`, `tf` (s) and `recovery`.
    #[getter]
    fn replans<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.log
            .replans
            .iter()
            .map(|r| {
                let d = PyDict::new(py);
                d.set_item("t", r.t)?;
                d.set_item("outcome", r.outcome.map(|k| k.name()))?;
                d.set_item("kf_star", r.kf_star)?;
                d.set_item("tf", r.tf)?;
                d.set_item("recovery", r.recovery)?;
                Ok(d)
            })
            .collect()
    }

    /// The limits of `v` (m/s), `a` (m/s²) and `j` (m/s³) from `/limits`.
    #[getter]
    fn limits(&self) -> (f64, f64, f64) {
        let [v, a, j] = self.log.limits;
        (v, a, j)
    }

    /// The recording's metadata records, by name: dicts of text.
    #[getter]
    fn metadata<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::arrays::to_python(py, &self.log.metadata)
    }

    /// The name of the world the run ran.
    #[getter]
    fn world(&self) -> String {
        self.log.world().to_string()
    }

    fn __repr__(&self) -> String {
        format!(
            "Recording(path={:?}, world={:?}, replans={})",
            self.path,
            self.log.world(),
            self.log.replans.len()
        )
    }
}

/// Reads an itersteer recording (an MCAP file).
#[pyfunction]
pub fn read(py: Python<'_>, path: PathBuf) -> PyResult<Recording> {
    let bytes = std::fs::read(&path)
        .map_err(|e| os_error(format!("{}: cannot read: {e}", path.display())))?;
    let log = py
        .detach(|| read_log(&bytes))
        .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
    Ok(Recording { log, path })
}
