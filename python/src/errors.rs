//! The library's errors as Python exceptions, their messages unchanged.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use itersteer::mtc;
use itersteer::world::WorldError;

pyo3::create_exception!(
    itersteer,
    PlanError,
    PyRuntimeError,
    "The planner found no plan: no horizon up to `max_steps` meets every limit, or the solver failed. Bad input is a ValueError instead."
);

/// A planner error: `ValueError` for input the planner refuses, else
/// [`PlanError`].
pub fn plan_error(e: &mtc::PlanError) -> PyErr {
    match e {
        mtc::PlanError::InvalidInput { .. }
        | mtc::PlanError::InvalidCap { .. }
        | mtc::PlanError::StartOutsideLimits { .. } => PyValueError::new_err(e.to_string()),
        _ => PlanError::new_err(e.to_string()),
    }
}

/// A world error: `OSError` when the file cannot be read, else `ValueError`.
pub fn world_error(e: &WorldError) -> PyErr {
    match e {
        WorldError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Any other error of the library, with its message.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A failure writing or reading a file.
pub fn os_error(e: impl std::fmt::Display) -> PyErr {
    PyOSError::new_err(e.to_string())
}
