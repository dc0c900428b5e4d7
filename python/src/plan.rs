//! `vigil.plan`: `vigil plan --json` from Python, the naive, paper and
//! exact ring sizes for a target, from a world or from the CLI's flags (a
//! plan is data: it runs nothing).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::json_to_py;
use crate::errors::{guarded, run_error};
use crate::world::World;

/// `vigil plan --json`: from a world, or from the CLI's flags.
#[pyfunction]
#[pyo3(signature = (world = None, *, fov_deg = None, speed_min = None, speed_max = None, axis_deg = None, radius = None, spin_deg_s = None, target_speed = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan<'py>(
    py: Python<'py>,
    world: Option<&World>,
    fov_deg: Option<f64>,
    speed_min: Option<f64>,
    speed_max: Option<f64>,
    axis_deg: Option<f64>,
    radius: Option<f64>,
    spin_deg_s: Option<f64>,
    target_speed: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let flags =
        vigil::cli::plan::PlanFlags { fov_deg, speed_min, speed_max, axis_deg, radius, spin_deg_s, target_speed };
    let value = guarded(|| {
        vigil::cli::plan::plan_json(world.map(|w| &w.scenario), &flags).map_err(|e| match e {
            vigil::cli::CliError::Input(m) => PyValueError::new_err(m),
            other => run_error(format!("{other:?}")),
        })
    })?;
    json_to_py(py, &value)
}
