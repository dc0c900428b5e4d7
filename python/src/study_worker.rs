//! `vigil._vigil.StudyWorker`: one worker process's side of a sweep driven
//! by a Python controller (see `vigil::cli::sweep_workers` for the pool
//! and the protocol, `vigil/worker.py` for the loop). It runs the indices
//! it is given exactly as the CLI runs them — the study's world for that
//! index, its trajectory when kept, its metrics — with the controller at
//! the law's place, and answers with the run's journal record.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use pyo3::prelude::*;

use vigil::control::Controller;
use vigil::report::study_run::StudyRunOutputs;
use vigil::study::runner::run_index;
use vigil::study::{RunRecord, Status, Study};

use crate::controller::{PyController, take_error};
use crate::errors::{run_error, world_error};
use crate::world::World;

/// A study loaded once, its runs run on request.
#[pyclass(module = "vigil._vigil", frozen)]
pub(crate) struct StudyWorker {
    study: Study,
}

#[pymethods]
impl StudyWorker {
    #[new]
    fn new(py: Python<'_>, study: PathBuf) -> PyResult<Self> {
        Ok(Self { study: vigil::study::load(&study).map_err(|e| world_error(py, &e))? })
    }

    /// Run `index` driven by `controller` (reset with the run's world and
    /// seed first), its trajectory to `trajectory` when given: the run's
    /// journal record, as a JSON line.
    #[pyo3(signature = (index, controller, trajectory = None))]
    fn run(
        &self,
        py: Python<'_>,
        index: usize,
        controller: Py<PyAny>,
        trajectory: Option<PathBuf>,
    ) -> PyResult<String> {
        if index >= self.study.runs() {
            return Err(run_error(format!("run {index}: the study has {} runs", self.study.runs())));
        }
        let stop = Arc::new(AtomicBool::new(false));
        let mut error = None;
        let mut make = |scenario: &vigil::world::Scenario| -> Result<Option<Box<dyn Controller>>, String> {
            let text = vigil::study::points::run_text(&self.study, index).map_err(|e| e.to_string())?;
            let world = World::parse_generated(py, text, self.study.base_name.clone()).map_err(|e| e.to_string())?;
            let world = Bound::new(py, world).map_err(|e| e.to_string())?;
            let (c, e) = PyController::new(py, controller.clone_ref(py), world.as_any(), scenario.seed)
                .map_err(|e| format!("the controller's reset failed: {e}"))?;
            error = Some(e);
            Ok(Some(Box::new(c.stopping(stop.clone()))))
        };
        let started = std::time::Instant::now();
        let outcome = run_index(&self.study, &StudyRunOutputs, index, trajectory.as_deref(), &stop, &mut make);
        let record = match (outcome, take_error(&error)) {
            (Err(e), _) => return Err(run_error(e)),
            (_, Some(e)) => RunRecord {
                index,
                status: Status::Failed,
                error: Some(format!("the controller failed: {e}")),
                metrics: None,
                wall_s: started.elapsed().as_secs_f64(),
                sim_s: 0.0,
            },
            (Ok(Some(record)), None) => record,
            (Ok(None), None) => return Err(run_error(format!("run {index} stopped"))),
        };
        serde_json::to_string(&record).map_err(|e| run_error(e.to_string()))
    }
}
