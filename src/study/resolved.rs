//! A study, resolved: what its file says, checked and expanded: the base
//! world's text, the plant, the seeds, the axes and the Monte Carlo
//! sample, the figures, and every point's values. [`file`](super::file)
//! reads a study file into it; [`points`](super::points) makes each
//! run's world from it. It is data: a study can be printed and tested
//! before anything runs.
//!
//! Run `i` is point `i / seeds` with seed `base_seed + i mod seeds`
//! ([`Study::run_at`]).

use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::sim::PlantKind;

/// One varied world key and its values, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Dotted world key, e.g. `formation.agents`.
    pub key: String,
    pub values: Vec<toml::Value>,
    /// Where each value is in the study file (byte ranges): one per value
    /// of a `values` list, one for a whole `range`.
    pub spans: Vec<Range<usize>>,
}

impl Axis {
    /// Where value `k` is in the study file.
    #[must_use]
    pub fn span(&self, k: usize) -> Range<usize> {
        self.spans.get(k).or(self.spans.last()).cloned().unwrap_or(0..0)
    }
}

/// Monte Carlo sampling: `count` points, each key uniform in its interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub count: usize,
    pub seed: u64,
    /// (key, low, high), in key order.
    pub uniform: Vec<(String, f64, f64)>,
    /// Where `[sample] uniform` is in the study file.
    pub span: Range<usize>,
}

/// One figure: a metric's median against an axis, one line per group.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub x: String,
    pub y: String,
    pub group: Option<String>,
}

/// A study, resolved: the base world's text and every point's values.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// The study file, as named on the command line.
    pub file: String,
    /// The study file's text.
    pub text: String,
    /// The base world's path, resolved against the study file's folder.
    pub base_path: PathBuf,
    /// The base world as the study file names it (what outputs and run
    /// errors show, so they do not depend on the folder the sweep ran from).
    pub base_name: String,
    /// The base world as written.
    pub base_text: String,
    pub plant: PlantKind,
    /// Runs per point.
    pub seeds: u64,
    /// The base world's seed: point runs use it + 0 … seeds − 1.
    pub base_seed: u64,
    pub axes: Vec<Axis>,
    pub sample: Option<Sample>,
    pub figures: Vec<Figure>,
    /// One trajectory.csv per run under DIR/runs/.
    pub keep_trajectory: bool,
    /// One run.mcap recording per run under DIR/runs/ (`keep = "mcap"`).
    pub keep_recording: bool,
    /// Every point: (key, value) for each axis, then each sampled key.
    pub points: Vec<Vec<(String, toml::Value)>>,
}

impl Study {
    /// Number of runs: points × seeds.
    #[must_use]
    pub fn runs(&self) -> usize {
        self.points.len() * self.seeds as usize
    }

    /// The varied keys, in column order: the axes', then the sampled ones.
    #[must_use]
    pub fn keys(&self) -> Vec<String> {
        let mut keys: Vec<String> = self.axes.iter().map(|a| a.key.clone()).collect();
        if let Some(s) = &self.sample {
            keys.extend(s.uniform.iter().map(|(k, _, _)| k.clone()));
        }
        keys
    }

    /// The study file's name without its folder.
    #[must_use]
    pub fn file_name(&self) -> String {
        Path::new(&self.file).file_name().map_or_else(|| self.file.clone(), |n| n.to_string_lossy().into_owned())
    }

    /// Point `point`'s value of axis `axis`, by index into its values:
    /// the grid's last axis varies fastest, and each grid point is taken
    /// with every sampled point in turn.
    #[must_use]
    pub fn value_index(&self, point: usize, axis: usize) -> usize {
        let grid = self.sample.as_ref().map_or(point, |s| point / s.count.max(1));
        let faster: usize = self.axes[axis + 1..].iter().map(|a| a.values.len().max(1)).product();
        (grid / faster) % self.axes[axis].values.len().max(1)
    }

    /// Where point `point`'s value of the varied key `key` is in the
    /// study file, and the value as written there.
    #[must_use]
    pub fn value_source(&self, point: usize, key: &str) -> Option<(Range<usize>, String)> {
        if let Some(a) = self.axes.iter().position(|a| a.key == key) {
            let k = self.value_index(point, a);
            return Some((self.axes[a].span(k), self.axes[a].values[k].to_string()));
        }
        let sample = self.sample.as_ref()?;
        sample.uniform.iter().any(|u| u.0 == key).then(|| {
            let value =
                self.points[point].iter().find(|(k, _)| k == key).map_or_else(String::new, |(_, v)| v.to_string());
            (sample.span.clone(), value)
        })
    }

    /// Run `index`'s point and seed.
    #[must_use]
    pub fn run_at(&self, index: usize) -> (usize, u64) {
        let seeds = self.seeds as usize;
        (index / seeds, self.base_seed + (index % seeds) as u64)
    }
}
