//! `vigil run WORLD`: simulate, write the outputs, check `[expect]`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use super::CliError;
use crate::report::atomic::prepare;
use crate::report::csv::TrajectoryCsv;
use crate::report::figure::render;
use crate::report::figure_recorder::FigureRecorder;
use crate::report::summary::{check_expectations, metrics_json, summary_json};
use crate::sim::run::run as run_scenario;
use crate::sim::{Observer, PlantKind, StepView};
use crate::world::{self, Overrides};

pub struct RunArgs {
    pub world: PathBuf,
    pub out: Option<PathBuf>,
    pub kinematic: bool,
    pub seed: Option<u64>,
    pub duration: Option<f64>,
    pub json: bool,
    pub quiet: bool,
}

/// The files of `--out`, filled while the run goes.
struct Outputs {
    csv: TrajectoryCsv,
    figure: FigureRecorder,
}

impl Observer for Outputs {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), String> {
        self.csv.observe(view)?;
        self.figure.observe(view)
    }
}

/// Draws a progress bar on stderr once a run has taken more than a second,
/// and only when stderr is a terminal.
struct Progress {
    started: Instant,
    enabled: bool,
    bar: Option<ProgressBar>,
}

impl Progress {
    fn new(enabled: bool) -> Self {
        Self { started: Instant::now(), enabled: enabled && std::io::stderr().is_terminal(), bar: None }
    }

    fn update(&mut self, fraction: f64) {
        if !self.enabled || self.started.elapsed() < Duration::from_secs(1) {
            return;
        }
        let bar = self.bar.get_or_insert_with(|| {
            let bar = ProgressBar::new(1000);
            if let Ok(style) = ProgressStyle::with_template("{bar:40} {percent:>3}% {elapsed} / ~{duration}") {
                bar.set_style(style);
            }
            bar
        });
        bar.set_position((fraction * 1000.0) as u64);
    }

    fn finish(self) {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
    }
}

fn io_error(what: &str, path: &Path, e: std::io::Error) -> CliError {
    CliError::Failed(format!("cannot write {what} {}: {e}", path.display()))
}

pub fn run(args: &RunArgs) -> Result<ExitCode, CliError> {
    let scenario = world::load_with(&args.world, Overrides { seed: args.seed, duration: args.duration })?;
    let plant = if args.kinematic { PlantKind::Kinematic } else { PlantKind::Physics };
    if !args.quiet {
        for warning in scenario.unreachable_slots() {
            super::warn(&format!("vigil: warning: {}: {warning}", args.world.display()));
        }
    }
    let mut outputs = match &args.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| io_error("the output folder", dir, e))?;
            let path = dir.join("trajectory.csv");
            let csv = TrajectoryCsv::create(&path).map_err(|e| io_error("the trajectory", &path, e))?;
            Some(Outputs { csv, figure: FigureRecorder::new(&scenario) })
        }
        None => None,
    };
    let mut progress = Progress::new(!args.quiet);
    let result = match outputs.as_mut() {
        Some(o) => run_scenario(&scenario, plant, o, &mut |f| progress.update(f)),
        None => run_scenario(&scenario, plant, &mut crate::sim::run::NoObserver, &mut |f| progress.update(f)),
    };
    progress.finish();
    let summary = result.map_err(|e| CliError::Failed(format!("{}: the run failed: {e}", args.world.display())))?;
    let checked = check_expectations(&summary, &scenario.expect);
    let document = summary_json(&summary, &scenario, plant, &checked);
    let text = serde_json::to_string_pretty(&document).map_err(|e| CliError::Failed(e.to_string()))? + "\n";
    if let (Some(dir), Some(o)) = (&args.out, outputs) {
        // All three are written and synced before any is renamed into place, and
        // summary.json goes last: a summary beside a trajectory and a figure
        // means those two are from its run. (Three renames are not one atomic
        // step; a rename failing midway is reported and leaves no temporary file.)
        let svg = render(&o.figure.finish());
        let plot = prepare(&dir.join("plot.svg"), svg.as_bytes()).map_err(|e| io_error("the figure", dir, e))?;
        let summary =
            prepare(&dir.join("summary.json"), text.as_bytes()).map_err(|e| io_error("the summary", dir, e))?;
        let trajectory = o.csv.finish().map_err(|e| io_error("the trajectory", dir, e))?;
        for file in [trajectory, plot, summary] {
            file.commit().map_err(|e| io_error("the outputs in", dir, e))?;
        }
    }
    if args.json {
        super::emit(&text)?;
    } else if !args.quiet {
        let mut out = summary_text(&scenario.name, plant, &metrics_json(&summary));
        for c in &checked {
            super::say!(out, "  expect {}", c.describe());
        }
        super::emit(&out)?;
    }
    let unmet: Vec<String> = checked.iter().filter(|c| !c.met).map(|c| c.describe()).collect();
    if unmet.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        Err(CliError::Failed(format!("{}: expectations not met: {}", args.world.display(), unmet.join("; "))))
    }
}

fn summary_text(name: &str, plant: PlantKind, metrics: &serde_json::Map<String, serde_json::Value>) -> String {
    let mut out = String::new();
    super::say!(out, "{name} — {} plant", plant.name());
    for (key, value) in metrics {
        let shown = match value.as_f64() {
            Some(v) if value.is_f64() => format!("{v:.6}"),
            _ => value.to_string(),
        };
        super::say!(out, "  {key:<22} {shown}");
    }
    out
}
