//! What `plot.svg` draws, as plain data: the run's paths, the formation
//! snapshots, and per recorded time who saw the target and the largest
//! formation errors. [`FigureRecorder`](crate::report::figure_recorder::FigureRecorder)
//! fills it while a run goes; [`render`](super::render) draws it.

use crate::geometry::Vec2;
use crate::surveillance::Sensor;
use crate::world::Obstacle;

/// Agents drawn as rows of the coverage raster at most; beyond it only the
/// "any agent" row and the count are drawn.
pub const MAX_RASTER_ROWS: usize = 48;

/// One agent at a snapshot instant.
#[derive(Debug, Clone, Copy)]
pub struct AgentPose {
    /// The agent's index (its colour).
    pub index: usize,
    pub position: Vec2,
    pub heading: f64,
    pub sees_target: bool,
    /// Its footprint holds the target but the line of sight is blocked.
    pub blocked: bool,
    /// Its own estimate of the target, with per-agent estimates.
    pub estimate: Option<Vec2>,
}

/// The formation at one instant.
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub time: f64,
    pub agents: Vec<AgentPose>,
    pub target: Option<Vec2>,
    pub leaders: [Vec2; 2],
    /// The team's estimate of the target and its position covariance
    /// (xx, xy, yy, m²), with `[tracking]`.
    pub estimate: Option<(Vec2, [f64; 3])>,
}

/// Everything the figure draws.
#[derive(Debug, Clone, Default)]
pub struct FigureData {
    pub title: String,
    /// One polyline per agent (already thinned).
    pub agent_paths: Vec<Vec<Vec2>>,
    pub target_path: Vec<Vec2>,
    pub leader_path: Vec<Vec2>,
    /// The estimated target's path, with `[tracking]`.
    pub estimate_path: Vec<Vec2>,
    pub snapshots: Vec<Snapshot>,
    pub sensor: Option<Sensor>,
    pub agent_radius: f64,
    pub obstacles: Vec<Obstacle>,
    /// Recorded times, s.
    pub times: Vec<f64>,
    /// Per recorded time, which of the first [`MAX_RASTER_ROWS`] agents saw the target (bit i).
    pub seen_rows: Vec<u64>,
    /// Per recorded time, how many agents saw the target.
    pub seen_count: Vec<u32>,
    /// With occlusion: per recorded time, which agents' footprints held the
    /// target behind something (bit i), and whether the target was covered
    /// only by blocked lines of sight then.
    pub hidden_rows: Vec<u64>,
    pub occluded: Vec<bool>,
    /// Lines of sight can be blocked in this run.
    pub occlusion: bool,
    /// Per recorded time, the largest |distance error| / dᵢ and |angle error|
    /// (deg); for a navigation task the largest distance to a goal (m) and 0.
    pub errors: Vec<(f64, f64)>,
    pub has_target: bool,
    /// A navigation task's goals, one per agent (empty for a formation),
    /// and its arrival tolerance, m.
    pub goals: Vec<Vec2>,
    pub goal_tolerance: f64,
    pub settle_time: f64,
    /// `[[event]]`s: time (s) and a label, marked on the timeline.
    pub events: Vec<(f64, String)>,
    /// With `[safety]`: where an agent's command was changed by the safety
    /// filter (at recorded steps, at most [`MAX_FILTER_MARKS`]).
    pub filter_marks: Option<Vec<Vec2>>,
}

/// Safety-filter marks drawn at most.
pub const MAX_FILTER_MARKS: usize = 4000;
