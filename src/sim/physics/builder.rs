//! Building a [`PhysicsPlant`]: the scenario's bodies, in one consuming
//! builder, checked, then assembled into a Rapier world and the pipeline.

use super::PhysicsPlant;
use super::actuation::Actuation;
// Also at its old path, `sim::physics::builder::AgentBody`.
pub use super::agent_body::AgentBody;
use super::bodies::{Agents, Spawn, Target};
use super::contact_map::ContactMap;
use super::contacts::ContactCounter;
use super::convert::vector;
use super::no_slip::{NoSlip, yaw_grip};
use super::proximity::Proximity;
use crate::comms::RadioSpec;
use crate::control::Controller;
use crate::formation::{AgentState, Grip, Law, Leaders, Limits, Path, Slot};
use crate::navigation::GoalLaw;
use crate::safety::Settings;
use crate::sim::coast::coast_turn_decel;
use crate::sim::drive::DriveTrain;
use crate::sim::evader::Evader;
use crate::sim::noise::NoiseStreams;
use crate::sim::noise::SelfNoise;
use crate::sim::obstacle_shape::ObstacleShape;
use crate::sim::own_controller::OwnController;
use crate::sim::pipeline::Pipeline;
use crate::sim::ring::LiveRing;
use crate::sim::safety::SafetyLayer;
use crate::sim::sensing::TargetSensing;
use crate::sim::sight::Sight;
use crate::sim::timing::CommandDelay;
use crate::sim::timing::ControlTiming;
use crate::surveillance::FootprintTest;
use crate::surveillance::{Sensor, SensorError};
use crate::tracking::TrackingSpec;
use crate::world::{DriveKind, Event, FailurePolicy, Occlusion};
use rapier2d_f64::prelude::*;
use std::fmt;

pub use crate::world::Obstacle;

/// Why a plant could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum BuildError {
    /// A non-positive or non-finite parameter, named.
    Parameter { name: &'static str, value: f64 },
    /// The sensor's γ, range or axis make no sector.
    Sensor(SensorError),
    /// Obstacle `index` has a non-positive size.
    Obstacle { index: usize },
    /// Tracking was asked for without a target to track.
    TrackingWithoutTarget,
    /// A controller of your own with per-agent estimates: its view carries
    /// one estimate of the target.
    ControllerWithAgentEstimates,
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Parameter { name, value } => write!(f, "{name} must be positive and finite, got {value}"),
            Self::Sensor(e) => write!(f, "sensor: {e}"),
            Self::Obstacle { index } => write!(f, "obstacle {index}: sizes must be positive"),
            Self::TrackingWithoutTarget => write!(f, "tracking needs a target"),
            Self::ControllerWithAgentEstimates => write!(
                f,
                "a controller of your own reads one estimate of the target; [tracking] fusion = \"local\" or \"ci\" \
                 gives each agent its own (not supported together yet: use fusion = \"shared\")"
            ),
        }
    }
}

impl std::error::Error for BuildError {}

/// The scenario for a [`PhysicsPlant`], assembled call by call.
///
/// ```
/// use vigil::formation::{AgentState, Law, Leaders, Limits, Path, Slot};
/// use vigil::geometry::Vec2;
/// use vigil::sim::physics::{AgentBody, NoSlip, PhysicsPlant};
/// let leaders = Leaders { path: Path::Line { start: Vec2::zeros(), velocity: Vec2::new(1.0, 0.0) },
///                         b1: 1.0, phase: 0.0, spin: 0.0 };
/// let mut plant = PhysicsPlant::builder(leaders, Law::default(), Limits::NONE)
///     .body(AgentBody { radius: 0.2, ..AgentBody::default() })
///     .no_slip(NoSlip::Friction { mu: 0.8 })
///     .agent(Slot::new(3.0, 1.5), AgentState::new(0.0, 3.0, 0.0, 1.0))
///     .dt(0.01)
///     .build()
///     .unwrap();
/// plant.step();
/// assert!((plant.time() - 0.01).abs() < 1e-15);
/// ```
#[derive(Debug)]
#[must_use]
pub struct PhysicsPlantBuilder {
    pub(super) leaders: Leaders,
    pub(super) law: Law,
    pub(super) limits: Limits,
    pub(super) grip: Option<Grip>,
    pub(super) goal_law: Option<GoalLaw>,
    pub(super) own: Option<OwnController>,
    pub(super) body: AgentBody,
    pub(super) no_slip: NoSlip,
    pub(super) sensor: Option<Sensor>,
    pub(super) occlusion: Occlusion,
    pub(super) target: Option<(Path, f64)>,
    pub(super) obstacles: Vec<Obstacle>,
    pub(super) agents: Vec<(Slot, AgentState)>,
    pub(super) dt: f64,
    pub(super) substeps: usize,
    pub(super) ccd: bool,
    /// m/s: the speed the soft-CCD margin covers in a step (see `build`).
    pub(super) soft_ccd_speed: f64,
    pub(super) timing: ControlTiming,
    pub(super) noise: (SelfNoise, u64),
    pub(super) tracking: Option<(TrackingSpec, u64)>,
    pub(super) communication: Option<RadioSpec>,
    pub(super) events: Vec<Event>,
    pub(super) on_failure: FailurePolicy,
    pub(super) respace_rate: f64,
    pub(super) safety: Option<Settings>,
    pub(super) evader: Option<Evader>,
}

impl PhysicsPlantBuilder {
    pub(super) fn new(leaders: Leaders, law: Law, limits: Limits) -> Self {
        Self {
            leaders,
            law,
            limits,
            grip: None,
            goal_law: None,
            evader: None,
            own: None,
            body: AgentBody::default(),
            no_slip: NoSlip::Ideal,
            sensor: None,
            occlusion: Occlusion::default(),
            target: None,
            obstacles: Vec::new(),
            agents: Vec::new(),
            dt: 0.01,
            substeps: 4,
            ccd: true,
            soft_ccd_speed: 0.0,
            timing: ControlTiming::default(),
            noise: (SelfNoise::NONE, 0),
            tracking: None,
            communication: None,
            events: Vec::new(),
            on_failure: FailurePolicy::Hold,
            respace_rate: crate::world::validate::RESPACE_RATE_DEG_S.to_radians(),
            safety: None,
        }
    }

    /// Every agent's body (default: [`AgentBody::default`]).
    pub fn body(mut self, body: AgentBody) -> Self {
        self.body = body;
        self
    }

    /// The law saturates its commands onto `grip` (default: none, the
    /// paper's law as is).
    pub fn grip(mut self, grip: Option<Grip>) -> Self {
        self.grip = grip;
        self
    }

    /// Each agent drives to its slot point, its goal, by `law` (a
    /// navigation task; default: the formation law).
    pub fn goal_law(mut self, law: Option<GoalLaw>) -> Self {
        self.goal_law = law;
        self
    }

    /// An evading target's decisions, steering the target's live path.
    pub fn evader(mut self, evader: Evader) -> Self {
        self.evader = Some(evader);
        self
    }

    /// A controller of your own in place of either law (default: none),
    /// its agents seeing their neighbours within `sensing_range` (m).
    pub fn controller(mut self, controller: Box<dyn Controller>, sensing_range: f64) -> Self {
        self.own = Some(OwnController::new(controller, sensing_range));
        self
    }

    /// The lateral constraint (default: ideal).
    pub fn no_slip(mut self, no_slip: NoSlip) -> Self {
        self.no_slip = no_slip;
        self
    }

    /// Every agent's sensor footprint (default: none).
    pub fn sensor(mut self, sensor: Sensor) -> Self {
        self.sensor = Some(sensor);
        self
    }

    /// What blocks the sensors' lines of sight (default: nothing): the
    /// builder's obstacles, other robots.
    pub fn occlusion(mut self, occlusion: Occlusion) -> Self {
        self.occlusion = occlusion;
        self
    }

    /// The target: a kinematic body moving along `path`, with a ball
    /// collider of `radius` m (none when 0).
    pub fn target(mut self, path: Path, radius: f64) -> Self {
        self.target = Some((path, radius));
        self
    }

    pub fn obstacle(mut self, obstacle: Obstacle) -> Self {
        self.obstacles.push(obstacle);
        self
    }

    /// An agent holding `slot`, starting at `state` (rolling, not turning).
    pub fn agent(mut self, slot: Slot, state: AgentState) -> Self {
        self.agents.push((slot, state));
        self
    }

    /// Physics and control step, s (default 0.01).
    pub fn dt(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }

    /// Rapier's substeps per step (`num_solver_iterations`, default 4).
    pub fn substeps(mut self, substeps: usize) -> Self {
        self.substeps = substeps.max(1);
        self
    }

    /// The controller's period and latency in steps (default: every step,
    /// no latency).
    pub fn timing(mut self, timing: ControlTiming) -> Self {
        self.timing = ControlTiming { period_steps: timing.period_steps.max(1), ..timing };
        self
    }

    /// Noise on what each law reads of its own agent (default: none), drawn
    /// from the world's `seed`.
    pub fn noise(mut self, noise: SelfNoise, seed: u64) -> Self {
        self.noise = (noise, seed);
        self
    }

    /// The team knows the target only by detecting it (`[tracking]`),
    /// drawing the detections' noise from the world's `seed`; VL1 rides on
    /// the estimate (default: the exact target). Needs a target.
    pub fn tracking(mut self, spec: TrackingSpec, seed: u64) -> Self {
        self.tracking = Some((spec, seed));
        self
    }

    /// The radio that carries each agent's estimate to the others among the
    /// builder's obstacles (`[communication]`, for `[tracking] fusion = "ci"`).
    pub fn communication(mut self, spec: RadioSpec) -> Self {
        self.communication = Some(spec);
        self
    }

    /// Scripted faults and joins (`[[event]]`, in time order), and what the
    /// ring does when the agents that can see change; `respace_rate` bounds
    /// a respacing slot's α̇ (rad/s).
    pub fn events(mut self, events: Vec<Event>, on_failure: FailurePolicy, respace_rate: f64) -> Self {
        self.events = events;
        self.on_failure = on_failure;
        self.respace_rate = respace_rate;
        self
    }

    /// Continuous collision detection on the agents (default: on), so
    /// that no step is long enough for two bodies to pass through each other.
    ///
    /// Rapier sweeps a fast body against fixed colliders always, and a
    /// "bullet" (CCD-enabled) body against kinematic and dynamic ones, but
    /// not bullets against bullets; agents against agents are held apart by
    /// soft CCD instead: speculative contacts out to the distance the pair
    /// can close in a step, so the solver stops them where they meet. The
    /// margin covers twice the fastest speed in the scenario (speed_max,
    /// every initial speed, the target's), or the target's and agents'
    /// actual speeds if they are faster.
    pub fn ccd(mut self, ccd: bool) -> Self {
        self.ccd = ccd;
        self
    }

    /// Filters every command through the safety filter (`[safety]`).
    pub fn safety(mut self, settings: Settings) -> Self {
        self.safety = Some(settings);
        self
    }

    /// Checks the parameters and creates the Rapier world.
    pub fn build(self) -> Result<PhysicsPlant, BuildError> {
        let positive = |name, value: f64| {
            if value > 0.0 && value.is_finite() { Ok(()) } else { Err(BuildError::Parameter { name, value }) }
        };
        positive("dt", self.dt)?;
        positive("agent radius", self.body.radius)?;
        positive("agent mass", self.body.mass)?;
        if self.body.turn_accel_max.is_nan() || self.body.turn_accel_max <= 0.0 {
            return Err(BuildError::Parameter { name: "turn_accel_max", value: self.body.turn_accel_max });
        }
        if self.body.safety_distance.is_nan() || self.body.safety_distance < 0.0 {
            return Err(BuildError::Parameter { name: "safety_distance", value: self.body.safety_distance });
        }
        if !(self.body.contact_friction >= 0.0 && self.body.contact_friction.is_finite()) {
            return Err(BuildError::Parameter { name: "contact_friction", value: self.body.contact_friction });
        }
        if !(0.0..=1.0).contains(&self.body.restitution) {
            return Err(BuildError::Parameter { name: "restitution", value: self.body.restitution });
        }
        if let DriveKind::Differential { track } = self.body.drive {
            positive("differential track", track)?;
            positive("speed_max (a differential drive's wheel bound)", self.limits.speed_max)?;
            positive("accel_max (a differential drive's wheel force bound)", self.limits.accel_max)?;
        }
        if let NoSlip::Friction { mu } = self.no_slip {
            positive("friction mu", mu)?;
        }
        if let Some(s) = &self.sensor {
            s.validate().map_err(BuildError::Sensor)?;
        }
        if let Some(&(_, radius)) = self.target.as_ref().filter(|(_, r)| !r.is_finite() || *r < 0.0) {
            return Err(BuildError::Parameter { name: "target radius", value: radius });
        }
        if self.tracking.is_some() && self.target.is_none() {
            return Err(BuildError::TrackingWithoutTarget);
        }
        for (index, o) in self.obstacles.iter().enumerate() {
            let ok = match *o {
                Obstacle::Box { half_extents, .. } => half_extents.x > 0.0 && half_extents.y > 0.0,
                Obstacle::Circle { radius, .. } => radius > 0.0,
                Obstacle::Polygon(_) => true,
            };
            if !ok {
                return Err(BuildError::Obstacle { index });
            }
        }
        if let Some(s) = &self.safety {
            for (name, value, ok) in [
                ("safety margin", s.margin, s.margin >= 0.0 && s.margin.is_finite()),
                ("safety gain", s.gain, s.gain > 0.0 && s.gain.is_finite()),
                ("safety horizon", s.horizon, s.horizon > 0.0 && s.horizon.is_finite()),
            ] {
                if !ok {
                    return Err(BuildError::Parameter { name, value });
                }
            }
        }
        let mut this = self;
        let fastest_agent = this.agents.iter().map(|(_, s)| s.speed.abs()).fold(0.0, f64::max);
        let speed_max = if this.limits.speed_max.is_finite() { this.limits.speed_max } else { 0.0 };
        let target = this.target.as_ref().map_or(0.0, |(path, _)| path.speed_bound());
        this.soft_ccd_speed = 2.0 * speed_max.max(fastest_agent).max(target);
        Ok(assemble(this))
    }
}

impl PhysicsPlant {
    /// Starts a scenario with the leaders, the law and the agents' limits.
    pub fn builder(leaders: Leaders, law: Law, limits: Limits) -> PhysicsPlantBuilder {
        PhysicsPlantBuilder::new(leaders, law, limits)
    }
}

/// The plant of builder `b`, checked: its bodies in a new Rapier world, the
/// pipeline's stages, and the first observation (so the first step's
/// effort is ready).
fn assemble(b: PhysicsPlantBuilder) -> PhysicsPlant {
    let mut world = PhysicsWorld { gravity: Vector::ZERO, ..PhysicsWorld::default() };
    world.integration_parameters.dt = b.dt;
    world.integration_parameters.num_solver_iterations = b.substeps;
    let (friction, restitution) = (b.body.contact_friction, b.body.restitution);
    let bumper = |c: ColliderBuilder| c.friction(friction).restitution(restitution);
    for o in &b.obstacles {
        let ObstacleShape { shape, center, angle } = ObstacleShape::of(o);
        let body = RigidBodyBuilder::fixed().translation(vector(center)).rotation(angle);
        world.insert(body, bumper(ColliderBuilder::new(shape)));
    }
    let target = b.target.map(|(path, radius)| {
        let start = path.at(0.0);
        let body = RigidBodyBuilder::kinematic_position_based()
            .translation(vector(start.position))
            .rotation(start.heading)
            .can_sleep(false);
        let handle = if radius > 0.0 {
            let body = body.soft_ccd_prediction(b.soft_ccd_speed * b.dt);
            world.insert(body, bumper(ColliderBuilder::ball(radius))).0
        } else {
            world.insert_body(body)
        };
        Target { path, handle, radius }
    });
    let safety = b.safety.map(|s| {
        SafetyLayer::new(
            s,
            b.body.radius,
            b.body.turn_accel_max,
            b.obstacles.clone(),
            target.as_ref().map(|t| t.radius),
        )
    });
    let mut agents = Agents::default();
    let (mut mass, mut inertia) = (b.body.mass, 0.5 * b.body.mass * b.body.radius * b.body.radius);
    let spawn = Spawn { body: b.body, ccd: b.ccd, soft_ccd: if b.ccd { b.soft_ccd_speed * b.dt } else { 0.0 } };
    for &(slot, state) in &b.agents {
        (mass, inertia) = spawn.insert(&mut world, &mut agents, slot, state);
    }
    let sensing = b.tracking.zip(target.as_ref()).map(|((spec, seed), t)| {
        let mut sensing = TargetSensing::new(&spec, t.path.clone(), None, b.dt, seed);
        if let Some(radio) = b.communication {
            sensing.radio(radio, b.obstacles.clone());
        }
        sensing.reserve_for(b.agents.len());
        sensing
    });
    let mut plant = PhysicsPlant {
        world,
        events: ContactCounter::default(),
        pipeline: Pipeline {
            leaders: b.leaders.clone(),
            law: b.law,
            limits: b.limits,
            grip: b.grip,
            goal_law: b.goal_law,
            own: b.own,
            estimate_now: None,
            agent_leaders: Vec::new(),
            delay: CommandDelay::new(b.timing, b.agents.len()),
            noise: NoiseStreams::new(b.noise.0, b.noise.1, b.agents.len()),
            sensing,
            leader_now: b.leaders.at(0.0),
            ring: LiveRing::new(
                &b.agents.iter().map(|a| a.0).collect::<Vec<_>>(),
                b.events.clone(),
                b.on_failure,
                b.respace_rate,
            ),
            safety,
            acting: Vec::new(),
            to_go: Vec::new(),
            plan: Default::default(),
            evader: b.evader,
        },
        actuation: Actuation {
            train: DriveTrain {
                kind: b.body.drive,
                accel_max: b.limits.accel_max,
                turn_accel_max: b.body.turn_accel_max,
                yaw_grip: yaw_grip(b.no_slip, mass, inertia, DriveTrain::yaw_lever(b.body.drive, b.body.radius)),
                speed_max: b.limits.speed_max,
                gyration_sq: inertia / mass,
                coast_turn_decel: coast_turn_decel(DriveTrain::yaw_lever(b.body.drive, b.body.radius), inertia / mass),
            },
            no_slip: b.no_slip,
            mass,
            dt: b.dt,
            substep: b.dt / b.substeps as f64,
            substep_split: if b.substeps > 1 {
                let k = b.substeps as f64;
                (-1.0 / (k - 1.0), k / (k - 1.0))
            } else {
                (0.0, 1.0)
            },
            rolling_weights: if b.substeps > 1 { (0.5, 0.5) } else { (0.0, 1.0) },
            ccd_margin: b.ccd.then_some(b.soft_ccd_speed * b.dt),
        },
        body: b.body,
        sensor: b.sensor.as_ref().map(FootprintTest::new),
        sight: b.sensor.and_then(|_| Sight::new(&b.obstacles, b.occlusion, b.body.radius)),
        target,
        dt: b.dt,
        steps: 0,
        time: 0.0,
        mass,
        inertia,
        agents,
        proximity: Proximity::new(),
        contacts_started: 0,
        contacts_total: 0,
        spawn,
        apart: Vec::new(),
        contact_map: ContactMap::default(),
        agent_contact_depth: f64::INFINITY,
        obstacles: b.obstacles.clone(),
    };
    plant.observe(false);
    plant
}
