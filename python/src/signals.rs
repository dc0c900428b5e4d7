//! Ctrl-C during Rust work: how the package lets Python see signals while
//! the GIL is released.
//!
//! Python handles a signal only when it runs bytecode or when Rust asks
//! (`Python::check_signals`), so work done without the GIL takes it back
//! now and then just to ask:
//!
//! - `vigil.run` takes it every
//!   [`PROGRESS_EVERY`](vigil::sim::run::PROGRESS_EVERY) steps, from the
//!   core's progress tick, to check for signals and call the progress
//!   callback ([`progress_check`]); either can stop the run.
//! - `Simulation.run` steps in chunks of as many steps and checks between
//!   them (in its own loop, beside the stepping).
//! - `vigil.sweep` runs on a worker thread while the calling thread checks
//!   every 50 ms and raises the sweep's stop flag on Ctrl-C
//!   ([`on_worker_watching_signals`]). Not the CLI's signal handlers: they
//!   would outlive the call in this interpreter.
//!
//! In every case the `KeyboardInterrupt` (or the callback's exception) is
//! what the call raises.

use std::sync::atomic::AtomicUsize;

use pyo3::prelude::*;
use pyo3::types::PyBool;

use crate::errors::guarded_plain;

/// Calls `progress` and checks for signals with the GIL, every so many steps.
pub(crate) fn progress_check(progress: &Option<Py<PyAny>>, fraction: f64, interrupted: &mut Option<PyErr>) -> bool {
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

/// Runs `work` on a worker thread while this thread, holding the GIL only
/// for that, checks Python's signals every 50 ms and raises `work`'s stop
/// flag on Ctrl-C (to 2, SIGINT's number, as the CLI records it). Returns
/// the work's result (`Err` on a panic) and the interrupt, if one came.
pub(crate) fn on_worker_watching_signals<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicUsize) -> T + Send,
) -> (Result<T, String>, Option<PyErr>) {
    let stop = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| guarded_plain(|| work(&stop)));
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
    })
}
