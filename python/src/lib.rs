//! `vigil._vigil`: the Python binding of the Vigil crate (PyO3). The
//! Python-facing names and their docs are in `vigil/__init__.pyi`; the pure
//! Python wrapper `vigil/__init__.py` re-exports them.
//!
//! Runs release the GIL (`Python::allow_threads`) and take it back every
//! [`PROGRESS_EVERY`](vigil::sim::run::PROGRESS_EVERY) steps only to check
//! for signals (Ctrl-C) and call the progress callback. Rust panics become
//! `RunError` (PyO3 turns a panic into `PanicException`; every entry point
//! here catches unwinds first).

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use vigil::formation::Controls;
use vigil::report::RUN_OUTPUTS;
use vigil::report::atomic::{OutputDir, prepare};
use vigil::report::csv::{Columns, TrajectoryCsv, time_text};
use vigil::report::figure::render;
use vigil::report::figure_recorder::FigureRecorder;
use vigil::report::replay::{self, ReplayRecorder};
use vigil::report::summary::{check_expectations, metrics_json, summary_json};
use vigil::sim::run::{Observer, kinematic_plant, physics_plant, run as run_scenario};
use vigil::sim::{
    KinematicPlant, KinematicProbe, MetricsRecorder, PhysicsPlant, PlantKind, RunError as CoreRunError, StepView,
};
use vigil::world::{self, Overrides, Scenario, WorldError as CoreWorldError};

create_exception!(_vigil, WorldError, PyValueError, "A world that cannot be read: the CLI's message, located.");
create_exception!(_vigil, RunError, PyRuntimeError, "A run that failed.");

/// A located world error as a Python `WorldError` with `.path`, `.line`,
/// `.column` and `.key`.
fn world_error(py: Python<'_>, e: &CoreWorldError) -> PyErr {
    let err = WorldError::new_err(e.to_string());
    let value = err.value(py);
    let _ = value.setattr("path", e.file.clone());
    let _ = value.setattr("line", e.line);
    let _ = value.setattr("column", e.column);
    let _ = value.setattr("key", e.key.clone());
    err
}

fn run_error(message: impl Into<String>) -> PyErr {
    RunError::new_err(message.into())
}

/// Runs `f`, turning a Rust panic into `RunError`.
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                .unwrap_or_else(|| "unknown".to_owned());
            Err(run_error(format!("internal error (a bug in vigil): {what}")))
        }
    }
}

fn plant_kind(name: &str) -> PyResult<PlantKind> {
    match name {
        "physics" => Ok(PlantKind::Physics),
        "kinematic" => Ok(PlantKind::Kinematic),
        other => Err(PyValueError::new_err(format!("plant: expected \"physics\" or \"kinematic\", got \"{other}\""))),
    }
}

/// A JSON value as Python objects (through the `json` module: exact for
/// floats, which serde_json writes in their shortest round-trip form).
fn json_to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| run_error(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Nesting deeper than a world file may (32 levels) is refused.
const MAX_DEPTH: usize = 32;

/// A Python value as TOML (bool, int, float, str, list, tuple, dict).
fn py_to_toml(value: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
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

/// A resolved world (immutable).
#[pyclass(module = "vigil._vigil", frozen)]
struct World {
    text: String,
    name: String,
    scenario: Scenario,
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

    fn with_overrides(&self, py: Python<'_>, seed: Option<u64>, duration: Option<f64>) -> PyResult<Scenario> {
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

/// trajectory.csv's columns, gathered as the run goes.
#[derive(Default)]
struct Columns_ {
    t: Vec<f64>,
    agent: Vec<i64>,
    x: Vec<f64>,
    y: Vec<f64>,
    heading_deg: Vec<f64>,
    speed: Vec<f64>,
    turn_rate_deg_s: Vec<f64>,
    accel: Vec<f64>,
    e_dist: Vec<f64>,
    e_angle_deg: Vec<f64>,
    sees_target: Vec<bool>,
    filtered: Vec<u8>,
}

#[derive(Default)]
struct PointRows {
    t: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    heading_deg: Vec<f64>,
    speed: Vec<f64>,
    turn_rate_deg_s: Vec<f64>,
    position_sigma: Vec<f64>,
}

/// Everything a Python run keeps: the CLI's files (the trajectory to a
/// temporary file, the figure, the replay) and the trajectory's columns.
struct Recorder {
    csv: Option<TrajectoryCsv>,
    figure: FigureRecorder,
    replay: ReplayRecorder,
    columns: Option<Columns_>,
    target: PointRows,
    estimate: PointRows,
    has_sees: bool,
    has_filtered: bool,
}

/// `t` as trajectory.csv prints it, read back.
fn csv_time(t: f64) -> f64 {
    time_text(t).parse().unwrap_or(t)
}

impl Observer for Recorder {
    fn every_step(&mut self, v: &StepView<'_>) {
        self.replay.every_step(v);
    }

    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        if let Some(csv) = self.csv.as_mut() {
            csv.observe(v)?;
        }
        self.figure.observe(v)?;
        self.replay.observe(v)?;
        let Some(c) = self.columns.as_mut() else { return Ok(()) };
        let t = csv_time(v.time);
        for i in 0..v.x.len() {
            c.t.push(t);
            c.agent.push(i as i64);
            c.x.push(v.x[i]);
            c.y.push(v.y[i]);
            c.heading_deg.push(v.heading.angle(i).to_degrees());
            c.speed.push(v.speed[i]);
            c.turn_rate_deg_s.push(v.turn_rate[i].to_degrees());
            c.accel.push(v.accel[i]);
            c.e_dist.push(v.distance_error[i]);
            c.e_angle_deg.push(v.angle_error[i].to_degrees());
            if let Some(s) = v.sees_target {
                c.sees_target.push(s[i]);
            }
            if self.has_filtered {
                c.filtered.push(v.filtered.and_then(|f| f.get(i)).copied().unwrap_or(0));
            }
        }
        self.has_sees |= v.sees_target.is_some();
        if let Some(target) = &v.target {
            let r = &mut self.target;
            r.t.push(t);
            r.x.push(target.position.x);
            r.y.push(target.position.y);
            r.heading_deg.push(vigil::geometry::wrap_angle(target.heading).to_degrees());
            r.speed.push(target.velocity.norm());
            r.turn_rate_deg_s.push(target.turn_rate().to_degrees());
        }
        if let Some(e) = &v.estimate {
            let r = &mut self.estimate;
            r.t.push(t);
            r.x.push(e.point.position.x);
            r.y.push(e.point.position.y);
            r.heading_deg.push(vigil::geometry::wrap_angle(e.point.heading).to_degrees());
            r.speed.push(e.speed);
            r.turn_rate_deg_s.push(e.turn_rate.to_degrees());
            r.position_sigma.push(e.position_sigma());
        }
        Ok(())
    }
}

/// The result of `vigil.run`.
#[pyclass(module = "vigil._vigil", frozen)]
struct Run {
    summary_text: String,
    svg: String,
    replay: String,
    /// The trajectory's file, in a folder that lives as long as the run.
    csv: Option<(tempfile::TempDir, PathBuf)>,
    trajectory: Py<PyAny>,
}

fn put<'py, T: numpy::Element>(py: Python<'py>, d: &Bound<'py, PyDict>, key: &str, v: Vec<T>) -> PyResult<()> {
    d.set_item(key, v.into_pyarray(py))
}

fn point_rows<'py>(py: Python<'py>, r: PointRows, sigma: bool) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    put(py, &d, "t", r.t)?;
    put(py, &d, "x", r.x)?;
    put(py, &d, "y", r.y)?;
    put(py, &d, "heading_deg", r.heading_deg)?;
    put(py, &d, "speed", r.speed)?;
    put(py, &d, "turn_rate_deg_s", r.turn_rate_deg_s)?;
    if sigma {
        put(py, &d, "position_sigma", r.position_sigma)?;
    }
    Ok(d)
}

#[pymethods]
impl Run {
    /// summary.json's keys and values exactly.
    #[getter]
    /// The metrics so far (summary.json's metric keys).
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.summary_text.clone(),))
    }

    /// trajectory.csv's columns as NumPy arrays (None without `trajectory=True`).
    #[getter]
    fn trajectory(&self, py: Python<'_>) -> Py<PyAny> {
        self.trajectory.clone_ref(py)
    }

    /// plot.svg's text.
    fn figure_svg(&self) -> String {
        self.svg.clone()
    }

    /// replay.html's text: the self-contained page that plays the run back.
    fn replay_html(&self) -> String {
        self.replay.clone()
    }

    /// Writes the CLI's files (trajectory.csv, plot.svg, replay.html,
    /// summary.json) into `dir`, as `vigil run --out` does: the folder
    /// locked while writing, every file checked replaceable first, each
    /// sealed before any is renamed into place, summary.json last.
    fn write(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        let Some((_, csv)) = &self.csv else {
            return Err(run_error("write: this run kept no trajectory (run with trajectory=True)"));
        };
        py.allow_threads(|| -> Result<(), String> {
            let cannot = |e: &dyn std::fmt::Display| format!("cannot write the outputs to {}: {e}", dir.display());
            let locked = OutputDir::lock(&dir).map_err(|e| cannot(&e))?;
            locked.check_replaceable(&RUN_OUTPUTS).map_err(|e| cannot(&e))?;
            let bytes = std::fs::read(csv).map_err(|e| e.to_string())?;
            let mut sealed = Vec::new();
            for name in RUN_OUTPUTS {
                let contents: &[u8] = match name {
                    "trajectory.csv" => &bytes,
                    "plot.svg" => self.svg.as_bytes(),
                    "replay.html" => self.replay.as_bytes(),
                    _ => self.summary_text.as_bytes(),
                };
                let path = locked.path().join(name);
                sealed.push(prepare(&path, contents).map_err(|e| format!("cannot write {}: {e}", path.display()))?);
            }
            for file in sealed {
                let path = file.path().to_owned();
                file.commit().map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            }
            Ok(())
        })
        .map_err(run_error)
    }

    fn __repr__(&self) -> String {
        "Run(…)".to_owned()
    }
}

/// Calls `progress` and checks for signals with the GIL, every so many steps.
fn progress_check(progress: &Option<Py<PyAny>>, fraction: f64, interrupted: &mut Option<PyErr>) -> bool {
    Python::with_gil(|py| {
        if let Err(e) = py.check_signals() {
            *interrupted = Some(e);
            return false;
        }
        if let Some(cb) = progress {
            match cb.call1(py, (fraction,)) {
                Ok(r) => {
                    if r.bind(py).is_instance_of::<PyBool>() && !r.extract::<bool>(py).unwrap_or(true) {
                        return false;
                    }
                }
                Err(e) => {
                    *interrupted = Some(e);
                    return false;
                }
            }
        }
        true
    })
}

/// Runs a world on a plant ("physics" or "kinematic"), as `vigil run`, without the GIL.
#[pyfunction]
#[pyo3(signature = (world, plant = "physics", seed = None, duration = None, trajectory = true, progress = None))]
fn run(
    py: Python<'_>,
    world: &World,
    plant: &str,
    seed: Option<u64>,
    duration: Option<f64>,
    trajectory: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<Run> {
    let kind = plant_kind(plant)?;
    let scenario = world.with_overrides(py, seed, duration)?;
    guarded(|| {
        let columns = Columns::of(&scenario);
        let csv = if trajectory {
            let dir = tempfile::Builder::new().prefix("vigil-run").tempdir().map_err(|e| run_error(e.to_string()))?;
            let path = dir.path().join("trajectory.csv");
            let writer = TrajectoryCsv::create(&path, columns).map_err(|e| run_error(e.to_string()))?;
            Some((dir, path, writer))
        } else {
            None
        };
        let (csv_dir, writer) = match csv {
            Some((dir, path, writer)) => (Some((dir, path)), Some(writer)),
            None => (None, None),
        };
        let mut recorder = Recorder {
            csv: writer,
            figure: FigureRecorder::new(&scenario),
            replay: ReplayRecorder::new(&scenario),
            columns: trajectory.then(Columns_::default),
            target: PointRows::default(),
            estimate: PointRows::default(),
            has_sees: false,
            has_filtered: columns.filtered,
        };
        let mut interrupted: Option<PyErr> = None;
        let result = py.allow_threads(|| {
            let mut tick = |f: f64| progress_check(&progress, f, &mut interrupted);
            run_scenario(&scenario, kind, &mut recorder, &mut tick)
        });
        if let Some(e) = interrupted {
            return Err(e);
        }
        py.check_signals()?;
        let summary = match result {
            Ok(s) => s,
            Err(CoreRunError::Stopped { time }) => {
                return Err(run_error(format!("{}: stopped by the progress callback at t = {time:.3} s", world.name)));
            }
            Err(e) => return Err(run_error(format!("{}: the run failed: {e}", world.name))),
        };
        let checked = check_expectations(&summary, &scenario.expect);
        let document = summary_json(&summary, &scenario, kind, &checked);
        let summary_text = serde_json::to_string_pretty(&document).map_err(|e| run_error(e.to_string()))? + "\n";
        if let Some(w) = recorder.csv.take() {
            let sealed = w.finish().map_err(|e| run_error(e.to_string()))?;
            sealed.commit().map_err(|e| run_error(e.to_string()))?;
        }
        let svg = render(&recorder.figure.finish());
        let replay = replay::render(&recorder.replay.finish(), kind.name(), &metrics_json(&summary));
        let trajectory_obj: Py<PyAny> = match recorder.columns.take() {
            None => py.None(),
            Some(c) => {
                let d = PyDict::new(py);
                let n = c.t.len();
                put(py, &d, "t", c.t)?;
                put(py, &d, "agent", c.agent)?;
                put(py, &d, "x", c.x)?;
                put(py, &d, "y", c.y)?;
                put(py, &d, "heading_deg", c.heading_deg)?;
                put(py, &d, "speed", c.speed)?;
                put(py, &d, "turn_rate_deg_s", c.turn_rate_deg_s)?;
                put(py, &d, "accel", c.accel)?;
                put(py, &d, "e_dist", c.e_dist)?;
                put(py, &d, "e_angle_deg", c.e_angle_deg)?;
                if recorder.has_sees {
                    put(py, &d, "sees_target", c.sees_target)?;
                }
                if columns.tracking {
                    put(py, &d, "position_sigma", vec![f64::NAN; n])?;
                }
                if columns.filtered {
                    put(py, &d, "filtered", c.filtered)?;
                }
                let target = std::mem::take(&mut recorder.target);
                let has_target = !target.t.is_empty();
                d.set_item(
                    "target",
                    if has_target { point_rows(py, target, false)?.into_any() } else { py.None().into_bound(py) },
                )?;
                let estimate = std::mem::take(&mut recorder.estimate);
                let has_estimate = !estimate.t.is_empty();
                d.set_item(
                    "estimate",
                    if has_estimate { point_rows(py, estimate, true)?.into_any() } else { py.None().into_bound(py) },
                )?;
                d.into_any().unbind()
            }
        };
        Ok(Run { summary_text, svg, replay, csv: csv_dir, trajectory: trajectory_obj })
    })
}

enum Plant {
    Physics { plant: Box<PhysicsPlant> },
    Kinematic { plant: Box<KinematicPlant>, probe: Box<KinematicProbe> },
}

/// A world stepped from Python.
#[pyclass(module = "vigil._vigil")]
struct Simulation {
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
    MetricsRecorder::new(s.dt, s.settle_time).ring_radius(vigil::sim::run::ring_radius(s)).events(
        s.events.iter().map(|e| (e.at, e.kind.name(), e.kind.agent())).collect(),
        vigil::sim::run::revolution(s),
    )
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

/// `vigil plan --json`: from a world, or from the CLI's flags.
#[pyfunction]
#[pyo3(signature = (world = None, *, fov_deg = None, speed_min = None, speed_max = None, axis_deg = None, radius = None, spin_deg_s = None, target_speed = None))]
#[allow(clippy::too_many_arguments)]
fn plan<'py>(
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

/// `vigil sweep`: runs.csv as a dict of NumPy arrays (a DataFrame with pandas).
#[pyfunction]
#[pyo3(signature = (study, out = None, jobs = None))]
fn sweep<'py>(
    py: Python<'py>,
    study: PathBuf,
    out: Option<PathBuf>,
    jobs: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let temp = match &out {
        Some(_) => None,
        None => Some(tempfile::Builder::new().prefix("vigil-sweep").tempdir().map_err(|e| run_error(e.to_string()))?),
    };
    let dir = out.clone().unwrap_or_else(|| temp.as_ref().map(|t| t.path().to_owned()).unwrap_or_default());
    // Study files name their base relative to themselves: loaded first, so
    // that a bad study is a WorldError like a bad world.
    vigil::study::load(&study).map_err(|e| world_error(py, &e))?;
    let args = vigil::cli::sweep::SweepArgs {
        study: study.clone(),
        out: dir.clone(),
        jobs,
        shard: None,
        resume: false,
        quiet: true,
        strict: false,
    };
    // Not the CLI's signal handlers (they would outlive the call in this
    // interpreter): the sweep runs on a worker while this thread, holding
    // the GIL only for that, checks Python's signals every 50 ms and raises
    // the sweep's stop flag on Ctrl-C. Runs in flight end at their next
    // check, the journal keeps what finished, and KeyboardInterrupt follows.
    let stop = std::sync::atomic::AtomicUsize::new(0);
    let (result, interrupted) = std::thread::scope(|scope| {
        let worker = scope.spawn(|| guarded_plain(|| vigil::cli::sweep::sweep_until(&args, &stop)));
        let mut interrupted = None;
        while !worker.is_finished() {
            py.allow_threads(|| std::thread::sleep(std::time::Duration::from_millis(50)));
            if interrupted.is_none()
                && let Err(e) = py.check_signals()
            {
                interrupted = Some(e);
                stop.store(2, std::sync::atomic::Ordering::Relaxed); // SIGINT's number, as the CLI records it
            }
        }
        (worker.join().unwrap_or_else(|_| Err("internal error (a bug in vigil)".to_owned())), interrupted)
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    py.check_signals()?;
    match result {
        Ok(Ok(_)) => {}
        Ok(Err(vigil::cli::CliError::Input(m))) => return Err(PyValueError::new_err(m)),
        Ok(Err(e)) => return Err(run_error(format!("{e:?}"))),
        Err(m) => return Err(run_error(m)),
    }
    guarded(|| read_runs(py, &dir.join("runs.csv")))
}

fn guarded_plain<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|_| "internal error (a bug in vigil)".to_owned())
}

/// runs.csv as a dict of arrays (numbers as float64, the rest as str), or a
/// DataFrame when pandas is installed.
fn read_runs<'py>(py: Python<'py>, path: &Path) -> PyResult<Bound<'py, PyAny>> {
    let text = std::fs::read_to_string(path).map_err(|e| run_error(format!("cannot read {}: {e}", path.display())))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap_or("").split(',').map(str::to_owned).collect();
    let mut cols: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    for line in lines {
        for (k, cell) in split_csv(line).into_iter().enumerate() {
            cols.entry(k).or_default().push(cell);
        }
    }
    let d = PyDict::new(py);
    for (k, name) in header.iter().enumerate() {
        let cells = cols.remove(&k).unwrap_or_default();
        let numbers: Option<Vec<f64>> =
            cells.iter().map(|c| if c.is_empty() { Some(f64::NAN) } else { c.parse().ok() }).collect();
        match numbers {
            Some(v) => d.set_item(name, v.into_pyarray(py))?,
            None => d.set_item(name, py.import("numpy")?.call_method1("asarray", (PyList::new(py, cells)?,))?)?,
        }
    }
    match py.import("pandas") {
        Ok(pandas) => pandas.call_method1("DataFrame", (d,)),
        Err(_) => Ok(d.into_any()),
    }
}

/// One CSV line's cells (quoted cells may hold commas and "").
fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cell)),
            (c, _) => cell.push(c),
        }
    }
    out.push(cell);
    out
}

#[pymodule]
fn _vigil(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("WorldError", py.get_type::<WorldError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // Set NumPy's C API up now, not inside a later call where a pending
    // KeyboardInterrupt could interrupt it.
    let _ = Vec::<f64>::new().into_pyarray(py);
    m.add_class::<World>()?;
    m.add_class::<Run>()?;
    m.add_class::<Simulation>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    Ok(())
}
