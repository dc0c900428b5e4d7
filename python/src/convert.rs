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
const MAX_DEPTH: usize = 32;

/// A Python value as TOML (bool, int, float, str, list, tuple, dict).
pub(crate) fn py_to_toml(value: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    py_to_toml_at(value, key, 0)
}

fn py_to_toml_at(value: &Bound<'_, PyAny>, key: &str, depth: usize) -> PyResult<toml::Value> {
    if depth > MAX_DEPTH {
        return Err(PyValueError::new_err(format!(
            "`{key}`: nests deeper than {MAX_DEPTH} levels (a world file may not; is the dict its own member?)"
        )));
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
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(d) = value.downcast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String =
                k.extract().map_err(|_| PyTypeError::new_err(format!("`{key}`: table keys must be strings")))?;
            let inner = if key.is_empty() { k.clone() } else { format!("{key}.{k}") };
            table.insert(k, py_to_toml_at(&v, &inner, depth + 1)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = value.try_iter()?.collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(
            items.iter().map(|v| py_to_toml_at(v, key, depth + 1)).collect::<PyResult<_>>()?,
        ));
    }
    if value.hasattr("tolist")? && value.hasattr("dtype")? {
        // NumPy arrays and scalars as the Python values they hold (a
        // np.bool_ a bool, not the number 1.0; an array a list).
        return py_to_toml_at(&value.call_method0("tolist")?, key, depth + 1);
    }
    if let Ok(f) = value.call_method0("__float__").and_then(|f| f.extract::<f64>()) {
        // Other numbers.
        if value.call_method0("__index__").is_ok() {
            return Ok(toml::Value::Integer(value.call_method0("__index__")?.extract()?));
        }
        return Ok(toml::Value::Float(f));
    }
    Err(PyTypeError::new_err(format!(
        "`{key}`: expected a bool, number, string, list or dict, got {}",
        value.get_type().name()?
    )))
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
