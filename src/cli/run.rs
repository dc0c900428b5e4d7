//! `vigil run WORLD`: simulate, write the outputs, check `[expect]`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use super::CliError;
use crate::report::atomic::{OutputDir, OutputDirError};
use crate::report::mcap::McapRun;
use crate::report::run_files::{FileError, RunFiles};
use crate::report::summary::{check_expectations, metrics_json, summary_json};
use crate::report::{RUN_OUTPUTS, RUN_OUTPUTS_MCAP};
use crate::sim::PlantKind;
use crate::sim::run::RunError;
use crate::sim::run::run as run_scenario;
use crate::world::{self, Overrides};
use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

pub struct RunArgs {
    pub world: PathBuf,
    pub out: Option<PathBuf>,
    pub kinematic: bool,
    pub seed: Option<u64>,
    pub duration: Option<f64>,
    pub json: bool,
    pub quiet: bool,
    /// The threads sharing a step's per-agent work (None: every core).
    pub threads: Option<usize>,
    /// Also write run.mcap.
    pub mcap: bool,
}

/// Draws a progress bar on stderr once a run has taken more than a second,
/// and only when stderr is a terminal.
struct Progress {
    started: Instant,
    last: Instant,
    enabled: bool,
    bar: Option<ProgressBar>,
}

impl Progress {
    fn new(enabled: bool) -> Self {
        let now = Instant::now();
        Self { started: now, last: now, enabled: enabled && std::io::stderr().is_terminal(), bar: None }
    }

    fn update(&mut self, fraction: f64) {
        if !self.enabled || self.started.elapsed() < Duration::from_secs(1) {
            return;
        }
        if self.bar.is_some() && fraction < 1.0 && self.last.elapsed() < Duration::from_millis(100) {
            return;
        }
        self.last = Instant::now();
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

pub(super) fn output_dir_error(dir: &Path, e: OutputDirError) -> CliError {
    let message = format!("cannot write the outputs to {}: {e}", dir.display());
    match e {
        OutputDirError::Io(_) => CliError::Failed(message),
        _ => CliError::Input(message),
    }
}

/// Locks `dir` for this run and checks its `outputs` can be put in place.
fn lock_output_dir(dir: &Path, outputs: &[&str]) -> Result<OutputDir, CliError> {
    let locked = OutputDir::lock(dir).map_err(|e| output_dir_error(dir, e))?;
    locked.check_replaceable(outputs).map_err(|e| output_dir_error(dir, e))?;
    Ok(locked)
}

fn file_error(e: FileError) -> CliError {
    CliError::Failed(e.to_string())
}

pub(super) fn io_error(what: &str, path: &Path, e: std::io::Error) -> CliError {
    CliError::Failed(format!("cannot write {what} {}: {e}", path.display()))
}

/// Watches SIGINT and SIGTERM: the first sets the returned flag to its
/// number (the run stops at its next check and removes its temporary
/// files); a second one ends the process at once, as the default would.
pub(super) fn watch_signals() -> Result<Arc<AtomicUsize>, CliError> {
    let signal = Arc::new(AtomicUsize::new(0));
    let armed = Arc::new(std::sync::atomic::AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        let watch = || -> std::io::Result<()> {
            signal_hook::flag::register_conditional_default(sig, Arc::clone(&armed))?;
            signal_hook::flag::register(sig, Arc::clone(&armed))?;
            signal_hook::flag::register_usize(sig, Arc::clone(&signal), sig as usize)?;
            Ok(())
        };
        watch().map_err(|e| CliError::Failed(format!("cannot watch for signal {sig}: {e}")))?;
    }
    Ok(signal)
}

/// Where the safety filter lost feasibility, if it did: how often, and the
/// first time, agent and place (the margin may not hold there).
fn infeasible_warning(summary: &crate::sim::Summary) -> Option<String> {
    let count = summary.filter_infeasible.filter(|&n| n > 0)?;
    let at = summary.filter_infeasible_first?;
    Some(format!(
        "the safety filter found no command meeting every barrier on {count} agent-step{} (the margin may not \
         hold there; each brakes at its best turn and its partners take over); the first in the step to t = {:.2} s, \
         agent {} at ({:.2}, {:.2}) m",
        if count == 1 { "" } else { "s" },
        at.time,
        at.agent,
        at.x,
        at.y
    ))
}

pub fn run(args: &RunArgs) -> Result<ExitCode, CliError> {
    // From the start: a signal before the first step still stops the run
    // and leaves no temporary file.
    let signal = watch_signals()?;
    // The run's pool: the run goes on one of its threads, which shares each
    // large pass with the others (a pass handed in from outside the pool
    // would wake this thread at every pass).
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::Failed(format!("vigil: cannot start the run's threads: {e}")))?;
    let scenario = world::load_with(&args.world, Overrides { seed: args.seed, duration: args.duration })?;
    let plant = if args.kinematic { PlantKind::Kinematic } else { PlantKind::Physics };
    if !args.quiet {
        for warning in scenario.warnings() {
            super::warn(&format!("vigil: warning: {}: {warning}", args.world.display()));
        }
    }
    // The output folder is this run's until it ends: locked, and checked
    // that every output can be put in place before the run starts.
    let mcap = args.mcap || scenario.mcap;
    let names: &[&str] = if mcap { &RUN_OUTPUTS_MCAP } else { &RUN_OUTPUTS };
    let out_dir = match &args.out {
        Some(dir) => Some(lock_output_dir(dir, names)?),
        None => None,
    };
    let mut outputs = match &out_dir {
        Some(dir) => {
            let files = RunFiles::create(dir, &scenario).map_err(file_error)?;
            Some(if mcap {
                // The world file's text for the recording's metadata (read
                // again, under the same bound).
                let bytes = world::read_bounded(&args.world, "world")?;
                let world = String::from_utf8_lossy(&bytes);
                let run = McapRun { world: &world, plant: plant.name() };
                files.with_mcap(dir, &scenario, &run).map_err(file_error)?
            } else {
                files
            })
        }
        None => None,
    };
    let mut progress = Progress::new(!args.quiet);
    let mut tick = |f: f64| {
        progress.update(f);
        signal.load(Ordering::Relaxed) == 0
    };
    let result = pool.install(|| match outputs.as_mut() {
        Some(o) => run_scenario(&scenario, plant, o, &mut tick),
        None => run_scenario(&scenario, plant, &mut crate::sim::run::NoObserver, &mut tick),
    });
    progress.finish();
    let summary = match result {
        Err(RunError::Stopped { .. }) => {
            drop(outputs);
            return Err(CliError::Interrupted { signal: signal.load(Ordering::Relaxed) as i32 });
        }
        r => r.map_err(|e| CliError::Failed(format!("{}: the run failed: {e}", args.world.display())))?,
    };
    if let Some(warning) = infeasible_warning(&summary).filter(|_| !args.quiet) {
        super::warn(&format!("vigil: warning: {}: {warning}", args.world.display()));
    }
    let checked = check_expectations(&summary, &scenario.expect);
    let document = summary_json(&summary, &scenario, plant, &checked);
    let text = serde_json::to_string_pretty(&document).map_err(|e| CliError::Failed(e.to_string()))? + "\n";
    let stop = signal.load(Ordering::Relaxed);
    if stop != 0 {
        // Stopped after the last step: still no outputs.
        drop(outputs);
        return Err(CliError::Interrupted { signal: stop as i32 });
    }
    if let (Some(out_dir), Some(o)) = (&out_dir, outputs) {
        let dir = out_dir.path();
        out_dir.check_replaceable(names).map_err(|e| output_dir_error(dir, e))?;
        // All four are written and synced before any is renamed into
        // place, summary.json last; a signal from here on lets the renames
        // finish.
        o.commit(out_dir, plant, crate::report::summary::BUILT_IN, &summary, &text).map_err(file_error)?;
    }
    // A reader that closed standard output does not hide the outcome.
    let printed = if args.json {
        super::emit_json(&text)
    } else if !args.quiet {
        let mut out = summary_text(&scenario.name, plant, &metrics_json(&summary));
        for c in &checked {
            super::say!(out, "  expect {}", c.describe());
        }
        super::emit(&out)
    } else {
        Ok(())
    };
    match printed {
        Ok(()) | Err(CliError::OutputClosed) => {}
        Err(e) => return Err(e),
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
