//! `vigil.Simulation`: a world stepped from Python, for your own
//! controllers. Each step is the paper's law (eq. 5) or the commands you
//! pass, through the same limits, safety filter and actuators as
//! `vigil.run`; the metrics are recorded as a run records them.
//!
//! The state and the law's commands cross as whole NumPy arrays, one per
//! quantity (never a Python call per agent); `run` steps without the GIL,
//! in chunks of [`PROGRESS_EVERY`](vigil::sim::run::PROGRESS_EVERY) steps
//! with a check for Ctrl-C between them.

use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use vigil::formation::Controls;
use vigil::report::summary::metrics_json;
use vigil::sim::run::{kinematic_plant, physics_plant};
use vigil::sim::{KinematicPlant, KinematicProbe, MetricsRecorder, PhysicsPlant, PlantKind};
use vigil::world::Scenario;

use crate::convert::{json_to_py, plant_kind, put};
use crate::errors::{guarded, run_error};
use crate::world::World;

/// The plant a `Simulation` steps; the kinematic plant with its probe (which
/// counts overlaps as contacts, as the physics plant counts touches).
enum Plant {
    Physics { plant: Box<PhysicsPlant> },
    Kinematic { plant: Box<KinematicPlant>, probe: Box<KinematicProbe> },
}

/// A world stepped from Python.
#[pyclass(module = "vigil._vigil")]
pub(crate) struct Simulation {
    scenario: Scenario,
    kind: PlantKind,
    plant: Plant,
    recorder: MetricsRecorder,
}

impl Simulation {
    fn advance(&mut self, controls: Option<&[Controls]>) {
        let dt = self.scenario.dt;
        match &mut self.plant {
            Plant::Physics { plant } => {
                match controls {
                    None => plant.step(),
                    Some(c) => plant.step_with_controls(c),
                }
                plant.record(&mut self.recorder);
            }
            Plant::Kinematic { plant, probe } => {
                match controls {
                    None => plant.step(dt),
                    Some(c) => plant.step_with_controls(dt, c),
                }
                probe.record(plant, &mut self.recorder);
            }
        }
    }

    fn len(&self) -> usize {
        match &self.plant {
            Plant::Physics { plant } => plant.len(),
            Plant::Kinematic { plant, .. } => plant.len(),
        }
    }
}

fn recorder_for(s: &Scenario) -> MetricsRecorder {
    vigil::sim::run::recorder(s)
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (world, plant = "physics"))]
    fn new(world: &World, plant: &str) -> PyResult<Self> {
        let kind = plant_kind(plant)?;
        let scenario = world.scenario.clone();
        guarded(|| {
            let plant = match kind {
                PlantKind::Physics => Plant::Physics {
                    plant: Box::new(
                        physics_plant(&scenario).map_err(|e| run_error(format!("cannot build the plant: {e}")))?,
                    ),
                },
                PlantKind::Kinematic => {
                    let (plant, probe) = kinematic_plant(&scenario);
                    Plant::Kinematic { plant: Box::new(plant), probe: Box::new(probe) }
                }
            };
            Ok(Self { recorder: recorder_for(&scenario), scenario, kind, plant })
        })
    }

    #[getter]
    fn time(&self) -> f64 {
        match &self.plant {
            Plant::Physics { plant } => plant.time(),
            Plant::Kinematic { plant, .. } => plant.time(),
        }
    }

    #[getter]
    fn steps(&self) -> u64 {
        match &self.plant {
            Plant::Physics { plant } => plant.steps(),
            Plant::Kinematic { plant, .. } => (plant.time() / self.scenario.dt).round() as u64,
        }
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
        let mut read = |agent: &dyn Fn(usize) -> vigil::formation::AgentState, rate: &dyn Fn(usize) -> f64| {
            for i in 0..n {
                let z = agent(i);
                x.push(z.x);
                y.push(z.y);
                theta.push(z.heading);
                v.push(z.speed);
                omega.push(rate(i));
            }
        };
        let (target, leaders) = match &self.plant {
            Plant::Physics { plant } => {
                read(&|i| plant.agent(i), &|i| plant.turn_rate(i));
                (plant.target_state(), plant.leader_state())
            }
            Plant::Kinematic { plant, .. } => {
                read(&|i| plant.agent(i), &|i| plant.turn_rate(i));
                let target = self
                    .scenario
                    .target
                    .as_ref()
                    .map(|t| vigil::formation::Path::Unicycle(t.track.clone()).at(plant.time()));
                (target, plant.leader_state())
            }
        };
        let d = PyDict::new(py);
        put(py, &d, "x", x)?;
        put(py, &d, "y", y)?;
        put(py, &d, "theta", theta)?;
        put(py, &d, "v", v)?;
        put(py, &d, "omega", omega)?;
        match target {
            Some(t) => {
                let td = PyDict::new(py);
                td.set_item("x", t.position.x)?;
                td.set_item("y", t.position.y)?;
                td.set_item("heading", t.heading)?;
                td.set_item("speed", t.velocity.norm())?;
                d.set_item("target", td)?;
            }
            None => d.set_item("target", py.None())?,
        }
        let ld = PyDict::new(py);
        ld.set_item("x1", leaders.first.position.x)?;
        ld.set_item("y1", leaders.first.position.y)?;
        ld.set_item("x2", leaders.second.position.x)?;
        ld.set_item("y2", leaders.second.position.y)?;
        ld.set_item("frame_angle", leaders.frame_angle())?;
        d.set_item("leaders", ld)?;
        Ok(d)
    }

    /// The paper's law (eq. 5) for every agent now: an (N, 2) array of (ω rad/s, u m/s²).
    fn law_commands<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let commands = guarded(|| {
            Ok(match &self.plant {
                Plant::Physics { plant } => plant.law_commands(),
                Plant::Kinematic { plant, .. } => plant.law_commands(),
            })
        })?;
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
            self.advance(controls.as_deref());
            Ok(())
        })
    }

    /// `steps` steps under the law, without the GIL.
    fn run(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let every = vigil::sim::run::PROGRESS_EVERY;
        let mut done = 0;
        while done < steps {
            let chunk = every.min(steps - done);
            py.allow_threads(|| {
                guarded(|| {
                    for _ in 0..chunk {
                        self.advance(None);
                    }
                    Ok(())
                })
            })?;
            done += chunk;
            py.check_signals()?;
        }
        Ok(())
    }

    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let _ = self.kind;
        let value = guarded(|| Ok(serde_json::Value::Object(metrics_json(&self.recorder.summary()))))?;
        json_to_py(py, &value)
    }
}
