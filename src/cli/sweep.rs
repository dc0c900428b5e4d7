//! `vigil sweep STUDY --out DIR`: run a study on every core, resumable,
//! shardable; and `vigil sweep merge SHARD... --out DIR`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressStyle};

use super::CliError;
use super::run::{io_error, output_dir_error, watch_signals};
use super::sweep_workers::{ControllerSpec, ProcessWorkers};
use crate::report::atomic::{OutputDir, prepare};
use crate::report::study::{aggregate_csv, fingerprint, runs_csv, study_document, timing_csv};
use crate::report::study_figure::{agent_marks, render};
use crate::report::study_run::StudyRunOutputs;
use crate::study::journal::{self, Header, JournalError};
use crate::study::runner::{Execution, RunWorker, Stop, execute, shard_indices};
use crate::study::{self, Journal, RunRecord, Status, Study};

pub struct SweepArgs {
    pub study: PathBuf,
    pub out: PathBuf,
    pub jobs: Option<usize>,
    /// "K/N" as typed.
    pub shard: Option<String>,
    pub resume: bool,
    pub quiet: bool,
    pub strict: bool,
    /// A Python controller in place of the world's law, run by worker
    /// processes.
    pub controller: Option<ControllerSpec>,
}

/// The files a whole sweep writes.
pub const STUDY_FILES: [&str; 5] = ["runs.csv", "aggregate.csv", "study.json", "plot.svg", "timing.csv"];

/// `K/N` with 0 ≤ K < N.
fn parse_shard(text: &str, what: &str) -> Result<(usize, usize), CliError> {
    let bad = || CliError::Input(format!("{what}: expected K/N with 0 ≤ K < N (e.g. 0/4), got \"{text}\""));
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The shard from `--shard`, or from Slurm's array variables when set
/// (task IDs counted from `SLURM_ARRAY_TASK_MIN`).
fn shard(flag: Option<&str>) -> Result<Option<(usize, usize)>, CliError> {
    if let Some(text) = flag {
        return parse_shard(text, "`--shard`").map(Some);
    }
    let var = |name: &str| std::env::var(name).ok().filter(|v| !v.trim().is_empty());
    match (var("SLURM_ARRAY_TASK_ID"), var("SLURM_ARRAY_TASK_COUNT")) {
        (None, None) => Ok(None),
        (Some(_), None) | (None, Some(_)) => Err(CliError::Input(
            "Slurm's SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT must be set together (or give --shard K/N)".into(),
        )),
        (Some(id), Some(count)) => {
            let min = var("SLURM_ARRAY_TASK_MIN").unwrap_or_else(|| "0".into());
            let step = var("SLURM_ARRAY_TASK_STEP").unwrap_or_else(|| "1".into());
            let number = |v: &str, name: &str| {
                v.trim()
                    .parse::<usize>()
                    .map_err(|_| CliError::Input(format!("`{name}`: expected a whole number, got \"{v}\"")))
            };
            let (id, count, min, step) = (
                number(&id, "SLURM_ARRAY_TASK_ID")?,
                number(&count, "SLURM_ARRAY_TASK_COUNT")?,
                number(&min, "SLURM_ARRAY_TASK_MIN")?,
                number(&step, "SLURM_ARRAY_TASK_STEP")?.max(1),
            );
            let from_min = id
                .checked_sub(min)
                .ok_or_else(|| CliError::Input("SLURM_ARRAY_TASK_ID below SLURM_ARRAY_TASK_MIN".into()))?;
            // `--array=0-8:2` runs tasks 0, 2, … 8: shards 0 … 4 of 5.
            parse_shard(&format!("{}/{count}", from_min / step), "Slurm's array variables").map(Some)
        }
    }
}

fn journal_error(dir: &Path, e: JournalError) -> CliError {
    match e {
        JournalError::Io(e) => CliError::Failed(format!("cannot use the journal in {}: {e}", dir.display())),
        other => CliError::Input(format!("cannot use the journal in {}: {other}", dir.display())),
    }
}

/// A progress bar over runs with an ETA, on a terminal only.
fn progress(total: usize, done: usize, quiet: bool) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(total as u64);
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} runs {elapsed} / ETA {eta}") {
        bar.set_style(style);
    }
    bar.set_position(done as u64);
    Some(bar)
}

fn header(study: &Study, shard: Option<(usize, usize)>, controller: Option<&ControllerSpec>) -> Header {
    Header {
        controller: controller.map(|c| c.identity.clone()),
        study: fingerprint(study),
        file: study.file.clone(),
        runs: study.runs(),
        shard,
        study_text: study.text.clone(),
        base_path: study.base_path.display().to_string(),
        base_text: study.base_text.clone(),
    }
}

/// Writes the study's files into `dir` (locked), whole or not at all.
fn write_outputs(
    dir: &OutputDir,
    study: &Study,
    controller: Option<&str>,
    records: &[RunRecord],
) -> Result<(), CliError> {
    let path = dir.path();
    dir.check_replaceable(&STUDY_FILES).map_err(|e| output_dir_error(path, e))?;
    // Who drove the runs (not part of the study's fingerprint: the journal
    // names the controller beside it).
    let mut document = study_document(study);
    document["study"]["controller"] = serde_json::json!(controller.unwrap_or(crate::report::summary::BUILT_IN));
    let document = serde_json::to_string_pretty(&document).map_err(|e| CliError::Failed(e.to_string()))? + "\n";
    let contents = [
        runs_csv(study, records),
        aggregate_csv(study, records),
        document,
        render(study, records, &agent_marks(study)),
        timing_csv(records),
    ];
    let mut sealed = Vec::new();
    for (name, text) in STUDY_FILES.iter().zip(&contents) {
        let file = path.join(name);
        sealed.push(prepare(&file, text.as_bytes()).map_err(|e| io_error("the study's", &file, e))?);
    }
    for file in sealed {
        let p = file.path().to_owned();
        file.commit().map_err(|e| io_error("the study's", &p, e))?;
    }
    Ok(())
}

fn counts(records: &[RunRecord]) -> String {
    let n = |s| records.iter().filter(|r| r.status == s).count();
    format!("{} ok, {} invalid, {} failed", n(Status::Ok), n(Status::Invalid), n(Status::Failed))
}

/// Exit 0 when some run is ok (or there were none to run), else 1 with
/// what went wrong: the counts and the first run's error.
fn verdict(records: &[RunRecord]) -> Result<ExitCode, CliError> {
    if records.is_empty() || records.iter().any(|r| r.status == Status::Ok) {
        return Ok(ExitCode::SUCCESS);
    }
    let n = |s| records.iter().filter(|r| r.status == s).count();
    let first = &records[0];
    Err(CliError::Failed(format!(
        "no run was ok ({} invalid, {} failed); the first, run {}, is {}: {}",
        n(Status::Invalid),
        n(Status::Failed),
        first.index,
        first.status.name(),
        first.error.as_deref().unwrap_or("no error recorded")
    )))
}

pub fn sweep(args: &SweepArgs) -> Result<ExitCode, CliError> {
    sweep_until(args, &*watch_signals()?)
}

/// `--jobs` at most: beyond it a sweep would spend itself starting threads.
pub const MAX_JOBS: usize = 4096;

/// The sweep, stopping when `signal` becomes non-zero (the CLI's SIGINT or
/// SIGTERM; a library caller's own flag, without touching signal handlers).
pub fn sweep_until(args: &SweepArgs, signal: &std::sync::atomic::AtomicUsize) -> Result<ExitCode, CliError> {
    let study = study::load(&args.study)?;
    let shard = shard(args.shard.as_deref())?;
    let jobs = match args.jobs {
        Some(n) if n == 0 || n > MAX_JOBS => {
            return Err(CliError::Input(format!("`--jobs`: expected a whole number from 1 to {MAX_JOBS}, got {n}")));
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let dir = match shard {
        Some((k, _)) => args.out.join(format!("shard-{k}")),
        None => args.out.clone(),
    };
    std::fs::create_dir_all(&dir).map_err(|e| CliError::Failed(format!("cannot create {}: {e}", dir.display())))?;
    let locked = OutputDir::lock(&dir).map_err(|e| output_dir_error(&dir, e))?;
    if shard.is_none() {
        locked.check_replaceable(&STUDY_FILES).map_err(|e| output_dir_error(&dir, e))?;
    }
    let (journal, resumed) = Journal::open(&dir, &header(&study, shard, args.controller.as_ref()), args.resume)
        .map_err(|e| journal_error(&dir, e))?;
    // --strict holds for the runs already in the journal too, before any more run.
    if args.strict
        && let Some(r) = resumed.iter().find(|r| r.status != Status::Ok)
    {
        return Err(CliError::Failed(format!(
            "{}: run {} in the journal is {}: {} (--strict)",
            args.study.display(),
            r.index,
            r.status.name(),
            r.error.clone().unwrap_or_default()
        )));
    }
    let mine = shard_indices(study.runs(), shard);
    let have: std::collections::BTreeSet<usize> = resumed.iter().map(|r| r.index).collect();
    let todo: Vec<usize> = mine.iter().copied().filter(|i| !have.contains(i)).collect();
    // A Python controller's runs go to its worker processes, the first
    // started (and its controller loaded) before any run.
    let workers = match (&args.controller, todo.is_empty()) {
        (Some(spec), false) => Some(ProcessWorkers::start(&args.study, spec.clone())?),
        _ => None,
    };
    let bar = progress(mine.len(), mine.len() - todo.len(), args.quiet);
    let stop = AtomicBool::new(false);
    // The signal flag, seen by the runs through `stop`.
    let watcher_done = AtomicBool::new(false);
    let outcome = std::thread::scope(|scope| {
        scope.spawn(|| {
            while !watcher_done.load(Ordering::Relaxed) {
                if signal.load(Ordering::Relaxed) != 0 {
                    stop.store(true, Ordering::Relaxed);
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
        });
        let done = |_: &RunRecord| {
            if let Some(bar) = &bar {
                bar.inc(1);
            }
        };
        let execution = Execution {
            study: &study,
            jobs,
            journal: &journal,
            out: &dir,
            strict: args.strict,
            stop: &stop,
            outputs: &StudyRunOutputs,
            worker: workers.as_ref().map(|w| w as &dyn RunWorker),
        };
        let outcome = execute(&execution, &todo, &done);
        watcher_done.store(true, Ordering::Relaxed);
        outcome
    });
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let fresh = match outcome {
        Ok(records) => records,
        Err(Stop::Interrupted) => {
            return Err(CliError::Interrupted { signal: signal.load(Ordering::Relaxed).max(1) as i32 });
        }
        Err(Stop::Strict(r)) => {
            let (point, seed) = study.run_at(r.index);
            return Err(CliError::Failed(format!(
                "{}: run {} (point {point}, seed {seed}) is {}: {} (--strict)",
                args.study.display(),
                r.index,
                r.status.name(),
                r.error.unwrap_or_default()
            )));
        }
        Err(Stop::Io(e)) => return Err(CliError::Failed(e)),
    };
    let mut records = resumed;
    records.extend(fresh);
    records.sort_by_key(|r| r.index);
    if signal.load(Ordering::Relaxed) != 0 {
        return Err(CliError::Interrupted { signal: signal.load(Ordering::Relaxed) as i32 });
    }
    let out = match shard {
        Some((k, n)) => format!(
            "shard {k}/{n}: {} runs ({}) in {}; join the shards with `vigil sweep merge {}/shard-* --out {}`",
            records.len(),
            counts(&records),
            dir.display(),
            args.out.display(),
            args.out.display()
        ),
        None => {
            write_outputs(&locked, &study, args.controller.as_ref().map(|c| c.identity.as_str()), &records)?;
            format!(
                "{} runs ({}); wrote {} in {}",
                records.len(),
                counts(&records),
                STUDY_FILES.join(", "),
                dir.display()
            )
        }
    };
    if !args.quiet {
        super::emit(&format!("{out}\n"))?;
    }
    verdict(&records)
}

/// Joins shards' journals into the files of one sweep.
pub fn merge(shards: &[PathBuf], out: &Path, quiet: bool) -> Result<ExitCode, CliError> {
    if shards.is_empty() {
        return Err(CliError::Input("merge needs the shards' folders".into()));
    }
    let mut first: Option<Header> = None;
    let mut records: Vec<RunRecord> = Vec::new();
    let mut seen_shards = std::collections::BTreeSet::new();
    for dir in shards {
        let path = dir.join(journal::JOURNAL_FILE);
        let (h, mut r, _) = journal::read(&path).map_err(|e| match e {
            JournalError::Io(e) => CliError::Input(format!("{}: not a shard of a sweep ({e})", dir.display())),
            other => CliError::Input(format!("{}: {other}", path.display())),
        })?;
        let Some((k, n)) = h.shard else {
            return Err(CliError::Input(format!("{}: the journal of a whole sweep, not of a shard", dir.display())));
        };
        if let Some(f) = &first {
            if f.study != h.study || f.runs != h.runs {
                return Err(CliError::Input(format!(
                    "{}: a shard of another study ({}) than {} ({})",
                    dir.display(),
                    h.file,
                    shards[0].display(),
                    f.file
                )));
            }
            if f.controller != h.controller {
                let show = |c: &Option<String>| c.clone().unwrap_or_else(|| "the world's law".into());
                return Err(CliError::Input(format!(
                    "{}: a shard run by {}, {} was run by {}",
                    dir.display(),
                    show(&h.controller),
                    shards[0].display(),
                    show(&f.controller)
                )));
            }
            if f.shard.map(|s| s.1) != Some(n) {
                return Err(CliError::Input(format!(
                    "{}: a shard of {n}, the others are of {}",
                    dir.display(),
                    f.shard.map_or(0, |s| s.1)
                )));
            }
        }
        if !seen_shards.insert(k) {
            return Err(CliError::Input(format!("{}: shard {k}/{n} given twice", dir.display())));
        }
        let expected = shard_indices(h.runs, Some((k, n)));
        r.sort_by_key(|x| x.index);
        r.dedup_by_key(|x| x.index);
        let missing = expected.iter().filter(|i| r.binary_search_by_key(*i, |x| x.index).is_err()).count();
        if missing > 0 || r.iter().any(|x| x.index % n != k) {
            return Err(CliError::Input(format!(
                "{}: shard {k}/{n} is not complete ({missing} of {} runs missing): run it again with --resume",
                dir.display(),
                expected.len()
            )));
        }
        records.extend(r);
        first.get_or_insert(h);
    }
    let header = first.ok_or_else(|| CliError::Input("merge needs the shards' folders".into()))?;
    let n = header.shard.map_or(1, |s| s.1);
    if seen_shards.len() != n {
        let missing: Vec<String> = (0..n).filter(|k| !seen_shards.contains(k)).map(|k| format!("{k}/{n}")).collect();
        return Err(CliError::Input(format!("the merge is missing shards {}", missing.join(", "))));
    }
    let study = study::file::resolve(
        &header.study_text,
        &header.file,
        PathBuf::from(&header.base_path),
        header.base_text.clone(),
    )?;
    if fingerprint(&study) != header.study {
        return Err(CliError::Input(format!(
            "the shards' study ({}) resolves differently with this version of vigil: merge with the version that ran it",
            header.file
        )));
    }
    records.sort_by_key(|r| r.index);
    std::fs::create_dir_all(out).map_err(|e| CliError::Failed(format!("cannot create {}: {e}", out.display())))?;
    let locked = OutputDir::lock(out).map_err(|e| output_dir_error(out, e))?;
    write_outputs(&locked, &study, header.controller.as_deref(), &records)?;
    if !quiet {
        super::emit(&format!(
            "{} runs from {n} shards ({}); wrote {} in {}\n",
            records.len(),
            counts(&records),
            STUDY_FILES.join(", "),
            out.display()
        ))?;
    }
    verdict(&records)
}
