//! The native module of the `itersteer` Python package, `itersteer._itersteer`.
//!
//! A thin layer over the library: every number, verdict and message comes
//! from it, and nothing here decides anything of its own. Errors become
//! Python exceptions carrying the library's messages (`ValueError` for bad
//! input, `itersteer.PlanError` when the planner finds nothing, `OSError`
//! for files); no Rust panic crosses into Python. The GIL is released
//! while Rust runs, and Ctrl-C ends a run or a sweep as `INTERRUPTED`.

use pyo3::prelude::*;

mod arrays;
mod errors;
mod plan;
mod read;
mod run;
mod supervisor;
mod sweep;
mod world;

#[pymodule]
fn _itersteer(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PlanError", py.get_type::<errors::PlanError>())?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<supervisor::Profile>()?;
    m.add_class::<supervisor::SupervisorState>()?;
    m.add_class::<world::World>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_class::<run::Run>()?;
    m.add_class::<run::CheckRow>()?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_class::<sweep::Results>()?;
    m.add_function(wrap_pyfunction!(read::read, m)?)?;
    m.add_class::<read::Recording>()?;
    Ok(())
}
