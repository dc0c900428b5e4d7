//! The physics plant: the formation law driving Rapier rigid bodies.
//!
//! Agents are dynamic bodies with ball colliders; the target is a
//! kinematic body following its analytic track; obstacles are fixed
//! colliders; gravity is zero (the plane is seen from above).
//!
//! # One step, in order
//!
//! 1. **Target**: its next pose from the track, for the kinematic body.
//! 2. **Engine**: `PhysicsPipeline::step` (K substeps; contacts solved with
//!    the forces set for this step, see 3); collision events are counted as
//!    they come.
//! 3. **State and control**, in one pass over the agents (flat arrays, each
//!    body touched once): read body i back; measure its motion over the
//!    step from its displacement (slip: the lateral part against the
//!    mid-step heading; ground speed); in ideal mode hold it to its rolling
//!    path (below); take its turn rate as the rate loop's plus whatever a
//!    contact added; test the footprint against the target point. Then,
//!    from the state just read, evaluate the law (eq. 5) against the
//!    leaders at the new t, clamp it with [`Limits::saturate`], and turn
//!    (ω, u) into actuator effort ([`drive`](crate::sim::drive)) for the *next* step: the
//!    rate loop's Δθ, set as the body's turn rate over the step, and one
//!    tyre force through the friction circle ([`no_slip`]). The law's
//!    formation error (eq. 3) is kept for [`PhysicsPlant::record`]. The law
//!    and the actuators take sin θ and cos θ straight from the body's
//!    rotation (a unit complex number, cos θ + i sin θ), not from θ; θ
//!    itself (one `atan2`) is computed only where it is read.
//! 4. **Proximity**: minimum surface separation and near pairs
//!    ([`proximity`]).
//!
//! Building the plant runs 3–4 once, so the first step's effort is ready.
//! Planning at the end of step k is the same computation as planning at
//! the start of step k + 1 (nothing touches the bodies in between), so the
//! order changes no result, only how often the bodies are visited.
//! [`step_with_controls`](PhysicsPlant::step_with_controls) replaces the
//! planned effort with its own before the engine steps.
//!
//! Nothing in the loop allocates once the plant is built (the contact
//! counter's list of touching pairs grows to the most pairs ever in touch,
//! then is reused). Results are deterministic: the same inputs give
//! bit-identical trajectories.
//!
//! # What "ideal" grip means under contacts
//!
//! The tyre force is set before the engine steps, so within a step the
//! solver sees an agent as free sideways. In ideal mode the lateral velocity
//! is removed after every step, and:
//!
//! - **pushed by an obstacle or the target only**, bodies that do not give,
//!   the agent is held to its rolling path: the part of the step's
//!   displacement across the mid-step heading beyond rolling is taken back.
//!   It is pushed only along its heading (it rolls, or stalls against a
//!   wall), and the target, which cannot give either, overlaps it instead
//!   (`min_separation` shows how deep);
//! - **touching another agent**, the engine's resolution of the contact
//!   stands, sideways part included, so two agents never pass through each
//!   other; `max_slip` shows the push. (An infinitely gripping pair would
//!   stall, its contact force growing until it cancels the drives; a solver
//!   that sees the agents as free sideways cannot give that, and holding
//!   both to their paths would let them overlap without bound.)
//!
//! With `friction = μ` nothing is taken back: a push slides the agent until
//! the tyre's bounded force stops it.
//!
//! # Turning
//!
//! The rate loop ([`RateLoop`](crate::sim::rate_loop::RateLoop)) gives the
//! step's Δθ with |dω/dt| bounded throughout; the body is given the turn
//! rate Δθ/dt for the step (corrected for Rapier's linearised rotation), so
//! it ends the step turned by exactly Δθ, the same as the kinematic plant.
//! A contact that spins the body adds to ω, and the loop brings it back with
//! the same bounded torque.
//!
//! # Agreement with the kinematic plant
//!
//! Without contacts the step reproduces eq. (1) with the same drive train
//! and rate loop. Rapier's K substeps are symplectic Euler, which would put
//! a body under a step's constant force ΔV·dt/(2K) ahead of the exact
//! motion; the velocity change is split so that the displacement is the
//! exact (V₀ + V₁)·dt/2 (see `Actuation::substep_split`; with K = 1 it is
//! V₁·dt). What is left is the trapezoid of the step's end velocities
//! against the exact arc, O(dt³) a step: the gap to the kinematic plant is
//! second order in dt and the same for any K ≥ 2 (measured in
//! `tests/physics_tracking.rs`).

pub mod builder;
pub mod footprint;
pub mod no_slip;
pub mod proximity;

pub use crate::sim::drive::{ActuatorSaturation, Drive, DriveKind, DriveTrain};
pub use builder::{AgentBody, BuildError, Obstacle, PhysicsPlantBuilder};
pub use footprint::{EDGE_TOLERANCE, ParrySector, compound, sensor_pose};
pub use no_slip::{GRAVITY, NoSlip, TyreImpulse, tyre_impulse, yaw_grip};
pub use proximity::Proximity;

use super::metrics::{Headings, StepSink, StepView};
use crate::formation::agent::HeadingVectorState;
use crate::formation::{
    AgentState, Command, Controls, Law, LawCase, LeaderState, Leaders, Limits, Path, PointState, Saturation, Slot,
};
use crate::geometry::Vec2;
use crate::sim::noise::NoiseStreams;
use crate::sim::ring::{LiveRing, coast};
use crate::sim::safety::{SafetyLayer, Surroundings};
use crate::sim::sensing::{EstimateView, TargetSensing};
use crate::sim::timing::{CommandDelay, IDLE as IDLE_COMMAND};
use crate::small_angle;
use crate::surveillance::FootprintTest;
use crate::world::EventKind;
use rapier2d_f64::prelude::*;
use std::sync::Mutex;

/// N agents under the formation law on Rapier bodies (see the module docs).
pub struct PhysicsPlant {
    world: PhysicsWorld,
    events: ContactCounter,
    leaders: Leaders,
    law: Law,
    limits: Limits,
    actuation: Actuation,
    body: AgentBody,
    sensor: Option<FootprintTest>,
    target: Option<Target>,
    dt: f64,
    steps: u64,
    time: f64,
    mass: f64,
    inertia: f64,
    agents: Agents,
    proximity: Proximity,
    contacts_started: u64,
    contacts_total: u64,
    /// The law's commands between its ticks and the actuators.
    delay: CommandDelay,
    /// What each law reads of its agent, besides the truth.
    noise: NoiseStreams,
    /// Detections and the shared estimate, with `[tracking]`.
    sensing: Option<TargetSensing>,
    /// The leaders the law used last: analytic, or around the estimate.
    leader_now: LeaderState,
    /// Who is alive and can see, and each slot over time, under `[[event]]`s.
    ring: LiveRing,
    spawn: Spawn,
    /// The safety filter, with `[safety]`.
    safety: Option<SafetyLayer>,
}

struct Target {
    path: Path,
    handle: RigidBodyHandle,
    radius: f64,
}

/// Structure of arrays, by agent index.
#[derive(Default)]
struct Agents {
    handle: Vec<RigidBodyHandle>,
    collider: Vec<ColliderHandle>,
    slot: Vec<Slot>,
    slot_distance: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    /// (sin θ, cos θ): the body's rotation. θ itself is computed only when
    /// read ([`PhysicsPlant::agent`], [`Headings`]): nothing in the step needs it.
    trig: Vec<(f64, f64)>,
    /// v = V·h, m/s.
    speed: Vec<f64>,
    /// World velocity V, m/s.
    velocity: Vec<Vec2>,
    /// ω, rad/s: the rate loop's, plus whatever contacts added.
    turn_rate: Vec<f64>,
    /// Lateral speed over the ground (m/s, signed, left positive): the
    /// last step's displacement across the mid-step heading, over dt.
    slip: Vec<f64>,
    /// The last step's displacement over dt, m/s.
    ground_speed: Vec<f64>,
    /// What the actuators did over the last step.
    applied: Effort,
    /// What the law asks of them over the next step, already set on the bodies.
    planned: Effort,
    sees_target: Vec<bool>,
    /// ‖r̃‖ − dᵢ (m) and e_θ (rad) now, from the law's evaluation.
    distance_error: Vec<f64>,
    angle_error: Vec<f64>,
    // Filled when recording.
    saturated: Vec<bool>,
}

impl Agents {
    /// The safety filter's view of everyone now: `alive` agents, the target.
    fn surroundings<'a>(&'a self, alive: Option<&'a [bool]>, target: Option<PointState>) -> Surroundings<'a> {
        Surroundings {
            x: &self.x,
            y: &self.y,
            velocity: &self.velocity,
            speed: &self.speed,
            heading: &self.trig,
            turn_rate: &self.turn_rate,
            alive,
            target,
        }
    }
}

/// How an agent's body is made, at the start or when it joins.
#[derive(Debug, Clone, Copy)]
struct Spawn {
    body: AgentBody,
    ccd: bool,
    /// Soft-CCD prediction distance, m.
    soft_ccd: f64,
}

impl Spawn {
    /// Inserts an agent's body and its state; returns the body's mass (kg)
    /// and moment of inertia (kg·m²) from its collider.
    fn insert(&self, world: &mut PhysicsWorld, agents: &mut Agents, slot: Slot, state: AgentState) -> (f64, f64) {
        let velocity = state.velocity();
        let (friction, restitution) = (self.body.contact_friction, self.body.restitution);
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::new(state.x, state.y))
            .rotation(state.heading)
            .linvel(vector(velocity))
            .can_sleep(false)
            // ω is the controller's, bounded by its limits, not the engine's 45°/step cap.
            .allow_fast_rotation(true)
            .ccd_enabled(self.ccd)
            .soft_ccd_prediction(self.soft_ccd);
        let collider = ColliderBuilder::ball(self.body.radius)
            .friction(friction)
            .restitution(restitution)
            .mass(self.body.mass)
            .active_events(ActiveEvents::COLLISION_EVENTS | ActiveEvents::CONTACT_FORCE_EVENTS)
            .contact_force_event_threshold(0.0)
            .user_data(AGENT_COLLIDER);
        let (handle, collider) = world.insert(body, collider);
        agents.collider.push(collider);
        let props = world.bodies[handle].mass_properties().local_mprops;
        agents.handle.push(handle);
        agents.slot.push(slot);
        agents.slot_distance.push(slot.distance);
        agents.x.push(state.x);
        agents.y.push(state.y);
        let rot = *world.bodies[handle].rotation();
        agents.trig.push((rot.sin(), rot.cos()));
        agents.speed.push(state.speed);
        agents.velocity.push(velocity);
        agents.turn_rate.push(0.0);
        agents.slip.push(0.0);
        agents.ground_speed.push(velocity.norm());
        agents.applied.push_idle();
        agents.planned.push_idle();
        agents.sees_target.push(false);
        agents.distance_error.push(0.0);
        agents.angle_error.push(0.0);
        agents.saturated.push(false);
        (props.mass(), props.principal_inertia())
    }
}

/// One step's actuator effort, by agent index.
#[derive(Default)]
struct Effort {
    /// After [`Limits::saturate`].
    command: Vec<Command>,
    actuator: Vec<ActuatorSaturation>,
    /// The drive's u, m/s².
    accel: Vec<f64>,
    /// The rate loop's ω at the step's end, rad/s.
    turn_rate: Vec<f64>,
    /// The angular velocity given to the engine for the step, rad/s.
    engine_rate: Vec<f64>,
    /// The friction circle cut the tyre force, or the yaw grip the turn.
    traction_limited: Vec<bool>,
}

impl Effort {
    fn push_idle(&mut self) {
        self.command.push(IDLE_COMMAND);
        self.actuator.push(ActuatorSaturation::default());
        self.accel.push(0.0);
        self.turn_rate.push(0.0);
        self.engine_rate.push(0.0);
        self.traction_limited.push(false);
    }
}

/// What turning a command into body effort needs: the bounds, the
/// constraint, the body's mass and the steps.
#[derive(Debug, Clone, Copy)]
struct Actuation {
    train: DriveTrain,
    no_slip: NoSlip,
    mass: f64,
    dt: f64,
    /// h = dt/K, Rapier's substep.
    substep: f64,
    /// (a, b): a step's velocity change ΔV is given as ΔV·a set on the
    /// velocity before the step and the force b·m·ΔV/dt over it.
    ///
    /// Rapier's substeps are symplectic Euler: under a constant force the
    /// body's displacement over K substeps is (V₀ + (K+1)/(2K)·ΔV)·dt, ahead
    /// of the exact (V₀ + ΔV/2)·dt by ΔV·dt/(2K). With a = −1/(K−1) and
    /// b = K/(K−1), the velocity still ends at V₀ + ΔV and the displacement
    /// is exactly (V₀ + ΔV/2)·dt: the step moves the body as a constant
    /// force would in continuous time. (K = 1 leaves it as is: (0, 1).)
    substep_split: (f64, f64),
    /// (w₀, w₁): the step's displacement is (w₀·V₀ + w₁·V₁)·dt, (½, ½) with
    /// the split and (0, 1) with one substep; slip is measured against
    /// rolling with the same weights.
    rolling_weights: (f64, f64),
    /// Soft-CCD margin at least, m (0: CCD off).
    ccd_margin: Option<f64>,
}

/// The kinematic state of one agent as the actuators see it.
struct Motion {
    velocity: Vec2,
    turn_rate: f64,
    /// (sin θ, cos θ)
    trig: (f64, f64),
}

impl Actuation {
    /// Sets `body`'s force and turn rate for `command` over the next step,
    /// and writes what it did into `effort[i]`.
    fn apply(&self, body: &mut RigidBody, command: &Command, motion: &Motion, effort: &mut Effort, i: usize) {
        let dt = self.dt;
        let (sin, cos) = motion.trig;
        let speed = motion.velocity.x * cos + motion.velocity.y * sin;
        let drive = self.train.step(command, speed, motion.turn_rate, dt);
        let h1 = rotated(motion.trig, drive.turn.angle);
        let speed_next = speed + drive.accel * dt;
        let tyre = tyre_impulse(self.no_slip, self.mass, motion.velocity, h1, speed_next, dt);
        // The tyre's force D/dt, constant over the step: V₁ = V₀ + D/m, and
        // the displacement that of a constant force, (V₀ + D/2m)·dt (see
        // `substep_split`).
        let (preset, force_scale) = self.substep_split;
        body.reset_forces(false);
        body.add_force(vector(tyre.impulse * (force_scale / dt)), false);
        body.set_linvel(vector(motion.velocity + tyre.impulse * (preset / self.mass)), false);
        if let Some(margin) = self.ccd_margin {
            // Speculative contacts out to where the body can be at the step's end.
            let reach = (motion.velocity.norm() + tyre.impulse.norm() / self.mass) * dt;
            body.set_soft_ccd_prediction(margin.max(1.5 * reach));
        }
        // Turned by exactly Δθ over the step.
        let engine = engine_rate(drive.turn.angle / dt, self.substep);
        body.set_angvel(engine, false);
        effort.command[i] = *command;
        effort.actuator[i] = drive.saturation;
        effort.accel[i] = drive.accel;
        effort.turn_rate[i] = drive.turn.rate;
        effort.engine_rate[i] = engine;
        effort.traction_limited[i] = tyre.on_circle || drive.yaw_grip_limited;
    }
}

/// Counts contacts from the solver: a contact is one meeting of a collider
/// pair in which the solver pushed the two apart at least once. Speculative
/// contacts that never pushed (a near miss inside the soft-CCD margin) do
/// not count, and a pair that stays in contact counts once, however many
/// steps it lasts. A meeting ends when the engine reports the pair apart
/// and the solver has not pushed it for [`CONTACT_GAP_STEPS`] steps: the
/// engine's broad phase can drop and re-find a touching pair within a step
/// or two (soft CCD reads the velocity the plant presets), which is one
/// meeting, not two.
#[derive(Default)]
struct ContactCounter {
    state: Mutex<ContactEpisodes>,
}

/// Steps without a push, after the engine reports a pair apart, that end its meeting.
const CONTACT_GAP_STEPS: u64 = 3;

#[derive(Default)]
struct ContactEpisodes {
    /// Pairs in a counted meeting, sorted by key: (key, last step pushed, reported apart).
    counted: Vec<((u64, u64), u64, bool)>,
    /// The step being taken.
    step: u64,
    started: u64,
}

fn pair_key(a: ColliderHandle, b: ColliderHandle) -> (u64, u64) {
    let key = |h: ColliderHandle| {
        let (index, generation) = h.into_raw_parts();
        (u64::from(generation) << 32) | u64::from(index)
    };
    let (a, b) = (key(a), key(b));
    if a <= b { (a, b) } else { (b, a) }
}

impl ContactCounter {
    fn lock(&self) -> std::sync::MutexGuard<'_, ContactEpisodes> {
        self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Contacts that started in the step just taken.
    fn take(&self) -> u64 {
        let mut s = self.lock();
        let step = s.step;
        s.counted.retain(|&(_, pushed, apart)| !apart || step < pushed + CONTACT_GAP_STEPS);
        s.step += 1;
        std::mem::take(&mut s.started)
    }
}

impl EventHandler for ContactCounter {
    fn handle_collision_event(
        &self,
        _: &RigidBodySet,
        _: &ColliderSet,
        event: CollisionEvent,
        _: Option<&ContactPair>,
    ) {
        let (a, b, apart) = match event {
            CollisionEvent::Started(a, b, _) => (a, b, false),
            CollisionEvent::Stopped(a, b, _) => (a, b, true),
        };
        let key = pair_key(a, b);
        let mut s = self.lock();
        if let Ok(at) = s.counted.binary_search_by_key(&key, |e| e.0) {
            s.counted[at].2 = apart;
        }
    }

    /// Called for every pair the solver pushed apart this step (force > 0).
    fn handle_contact_force_event(&self, _: Real, _: &RigidBodySet, _: &ColliderSet, pair: &ContactPair, _: Real) {
        let key = pair_key(pair.collider1, pair.collider2);
        let mut s = self.lock();
        let step = s.step;
        match s.counted.binary_search_by_key(&key, |e| e.0) {
            Ok(at) => s.counted[at] = (key, step, false),
            Err(at) => {
                s.counted.insert(at, (key, step, false));
                s.started += 1;
            }
        }
    }

    fn handle_soft_body_tear_event(&self, _: &SoftBodySet, _: &SoftBodyTearEvent) {}
}

/// Rapier's 2-D position update turns a body by atan(ω'·h), not ω'·h, in a
/// substep h (it normalises the linearised rotation 1 + i·ω'h). For the body
/// to turn by exactly ω·h the engine is given ω' = tan(ω·h)/h (ω·h capped
/// just below 90°, far beyond any agent's turn rate).
fn engine_rate(turn_rate: f64, substep: f64) -> f64 {
    small_angle::tan((turn_rate * substep).clamp(-MAX_SUBSTEP_TURN, MAX_SUBSTEP_TURN)) / substep
}

/// The inverse of [`engine_rate`]: the body's physical turn rate.
fn body_rate(engine_rate: f64, substep: f64) -> f64 {
    small_angle::atan(engine_rate * substep) / substep
}

/// rad per substep.
const MAX_SUBSTEP_TURN: f64 = 1.5;

/// The unit heading (sin θ, cos θ) = `trig` turned by `angle` (rad, small).
fn rotated((sin, cos): (f64, f64), angle: f64) -> Vec2 {
    let (sin_w, cos_w) = small_angle::sin_cos(angle);
    Vec2::new(cos * cos_w - sin * sin_w, sin * cos_w + cos * sin_w)
}

/// (sin, cos) of θ + `angle`, from (sin θ, cos θ).
fn rotated_trig(trig: (f64, f64), angle: f64) -> (f64, f64) {
    let h = rotated(trig, angle);
    (h.y, h.x)
}

/// `user_data` of an agent's collider.
const AGENT_COLLIDER: u128 = 1;

/// Whether `collider` is in contact with another agent's collider.
fn touches_agent(narrow_phase: &NarrowPhase, colliders: &ColliderSet, collider: ColliderHandle) -> bool {
    narrow_phase.contact_pairs_with(collider).any(|pair| {
        let other = if pair.collider1 == collider { pair.collider2 } else { pair.collider1 };
        pair.has_any_active_contact() && colliders.get(other).is_some_and(|c| c.user_data == AGENT_COLLIDER)
    })
}

/// m: an ideal agent's sideways displacement in a step above this is a
/// contact's and is taken back.
const IDEAL_LATERAL_TOLERANCE: f64 = 1e-9;

fn vector(v: Vec2) -> Vector {
    Vector::new(v.x, v.y)
}

fn vec2(v: Vector) -> Vec2 {
    Vec2::new(v.x, v.y)
}

impl PhysicsPlant {
    /// Starts a scenario with the leaders, the law and the agents' limits.
    pub fn builder(leaders: Leaders, law: Law, limits: Limits) -> PhysicsPlantBuilder {
        PhysicsPlantBuilder::new(leaders, law, limits)
    }

    fn from_builder(b: PhysicsPlantBuilder) -> Self {
        let mut world = PhysicsWorld { gravity: Vector::ZERO, ..PhysicsWorld::default() };
        world.integration_parameters.dt = b.dt;
        world.integration_parameters.num_solver_iterations = b.substeps;
        let (friction, restitution) = (b.body.contact_friction, b.body.restitution);
        let bumper = |c: ColliderBuilder| c.friction(friction).restitution(restitution);
        for o in &b.obstacles {
            let (body, collider) = match *o {
                Obstacle::Box { center, half_extents, angle } => (
                    RigidBodyBuilder::fixed().translation(vector(center)).rotation(angle),
                    ColliderBuilder::cuboid(half_extents.x, half_extents.y),
                ),
                Obstacle::Circle { center, radius } => {
                    (RigidBodyBuilder::fixed().translation(vector(center)), ColliderBuilder::ball(radius))
                }
            };
            world.insert(body, bumper(collider));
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
            sensing.reserve_for(b.agents.len());
            sensing
        });
        let mut plant = Self {
            world,
            events: ContactCounter::default(),
            leaders: b.leaders.clone(),
            law: b.law,
            limits: b.limits,
            actuation: Actuation {
                train: DriveTrain {
                    kind: b.body.drive,
                    accel_max: b.limits.accel_max,
                    turn_accel_max: b.body.turn_accel_max,
                    yaw_grip: yaw_grip(b.no_slip, mass, inertia, DriveTrain::yaw_lever(b.body.drive, b.body.radius)),
                    speed_max: b.limits.speed_max,
                    gyration_sq: inertia / mass,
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
            spawn,
            safety,
        };
        plant.observe(false);
        plant
    }

    /// Advances one step of `dt` under the formation law (see the module docs).
    pub fn step(&mut self) {
        self.advance(None);
    }

    /// Advances one step with given controls instead of the law, agent by
    /// agent (still clamped by the limits and the actuators).
    ///
    /// # Panics
    /// If `controls` has fewer entries than there are agents.
    pub fn step_with_controls(&mut self, controls: &[Controls]) {
        assert!(controls.len() >= self.len(), "one control per agent");
        self.advance(Some(controls));
    }

    fn advance(&mut self, open_loop: Option<&[Controls]>) {
        let dt = self.dt;
        let a = &mut self.agents;
        match open_loop {
            // The law's effort is on the bodies already (see `observe`).
            None => {
                std::mem::swap(&mut a.applied, &mut a.planned);
                if let Some(safety) = &mut self.safety {
                    safety.commit();
                }
            }
            Some(controls) => {
                for (i, c) in controls.iter().enumerate().take(a.handle.len()) {
                    let wanted = Command {
                        turn_rate: c.turn_rate,
                        accel: c.accel,
                        case: LawCase::Regular,
                        saturation: Saturation::NONE,
                    };
                    let failed = !self.ring.is_still() && !self.ring.alive(i);
                    // A failed agent coasts whatever it is told.
                    let mut command =
                        if failed { coast(a.speed[i], dt) } else { self.limits.saturate(wanted, a.speed[i], dt) };
                    if let Some(safety) = &mut self.safety {
                        let world = a.surroundings(
                            (!self.ring.is_still()).then_some(self.ring.alive_mask()),
                            self.target.as_ref().map(|t| t.path.at(self.time)),
                        );
                        if i == 0 {
                            safety.prepare(&world, &self.limits, dt);
                        }
                        if failed {
                            safety.skip(i);
                        } else {
                            let filtered = safety.filter(self.time, i, command, &world);
                            command = self.limits.saturate(filtered, a.speed[i], dt);
                        }
                    }
                    let motion = Motion { velocity: a.velocity[i], turn_rate: a.turn_rate[i], trig: a.trig[i] };
                    let body = &mut self.world.bodies[a.handle[i]];
                    self.actuation.apply(body, &command, &motion, &mut a.applied, i);
                }
                if let Some(safety) = &mut self.safety {
                    safety.commit();
                }
            }
        }
        // Target.
        let next_time = (self.steps + 1) as f64 * dt;
        if let Some(target) = &self.target {
            let next = target.path.at(next_time);
            self.world.bodies[target.handle]
                .set_next_kinematic_position(Pose::new(vector(next.position), next.heading));
        }
        // Engine.
        self.world.step_with_events(&(), &self.events);
        self.contacts_started = self.events.take();
        self.contacts_total += self.contacts_started;
        self.steps += 1;
        self.time = next_time;
        self.observe(true);
    }

    /// Reads the bodies back (holding ideal agents to their rolling path
    /// after a step), tests footprints, takes the team's detections, plans
    /// and sets the law's effort for the next step, and updates proximity:
    /// steps 3–4 of the module docs.
    fn observe(&mut self, stepped: bool) {
        self.apply_events();
        let target = self.target.as_ref().map(|t| t.path.at(self.time).position);
        self.read_back(stepped, target);
        let a = &self.agents;
        self.leader_now = match (&mut self.sensing, target) {
            (Some(sensing), Some(t)) => {
                let seen =
                    (0..a.handle.len()).filter(|&i| a.sees_target[i]).map(|i| (Vec2::new(a.x[i], a.y[i]), a.trig[i]));
                self.leaders.around(sensing.sense(self.steps, t, seen), self.time)
            }
            _ => self.leaders.at(self.time),
        };
        self.plan();
        let a = &self.agents;
        self.proximity.update(&a.x, &a.y, self.body.radius, self.body.safety_distance);
    }

    /// The `[[event]]`s due now: a failed agent's actuators stop (it coasts
    /// from the next step), a joiner's body appears, the ring relays.
    fn apply_events(&mut self) {
        while let Some(event) = self.ring.due(self.time, self.dt) {
            let leaders = self.leader_now;
            let joiner = match event.kind {
                EventKind::AgentJoin { pose } => {
                    self.spawn.insert(&mut self.world, &mut self.agents, Slot::new(0.0, 0.0), pose);
                    self.delay.add_agent();
                    self.noise.add_agent();
                    Some(Vec2::new(pose.x, pose.y))
                }
                _ => None,
            };
            self.ring.apply(&event, self.time, &leaders, joiner);
            if joiner.is_some() {
                let i = self.agents.handle.len() - 1;
                let slot = self.ring.slot(i, self.time);
                self.agents.slot[i] = slot;
                self.agents.slot_distance[i] = slot.distance;
            }
        }
        self.ring.settle(self.time);
    }

    /// Each body's state after a step (see [`observe`](Self::observe)),
    /// and whether its footprint holds the target at `target`.
    fn read_back(&mut self, stepped: bool, target: Option<Vec2>) {
        let a = &mut self.agents;
        let dt = self.dt;
        let substep = self.actuation.substep;
        let ideal = self.actuation.no_slip == NoSlip::Ideal;
        let PhysicsWorld { bodies, narrow_phase, colliders, .. } = &mut self.world;
        let (w0, w1) = self.actuation.rolling_weights;
        for i in 0..a.handle.len() {
            let body = &mut bodies[a.handle[i]];
            let rot = *body.rotation();
            let (sin, cos) = (rot.sin(), rot.cos());
            let mut velocity = vec2(body.linvel());
            let speed = velocity.x * cos + velocity.y * sin;
            let mut p = vec2(body.translation());
            let mut turn_rate = a.turn_rate[i];
            if stepped {
                // Slip: the step's displacement beyond what rolling at its
                // start and end speeds gives, (v₀h₀ + v₁h₁)·dt/2 (the plant's
                // displacement is the trapezoid of its velocities, see
                // `substep_split`), across the mid-step heading h₀ + h₁.
                let (sin0, cos0) = a.trig[i];
                let (h0, h1) = (Vec2::new(cos0, sin0), Vec2::new(cos, sin));
                let mid = h0 + h1;
                let mid = if mid.norm_squared() > 1e-12 { mid.normalize() } else { h1 };
                let normal = Vec2::new(-mid.y, mid.x);
                let mut moved = p - Vec2::new(a.x[i], a.y[i]);
                let rolling = dt * (w0 * a.speed[i] * h0 + w1 * speed * h1);
                let mut lateral = (moved - rolling).dot(&normal);
                if ideal {
                    // Infinite grip: take back the sideways part of a step in
                    // which only obstacles or the target pushed the body (see
                    // the module docs), and the lateral velocity (set on the
                    // body with the next step's effort). Without a contact
                    // the part is round-off (~1e-14 m), left alone so the body
                    // is not marked moved.
                    if lateral.abs() > IDEAL_LATERAL_TOLERANCE && !touches_agent(narrow_phase, colliders, a.collider[i])
                    {
                        p -= lateral * normal;
                        moved -= lateral * normal;
                        lateral = 0.0;
                        body.set_translation(vector(p), false);
                    }
                    velocity = Vec2::new(speed * cos, speed * sin);
                }
                a.slip[i] = lateral / dt;
                a.ground_speed[i] = moved.norm() / dt;
                // The rate loop's ω, plus what contacts added to the body's.
                let e = &a.applied;
                turn_rate = e.turn_rate[i] + (body_rate(body.angvel(), substep) - body_rate(e.engine_rate[i], substep));
            }
            a.x[i] = p.x;
            a.y[i] = p.y;
            a.trig[i] = (sin, cos);
            a.speed[i] = speed;
            a.velocity[i] = velocity;
            a.turn_rate[i] = turn_rate;
            a.sees_target[i] = match (&self.sensor, target) {
                (Some(sensor), Some(t)) => sensor.contains(t - p, (sin, cos)) && self.ring.can_see(i),
                _ => false,
            };
        }
    }

    /// The law's command for each agent from the state just read, against
    /// the leaders now, through the controller's clock, set on the bodies
    /// as the next step's effort.
    fn plan(&mut self) {
        let a = &mut self.agents;
        let leaders = self.leader_now;
        let bodies = &mut self.world.bodies;
        // The controller's clock: a tick runs the law; its commands act
        // `latency` steps on, held until the next one.
        let step = self.steps;
        let timing = self.delay.timing();
        let tick = timing.is_tick(step);
        let hold = timing.period_steps as f64 * self.dt;
        let late_or_noisy = timing.latency_steps > 0 || !self.noise.is_none();
        self.delay.release(step);
        let still = self.ring.is_still();
        let target_now = self.safety.as_ref().and(self.target.as_ref()).map(|t| t.path.at(self.time));
        if let Some(safety) = &mut self.safety {
            let world = a.surroundings((!still).then_some(self.ring.alive_mask()), target_now);
            safety.prepare(&world, &self.limits, self.dt);
        }
        for i in 0..a.handle.len() {
            let (p, speed, (sin, cos)) = (Vec2::new(a.x[i], a.y[i]), a.speed[i], a.trig[i]);
            if !still && !self.ring.alive(i) {
                if let Some(safety) = &mut self.safety {
                    safety.skip(i);
                }
                // Failed: no law, no actuators; it rolls to a stop.
                (a.distance_error[i], a.angle_error[i]) = (0.0, 0.0);
                let motion = Motion { velocity: a.velocity[i], turn_rate: a.turn_rate[i], trig: (sin, cos) };
                self.actuation.apply(&mut bodies[a.handle[i]], &coast(speed, self.dt), &motion, &mut a.planned, i);
                continue;
            }
            let moving_slot;
            let slot = if still {
                &a.slot[i]
            } else {
                moving_slot = self.ring.slot(i, self.time);
                &moving_slot
            };
            // θ as (sin θ, cos θ), straight from the rotation.
            let state = HeadingVectorState { position: p, speed, sin_cos: (sin, cos) };
            // The true state's command only at a tick without noise; otherwise
            // only its error (for the metrics).
            let (wanted, error) = if tick && self.noise.is_none() {
                self.law.evaluate(slot, &state, &leaders)
            } else {
                (IDLE_COMMAND, self.law.error(slot, &state, &leaders))
            };
            (a.distance_error[i], a.angle_error[i]) = match error {
                Some(e) => (e.distance, e.angle),
                None => (-slot.distance, std::f64::consts::PI),
            };
            if tick {
                let command = if self.noise.is_none() {
                    self.limits.saturate(wanted, speed, hold)
                } else {
                    // The law acts on what the agent believes of itself.
                    let e = self.noise.draw(i);
                    let believed = HeadingVectorState {
                        position: p + Vec2::new(e.x, e.y),
                        speed: speed + e.speed,
                        sin_cos: rotated_trig((sin, cos), e.heading),
                    };
                    self.limits.saturate(self.law.evaluate(slot, &believed, &leaders).0, believed.speed, hold)
                };
                self.delay.offer(step, i, command);
            }
            let motion = Motion { velocity: a.velocity[i], turn_rate: a.turn_rate[i], trig: (sin, cos) };
            // A late or noisy command is brought back into the speed window
            // as it acts, on the true speed. (Without either, the command
            // saturated over its hold already keeps it: left as is.)
            let mut acting = if late_or_noisy {
                self.limits.saturate(*self.delay.acting(i), speed, self.dt)
            } else {
                *self.delay.acting(i)
            };
            if let Some(safety) = &mut self.safety {
                let world = a.surroundings((!still).then_some(self.ring.alive_mask()), target_now);
                let filtered = safety.filter(self.time, i, acting, &world);
                acting = self.limits.saturate(filtered, speed, self.dt);
            }
            self.actuation.apply(&mut bodies[a.handle[i]], &acting, &motion, &mut a.planned, i);
        }
        if tick {
            self.delay.close_tick();
        }
    }

    /// Feeds the state after the last step to `recorder` (each agent's
    /// formation error, eq. 3, is the one the law computed from it).
    pub fn record(&mut self, recorder: &mut impl StepSink) {
        let target = self.target_state();
        let a = &mut self.agents;
        for i in 0..a.handle.len() {
            a.saturated[i] = a.applied.command[i].saturation.any() || a.applied.actuator[i].any();
        }
        let has_target = self.target.is_some() && self.sensor.is_some();
        recorder.record(&StepView {
            time: self.time,
            slot_distance: &a.slot_distance,
            distance_error: &a.distance_error,
            angle_error: &a.angle_error,
            sees_target: has_target.then_some(&a.sees_target[..]),
            saturated: &a.saturated,
            slip: &a.slip,
            ground_speed: &a.ground_speed,
            traction_limited: (self.actuation.no_slip != NoSlip::Ideal).then_some(&a.applied.traction_limited[..]),
            x: &a.x,
            y: &a.y,
            heading: Headings::SinCos(&a.trig),
            speed: &a.speed,
            turn_rate: &a.turn_rate,
            accel: &a.applied.accel,
            active: (!self.ring.is_still()).then_some(self.ring.alive_mask()),
            target,
            estimate: self.sensing.as_ref().map(TargetSensing::view),
            min_separation: self.proximity.min_separation(),
            near_pairs: self.proximity.near_pairs(),
            contacts_started: self.contacts_started,
            filtered: self.safety.as_ref().map(SafetyLayer::verdicts),
            deadlocks_started: self.safety.as_ref().map_or(0, SafetyLayer::deadlocks_started),
        });
    }

    /// Number of agents.
    #[must_use]
    pub fn len(&self) -> usize {
        self.agents.handle.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.agents.handle.is_empty()
    }

    /// Simulated time, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The step, s.
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The paper's law (eq. 5) for every agent now, before the limits, as
    /// the next [`step`](Self::step) would evaluate it (a failed agent's
    /// coasting command).
    #[must_use]
    pub fn law_commands(&self) -> Vec<Controls> {
        let a = &self.agents;
        let still = self.ring.is_still();
        (0..a.handle.len())
            .map(|i| {
                let c = if still || self.ring.alive(i) {
                    let slot = if still { a.slot[i] } else { self.ring.slot(i, self.time) };
                    let state = HeadingVectorState {
                        position: Vec2::new(a.x[i], a.y[i]),
                        speed: a.speed[i],
                        sin_cos: a.trig[i],
                    };
                    self.law.evaluate(&slot, &state, &self.leader_now).0
                } else {
                    coast(a.speed[i], self.dt)
                };
                Controls { turn_rate: c.turn_rate, accel: c.accel }
            })
            .collect()
    }

    /// Agent `i`'s state z = (x, y, θ, v), v along the heading.
    #[must_use]
    pub fn agent(&self, i: usize) -> AgentState {
        let a = &self.agents;
        let (sin, cos) = a.trig[i];
        AgentState::new(a.x[i], a.y[i], sin.atan2(cos), a.speed[i])
    }

    /// Agent `i`'s turn rate ω, rad/s.
    #[must_use]
    pub fn turn_rate(&self, i: usize) -> f64 {
        self.agents.turn_rate[i]
    }

    /// Agent `i`'s lateral speed over the ground in the last step (m/s, left
    /// positive): its displacement across the mid-step heading over dt.
    #[must_use]
    pub fn slip(&self, i: usize) -> f64 {
        self.agents.slip[i]
    }

    /// Whether agent `i`'s footprint held the target point after the last step.
    #[must_use]
    pub fn sees_target(&self, i: usize) -> bool {
        self.agents.sees_target[i]
    }

    /// The command applied to agent `i` over the last step, after
    /// [`Limits::saturate`] (its `saturation` says which limits it hit).
    #[must_use]
    pub fn command(&self, i: usize) -> Command {
        self.agents.applied.command[i]
    }

    /// Which actuator bounds agent `i`'s last step hit.
    #[must_use]
    pub fn actuator_saturation(&self, i: usize) -> ActuatorSaturation {
        self.agents.applied.actuator[i]
    }

    /// The drive's forward acceleration u over the last step, m/s².
    #[must_use]
    pub fn accel(&self, i: usize) -> f64 {
        self.agents.applied.accel[i]
    }

    /// Whether agent `i`'s tyre was on its friction circle in the last step
    /// (the patch slid or the wheel spun), or its turn was held to the
    /// yaw grip (friction mode only).
    #[must_use]
    pub fn traction_limited(&self, i: usize) -> bool {
        self.agents.applied.traction_limited[i]
    }

    /// Agent `i`'s speed over the ground in the last step (m/s): its
    /// displacement over dt.
    #[must_use]
    pub fn ground_speed(&self, i: usize) -> f64 {
        self.agents.ground_speed[i]
    }

    /// Agent `i`'s velocity over the ground now, m/s.
    #[must_use]
    pub fn velocity(&self, i: usize) -> Vec2 {
        self.agents.velocity[i]
    }

    /// The slots, by agent index.
    #[must_use]
    pub fn slots(&self) -> &[Slot] {
        &self.agents.slot
    }

    /// The target's position, velocity and heading now, if there is one.
    #[must_use]
    pub fn target_state(&self) -> Option<PointState> {
        self.target.as_ref().map(|t| t.path.at(self.time))
    }

    /// The target's collider radius, m.
    #[must_use]
    pub fn target_radius(&self) -> Option<f64> {
        self.target.as_ref().map(|t| t.radius)
    }

    /// The leaders' state now, as the law sees them: on their path, or
    /// around the team's estimate of the target.
    #[must_use]
    pub fn leader_state(&self) -> LeaderState {
        self.leader_now
    }

    /// The live ring: who is alive and can see, each slot over time.
    #[must_use]
    pub fn ring(&self) -> &LiveRing {
        &self.ring
    }

    /// The team's estimate of the target now, with `[tracking]`.
    #[must_use]
    pub fn estimate(&self) -> Option<EstimateView> {
        self.sensing.as_ref().map(TargetSensing::view)
    }

    /// Detections, the tracker and its estimate, with `[tracking]`.
    #[must_use]
    pub fn sensing(&self) -> Option<&TargetSensing> {
        self.sensing.as_ref()
    }

    /// Minimum separation and near pairs after the last step.
    #[must_use]
    pub fn proximity(&self) -> &Proximity {
        &self.proximity
    }

    /// Contact pairs that started in the last step.
    #[must_use]
    pub fn contacts_started(&self) -> u64 {
        self.contacts_started
    }

    /// Contact pairs that started since the plant was built.
    #[must_use]
    pub fn contacts_total(&self) -> u64 {
        self.contacts_total
    }

    /// The agent body every agent uses.
    #[must_use]
    pub fn agent_body(&self) -> &AgentBody {
        &self.body
    }

    /// The body's mass (kg) and moment of inertia (kg·m²) from its collider.
    #[must_use]
    pub fn mass_properties(&self) -> (f64, f64) {
        (self.mass, self.inertia)
    }

    /// The Rapier world, for inspection. Between steps its bodies already
    /// carry the effort planned for the next step (forces, commanded turn
    /// rate); the last step's turn rate is [`turn_rate`](Self::turn_rate).
    #[must_use]
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Agent `i`'s rigid body handle in [`world`](Self::world).
    #[must_use]
    pub fn body_handle(&self, i: usize) -> RigidBodyHandle {
        self.agents.handle[i]
    }
}
