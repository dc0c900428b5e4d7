//! What a study's run writes through the layer above it: its trajectory
//! (with `keep = "trajectory"`) or recording (`keep = "mcap"`) and its metrics as `summary.json` names
//! them.
//!
//! `study` sits below `report`: report's study tables and figure read a
//! [`Study`](super::Study) and its [`RunRecord`](super::RunRecord)s. So the
//! runner does not name report's writers; it asks for them through
//! [`RunOutputs`], an interface study owns.
//! `report::study_run::StudyRunOutputs` implements it with trajectory.csv's
//! writer and summary.json's metrics, and the CLI hands it to
//! [`execute`](super::runner::execute). Data still flows one way: study
//! knows only these two traits, report knows study.

use std::io;
use std::path::Path;

use serde_json::{Map, Value};

use crate::sim::{Observer, Summary};
use crate::world::Scenario;

/// A run's trajectory file being written: it watches the run, then is put
/// in place whole. Dropped without [`commit`](Self::commit) (the run
/// failed or was stopped), it leaves nothing behind.
pub trait TrajectoryFile: Observer {
    /// Completes the file, syncs it and renames it into place.
    fn commit(self: Box<Self>) -> io::Result<()>;
}

/// The writers a study's runs use.
pub trait RunOutputs: Sync {
    /// Starts the trajectory of a run of `scenario` at `path`, with the
    /// columns that scenario has.
    fn trajectory(&self, scenario: &Scenario, path: &Path) -> io::Result<Box<dyn TrajectoryFile>>;

    /// Starts the recording (run.mcap) of a run of `scenario` on `plant`,
    /// whose world file text is `world`, at `path` (`keep = "mcap"`).
    fn recording(
        &self,
        scenario: &Scenario,
        run: (&str, crate::sim::PlantKind),
        path: &Path,
    ) -> io::Result<Box<dyn TrajectoryFile>>;

    /// The run's metrics as a study's tables hold them: summary.json's
    /// metric keys, less the timings (they measure the machine, not the
    /// run, and would make equal studies differ).
    fn metrics(&self, summary: &Summary) -> Map<String, Value>;
}
