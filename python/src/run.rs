//! `vigil.run` and its result `vigil.Run`: a world run on a plant as
//! `vigil run` runs it, without the GIL, keeping the CLI's outputs in
//! memory (the trajectory in a temporary folder that lives as long as the
//! `Run`) until `Run.write` puts them into a folder as `vigil run --out`
//! does.

use std::path::PathBuf;

use pyo3::prelude::*;

use vigil::control::Controller;
use vigil::report::atomic::{OutputDir, prepare};
use vigil::report::csv::{Columns, TrajectoryCsv};
use vigil::report::figure::render;
use vigil::report::mcap::{McapRecorder, McapRun};
use vigil::report::replay;
use vigil::report::run_files::put_in_place;
use vigil::report::summary::{BUILT_IN, check_expectations, metrics_json, summary_json_by};
use vigil::report::{RUN_OUTPUTS, RUN_OUTPUTS_MCAP};
use vigil::sim::run::run_with;
use vigil::sim::{PlantKind, RunError as CoreRunError, Summary};
use vigil::world::Scenario;

use crate::controller::{own_controller, take_error};
use crate::convert::plant_kind;
use crate::errors::{guarded, run_error};
use crate::recorder::Recorder;
use crate::signals::progress_check;
use crate::world::World;

/// The result of `vigil.run`.
#[pyclass(module = "vigil._vigil", frozen)]
pub(crate) struct Run {
    summary_text: String,
    svg: String,
    replay: String,
    /// The trajectory's file, in a folder that lives as long as the run.
    csv: TempTrajectory,
    /// run.mcap's file likewise, with `mcap=True`.
    mcap: TempTrajectory,
    trajectory: Py<PyAny>,
}

#[pymethods]
impl Run {
    /// summary.json's keys and values exactly.
    #[getter]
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
    #[pyo3(signature = (dir, mcap = false))]
    fn write(&self, py: Python<'_>, dir: PathBuf, mcap: bool) -> PyResult<()> {
        let Some((_, csv)) = &self.csv else {
            return Err(run_error("write: this run kept no trajectory (run with trajectory=True)"));
        };
        let recording = match (&self.mcap, mcap) {
            (_, false) => None,
            (Some((_, path)), true) => Some(path.clone()),
            (None, true) => return Err(run_error("write: this run kept no recording (run with mcap=True)")),
        };
        py.allow_threads(|| -> Result<(), String> {
            let cannot = |e: &dyn std::fmt::Display| format!("cannot write the outputs to {}: {e}", dir.display());
            let locked = OutputDir::lock(&dir).map_err(|e| cannot(&e))?;
            let names: &[&str] = if recording.is_some() { &RUN_OUTPUTS_MCAP } else { &RUN_OUTPUTS };
            locked.check_replaceable(names).map_err(|e| cannot(&e))?;
            let copy = |from: &PathBuf, name: &str| {
                let bytes = std::fs::read(from).map_err(|e| e.to_string())?;
                let path = locked.path().join(name);
                prepare(&path, &bytes).map_err(|e| format!("cannot write {}: {e}", path.display()))
            };
            let trajectory = copy(csv, "trajectory.csv")?;
            let recording = recording.map(|from| copy(&from, "run.mcap")).transpose()?;
            let (svg, replay, summary) = (self.svg.as_bytes(), self.replay.as_bytes(), self.summary_text.as_bytes());
            put_in_place(locked.path(), (trajectory, recording), svg, replay, summary).map_err(|e| e.to_string())
        })
        .map_err(run_error)
    }

    fn __repr__(&self) -> String {
        "Run(…)".to_owned()
    }
}

/// A temporary folder holding the trajectory's file being written, while
/// a run goes (None without `trajectory`).
pub(crate) type TempTrajectory = Option<(tempfile::TempDir, PathBuf)>;

/// The recorder of a run of `scenario`: the trajectory to a temporary file
/// with `trajectory`.
pub(crate) fn start_recorder(scenario: &Scenario, trajectory: bool) -> PyResult<(Recorder, TempTrajectory)> {
    let columns = Columns::of(scenario);
    if !trajectory {
        return Ok((Recorder::new(scenario, None, false, columns), None));
    }
    let dir = tempfile::Builder::new().prefix("vigil-run").tempdir().map_err(|e| run_error(e.to_string()))?;
    let path = dir.path().join("trajectory.csv");
    let writer = TrajectoryCsv::create(&path, columns).map_err(|e| run_error(e.to_string()))?;
    Ok((Recorder::new(scenario, Some(writer), true, columns), Some((dir, path))))
}

/// Also records run.mcap (into a temporary folder of its own) for the run
/// of `scenario` on `plant`, its metadata holding the world's `text`.
pub(crate) fn start_recording(
    recorder: &mut Recorder,
    scenario: &Scenario,
    text: &str,
    plant: PlantKind,
) -> PyResult<TempTrajectory> {
    let dir = tempfile::Builder::new().prefix("vigil-mcap").tempdir().map_err(|e| run_error(e.to_string()))?;
    let path = dir.path().join("run.mcap");
    let run = McapRun { world: text, plant: plant.name() };
    recorder.mcap = Some(McapRecorder::create(&path, scenario, &run).map_err(|e| run_error(e.to_string()))?);
    Ok(Some((dir, path)))
}

/// The finished run as `Run`: summary.json's text (driven by `controller`),
/// the trajectory sealed, the figure and the replay rendered.
pub(crate) fn finish_run(
    py: Python<'_>,
    scenario: &Scenario,
    kind: PlantKind,
    summary: &Summary,
    mut recorder: Recorder,
    (csv, mcap): (TempTrajectory, TempTrajectory),
    controller: &str,
) -> PyResult<Run> {
    let checked = check_expectations(summary, &scenario.expect);
    let document = summary_json_by(summary, scenario, kind, &checked, controller);
    let summary_text = serde_json::to_string_pretty(&document).map_err(|e| run_error(e.to_string()))? + "\n";
    if let Some(w) = recorder.csv.take() {
        let sealed = w.finish().map_err(|e| run_error(e.to_string()))?;
        sealed.commit().map_err(|e| run_error(e.to_string()))?;
    }
    if let Some(m) = recorder.mcap.take() {
        m.finish().and_then(|sealed| sealed.commit()).map_err(|e| run_error(e.to_string()))?;
    }
    let svg = render(&recorder.figure.finish());
    let replay = replay::render(&recorder.replay.finish(), kind.name(), controller, &metrics_json(summary));
    let trajectory = recorder.rows.into_trajectory(py, Columns::of(scenario))?;
    Ok(Run { summary_text, svg, replay, csv, mcap, trajectory })
}

/// Runs a world on a plant ("physics" or "kinematic"), as `vigil run`,
/// without the GIL; driven by `controller` (a Python callable) in place of
/// the world's law when given.
#[pyfunction]
#[pyo3(signature = (world, plant = "physics", seed = None, duration = None, trajectory = true, progress = None, controller = None, mcap = false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn run(
    py: Python<'_>,
    world: Bound<'_, World>,
    plant: &str,
    seed: Option<u64>,
    duration: Option<f64>,
    trajectory: bool,
    progress: Option<Py<PyAny>>,
    controller: Option<Py<PyAny>>,
    mcap: bool,
) -> PyResult<Run> {
    let kind = plant_kind(plant)?;
    let w = world.get();
    let scenario = w.with_overrides(py, seed, duration)?;
    let (own, own_error) = own_controller(py, controller, world.as_any(), scenario.seed)?;
    let name = own.as_ref().map_or(BUILT_IN.to_owned(), |c| c.name().to_owned());
    guarded(|| {
        let (mut recorder, csv) = start_recorder(&scenario, trajectory)?;
        let recording = if mcap { start_recording(&mut recorder, &scenario, w.text(), kind)? } else { None };
        let mut interrupted: Option<PyErr> = None;
        let result = py.allow_threads(|| {
            let mut tick = |f: f64| {
                progress_check(&progress, f, &mut interrupted)
                    && own_error.as_ref().is_none_or(|e| e.lock().map_or(true, |e| e.is_none()))
            };
            run_with(&scenario, kind, own, &mut recorder, &mut tick)
        });
        if let Some(e) = take_error(&own_error) {
            return Err(e);
        }
        if let Some(e) = interrupted {
            return Err(e);
        }
        py.check_signals()?;
        let summary = match result {
            Ok(s) => s,
            Err(CoreRunError::Stopped { time }) => {
                return Err(run_error(format!("{}: stopped by the progress callback at t = {time:.3} s", w.name)));
            }
            Err(e) => return Err(run_error(format!("{}: the run failed: {e}", w.name))),
        };
        finish_run(py, &scenario, kind, &summary, recorder, (csv, recording), &name)
    })
}
