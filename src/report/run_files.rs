//! A run's four files — trajectory.csv, plot.svg, replay.html and
//! summary.json — recorded as the run goes (an [`Observer`]) and put into
//! the output folder together, as `vigil run --out` does: each written
//! and synced before any is renamed into place, summary.json last (its
//! presence means the set is complete). Four renames are not one atomic
//! step: a rename failing midway is reported and leaves no temporary file.

use std::io;
use std::path::{Path, PathBuf};

use super::atomic::{OutputDir, Sealed, prepare};
use super::csv::{Columns, TrajectoryCsv};
use super::figure::render;
use super::figure_recorder::FigureRecorder;
use super::mcap::{McapRecorder, McapRun};
use super::replay::{self, ReplayRecorder};
use super::summary::{check_expectations, metrics_json, summary_json_by};
use super::{RUN_OUTPUTS, RUN_OUTPUTS_MCAP};
use crate::control::Controller;
use crate::sim::run::{Observer, run_with};
use crate::sim::{PlantKind, StepView, Summary};
use crate::world::Scenario;

/// A file that could not be written: which output, where, and why.
#[derive(Debug)]
pub struct FileError {
    /// "the trajectory", "the figure", "the replay", "the summary", "the output".
    pub what: &'static str,
    pub path: PathBuf,
    pub source: io::Error,
}

impl std::fmt::Display for FileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot write {} {}: {}", self.what, self.path.display(), self.source)
    }
}

impl std::error::Error for FileError {}

/// The files of a run in the making, in `dir`.
pub struct RunFiles {
    csv: TrajectoryCsv,
    figure: FigureRecorder,
    replay: ReplayRecorder,
    /// With `--mcap`.
    mcap: Option<McapRecorder>,
    /// The first error writing the recording between recorded steps.
    mcap_error: Option<String>,
}

impl Observer for RunFiles {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), String> {
        if let Some(e) = self.mcap_error.take() {
            return Err(e);
        }
        self.csv.observe(view)?;
        self.figure.observe(view)?;
        if let Some(m) = self.mcap.as_mut() {
            m.observe(view)?;
        }
        self.replay.observe(view)
    }

    fn every_step(&mut self, view: &StepView<'_>) {
        self.replay.every_step(view);
        if let Some(Err(e)) = self.mcap.as_mut().map(|m| m.every_step(view)) {
            self.mcap_error.get_or_insert(e);
        }
    }
}

impl RunFiles {
    /// Starts `scenario`'s files in the locked `dir` (the trajectory to a
    /// temporary file there).
    pub fn create(dir: &OutputDir, scenario: &Scenario) -> Result<Self, FileError> {
        let path = dir.path().join("trajectory.csv");
        let csv = TrajectoryCsv::create(&path, Columns::of(scenario)).map_err(|source| FileError {
            what: "the trajectory",
            path,
            source,
        })?;
        Ok(Self {
            csv,
            figure: FigureRecorder::new(scenario),
            replay: ReplayRecorder::new(scenario),
            mcap: None,
            mcap_error: None,
        })
    }

    /// Also records `run.mcap` (a temporary file in `dir` until the commit).
    pub fn with_mcap(mut self, dir: &OutputDir, scenario: &Scenario, run: &McapRun<'_>) -> Result<Self, FileError> {
        let path = dir.path().join("run.mcap");
        let recorder = McapRecorder::create(&path, scenario, run).map_err(|source| FileError {
            what: "the recording",
            path,
            source,
        })?;
        self.mcap = Some(recorder);
        Ok(self)
    }

    /// The names this run puts in place.
    #[must_use]
    pub fn outputs(&self) -> &'static [&'static str] {
        if self.mcap.is_some() { &RUN_OUTPUTS_MCAP } else { &RUN_OUTPUTS }
    }

    /// Puts the four files in place: the run on `plant` driven by
    /// `controller` with `summary`, summary.json's text `summary_text`.
    pub fn commit(
        self,
        dir: &OutputDir,
        plant: PlantKind,
        controller: &str,
        summary: &Summary,
        summary_text: &str,
    ) -> Result<(), FileError> {
        let dir = dir.path();
        let trajectory = self.csv.finish().map_err(|source| FileError {
            what: "the trajectory",
            path: dir.join("trajectory.csv"),
            source,
        })?;
        let recording = match self.mcap {
            Some(m) => Some(m.finish().map_err(|source| FileError {
                what: "the recording",
                path: dir.join("run.mcap"),
                source,
            })?),
            None => None,
        };
        let plot = render(&self.figure.finish());
        let page = replay::render(&self.replay.finish(), plant.name(), controller, &metrics_json(summary));
        put_in_place(dir, (trajectory, recording), plot.as_bytes(), page.as_bytes(), summary_text.as_bytes())
    }
}

/// Puts a run's four files into `dir` (locked, checked replaceable): the
/// trajectory already sealed there, plot.svg, replay.html and
/// summary.json written and sealed beside it, then all renamed into place
/// in [`RUN_OUTPUTS`]' order, summary.json last.
pub fn put_in_place(
    dir: &Path,
    (trajectory, recording): (Sealed, Option<Sealed>),
    plot: &[u8],
    replay: &[u8],
    summary: &[u8],
) -> Result<(), FileError> {
    let file = |what, name: &str, contents: &[u8]| {
        let path = dir.join(name);
        prepare(&path, contents).map_err(|source| FileError { what, path, source })
    };
    let plot = file("the figure", "plot.svg", plot)?;
    let replay = file("the replay", "replay.html", replay)?;
    let summary = file("the summary", "summary.json", summary)?;
    for sealed in [Some(trajectory), Some(plot), Some(replay), recording, Some(summary)].into_iter().flatten() {
        let path = sealed.path().to_owned();
        sealed.commit().map_err(|source| FileError { what: "the output", path, source })?;
    }
    Ok(())
}

/// Runs `scenario` on `plant`, driven by `controller` (None: the world's
/// law), into the folder `dir` as `vigil run --out` writes it; returns the
/// summary and summary.json's text.
pub fn run_into(
    dir: &Path,
    scenario: &Scenario,
    plant: PlantKind,
    controller: Option<Box<dyn Controller>>,
) -> Result<(Summary, String), String> {
    let cannot = |e: &dyn std::fmt::Display| format!("cannot write the outputs to {}: {e}", dir.display());
    let locked = OutputDir::lock(dir).map_err(|e| cannot(&e))?;
    locked.check_replaceable(&RUN_OUTPUTS).map_err(|e| cannot(&e))?;
    let mut files = RunFiles::create(&locked, scenario).map_err(|e| e.to_string())?;
    let name = controller.as_ref().map_or(super::summary::BUILT_IN.to_owned(), |c| c.name().to_owned());
    let summary = run_with(scenario, plant, controller, &mut files, &mut |_| true)
        .map_err(|e| format!("{}: the run failed: {e}", scenario.name))?;
    let checked = check_expectations(&summary, &scenario.expect);
    let document = summary_json_by(&summary, scenario, plant, &checked, &name);
    let text = serde_json::to_string_pretty(&document).map_err(|e| e.to_string())? + "\n";
    locked.check_replaceable(&RUN_OUTPUTS).map_err(|e| cannot(&e))?;
    files.commit(&locked, plant, &name, &summary, &text).map_err(|e| e.to_string())?;
    Ok((summary, text))
}
