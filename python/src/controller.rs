//! A Python controller inside the pipeline: any callable `view -> (N, 2)`
//! (or an object with `reset(world, seed)` and `__call__(view)`) as a
//! [`vigil::control::Controller`], called at each controller tick with the
//! GIL taken back, its commands then going through the period, latency,
//! safety filter, limits and actuators as the law's do.
//!
//! The view is a dict of NumPy arrays, one per quantity (see
//! `vigil/__init__.pyi`, `ControllerView`). An exception in the controller,
//! or a result of the wrong shape, stops the run: the error is kept here
//! (the agents get zero commands until the run checks it: after each step
//! of a `Simulation`, within 64 steps in `vigil.run`, and a sweep's worker
//! stops its run at once) and raised by the call that stepped.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use numpy::PyReadonlyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use vigil::control::{Controller, TeamView};
use vigil::formation::Controls;

use crate::convert::{leaders_dict, point_dict, put};

/// The first error a Python controller raised, shared with the call that
/// steps the run.
pub(crate) type ControllerError = Arc<Mutex<Option<PyErr>>>;

/// A Python callable as a controller of the team.
pub(crate) struct PyController {
    callable: Py<PyAny>,
    error: ControllerError,
    /// Raised on an error, to end the run at its next check.
    stop: Option<Arc<AtomicBool>>,
}

impl PyController {
    /// `controller` for a world with `seed`: its `reset(world, seed)` called
    /// first when it has one.
    pub(crate) fn new(
        py: Python<'_>,
        controller: Py<PyAny>,
        world: &Bound<'_, PyAny>,
        seed: u64,
    ) -> PyResult<(Self, ControllerError)> {
        let c = controller.bind(py);
        if !c.is_callable() {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "controller: expected a callable view -> (N, 2) array, or an object with reset(world, seed) and \
                 __call__(view), got {}",
                c.get_type().name()?
            )));
        }
        if c.hasattr("reset")? {
            c.call_method1("reset", (world, seed))?;
        }
        let error = ControllerError::default();
        Ok((Self { callable: controller, error: error.clone(), stop: None }, error))
    }

    /// Raises `stop` when the controller fails.
    pub(crate) fn stopping(mut self, stop: Arc<AtomicBool>) -> Self {
        self.stop = Some(stop);
        self
    }

    /// The controller's commands for `view`.
    fn call(&self, py: Python<'_>, view: &TeamView<'_>, out: &mut [Controls]) -> PyResult<()> {
        let d = view_dict(py, view)?;
        let result = self.callable.bind(py).call1((d,))?;
        let array = py.import("numpy")?.call_method1("asarray", (result, "float64"))?;
        let shape = array.getattr("shape")?.to_string();
        let array: PyReadonlyArray2<'_, f64> = array.extract().map_err(|_| {
            PyValueError::new_err(format!(
                "controller: expected an (N, 2) array of (ω rad/s, u m/s²), got shape {shape}"
            ))
        })?;
        let a = array.as_array();
        let n = view.len();
        if a.shape() != [n, 2] {
            return Err(PyValueError::new_err(format!(
                "controller: expected an ({n}, 2) array of (ω rad/s, u m/s²), got shape {:?}",
                a.shape()
            )));
        }
        for (i, out) in out.iter_mut().enumerate() {
            let (turn_rate, accel) = (a[[i, 0]], a[[i, 1]]);
            if view.alive[i] && !(turn_rate.is_finite() && accel.is_finite()) {
                return Err(PyValueError::new_err(format!(
                    "controller: expected finite numbers, got ({turn_rate}, {accel}) for agent {i} at t = {} s",
                    view.time
                )));
            }
            *out = Controls { turn_rate, accel };
        }
        Ok(())
    }
}

impl Controller for PyController {
    fn commands(&mut self, view: &TeamView<'_>, out: &mut [Controls]) {
        Python::with_gil(|py| {
            let mut kept = self.error.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            if kept.is_some() {
                out.fill(Controls::default());
                return;
            }
            if let Err(e) = self.call(py, view, out) {
                *kept = Some(e);
                out.fill(Controls::default());
                if let Some(stop) = &self.stop {
                    stop.store(true, Ordering::Relaxed);
                }
            }
        });
    }

    fn name(&self) -> &str {
        "python"
    }
}

/// A run's controller of the user's own, if any, and where its errors go.
pub(crate) type OwnController = (Option<Box<dyn Controller>>, Option<ControllerError>);

/// `controller` (a Python object, if given) as a run's controller for a
/// world with `seed`, reset first, with the slot its errors go to.
pub(crate) fn own_controller(
    py: Python<'_>,
    controller: Option<Py<PyAny>>,
    world: &Bound<'_, PyAny>,
    seed: u64,
) -> PyResult<OwnController> {
    Ok(match controller {
        Some(c) => {
            let (c, e) = PyController::new(py, c, world, seed)?;
            (Some(Box::new(c)), Some(e))
        }
        None => (None, None),
    })
}

/// The error a controller raised, if any, taken.
pub(crate) fn take_error(error: &Option<ControllerError>) -> Option<PyErr> {
    error.as_ref().and_then(|e| e.lock().unwrap_or_else(std::sync::PoisonError::into_inner).take())
}

/// The view as a dict of NumPy arrays.
pub(crate) fn view_dict<'py>(py: Python<'py>, v: &TeamView<'_>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time", v.time)?;
    d.set_item("hold", v.hold)?;
    let each = |f: &dyn Fn(usize) -> f64| (0..v.len()).map(f).collect::<Vec<f64>>();
    put(py, &d, "x", each(&|i| v.agents[i].position.x))?;
    put(py, &d, "y", each(&|i| v.agents[i].position.y))?;
    put(py, &d, "theta", each(&|i| v.agents[i].heading()))?;
    put(py, &d, "v", each(&|i| v.agents[i].speed))?;
    put(py, &d, "omega", v.turn_rates.to_vec())?;
    put(py, &d, "alive", v.alive.to_vec())?;
    let points: Vec<_> = v.slots.iter().map(|s| s.point(v.leaders)).collect();
    put(py, &d, "slot_x", points.iter().map(|p| p.position.x).collect())?;
    put(py, &d, "slot_y", points.iter().map(|p| p.position.y).collect())?;
    put(py, &d, "slot_vx", points.iter().map(|p| p.velocity.x).collect())?;
    put(py, &d, "slot_vy", points.iter().map(|p| p.velocity.y).collect())?;
    match v.target {
        Some(t) => d.set_item("target", point_dict(py, &t)?)?,
        None => d.set_item("target", py.None())?,
    }
    d.set_item("leaders", leaders_dict(py, v.leaders)?)?;
    d.set_item("sensing_range", v.sensing_range)?;
    if v.sensing_range.is_finite() {
        let lists = PyList::empty(py);
        for i in 0..v.len() {
            let near: Vec<i64> = v.neighbours(i).map(|j| j as i64).collect();
            lists.append(numpy::IntoPyArray::into_pyarray(near, py))?;
        }
        d.set_item("neighbours", lists)?;
    } else {
        // Without a sensor range every live agent sees every other.
        d.set_item("neighbours", py.None())?;
    }
    Ok(d)
}
