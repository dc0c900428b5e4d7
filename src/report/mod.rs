//! Outputs of a run: `trajectory.csv`, `summary.json`, `plot.svg` and
//! `replay.html` (and `run.mcap`); and of a study: `runs.csv`, `aggregate.csv`, `study.json`
//! and `plot.svg`; each written whole or not at all.

/// The files of `vigil run --out`, in the order they are renamed into
/// place (summary.json last: its presence means the set is complete).
pub const RUN_OUTPUTS: [&str; 4] = ["trajectory.csv", "plot.svg", "replay.html", "summary.json"];
/// The same with `--mcap`: run.mcap before summary.json.
pub const RUN_OUTPUTS_MCAP: [&str; 5] = ["trajectory.csv", "plot.svg", "replay.html", "run.mcap", "summary.json"];

pub mod atomic;
pub mod csv;
pub mod figure;
pub mod figure_recorder;
pub mod mcap;
pub mod replay;
pub mod run_files;
pub mod scenario;
pub mod study;
pub mod study_figure;
pub mod study_run;
pub mod summary;
