//! A sweep driven by a Python controller (`vigil sweep STUDY --controller
//! module:callable`, `vigil.sweep(study, controller=…)`): its runs go to a
//! pool of worker processes, `PYTHON -m vigil.worker STUDY SPEC`, each of
//! which loads the controller once and then runs the indices it is sent,
//! one at a time, answering each with the run's journal record.
//!
//! The protocol is one JSON line each way: `{"index": i, "trajectory":
//! path | null}` in; the [`RunRecord`] out. A worker's first line says it
//! is ready (`{"ready": true}`) or why it cannot be (`{"error": "…"}`), so
//! a controller that cannot be imported or unpickled is the sweep's error
//! before any run. Each rayon thread of the runner borrows an idle worker
//! (starting one when none is idle), so there are as many processes as
//! jobs. A stop (Ctrl-C) kills the workers in flight: their runs are not
//! recorded, as a stopped run of the CLI is not. A worker that dies
//! mid-run fails that run, and the next run gets a new worker.

use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::Duration;

use super::CliError;
use crate::study::runner::RunWorker;
use crate::study::{RunRecord, Status};

/// A Python controller for a sweep's runs.
#[derive(Debug, Clone)]
pub struct ControllerSpec {
    /// What the workers load: `module:callable`, or `pickle:PATH`.
    pub spec: String,
    /// What the journal names it by (the spec, or the pickle's fingerprint):
    /// a resume with another controller is refused.
    pub identity: String,
    /// The Python interpreter with the `vigil` package.
    pub python: PathBuf,
    /// Extra environment for the workers (e.g. `PYTHONPATH`).
    pub env: Vec<(String, String)>,
}

impl ControllerSpec {
    /// `module:callable` by `python` (None: `$VIGIL_PYTHON`, else `python3`),
    /// named by itself in the journal.
    #[must_use]
    pub fn importable(spec: String, python: Option<PathBuf>) -> Self {
        let python = python
            .or_else(|| std::env::var_os("VIGIL_PYTHON").filter(|p| !p.is_empty()).map(PathBuf::from))
            .unwrap_or_else(|| PathBuf::from("python3"));
        Self { identity: spec.clone(), spec, python, env: Vec::new() }
    }
}

/// One worker process and the lines it writes.
struct Worker {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<String>,
}

impl Worker {
    fn kill(mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The pool of workers for one sweep.
pub struct ProcessWorkers {
    study: PathBuf,
    spec: ControllerSpec,
    idle: Mutex<Vec<Worker>>,
}

impl ProcessWorkers {
    /// A pool for `study`'s runs by `spec`, its first worker started (and
    /// ready) now.
    pub fn start(study: &Path, spec: ControllerSpec) -> Result<Self, CliError> {
        let pool = Self { study: study.to_owned(), spec, idle: Mutex::new(Vec::new()) };
        let first = pool.spawn().map_err(CliError::Input)?;
        pool.idle.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(first);
        Ok(pool)
    }

    fn spawn(&self) -> Result<Worker, String> {
        let s = &self.spec;
        let what = || format!("{} -m vigil.worker", s.python.display());
        let mut child = Command::new(&s.python)
            .args(["-m", "vigil.worker"])
            .arg(&self.study)
            .arg(&s.spec)
            .envs(s.env.iter().map(|(k, v)| (k, v)))
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            // Its own process group: a Ctrl-C at the terminal reaches the
            // sweep, which stops the workers, not the workers mid-run.
            .process_group(0)
            .spawn()
            .map_err(|e| format!("cannot start the controller's worker ({}): {e}", what()))?;
        let (stdin, stdout) = match (child.stdin.take(), child.stdout.take()) {
            (Some(i), Some(o)) => (i, o),
            _ => return Err(format!("cannot talk to the controller's worker ({})", what())),
        };
        let (send, lines) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if send.send(line).is_err() {
                    break;
                }
            }
        });
        let worker = Worker { child, stdin, lines };
        let hello = worker.lines.recv_timeout(Duration::from_secs(120));
        match hello {
            Ok(line) => match serde_json::from_str::<serde_json::Value>(&line) {
                Ok(v) if v["ready"] == true => Ok(worker),
                Ok(v) if v["error"].is_string() => {
                    let why = v["error"].as_str().unwrap_or_default().to_owned();
                    worker.kill();
                    Err(format!("controller `{}`: {why}", s.spec))
                }
                _ => {
                    worker.kill();
                    Err(format!("the controller's worker ({}) said {line:?}, not that it was ready", what()))
                }
            },
            Err(_) => {
                worker.kill();
                Err(format!(
                    "the controller's worker ({}) did not start (is the vigil package installed for {}?)",
                    what(),
                    s.python.display()
                ))
            }
        }
    }
}

impl RunWorker for ProcessWorkers {
    fn run(&self, index: usize, trajectory: Option<&Path>, stop: &AtomicBool) -> Result<Option<RunRecord>, String> {
        let idle = self.idle.lock().unwrap_or_else(std::sync::PoisonError::into_inner).pop();
        let mut worker = match idle {
            Some(w) => w,
            None => self.spawn()?,
        };
        let failed = |why: String| RunRecord {
            index,
            status: Status::Failed,
            error: Some(why),
            metrics: None,
            wall_s: 0.0,
            sim_s: 0.0,
        };
        let request = serde_json::json!({ "index": index, "trajectory": trajectory.map(|p| p.display().to_string()) });
        if writeln!(worker.stdin, "{request}").and_then(|()| worker.stdin.flush()).is_err() {
            worker.kill();
            return Ok(Some(failed("the controller's worker exited before the run".into())));
        }
        loop {
            match worker.lines.recv_timeout(Duration::from_millis(50)) {
                Ok(line) => {
                    let record = match serde_json::from_str::<RunRecord>(&line) {
                        Ok(record) => record,
                        Err(e) => {
                            worker.kill();
                            return Err(format!("the controller's worker answered {line:?}: {e}"));
                        }
                    };
                    self.idle.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(worker);
                    return Ok(Some(record));
                }
                Err(RecvTimeoutError::Timeout) => {
                    if stop.load(Ordering::Relaxed) {
                        worker.kill();
                        return Ok(None);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    let status = worker.child.wait().map(|s| s.to_string()).unwrap_or_default();
                    if stop.load(Ordering::Relaxed) {
                        // Stopped: the run is not recorded.
                        return Ok(None);
                    }
                    return Ok(Some(failed(format!("the controller's worker exited during the run ({status})"))));
                }
            }
        }
    }
}

impl Drop for ProcessWorkers {
    fn drop(&mut self) {
        // Closing a worker's stdin ends its loop; it is waited for.
        for mut w in self.idle.get_mut().unwrap_or_else(std::sync::PoisonError::into_inner).drain(..) {
            drop(w.stdin);
            let _ = w.child.wait();
        }
    }
}
