//! The typed scenario a world file resolves to: SI units and radians, every
//! value checked, every random choice (initial poses) already drawn from the
//! seed. This is what the plants are built from.

use crate::formation::{AgentState, Law, Leaders, Limits, Maneuver, Slot, UnicycleTrack};
use crate::geometry::Vec2;
use crate::surveillance::Sensor;

/// A complete, valid scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: String,
    /// s
    pub duration: f64,
    /// s, physics and control step
    pub dt: f64,
    pub seed: u64,
    /// s; settled metrics count t ≥ settle_time only
    pub settle_time: f64,
    /// Record every k-th step in the trajectory.
    pub record_every: usize,
    pub agent: AgentSpec,
    pub law: Law,
    pub target: Option<TargetSpec>,
    pub leaders: Leaders,
    /// One slot per agent, by agent index.
    pub slots: Vec<Slot>,
    /// How the ring's agent count was chosen, when it was a rule.
    pub ring: Option<RingChoice>,
    /// One initial state per agent.
    pub initial: Vec<AgentState>,
    pub obstacles: Vec<Obstacle>,
    pub expect: Vec<Expectation>,
}

/// Properties shared by every agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentSpec {
    /// m
    pub radius: f64,
    /// kg
    pub mass: f64,
    pub limits: Limits,
    /// Bound on dω/dt, rad/s²; the torque limit is I times it.
    pub turn_accel_max: f64,
    /// m between surfaces; closer pairs are counted.
    pub safety_distance: f64,
    pub no_slip: NoSlip,
    pub sensor: Option<Sensor>,
}

/// The lateral no-slip constraint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NoSlip {
    /// Lateral velocity removed every step.
    Ideal,
    /// Lateral force bounded by μ·m·g: the agent skids past its grip.
    Friction { mu: f64 },
}

/// The target: a unicycle (eq. 7) with timed maneuvers.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetSpec {
    pub position: Vec2,
    /// rad
    pub heading: f64,
    /// m/s
    pub speed: f64,
    /// rad/s
    pub turn_rate: f64,
    pub maneuvers: Vec<Maneuver>,
    /// m, the kinematic body's collider
    pub radius: f64,
    pub track: UnicycleTrack,
}

/// A static obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Obstacle {
    Box { center: Vec2, half_extents: Vec2, angle: f64 },
    Circle { center: Vec2, radius: f64 },
}

/// The rule that set the ring's agent count.
#[derive(Debug, Clone, PartialEq)]
pub struct RingChoice {
    /// `paper`, `exact`, `naive` or `fixed`.
    pub rule: String,
    pub agents: usize,
    /// Angle between neighbouring slots, rad.
    pub spacing: f64,
    /// The paper's case (I or II) at the target's initial speed, when known.
    pub case: Option<String>,
}

/// An `[expect]` bound on a summary key.
#[derive(Debug, Clone, PartialEq)]
pub struct Expectation {
    /// A summary key, e.g. `coverage_settled`.
    pub key: String,
    pub bound: Bound,
    pub value: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    Min,
    Max,
}

/// The summary keys an `[expect]` block may bound.
pub const EXPECTABLE_KEYS: &[&str] = &[
    "coverage",
    "coverage_settled",
    "longest_gap_s",
    "converged_at_s",
    "distance_error_max",
    "distance_error_rms",
    "angle_error_max_deg",
    "angle_error_rms_deg",
    "min_separation",
    "contacts",
    "near_pairs",
    "saturation",
    "max_slip",
    "reversed",
    "steps",
    "agents",
];
