//! Running a study's runs on every core: each run is the ordinary run
//! path (`sim::run::run`, no trajectory unless asked), on a rayon pool of
//! `jobs` threads, its record appended to the journal (and synced, by one
//! writer thread, while the workers go on) as it ends. Runs
//! are independent and each is deterministic, so the records do not depend
//! on the number of threads or their order.
//!
//! A run driven by a controller of the user's own runs where that
//! controller lives: a [`RunWorker`] (the CLI's pool of Python worker
//! processes) takes the run index and hands back its record.
//!
//! A run's trajectory and its metrics are written by the layer above
//! (`report`), reached through [`RunOutputs`]
//! in [`Execution::outputs`]: see `outputs.rs` for why.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::journal::{Journal, RunRecord, Status};
use super::outputs::RunOutputs;
use super::points;
use super::resolved::Study;
use crate::control::Controller;
use crate::sim::run::{NoObserver, RunError, run_with};
use crate::world::Scenario;

/// The run indices of shard `k` of `n`: those ≡ k (mod n). Interleaved
/// rather than in blocks, so that each shard gets every part of the grid
/// and shards take about as long as one another.
#[must_use]
pub fn shard_indices(runs: usize, shard: Option<(usize, usize)>) -> Vec<usize> {
    match shard {
        None => (0..runs).collect(),
        Some((k, n)) => (k..runs).step_by(n.max(1)).collect(),
    }
}

/// Why a sweep stopped before its end.
#[derive(Debug)]
pub enum Stop {
    /// The stop flag was raised (a signal).
    Interrupted,
    /// `--strict` and a run was not `ok`.
    Strict(Box<RunRecord>),
    /// The journal or a trajectory could not be written.
    Io(String),
}

/// Where a run's trajectory goes, when the study keeps them.
#[must_use]
pub fn trajectory_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("runs").join(format!("run-{index:06}.csv"))
}

/// Where a run's recording goes, with `keep = "mcap"`.
#[must_use]
pub fn recording_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("runs").join(format!("run-{index:06}.mcap"))
}

/// Makes the controller of a run of a scenario: None for the world's own
/// law (eq. 5, or the go-to-goal law), an error to fail the run.
pub type ControllerFactory<'a> = dyn FnMut(&Scenario) -> Result<Option<Box<dyn Controller>>, String> + 'a;

/// Runs a study's runs somewhere other than this thread (a Python
/// controller's worker processes): one run, its trajectory to
/// `trajectory` when given, or None if `stop` ended it first.
pub trait RunWorker: Sync {
    fn run(&self, index: usize, trajectory: Option<&Path>, stop: &AtomicBool) -> Result<Option<RunRecord>, String>;
}

/// Run `index` of `study` on this thread, driven by what `controller`
/// makes for its world, its trajectory to `trajectory` when given; None
/// if `stop` ended it first. An error is one the sweep cannot go on from
/// (a trajectory that cannot be written).
pub fn run_index(
    study: &Study,
    outputs: &dyn RunOutputs,
    index: usize,
    trajectory: Option<&Path>,
    stop: &AtomicBool,
    controller: &mut ControllerFactory<'_>,
) -> Result<Option<RunRecord>, String> {
    let started = Instant::now();
    let record = |status, error, metrics, sim_s| RunRecord {
        index,
        status,
        error,
        metrics,
        wall_s: started.elapsed().as_secs_f64(),
        sim_s,
    };
    let scenario = match points::run_world(study, index) {
        Ok(s) => s,
        Err(e) => return Ok(Some(record(Status::Invalid, Some(e.to_string()), None, 0.0))),
    };
    let controller = match controller(&scenario) {
        Ok(c) => c,
        Err(e) => return Ok(Some(record(Status::Failed, Some(e), None, 0.0))),
    };
    let sim = Instant::now();
    let mut keep_going = |_: f64| !stop.load(Ordering::Relaxed);
    let (result, file) = match trajectory {
        Some(path) => {
            let cannot = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", path.display());
            let mut file = if study.keep_recording {
                let text = points::run_text(study, index).map_err(|e| cannot(&e))?;
                outputs.recording(&scenario, (&text, study.plant), path).map_err(|e| cannot(&e))?
            } else {
                outputs.trajectory(&scenario, path).map_err(|e| cannot(&e))?
            };
            (run_with(&scenario, study.plant, controller, &mut *file, &mut keep_going), Some((file, path)))
        }
        None => (run_with(&scenario, study.plant, controller, &mut NoObserver, &mut keep_going), None),
    };
    let sim_s = sim.elapsed().as_secs_f64();
    match result {
        Ok(summary) => {
            if let Some((file, path)) = file {
                file.commit().map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            }
            Ok(Some(record(Status::Ok, None, Some(outputs.metrics(&summary)), sim_s)))
        }
        Err(RunError::Stopped { .. }) => Ok(None),
        Err(e) => Ok(Some(record(Status::Failed, Some(e.to_string()), None, sim_s))),
    }
}

/// How a sweep's runs are executed.
pub struct Execution<'a> {
    pub study: &'a Study,
    /// Threads.
    pub jobs: usize,
    pub journal: &'a Journal,
    /// The sweep's folder (trajectories go to its `runs/`).
    pub out: &'a Path,
    /// Stop at the first run that is not ok.
    pub strict: bool,
    /// Raised to stop: runs in flight end at their next check, none starts.
    pub stop: &'a AtomicBool,
    /// Writes each run's trajectory and gives its metrics.
    pub outputs: &'a dyn RunOutputs,
    /// Where the runs run: None on this process's threads with the
    /// world's law; a [`RunWorker`] for a controller of the user's own.
    pub worker: Option<&'a dyn RunWorker>,
}

/// Runs `todo`, appending each record to the journal before `done` is
/// told of it; returns the new records, by index.
pub fn execute(e: &Execution<'_>, todo: &[usize], done: &(dyn Fn(&RunRecord) + Sync)) -> Result<Vec<RunRecord>, Stop> {
    let Execution { study, jobs, journal, out, strict, stop, outputs, worker } = *e;
    let keep = (study.keep_trajectory || study.keep_recording).then_some(out);
    let kept_path = if study.keep_recording { recording_path } else { trajectory_path };
    if let Some(dir) = keep {
        std::fs::create_dir_all(dir.join("runs"))
            .map_err(|e| Stop::Io(format!("cannot create {}/runs: {e}", dir.display())))?;
    }
    let records = Mutex::new(Vec::with_capacity(todo.len()));
    let failure: Mutex<Option<Stop>> = Mutex::new(None);
    let halt = |why: Stop| {
        let mut f = failure.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if f.is_none() {
            *f = Some(why);
        }
        stop.store(true, Ordering::Relaxed);
    };
    let pool = rayon::ThreadPoolBuilder::new()
        // Never more workers than runs.
        .num_threads(jobs.clamp(1, todo.len().max(1)))
        .build()
        .map_err(|e| Stop::Io(format!("cannot start {jobs} threads: {e}")))?;
    // One writer appends and syncs each record while the workers go on
    // with their next runs: a run is counted (and kept) only once its line
    // is durable, but no worker waits for the disk.
    let (sender, receiver) = std::sync::mpsc::channel::<RunRecord>();
    std::thread::scope(|scope| {
        let (records, halt) = (&records, &halt);
        scope.spawn(move || {
            // Whatever has arrived is written with one sync: many short runs
            // are not held to the disk's pace, one line at a time.
            while let Ok(first) = receiver.recv() {
                let batch: Vec<RunRecord> = std::iter::once(first).chain(receiver.try_iter()).collect();
                if let Err(e) = journal.append_all(&batch) {
                    halt(Stop::Io(format!("cannot write {}: {e}", journal.path().display())));
                    break;
                }
                for record in &batch {
                    done(record);
                }
                records.lock().unwrap_or_else(std::sync::PoisonError::into_inner).extend(batch);
            }
        });
        pool.install(|| {
            todo.par_iter().with_max_len(1).for_each_with(sender, |sender, &index| {
                if stop.load(Ordering::Relaxed) {
                    return;
                }
                // A run that panics is a failed run, not the end of the sweep.
                let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    let trajectory = keep.map(|dir| kept_path(dir, index));
                    match worker {
                        Some(w) => w.run(index, trajectory.as_deref(), stop),
                        None => run_index(study, outputs, index, trajectory.as_deref(), stop, &mut |_| Ok(None)),
                    }
                }))
                .unwrap_or_else(|panic| {
                    let why = panic
                        .downcast_ref::<&str>()
                        .map(|s| (*s).to_owned())
                        .or_else(|| panic.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "unknown".into());
                    Ok(Some(RunRecord {
                        index,
                        status: Status::Failed,
                        error: Some(format!("the run panicked: {why}")),
                        metrics: None,
                        wall_s: 0.0,
                        sim_s: 0.0,
                    }))
                });
                match outcome {
                    Ok(Some(record)) => {
                        if strict && record.status != Status::Ok {
                            halt(Stop::Strict(Box::new(record.clone())));
                        }
                        // The writer is gone only after an error, which halted the sweep.
                        let _ = sender.send(record);
                    }
                    Ok(None) => {}
                    Err(e) => halt(Stop::Io(e)),
                }
            });
        });
    });
    if let Some(why) = failure.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner) {
        return Err(why);
    }
    if stop.load(Ordering::Relaxed) {
        return Err(Stop::Interrupted);
    }
    let mut records = records.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
    records.sort_by_key(|r| r.index);
    Ok(records)
}
