//! A study's runs write through report's writers: [`StudyRunOutputs`]
//! implements study's [`RunOutputs`] with trajectory.csv's writer
//! ([`TrajectoryCsv`], which is a [`TrajectoryFile`]) and summary.json's
//! metrics ([`metrics_json`]) less the [`TIMING_KEYS`]. The CLI hands it
//! to the study runner (`study::runner::Execution::outputs`); study itself
//! never names report.

use std::io;
use std::path::Path;

use serde_json::{Map, Value};

use super::csv::{Columns, TrajectoryCsv};
use super::mcap::{McapRecorder, McapRun};
use super::summary::{TIMING_KEYS, metrics_json};
use crate::sim::Summary;
use crate::study::{RunOutputs, TrajectoryFile};
use crate::world::Scenario;

/// trajectory.csv and summary.json's metrics, for a study's runs.
#[derive(Debug, Clone, Copy, Default)]
pub struct StudyRunOutputs;

impl TrajectoryFile for TrajectoryCsv {
    fn commit(self: Box<Self>) -> io::Result<()> {
        (*self).finish()?.commit()
    }
}

impl TrajectoryFile for McapRecorder {
    fn commit(self: Box<Self>) -> io::Result<()> {
        (*self).finish()?.commit()
    }
}

impl crate::sim::Observer for McapRecorder {
    fn observe(&mut self, view: &crate::sim::StepView<'_>) -> Result<(), String> {
        McapRecorder::observe(self, view)
    }

    fn every_step(&mut self, view: &crate::sim::StepView<'_>) {
        // An error here shows at the next recorded step's write.
        let _ = McapRecorder::every_step(self, view);
    }
}

impl RunOutputs for StudyRunOutputs {
    fn trajectory(&self, scenario: &Scenario, path: &Path) -> io::Result<Box<dyn TrajectoryFile>> {
        Ok(Box::new(TrajectoryCsv::create(path, Columns::of(scenario))?))
    }

    fn recording(
        &self,
        scenario: &Scenario,
        (world, plant): (&str, crate::sim::PlantKind),
        path: &Path,
    ) -> io::Result<Box<dyn TrajectoryFile>> {
        let run = McapRun { world, plant: plant.name() };
        Ok(Box::new(McapRecorder::create(path, scenario, &run)?))
    }

    fn metrics(&self, summary: &Summary) -> Map<String, Value> {
        let mut metrics = metrics_json(summary);
        for key in TIMING_KEYS {
            metrics.remove(key);
        }
        metrics
    }
}
