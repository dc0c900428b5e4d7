//! The two exception classes and the guards that turn a Rust panic into one.
//!
//! Each error type of the core maps to one Python class: a located
//! [`vigil::world::WorldError`] becomes `WorldError` (a `ValueError`) with
//! `.path`, `.line`, `.column` and `.key`; everything else that makes a run
//! fail is `RunError` (a `RuntimeError`). Rust panics become `RunError` too:
//! PyO3 would turn a panic into `PanicException`, so every entry point of the
//! package runs its work inside [`guarded`] (or [`guarded_plain`] on a thread
//! without the GIL) to catch the unwind first.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use vigil::world::WorldError as CoreWorldError;

create_exception!(_vigil, WorldError, PyValueError, "A world that cannot be read: the CLI's message, located.");
create_exception!(_vigil, RunError, PyRuntimeError, "A run that failed.");

/// A located world error as a Python `WorldError` with `.path`, `.line`,
/// `.column` and `.key`.
pub(crate) fn world_error(py: Python<'_>, e: &CoreWorldError) -> PyErr {
    let err = WorldError::new_err(e.to_string());
    let value = err.value(py);
    let _ = value.setattr("path", e.file.clone());
    let _ = value.setattr("line", e.line);
    let _ = value.setattr("column", e.column);
    let _ = value.setattr("key", e.key.clone());
    err
}

/// `message` as a Python `RunError`.
pub(crate) fn run_error(message: impl Into<String>) -> PyErr {
    RunError::new_err(message.into())
}

/// Runs `f`, turning a Rust panic into `RunError`.
pub(crate) fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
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

pub(crate) fn guarded_plain<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|_| "internal error (a bug in vigil)".to_owned())
}
