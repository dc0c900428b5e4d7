//! `vigil.World`: a resolved world, read from a file, TOML text or a dict,
//! and copies of it with values set at dotted keys (as studies set them).
//!
//! A world keeps its TOML text beside the resolved [`Scenario`], so that a
//! run with another seed or duration resolves the same text again with
//! [`Overrides`], as `vigil run --seed --duration` does. Text the package
//! wrote itself (from a dict, or with values set) has lines that are no
//! one's, so its errors name the key only (line and column 0).

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use vigil::world::{self, Overrides, Scenario, WorldError as CoreWorldError};

use crate::convert::{Budget, ValueError, json_to_py, py_to_toml};
use crate::errors::{guarded, world_error};

/// A resolved world (immutable).
#[pyclass(module = "vigil._vigil", frozen)]
pub(crate) struct World {
    text: String,
    pub(crate) name: String,
    pub(crate) scenario: Scenario,
}

impl World {
    fn parse(py: Python<'_>, text: String, name: String) -> PyResult<Self> {
        let scenario = world::parse(&text, &name, Overrides::default()).map_err(|e| world_error(py, &e))?;
        Ok(Self { text, name, scenario })
    }

    /// As `parse`, for text the package wrote (from a dict, or with values
    /// set): its lines are no one's, so errors name the key only.
    pub(crate) fn parse_generated(py: Python<'_>, text: String, name: String) -> PyResult<Self> {
        let scenario = world::parse(&text, &name, Overrides::default())
            .map_err(|e| world_error(py, &CoreWorldError { line: 0, column: 0, ..e }))?;
        Ok(Self { text, name, scenario })
    }

    /// The scenario again with world seed `seed` (no Python needed).
    /// The world's TOML text.
    pub(crate) fn text(&self) -> &str {
        &self.text
    }

    pub(crate) fn reseeded(&self, seed: u64) -> Result<Scenario, String> {
        world::parse(&self.text, &self.name, Overrides { seed: Some(seed), duration: None }).map_err(|e| e.to_string())
    }

    pub(crate) fn with_overrides(
        &self,
        py: Python<'_>,
        seed: Option<u64>,
        duration: Option<f64>,
    ) -> PyResult<Scenario> {
        if seed.is_none() && duration.is_none() {
            return Ok(self.scenario.clone());
        }
        world::parse(&self.text, &self.name, Overrides { seed, duration }).map_err(|e| world_error(py, &e))
    }
}

/// What `with_values` errors name as their file.
const WITH_VALUES: &str = "with_values";

/// An error at `key` of `file` with no line (values given from Python).
fn bound_error(file: &str, key: &str, message: String) -> CoreWorldError {
    CoreWorldError { file: file.to_owned(), line: 0, column: 0, key: key.to_owned(), message }
}

/// A value that could not become TOML: `WorldError` for a world file's
/// bounds, the Python error as it is otherwise.
fn value_error(py: Python<'_>, file: &str, e: ValueError) -> PyErr {
    match e {
        ValueError::Bound { key, message } => world_error(py, &bound_error(file, &key, message)),
        ValueError::Other(e) => e,
    }
}

#[pymethods]
impl World {
    /// Reads and validates a world file (as `vigil check`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        guarded(|| {
            let name = path.display().to_string();
            // Read once, under the command line's bound.
            let bytes = world::read_bounded(&path, "world").map_err(|e| world_error(py, &e))?;
            let scenario = world::parse_bytes(&bytes, &name, Overrides::default()).map_err(|e| world_error(py, &e))?;
            let text = String::from_utf8(bytes).map_err(|e| PyValueError::new_err(e.to_string()))?;
            Ok(Self { text, name, scenario })
        })
    }

    /// A world from TOML text; `name` names it in errors. Text over the
    /// world file's bound is refused before it is copied.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>".to_owned()))]
    fn from_toml(py: Python<'_>, text: &Bound<'_, PyString>, name: String) -> PyResult<Self> {
        guarded(|| {
            // Counted in characters before it is copied (UTF-8 is longer).
            let too_long = |bytes: usize| bytes > world::MAX_WORLD_BYTES;
            let chars = text.len()?;
            let text = if too_long(chars) { std::borrow::Cow::Borrowed("") } else { text.to_cow()? };
            if too_long(chars) || too_long(text.len()) {
                let size =
                    if too_long(chars) { format!("{chars} characters") } else { format!("{} bytes", text.len()) };
                let message =
                    format!("the text is {size}; world files are limited to {} bytes", world::MAX_WORLD_BYTES);
                return Err(world_error(py, &bound_error(&name, "", message)));
            }
            Self::parse(py, text.into_owned(), name)
        })
    }

    /// A world from a dict shaped like the TOML file, within a world file's
    /// size and depth.
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>) -> PyResult<Self> {
        guarded(|| {
            let value = py_to_toml(d.as_any(), "", &mut Budget::new()).map_err(|e| value_error(py, "<dict>", e))?;
            let text = toml::to_string(&value).map_err(|e| PyValueError::new_err(format!("not a world: {e}")))?;
            Self::parse_generated(py, text, "<dict>".to_owned())
        })
    }

    /// A copy with values set at dotted keys, as studies set them. Errors
    /// the values cause are located at them: "with_values: `world.dt`: …".
    fn with_values(&self, py: Python<'_>, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        guarded(|| {
            let mut table: toml::Table =
                toml::from_str(&self.text).map_err(|e| PyValueError::new_err(e.to_string()))?;
            let mut budget = Budget::new();
            let mut keys = Vec::with_capacity(values.len());
            for (k, v) in values.iter() {
                let key: String = k.extract()?;
                let value = py_to_toml(&v, &key, &mut budget).map_err(|e| value_error(py, WITH_VALUES, e))?;
                vigil::study::points::set(&mut table, &key, value)
                    .map_err(|m| world_error(py, &bound_error(WITH_VALUES, &key, m)))?;
                keys.push(key);
            }
            let text = toml::to_string(&table).map_err(|e| PyValueError::new_err(e.to_string()))?;
            let scenario = world::parse(&text, &self.name, Overrides::default()).map_err(|e| {
                // The base world is valid: the values made the error. At the
                // one it names, or (a rule between keys) at all of them.
                let names = |k: &str| {
                    e.key == k || e.key.starts_with(&format!("{k}.")) || k.starts_with(&format!("{}.", e.key))
                };
                let file = if keys.iter().any(|k| !e.key.is_empty() && names(k)) {
                    WITH_VALUES.to_owned()
                } else {
                    format!("{WITH_VALUES} ({}) on {}", keys.join(", "), self.name)
                };
                world_error(py, &CoreWorldError { file, line: 0, column: 0, ..e })
            })?;
            Ok(Self { text, name: self.name.clone(), scenario })
        })
    }

    /// The resolved scenario, as summary.json's `scenario` entry.
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let value = guarded(|| Ok(vigil::report::scenario::scenario_json(&self.scenario)))?;
        json_to_py(py, &value)
    }

    /// What `vigil check` warns about.
    fn warnings(&self) -> Vec<String> {
        self.scenario.warnings()
    }

    /// The world's TOML text.
    fn to_toml(&self) -> String {
        self.text.clone()
    }

    #[getter]
    fn name(&self) -> String {
        self.scenario.name.clone()
    }

    #[getter]
    fn agents(&self) -> usize {
        self.scenario.slots.len()
    }

    #[getter]
    fn duration(&self) -> f64 {
        self.scenario.duration
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.scenario.dt
    }

    fn __repr__(&self) -> String {
        format!("World({:?}, {} agents, {} s)", self.scenario.name, self.scenario.slots.len(), self.scenario.duration)
    }
}
