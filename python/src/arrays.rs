//! NumPy arrays out of Rust vectors, and a JSON value as Python objects.

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `values` as a read-only 1-D float array: a view of a result, not a
/// buffer to write into.
pub fn frozen(py: Python<'_>, values: Vec<f64>) -> PyResult<Py<PyArray1<f64>>> {
    let array = values.into_pyarray(py);
    freeze(array.as_any())?;
    Ok(array.unbind())
}

/// Rows of two numbers as a read-only `(n, 2)` float array.
pub fn frozen_pairs(py: Python<'_>, rows: &[[f64; 2]]) -> PyResult<Py<PyArray2<f64>>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    let array = flat.into_pyarray(py).reshape([rows.len(), 2])?;
    freeze(array.as_any())?;
    Ok(array.unbind())
}

fn freeze(array: &Bound<'_, PyAny>) -> PyResult<()> {
    let flags = PyDict::new(array.py());
    flags.set_item("write", false)?;
    array.call_method("setflags", (), Some(&flags))?;
    Ok(())
}

/// A serializable value as the Python objects `json.loads` makes of it: the
/// same keys and numbers as the CLI's JSON.
pub fn to_python<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(crate::errors::value_error)?;
    py.import("json")?.call_method1("loads", (text,))
}
