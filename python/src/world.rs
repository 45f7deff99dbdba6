//! `itersteer.World`: a validated world file, and changed copies of it.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use itersteer::world::{self as lib, Override, DEFAULT_WORLD, DEFAULT_WORLD_NAME};

use crate::arrays::to_python;
use crate::errors::{os_error, value_error, world_error};

/// A validated world: the robot, the path, the obstacles, the supervisor
/// and the criteria its runs are judged by (the format of `worlds/*.toml`).
#[pyclass(frozen, module = "itersteer")]
#[derive(Clone)]
pub struct World {
    pub(crate) world: lib::World,
    /// The text and name it was parsed from, before any overrides.
    text: String,
    file: String,
    overrides: Vec<Override>,
}

impl World {
    fn parse(text: String, file: String, overrides: Vec<Override>) -> PyResult<World> {
        let world = if overrides.is_empty() {
            lib::World::parse(&text, &file)
        } else {
            lib::World::parse_with(&text, &file, &overrides)
        }
        .map_err(|e| world_error(&e))?;
        Ok(World {
            world,
            text,
            file,
            overrides,
        })
    }
}

#[pymethods]
impl World {
    /// Reads and validates a world file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<World> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| os_error(format!("{file}: cannot read the world file: {e}")))?;
        World::parse(text, file, Vec::new())
    }

    /// Parses and validates world text; `name` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn from_toml(text: String, name: &str) -> PyResult<World> {
        World::parse(text, name.to_string(), Vec::new())
    }

    /// The world embedded in the package: the S-curve (`worlds/s_curve.toml`).
    #[staticmethod]
    fn default() -> PyResult<World> {
        World::parse(
            DEFAULT_WORLD.to_string(),
            DEFAULT_WORLD_NAME.to_string(),
            Vec::new(),
        )
    }

    /// A changed copy: `{"supervisor.replan_period": 0.1}` sets that field,
    /// validated with the same messages as the CLI's `--set`.
    fn with_overrides(&self, overrides: &Bound<'_, PyDict>) -> PyResult<World> {
        let mut all = self.overrides.clone();
        for (field, value) in overrides.iter() {
            let field: String = field
                .extract()
                .map_err(|_| value_error(format!("override key {field}: must be a field name")))?;
            let value = toml_value(&value)
                .map_err(|reason| value_error(format!("override {field}: {reason}")))?;
            all.retain(|o| o.field != field);
            all.push(Override { field, value });
        }
        World::parse(self.text.clone(), self.file.clone(), all)
    }

    /// The world as TOML text, overrides applied.
    fn to_toml(&self) -> String {
        self.world.source.clone()
    }

    /// The world's name.
    #[getter]
    fn name(&self) -> String {
        self.world.spec.name.clone()
    }

    /// Where it came from, with its overrides, as errors name it.
    #[getter]
    fn file(&self) -> String {
        self.world.file.clone()
    }

    /// Its own seed (`sim.seed`).
    #[getter]
    fn seed(&self) -> u64 {
        self.world.spec.sim.seed
    }

    /// The velocity, acceleration and jerk limits, SI units.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.world.limits())
    }

    /// Length of the path to the goal, m.
    #[getter]
    fn goal_s(&self) -> f64 {
        self.world.goal_s
    }

    fn __repr__(&self) -> String {
        format!(
            "World(name={:?}, file={:?})",
            self.world.spec.name, self.world.file
        )
    }
}

/// A Python value as the TOML text of an override: `True` is `true`, a
/// number its shortest exact form, a list a TOML array, a string itself
/// (as `--set` takes an unquoted word).
pub(crate) fn toml_value(value: &Bound<'_, PyAny>) -> Result<String, String> {
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(b.is_true().to_string());
    }
    if value.is_instance_of::<PyInt>() {
        let n: i64 = value.extract().map_err(|e: PyErr| e.to_string())?;
        return Ok(n.to_string());
    }
    if value.is_instance_of::<PyFloat>() {
        let x: f64 = value.extract().map_err(|e: PyErr| e.to_string())?;
        return Ok(float_text(x));
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(s.to_string());
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()
            .map_err(|e| e.to_string())?
            .map(|item| toml_value(&item.map_err(|e| e.to_string())?))
            .collect::<Result<Vec<_>, _>>()?;
        return Ok(format!("[{}]", items.join(", ")));
    }
    let kind = value
        .get_type()
        .name()
        .map_or("?".to_string(), |n| n.to_string());
    Err(format!(
        "a value of type {kind}: give a bool, a number, a string or a list"
    ))
}

fn float_text(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else if x == x.trunc() && x.abs() < 1e15 {
        // TOML needs the point: `2` would be an integer.
        format!("{x:.1}")
    } else {
        format!("{x:?}")
    }
}
