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
use pyo3::types::PyDict;

use vigil::world::{self, Overrides, Scenario, WorldError as CoreWorldError};

use crate::convert::{json_to_py, py_to_toml};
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
    fn parse_generated(py: Python<'_>, text: String, name: String) -> PyResult<Self> {
        let scenario = world::parse(&text, &name, Overrides::default())
            .map_err(|e| world_error(py, &CoreWorldError { line: 0, column: 0, ..e }))?;
        Ok(Self { text, name, scenario })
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

#[pymethods]
impl World {
    /// Reads and validates a world file (as `vigil check`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        guarded(|| {
            let name = path.display().to_string();
            let scenario = world::load(&path).map_err(|e| world_error(py, &e))?;
            let text = std::fs::read_to_string(&path).map_err(|e| {
                world_error(
                    py,
                    &CoreWorldError {
                        file: name.clone(),
                        line: 0,
                        column: 0,
                        key: String::new(),
                        message: format!("cannot read the world file: {e}"),
                    },
                )
            })?;
            Ok(Self { text, name, scenario })
        })
    }

    /// A world from TOML text; `name` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>".to_owned()))]
    fn from_toml(py: Python<'_>, text: String, name: String) -> PyResult<Self> {
        guarded(|| Self::parse(py, text, name))
    }

    /// A world from a dict shaped like the TOML file.
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>) -> PyResult<Self> {
        guarded(|| {
            let value = py_to_toml(d.as_any(), "")?;
            let text = toml::to_string(&value).map_err(|e| PyValueError::new_err(format!("not a world: {e}")))?;
            Self::parse_generated(py, text, "<dict>".to_owned())
        })
    }

    /// A copy with values set at dotted keys, as studies set them.
    fn with_values(&self, py: Python<'_>, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        guarded(|| {
            let mut table: toml::Table =
                toml::from_str(&self.text).map_err(|e| PyValueError::new_err(e.to_string()))?;
            for (k, v) in values.iter() {
                let key: String = k.extract()?;
                let value = py_to_toml(&v, &key)?;
                vigil::study::points::set(&mut table, &key, value).map_err(|m| {
                    world_error(
                        py,
                        &CoreWorldError { file: self.name.clone(), line: 0, column: 0, key: key.clone(), message: m },
                    )
                })?;
            }
            let text = toml::to_string(&table).map_err(|e| PyValueError::new_err(e.to_string()))?;
            Self::parse_generated(py, text, self.name.clone())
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
