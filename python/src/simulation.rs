//! `vigil.Simulation`: a world stepped from Python, for your own
//! controllers. Each step is the world's law (eq. 5, or the go-to-goal
//! law), a controller of yours called at stage 4 (`controller=`), or the
//! commands you pass to `step`, through the same limits, safety filter and
//! actuators as `vigil.run`; the run is recorded as `vigil.run` records it,
//! and `result()` gives the same `Run` (with `trajectory=True`, its files).
//!
//! The state and the law's commands cross as whole NumPy arrays, one per
//! quantity (never a Python call per agent); `run` steps without the GIL,
//! in chunks of [`PROGRESS_EVERY`](vigil::sim::run::PROGRESS_EVERY) steps
//! with a check for Ctrl-C between them.

use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use vigil::control::observation::{Observations, team_reward, width};
use vigil::formation::Controls;
use vigil::report::summary::{BUILT_IN, metrics_json};
use vigil::sim::run::{Observer, Recording, sensing_range};
use vigil::sim::{PlantKind, StepSink, StepView};
use vigil::world::Scenario;

use crate::controller::{ControllerError, own_controller, take_error, view_dict};
use crate::convert::{json_to_py, leaders_dict, plant_kind, point_dict, put};
use crate::errors::{guarded, run_error};
use crate::plant::{LastStep, Plant};
use crate::recorder::Recorder;
use crate::run::{Run, TempTrajectory, finish_run, start_recorder};
use crate::world::World;

/// What a `Simulation` keeps of its steps besides the metrics: the run's
/// files (with `trajectory=True`), and the last step's coverage and
/// contacts (for rewards).
struct Watch {
    files: Option<Recorder>,
    last: LastStep,
}

impl Observer for Watch {
    fn every_step(&mut self, v: &StepView<'_>) {
        self.last.record(v);
        if let Some(files) = self.files.as_mut() {
            files.every_step(v);
        }
    }

    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        match self.files.as_mut() {
            Some(files) => files.observe(v),
            None => Ok(()),
        }
    }
}

/// Stepping, or asking for the run, after `result()` ended it.
fn ended() -> PyErr {
    run_error("this simulation has ended: result() was called")
}

/// A world stepped from Python.
#[pyclass(module = "vigil._vigil")]
pub(crate) struct Simulation {
    scenario: Scenario,
    kind: PlantKind,
    plant: Plant,
    /// None once `result()` has finished the run.
    recording: Option<Recording<Watch>>,
    csv: TempTrajectory,
    /// The error a Python controller raised, if one drives the run.
    own_error: Option<ControllerError>,
    /// Who has driven the run so far: the world's law, or "python" (a
    /// controller, or commands that were not the law's).
    driven_by: &'static str,
    /// Scratch for `observe`.
    observer: Observations,
}

impl Simulation {
    fn advance(&mut self, controls: Option<&[Controls]>) -> PyResult<()> {
        let Some(recording) = self.recording.as_mut() else {
            return Err(ended());
        };
        self.plant.step(controls, recording);
        if let Some(e) = take_error(&self.own_error) {
            return Err(e);
        }
        if let Some(e) = recording.take_error() {
            return Err(run_error(e));
        }
        if !recording.finite() {
            return Err(run_error(format!("the simulation diverged (non-finite state) at t = {:.3} s", self.now())));
        }
        Ok(())
    }

    fn len(&self) -> usize {
        self.plant.len()
    }

    fn now(&self) -> f64 {
        self.plant.time()
    }

    fn law_controls(&self) -> Vec<Controls> {
        self.plant.law_controls()
    }

    fn watch(&self) -> PyResult<&Watch> {
        match self.recording.as_ref() {
            Some(r) => Ok(r.observer()),
            None => Err(ended()),
        }
    }
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (world, plant = "physics", trajectory = false, controller = None))]
    fn new(world: Bound<'_, World>, plant: &str, trajectory: bool, controller: Option<Py<PyAny>>) -> PyResult<Self> {
        let py = world.py();
        let kind = plant_kind(plant)?;
        let scenario = world.get().scenario.clone();
        let (own, own_error) = own_controller(py, controller, world.as_any(), scenario.seed)?;
        let driven_by = if own.is_some() { "python" } else { BUILT_IN };
        guarded(|| {
            let mut plant = Plant::build(&scenario, kind, own).map_err(run_error)?;
            if let Some(e) = take_error(&own_error) {
                return Err(e);
            }
            let (files, csv) =
                if trajectory { start_recorder(&scenario, true).map(|(r, c)| (Some(r), c))? } else { (None, None) };
            let mut recording = Recording::new(&scenario, Watch { files, last: LastStep::default() });
            plant.record_now(&mut recording.observer_only());
            if let Some(e) = recording.take_error() {
                return Err(run_error(e));
            }
            Ok(Self {
                scenario,
                kind,
                plant,
                recording: Some(recording),
                csv,
                own_error,
                driven_by,
                observer: Default::default(),
            })
        })
    }

    #[getter]
    fn time(&self) -> f64 {
        self.now()
    }

    /// Whether some footprint held the target after the last step (None:
    /// no target or no sensor, or no step yet).
    #[getter]
    fn covered(&self) -> PyResult<Option<bool>> {
        Ok(self.watch()?.last.covered)
    }

    /// Which agents are alive now (bool array of shape (N,)).
    #[getter]
    fn alive<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<bool>> {
        self.plant.alive().into_pyarray(py)
    }

    /// Contacts that started in the last step.
    #[getter]
    fn contacts(&self) -> PyResult<u64> {
        Ok(self.watch()?.last.contacts)
    }

    #[getter]
    fn steps(&self) -> u64 {
        self.plant.steps()
    }

    fn __len__(&self) -> usize {
        self.len()
    }

    /// Every agent's x, y, theta, v, omega now, the target's and the leaders' states.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.len();
        let (mut x, mut y, mut theta, mut v, mut omega) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for i in 0..n {
            let (z, rate) = self.plant.agent(i);
            x.push(z.x);
            y.push(z.y);
            theta.push(z.heading);
            v.push(z.speed);
            omega.push(rate);
        }
        let (target, leaders) = (self.plant.target_state(), self.plant.leader_state());
        let d = PyDict::new(py);
        put(py, &d, "x", x)?;
        put(py, &d, "y", y)?;
        put(py, &d, "theta", theta)?;
        put(py, &d, "v", v)?;
        put(py, &d, "omega", omega)?;
        match target {
            Some(t) => d.set_item("target", point_dict(py, &t)?)?,
            None => d.set_item("target", py.None())?,
        }
        d.set_item("leaders", leaders_dict(py, &leaders)?)?;
        Ok(d)
    }

    /// What a controller of yours would be given now (the truth, no noise
    /// drawn): the dict `vigil.run(controller=…)` passes at each tick.
    fn view<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let range = sensing_range(&self.scenario);
        self.plant.team_view(range, |v| view_dict(py, v))
    }

    /// Every agent's observation now with `neighbours` neighbours: an
    /// (N, 11 + 5·neighbours) float32 array (`vigil.env`'s layout).
    #[pyo3(signature = (neighbours = 4))]
    fn observe<'py>(&mut self, py: Python<'py>, neighbours: usize) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let range = sensing_range(&self.scenario);
        let n = self.len();
        let mut out = vec![0.0_f32; n * width(neighbours)];
        let observer = &mut self.observer;
        self.plant.team_view(range, |v| observer.observe(v, neighbours, &mut out));
        let array = numpy::ndarray::Array2::from_shape_vec((n, width(neighbours)), out)
            .map_err(|e| run_error(format!("internal error (a bug in vigil): {e}")))?;
        Ok(array.into_pyarray(py))
    }

    /// The team's reward for the last step (`vigil.env`'s): 1 when some
    /// footprint held the target after it (0 otherwise), or without a
    /// target and sensors minus the live agents' mean distance to their
    /// slot points (m); less `contact_penalty` per contact started in it.
    #[pyo3(signature = (contact_penalty = 1.0))]
    fn reward(&self, contact_penalty: f64) -> PyResult<f64> {
        let watch = self.watch()?;
        let range = sensing_range(&self.scenario);
        Ok(self.plant.team_view(range, |v| team_reward(v, watch.last.covered, watch.last.contacts, contact_penalty)))
    }

    /// The paper's law (eq. 5) for every agent now: an (N, 2) array of (ω rad/s, u m/s²).
    fn law_commands<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let commands = guarded(|| Ok(self.law_controls()))?;
        let flat: Vec<f64> = commands.iter().flat_map(|c| [c.turn_rate, c.accel]).collect();
        // An (N, 2) array that owns its buffer (not a view of a flat one).
        let array = numpy::ndarray::Array2::from_shape_vec((commands.len(), 2), flat)
            .map_err(|e| run_error(format!("internal error (a bug in vigil): {e}")))?;
        Ok(array.into_pyarray(py))
    }

    /// One step of dt: the law (None), or an (N, 2) array of (ω, u) through the same limits, safety filter
    /// and actuators. Passing law_commands() back equals vigil.run only without a controller period,
    /// latency or self-noise (those sit between the law and the plant; your commands replace them).
    #[pyo3(signature = (commands = None))]
    fn step(&mut self, py: Python<'_>, commands: Option<Bound<'_, PyAny>>) -> PyResult<()> {
        // Any array-like of numbers, as float64 (one copy at most).
        let array: Option<PyReadonlyArray2<'_, f64>> = match commands {
            None => None,
            Some(c) => {
                let a = py.import("numpy")?.call_method1("asarray", (c, "float64"))?;
                Some(a.extract().map_err(|_| {
                    PyValueError::new_err(format!(
                        "commands: expected an (N, 2) array of (ω rad/s, u m/s²), got an array of shape {}",
                        a.getattr("shape").map_or_else(|_| "?".to_owned(), |s| s.to_string())
                    ))
                })?)
            }
        };
        let controls = match &array {
            None => None,
            Some(array) => {
                let view = array.as_array();
                let n = self.len();
                if view.shape() != [n, 2] {
                    return Err(PyValueError::new_err(format!(
                        "commands: expected an ({n}, 2) array of (ω rad/s, u m/s²), got shape {:?}",
                        view.shape()
                    )));
                }
                if view.iter().any(|v| !v.is_finite()) {
                    return Err(PyValueError::new_err("commands: expected finite numbers, got NaN or ±inf"));
                }
                Some((0..n).map(|i| Controls { turn_rate: view[[i, 0]], accel: view[[i, 1]] }).collect::<Vec<_>>())
            }
        };
        guarded(|| {
            if let Some(c) = &controls {
                // Commands that are not the law's make this a run of yours.
                if self.driven_by == BUILT_IN && *c != self.law_controls() {
                    self.driven_by = "python";
                }
            }
            self.advance(controls.as_deref())
        })
    }

    /// `steps` steps under the law, without the GIL.
    fn run(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let every = vigil::sim::run::PROGRESS_EVERY;
        let mut done = 0;
        while done < steps {
            let chunk = every.min(steps - done);
            if self.own_error.is_some() {
                // A Python controller takes the GIL at its ticks.
                guarded(|| (0..chunk).try_for_each(|_| self.advance(None)))?;
            } else {
                py.allow_threads(|| guarded(|| (0..chunk).try_for_each(|_| self.advance(None))))?;
            }
            done += chunk;
            py.check_signals()?;
        }
        Ok(())
    }

    /// The metrics so far (summary.json's metric keys).
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let Some(recording) = self.recording.as_ref() else {
            return Err(ended());
        };
        let value = guarded(|| Ok(serde_json::Value::Object(metrics_json(&recording.summary()))))?;
        json_to_py(py, &value)
    }

    /// Ends the run and returns it as `vigil.run` does: a `Run` with the
    /// summary (its `controller` "law", or "python" when a controller of
    /// yours or commands other than the law's drove it), the figure, the
    /// replay and, with `trajectory=True`, the trajectory and `write(dir)`.
    /// Stepped with the law to the world's duration, its files equal
    /// `vigil run --out`'s byte for byte.
    fn result(&mut self, py: Python<'_>) -> PyResult<Run> {
        let Some(mut recording) = self.recording.take() else {
            return Err(ended());
        };
        guarded(|| {
            if !recording.observed() {
                self.plant.record_now(&mut recording.observer_only());
            }
            let summary = recording.summary();
            let watch = recording.into_observer();
            let (recorder, csv) = match watch.files {
                Some(files) => (files, self.csv.take()),
                None => start_recorder(&self.scenario, false)?,
            };
            finish_run(py, &self.scenario, self.kind, &summary, recorder, (csv, None), self.driven_by)
        })
    }
}
