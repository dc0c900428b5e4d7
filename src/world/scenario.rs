//! The typed scenario a world file resolves to: SI units and radians, every
//! value checked, every random choice (initial poses) already drawn from the
//! seed. This is what the plants are built from.

use crate::formation::{AgentState, Law, Leaders, Limits, Maneuver, Path, Slot};
use crate::geometry::Vec2;
use crate::surveillance::Sensor;
use crate::tracking::TrackingSpec;
pub use crate::world::obstacle::Obstacle;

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
    /// `[navigation]` / `[scenario]`: each agent to its goal (its slot
    /// point), instead of a formation.
    pub navigation: Option<Navigation>,
    /// `[controller] grip`: whether the law saturates onto its tyres' grip
    /// (with friction; ideal grip has nothing to saturate onto).
    pub grip: GripMode,
    /// The controller's period, in steps (≥ 1).
    pub control_period_steps: u64,
    /// The controller's latency, in steps (≥ 0).
    pub control_latency_steps: u64,
    pub target: Option<TargetSpec>,
    /// `[tracking]`: the team knows the target only by detecting it.
    pub tracking: Option<TrackingSpec>,
    /// The radio carrying each agent's estimate (`[communication]`, with
    /// `[tracking] fusion = "ci"`).
    pub communication: Option<crate::comms::RadioSpec>,
    /// `[safety] filter = "cbf"`: the safety filter's settings (None: no filter).
    pub safety: Option<crate::safety::Settings>,
    pub leaders: Leaders,
    /// One slot per agent, by agent index.
    pub slots: Vec<Slot>,
    /// How the ring's agent count was chosen, when it was a rule.
    pub ring: Option<RingChoice>,
    /// One initial state per agent.
    pub initial: Vec<AgentState>,
    pub obstacles: Vec<Obstacle>,
    /// Scripted faults and joins, in time order.
    pub events: Vec<Event>,
    /// What the ring does when the agents that can see change.
    pub on_failure: FailurePolicy,
    /// Bound on |α̇| of a respacing slot, rad/s.
    pub respace_rate: f64,
    pub expect: Vec<Expectation>,
    /// `[output] mcap`: a run with `--out` also writes run.mcap.
    pub mcap: bool,
}

/// A navigation task: agent i to `goals[i]`, arrived within `tolerance`.
#[derive(Debug, Clone, PartialEq)]
pub struct Navigation {
    /// One per agent, m.
    pub goals: Vec<Vec2>,
    /// m
    pub tolerance: f64,
}

/// `[controller] grip`: whether the law knows what its tyres can give.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GripMode {
    /// Saturate the law onto the tyres' grip (the default with friction).
    Aware,
    /// The paper's law as is, whatever the tyres can give.
    Unaware,
}

/// What the ring does when the set of agents that can see changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailurePolicy {
    /// Survivors keep their slots (a newcomer takes the middle of the widest gap).
    Hold,
    /// The live, seeing agents spread evenly over the ring.
    Respace,
}

impl FailurePolicy {
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Hold => "hold",
            Self::Respace => "respace",
        }
    }
}

/// A scripted event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// s
    pub at: f64,
    pub kind: EventKind,
}

/// What happens at an event; agents are named by index (ring order, as
/// `vigil check` lists the slots; joined agents take the next indices).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// The agent's actuators stop for good; its body stays.
    AgentFail { agent: usize },
    /// Its footprint stops counting.
    SensorFail { agent: usize },
    /// Its footprint counts again.
    SensorRestore { agent: usize },
    /// A new agent appears with this pose and enters the ring.
    AgentJoin { pose: AgentState },
}

impl EventKind {
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::AgentFail { .. } => "agent_fail",
            Self::SensorFail { .. } => "sensor_fail",
            Self::SensorRestore { .. } => "sensor_restore",
            Self::AgentJoin { .. } => "agent_join",
        }
    }

    /// The agent the event names (None for a join).
    #[must_use]
    pub fn agent(&self) -> Option<usize> {
        match *self {
            Self::AgentFail { agent } | Self::SensorFail { agent } | Self::SensorRestore { agent } => Some(agent),
            Self::AgentJoin { .. } => None,
        }
    }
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
    /// Bumper friction against agents, obstacles and the target.
    pub contact_friction: f64,
    /// Bumper restitution, 0 to 1.
    pub restitution: f64,
    pub drive: DriveKind,
    /// σ of what each law reads of its own agent: position (m), heading
    /// (rad), speed (m/s); zeros for none.
    pub noise: [f64; 3],
    pub sensor: Option<Sensor>,
    /// What blocks the sensor's line of sight (nothing without a sensor).
    pub occlusion: Occlusion,
}

/// `[agent] sensor = { occlusion, occluded_by_agents }`: what stands
/// between a sensor and the target so that it does not see it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Occlusion {
    /// Obstacles block the line (default: when the world has obstacles).
    pub by_obstacles: bool,
    /// Other robots' bodies block it.
    pub by_agents: bool,
}

impl Occlusion {
    /// Whether anything can block a line of sight.
    #[must_use]
    pub fn any(self) -> bool {
        self.by_obstacles || self.by_agents
    }
}

impl AgentSpec {
    /// Default bumper friction: rubber-faced bumpers sliding on each other
    /// or on a wall.
    pub const BUMPER_FRICTION: f64 = 0.3;
    /// Default bumper restitution: almost no bounce.
    pub const BUMPER_RESTITUTION: f64 = 0.05;
}

/// How the agent's wheels drive it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriveKind {
    /// The paper's unicycle: u and ω bounded separately.
    Unicycle,
    /// Two wheels `track` m apart share one speed and force budget.
    Differential { track: f64 },
}

/// The lateral no-slip constraint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NoSlip {
    /// Infinite grip: the agent never moves sideways, whoever pushes it.
    Ideal,
    /// A friction circle: the tyre's whole force (drive and lateral) is at
    /// most μ·m·g, its yaw torque μ·m·g times the radius.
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
    /// The path it follows: its unicycle track (the fields above), or a
    /// recorded one (`behaviour = "track"`; the fields above are then its
    /// start, and no maneuvers).
    pub path: Path,
    /// `behaviour = "evade"`: the rules it steers by (its path is then a
    /// straight start, steered as the run goes: see [`TargetSpec::path_for_run`]).
    pub evasion: Option<crate::surveillance::evasion::Evasion>,
}

impl TargetSpec {
    /// The path one run's target follows: its own, or, for an evader, a
    /// new live track from its start that the run steers.
    #[must_use]
    pub fn path_for_run(&self) -> Path {
        match self.evasion {
            Some(e) => Path::Live(crate::formation::LiveTrack::new(
                crate::formation::UnicycleTrack::new(self.position, self.heading, e.speed, 0.0, &[]),
                e.speed,
            )),
            None => self.path.clone(),
        }
    }

    /// The slowest and fastest speeds of the run (m/s): the initial speed and
    /// every maneuver's.
    #[must_use]
    pub fn speed_range(&self) -> (f64, f64) {
        if let Path::Recorded(track) = &self.path {
            return track.speed_range();
        }
        let speeds = || std::iter::once(self.speed).chain(self.maneuvers.iter().map(|m| m.speed));
        (speeds().fold(f64::INFINITY, f64::min), speeds().fold(0.0, f64::max))
    }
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
    "max_penetration",
    "min_clearance_obstacles",
    "min_clearance_target",
    "contacts",
    "near_pairs",
    "saturation",
    "max_slip",
    "max_ground_speed",
    "traction_limited",
    "track_error_max",
    "track_error_rms",
    "track_lost_s",
    "estimate_disagreement_max",
    "estimate_disagreement_rms",
    "messages_sent",
    "messages_delivered",
    "link_fraction",
    "occluded_s",
    "los_blocked",
    "filter_active",
    "filter_active_settled",
    "filter_infeasible",
    "filter_deadlocks",
    "arrived",
    "success",
    "arrival_time_mean",
    "arrival_time_max",
    "path_efficiency",
    "reversed",
    "steps",
    "agents",
];

impl Scenario {
    /// The ring-sizing request for this world's sensor, speed limits and
    /// ring (`vigil plan WORLD`); None without a sensor.
    #[must_use]
    pub fn plan_request(&self) -> Option<crate::surveillance::PlanRequest> {
        use crate::surveillance::{Envelope, PlanRequest};
        let sensor = self.agent.sensor?;
        let l = &self.agent.limits;
        let mut request = PlanRequest::new(sensor.fov_rad, l.speed_min, l.speed_max).axis(sensor.axis_rad);
        if let (Some(target), Some(slot)) = (&self.target, self.slots.first()) {
            let (lo, hi) = target.speed_range();
            let spin_d = self.leaders.spin * slot.distance;
            request = if hi > lo {
                request.envelope(Envelope::Range { v_t: (lo, hi), spin_d: (spin_d, spin_d) })
            } else {
                request.ring(slot.distance, self.leaders.spin, target.speed)
            };
        }
        Some(request)
    }

    /// Speeds an agent needs to hold each slot with zero error, sampled at
    /// 256 instants over the run: (slot index, slowest, fastest), m/s.
    #[must_use]
    pub fn slot_speeds(&self) -> Vec<(usize, f64, f64)> {
        let samples = 256;
        let mut range = vec![(f64::INFINITY, 0.0f64); self.slots.len()];
        for k in 0..=samples {
            let leaders = self.leaders.at(self.duration * f64::from(k) / f64::from(samples));
            for (r, slot) in range.iter_mut().zip(&self.slots) {
                let v = slot.point(&leaders).velocity.norm();
                *r = (r.0.min(v), r.1.max(v));
            }
        }
        range.into_iter().enumerate().map(|(i, (lo, hi))| (i, lo, hi)).collect()
    }

    /// Everything legal but likely unintended, one message each: slots the
    /// speed window cannot hold, a step far outside the tested range, a
    /// duration that is not a whole number of steps, slots that coincide or
    /// overlap, agents that start overlapping, agents or the target that
    /// start inside an obstacle.
    #[must_use]
    pub fn warnings(&self) -> Vec<String> {
        let mut out = self.unreachable_slots();
        let steps = (self.duration / self.dt).round().max(1.0);
        if self.dt > 0.1 {
            out.push(format!("dt = {} s is coarse: the law and the engine are tested up to dt = 0.1 s", self.dt));
        }
        if self.dt < 1e-4 {
            out.push(format!("dt = {} s makes {steps:e} steps: the run will be long", self.dt));
        }
        if ((self.duration / self.dt) - steps).abs() > 1e-9 * steps {
            out.push(format!(
                "duration {} s is not a whole number of steps of dt = {} s: the run takes {steps} steps, {} s",
                self.duration,
                self.dt,
                steps * self.dt
            ));
        }
        if self.control_latency_steps as f64 >= steps {
            out.push(format!(
                "the latency ({} steps) is as long as the run ({steps} steps): no command ever acts",
                self.control_latency_steps
            ));
        }
        if let (GripMode::Unaware, NoSlip::Friction { mu }) = (self.grip, self.agent.no_slip) {
            let l = &self.agent.limits;
            let grip = mu * crate::formation::grip::GRAVITY;
            let turn = l.speed_max * l.turn_rate_max;
            if l.accel_max > grip || turn > grip {
                out.push(format!(
                    "[controller] grip = \"unaware\" on friction μ = {mu}: accel_max {} m/s² and speed_max·turn_rate_max \
                     {turn:.3} m/s² against μ·g = {grip:.3} m/s²; the law will ask for more than the tyres give \
                     and the agents skid (grip = \"aware\" saturates the law onto the grip)",
                    l.accel_max
                ));
            }
        }
        if let Some(t) = &self.tracking
            && t.process_noise == 0.0
            && (t.model == crate::tracking::ModelKind::ConstantVelocity || t.turn_noise == 0.0)
        {
            out.push(
                "[tracking] without process noise: the estimate's covariance shrinks to nothing and later \
                 detections stop moving it; a target that manoeuvres is lost"
                    .to_owned(),
            );
        }
        if let Some(t) = &self.tracking {
            if t.latency_steps as f64 >= steps {
                out.push(format!(
                    "[tracking] latency ({} steps) is as long as the run ({steps} steps): no detection is ever fused, \
                     the estimate is only predicted",
                    t.latency_steps
                ));
            } else if t.detection.drop >= 0.99 {
                out.push(format!(
                    "[tracking] drop = {}: almost every detection is lost, the estimate is almost only predicted",
                    t.detection.drop
                ));
            }
        }
        if self.tracking.is_some() && self.agent.sensor.is_none() {
            out.push(
                "[tracking] without an [agent] sensor: nobody ever detects the target, the estimate is only predicted"
                    .to_owned(),
            );
        }
        if let Some(f) = &self.safety {
            let closing = 2.0 * self.agent.limits.speed_max;
            let needed = f.margin + closing / f.gain;
            if f.horizon < needed {
                out.push(format!(
                    "[safety] horizon {} m is shorter than margin + 2·speed_max/gain = {needed:.3} m: two agents \
                     closing at full speed would come inside their barrier before they see each other",
                    f.horizon
                ));
            }
            if matches!(self.agent.drive, DriveKind::Differential { .. }) {
                out.push(
                    "[safety] with a differential drive: the filter keeps a unicycle's limits, and the wheels' \
                     bound |v ± ω·track/2| ≤ speed_max can refuse the turn it picks, so the margin is not guaranteed"
                        .to_owned(),
                );
            }
        }
        let r = self.agent.radius;
        let leaders = self.leaders.at(0.0);
        let slot_points: Vec<Vec2> =
            self.slots.iter().map(|s| leaders.first.position + s.offset(leaders.frame_angle())).collect();
        let (same, close) = close_pairs(&slot_points, 2.0 * r);
        if same > 0 {
            out.push(format!("{same} pair(s) of slots coincide: their agents would sit on each other"));
        }
        if close > same {
            out.push(format!(
                "{} pair(s) of slots are closer than two agent radii ({} m): their agents would overlap",
                close - same,
                2.0 * r
            ));
        }
        let starts: Vec<Vec2> = self.initial.iter().map(|z| Vec2::new(z.x, z.y)).collect();
        let (_, overlapping) = close_pairs(&starts, 2.0 * r);
        if overlapping > 0 {
            out.push(format!(
                "{overlapping} pair(s) of agents start overlapping{}: expect heavy contact at the start",
                if overlapping >= CLOSE_PAIRS_COUNTED { " (at least)" } else { "" }
            ));
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            let inside = starts.iter().filter(|&&p| o.gap(p) < r).count();
            if inside > 0 {
                out.push(format!("{inside} agent(s) start inside or touching obstacle {k}"));
            }
            if let Some(t) = &self.target
                && o.gap(t.position) < t.radius
            {
                out.push(format!("the target starts inside or touching obstacle {k}"));
            }
        }
        out
    }

    /// Slots whose zero-error speed leaves the speed window the law keeps
    /// (max(V_min, speed floor) to V_max): agents there cannot settle.
    #[must_use]
    pub fn unreachable_slots(&self) -> Vec<String> {
        if self.navigation.is_some() {
            // A navigation task's goals are slots that hold still: no ring speed to reach.
            return Vec::new();
        }
        let low = self.agent.limits.speed_min.max(self.law.speed_floor);
        let high = self.agent.limits.speed_max;
        self.slot_speeds()
            .into_iter()
            .filter(|&(_, lo, hi)| lo < low - 1e-9 || hi > high + 1e-9)
            .map(|(i, lo, hi)| {
                format!("slot {i} needs speeds from {lo:.3} to {hi:.3} m/s, outside [{low}, {high}]: its agent cannot settle")
            })
            .collect()
    }
}

/// Counting close pairs stops here (a dense start can hold billions).
const CLOSE_PAIRS_COUNTED: usize = 10_000;

/// (pairs at the same point, pairs closer than `within`) among `points`,
/// by a grid of cells `within` wide (each point against its own and the
/// neighbouring cells, in sorted order); counting stops at
/// [`CLOSE_PAIRS_COUNTED`] pairs, so even a pile of coinciding points costs
/// little.
fn close_pairs(points: &[Vec2], within: f64) -> (usize, usize) {
    if within.is_nan() || within <= 0.0 {
        return (0, 0);
    }
    let cell = |p: &Vec2| ((p.x / within).floor() as i64, (p.y / within).floor() as i64);
    let mut cells: Vec<((i64, i64), Vec2)> =
        points.iter().filter(|p| p.x.is_finite() && p.y.is_finite()).map(|p| (cell(p), *p)).collect();
    cells.sort_by_key(|e| e.0);
    let (mut same, mut close) = (0, 0);
    for (i, &(c, p)) in cells.iter().enumerate() {
        // The same cell after i, and the cells (cx, cy + 1), (cx + 1, cy − 1 … cy + 1).
        for (dx, dy) in [(0, 0), (0, 1), (1, -1), (1, 0), (1, 1)] {
            let key = (c.0 + dx, c.1 + dy);
            let start = if (dx, dy) == (0, 0) { i + 1 } else { cells.partition_point(|e| e.0 < key) };
            for &(k, q) in cells[start..].iter().take_while(|e| e.0 == key) {
                debug_assert_eq!(k, key);
                let d = (q - p).norm();
                same += usize::from(d < 1e-9);
                close += usize::from(d < within);
                if close >= CLOSE_PAIRS_COUNTED {
                    return (same, close);
                }
            }
        }
    }
    (same, close)
}
