//! `vigil._vigil`: the Python binding of the Vigil crate (PyO3). The
//! Python-facing names and their docs are in `vigil/__init__.pyi`; the pure
//! Python wrapper `vigil/__init__.py` re-exports them.
//!
//! The Rust library knows nothing of Python: this crate converts at the
//! boundary once, releases the GIL for the work, and maps each error type
//! to one exception class. One file per Python class or function, and the
//! boundary's machinery in files of its own:
//!
//! | file            | owns                                                        |
//! |-----------------|-------------------------------------------------------------|
//! | `world.rs`      | `vigil.World`: a resolved world, from a file, TOML or a dict |
//! | `run.rs`        | `vigil.run` and its result `vigil.Run`                      |
//! | `recorder.rs`   | what a run keeps as it goes; its trajectory as NumPy arrays |
//! | `simulation.rs` | `vigil.Simulation`: a world stepped from Python             |
//! | `controller.rs` | a Python callable as the team's controller, its view as NumPy arrays |
//! | `plant.rs`     | either core plant behind one interface, for the stepping classes |
//! | `vector.rs`     | `VectorSimulation`: M copies of a world stepped on every core, for `vigil.env` |
//! | `plan.rs`       | `vigil.plan` (`vigil plan --json`)                          |
//! | `study_worker.rs` | a sweep's worker process: runs by index with a Python controller |
//! | `sweep.rs`      | `vigil.sweep` (`vigil sweep`) and runs.csv read back        |
//! | `convert.rs`    | Python values ↔ TOML and JSON, columns as NumPy arrays      |
//! | `errors.rs`     | `WorldError`, `RunError`, and the panic guards              |
//! | `signals.rs`    | Ctrl-C while the GIL is released                            |
//!
//! Runs release the GIL (`Python::allow_threads`) and take it back every
//! [`PROGRESS_EVERY`](vigil::sim::run::PROGRESS_EVERY) steps only to check
//! for signals (Ctrl-C) and call the progress callback. Rust panics become
//! `RunError` (PyO3 turns a panic into `PanicException`; every entry point
//! here catches unwinds first).

mod controller;
mod convert;
mod errors;
mod plan;
mod plant;
mod recorder;
mod run;
mod signals;
mod simulation;
mod study_worker;
mod sweep;
mod vector;
mod world;

use numpy::IntoPyArray;
use pyo3::prelude::*;

use crate::errors::{RunError, WorldError};

#[pymodule]
fn _vigil(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("WorldError", py.get_type::<WorldError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // Set NumPy's C API up now, not inside a later call where a pending
    // KeyboardInterrupt could interrupt it.
    let _ = Vec::<f64>::new().into_pyarray(py);
    m.add_class::<world::World>()?;
    m.add_class::<run::Run>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_class::<vector::VectorSimulation>()?;
    m.add_class::<study_worker::StudyWorker>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    Ok(())
}
