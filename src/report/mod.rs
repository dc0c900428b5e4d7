//! Outputs of a run: `trajectory.csv`, `summary.json`, `plot.svg` and
//! `replay.html`; and of a study: `runs.csv`, `aggregate.csv`, `study.json`
//! and `plot.svg`; each written whole or not at all.

pub mod atomic;
pub mod csv;
pub mod figure;
pub mod figure_recorder;
pub mod replay;
pub mod scenario;
pub mod study;
pub mod study_figure;
pub mod summary;
