//! Values across the boundary: Python values as TOML (a world from a dict,
//! values set at dotted keys), JSON documents as Python objects, columns as
//! NumPy arrays, and the `plant` argument as a [`PlantKind`].
//!
//! Whole columns cross as one NumPy array each ([`put`]), never a Python
//! call per agent. NumPy arrays and scalars given as values are the Python
//! values they hold (`tolist()`): an `np.bool_` is a bool, an array a list.

use numpy::IntoPyArray;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use vigil::formation::{LeaderState, PointState};
use vigil::sim::PlantKind;

use crate::errors::run_error;

pub(crate) fn plant_kind(name: &str) -> PyResult<PlantKind> {
    match name {
        "physics" => Ok(PlantKind::Physics),
        "kinematic" => Ok(PlantKind::Kinematic),
        other => Err(PyValueError::new_err(format!("plant: expected \"physics\" or \"kinematic\", got \"{other}\""))),
    }
}

/// A JSON value as Python objects (through the `json` module: exact for
/// floats, which serde_json writes in their shortest round-trip form).
pub(crate) fn json_to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| run_error(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Nesting deeper than a world file may (32 levels) is refused.
const MAX_DEPTH: usize = vigil::world::MAX_NESTING;

/// The most a value given from Python may hold, in bytes of the TOML it
/// would be: the world file's bound. Each number or bool counts 8 bytes, a
/// string or key its length plus 3; a list, dict or array is refused
/// before its items are gathered when they could not fit at 8 bytes each.
pub(crate) const MAX_VALUE_BYTES: usize = vigil::world::MAX_WORLD_BYTES;

/// Why a Python value could not become TOML: beyond a world file's bounds
/// (size, depth: a `WorldError` at `key`), or not a value TOML has.
pub(crate) enum ValueError {
    Bound { key: String, message: String },
    Other(PyErr),
}

impl From<PyErr> for ValueError {
    fn from(e: PyErr) -> Self {
        ValueError::Other(e)
    }
}

/// What is left of [`MAX_VALUE_BYTES`] while values are converted.
pub(crate) struct Budget(usize);

impl Budget {
    pub(crate) fn new() -> Self {
        Budget(MAX_VALUE_BYTES)
    }

    fn spend(&mut self, bytes: usize, key: &str) -> Result<(), ValueError> {
        self.afford(bytes, key)?;
        self.0 -= bytes;
        Ok(())
    }

    /// Refuses what could not fit, before it is gathered.
    fn afford(&self, bytes: usize, key: &str) -> Result<(), ValueError> {
        if bytes > self.0 {
            return Err(ValueError::Bound {
                key: key.to_owned(),
                message: format!(
                    "the values hold more than {MAX_VALUE_BYTES} bytes of TOML, the limit for world files"
                ),
            });
        }
        Ok(())
    }
}

/// A Python value as TOML (bool, int, float, str, list, tuple, dict),
/// within `budget`.
pub(crate) fn py_to_toml(value: &Bound<'_, PyAny>, key: &str, budget: &mut Budget) -> Result<toml::Value, ValueError> {
    py_to_toml_at(value, key, 0, budget)
}

fn py_to_toml_at(
    value: &Bound<'_, PyAny>,
    key: &str,
    depth: usize,
    budget: &mut Budget,
) -> Result<toml::Value, ValueError> {
    if depth > MAX_DEPTH {
        return Err(ValueError::Bound {
            key: key.to_owned(),
            message: format!(
                "nests deeper than {MAX_DEPTH} levels (a world file may not; is the dict its own member?)"
            ),
        });
    }
    if value.is_instance_of::<PyString>() {
        // Measured before it is copied (in characters: UTF-8 is longer).
        budget.afford(value.len()?, key)?;
        let s = value.downcast::<PyString>().map_err(PyErr::from)?.to_cow()?;
        budget.spend(s.len() + 3, key)?;
        return Ok(toml::Value::String(s.into_owned()));
    }
    if let Ok(d) = value.downcast::<PyDict>() {
        budget.afford(d.len().saturating_mul(8), key)?;
    } else if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        budget.afford(value.len()?.saturating_mul(8), key)?;
    } else if !value.hasattr("dtype")? {
        budget.spend(8, key)?;
    }
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(value.extract()?));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if let Ok(d) = value.downcast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String =
                k.extract().map_err(|_| PyTypeError::new_err(format!("`{key}`: table keys must be strings")))?;
            budget.spend(k.len() + 3, key)?;
            let inner = if key.is_empty() { k.clone() } else { format!("{key}.{k}") };
            table.insert(k, py_to_toml_at(&v, &inner, depth + 1, budget)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut items = Vec::with_capacity(value.len()?);
        for item in value.try_iter()? {
            items.push(py_to_toml_at(&item?, key, depth + 1, budget)?);
        }
        return Ok(toml::Value::Array(items));
    }
    if value.hasattr("tolist")? && value.hasattr("dtype")? {
        // NumPy arrays and scalars as the Python values they hold (a
        // np.bool_ a bool, not the number 1.0; an array a list), refused
        // by their size before they are listed.
        if let Ok(size) = value.getattr("size").and_then(|s| s.extract::<usize>()) {
            budget.afford(size.saturating_mul(8), key)?;
        }
        return py_to_toml_at(&value.call_method0("tolist")?, key, depth + 1, budget);
    }
    if let Ok(f) = value.call_method0("__float__").and_then(|f| f.extract::<f64>()) {
        // Other numbers.
        if value.call_method0("__index__").is_ok() {
            return Ok(toml::Value::Integer(value.call_method0("__index__")?.extract()?));
        }
        return Ok(toml::Value::Float(f));
    }
    Err(ValueError::Other(PyTypeError::new_err(format!(
        "`{key}`: expected a bool, number, string, list or dict, got {}",
        value.get_type().name()?
    ))))
}

/// A column as a NumPy array at `key` of `d`.
pub(crate) fn put<'py, T: numpy::Element>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    key: &str,
    v: Vec<T>,
) -> PyResult<()> {
    d.set_item(key, v.into_pyarray(py))
}

/// A point's state as a dict: `x`, `y`, `vx`, `vy` (m, m/s), `heading`
/// (rad), `speed` (m/s).
pub(crate) fn point_dict<'py>(py: Python<'py>, p: &PointState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x", p.position.x)?;
    d.set_item("y", p.position.y)?;
    d.set_item("vx", p.velocity.x)?;
    d.set_item("vy", p.velocity.y)?;
    d.set_item("heading", p.heading)?;
    d.set_item("speed", p.velocity.norm())?;
    Ok(d)
}

/// The leaders as a dict: `x1`, `y1`, `x2`, `y2` (m), `frame_angle` (rad).
pub(crate) fn leaders_dict<'py>(py: Python<'py>, l: &LeaderState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x1", l.first.position.x)?;
    d.set_item("y1", l.first.position.y)?;
    d.set_item("x2", l.second.position.x)?;
    d.set_item("y2", l.second.position.y)?;
    d.set_item("frame_angle", l.frame_angle())?;
    Ok(d)
}
