//! Studies: one base world, axes of values to vary, seeds per point; every
//! combination run on every core, a journal to resume from, shards for a
//! cluster's job array, and one table and one figure for the lot.
//!
//! | module | holds |
//! | --- | --- |
//! | [`mod@file`] | the study file: base, plant, seeds, axes, Monte Carlo sampling, figures |
//! | [`resolved`] | the study the file resolves to: every point's values, the seeds, the figures |
//! | [`points`] | a run's world: the base with its point's values and its seed |
//! | [`runner`] | running runs on a thread pool, shards |
//! | [`outputs`] | what a run writes through `report` (its trajectory, its metrics), as traits study owns |
//! | [`journal`] | finished runs made durable as they end, for `--resume` and `merge` |
//! | [`aggregate`] | per-point statistics of every metric |
//!
//! Run `i` is point `i / seeds` with seed `base seed + i mod seeds`; every
//! table is in run (or point) order, so a sweep's files are the same
//! whatever the number of threads, the shards, or the resumes.

pub mod aggregate;
pub mod file;
pub mod journal;
pub mod outputs;
pub mod points;
pub mod resolved;
pub mod runner;

pub use file::{load, parse};
pub use journal::{Journal, JournalError, RunRecord, Status};
pub use outputs::{RunOutputs, TrajectoryFile};
pub use resolved::{Axis, Figure, Sample, Study};
