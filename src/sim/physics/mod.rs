//! The physics plant: the formation law driving Rapier rigid bodies.
//!
//! Agents are dynamic bodies with ball colliders; the target is a
//! kinematic body following its analytic track; obstacles are fixed
//! colliders; gravity is zero (the plane is seen from above).
//!
//! The plant is plumbing for the [pipeline](crate::sim::pipeline), which
//! runs the stages both plants share; this module supplies the engine, the
//! read-back and the actuators.
//!
//! | file | holds |
//! | --- | --- |
//! | [`builder`] | the scenario's bodies, in one consuming builder; building the plant |
//! | `agent_body` | every agent's body and actuator bounds (`[agent]`) |
//! | `bodies.rs` | every agent's state as flat arrays, spawning a body, the target's body |
//! | `stages.rs` | the plant's side of the pipeline: read-back, detections, actuators |
//! | `read_back.rs` | a body's state after the step: pose, slip, ground speed, footprint; ideal grip under contacts |
//! | `actuation.rs` | a command turned into one step's force and turn rate on a body |
//! | `contacts.rs` | the contact counter over Rapier's events |
//! | `contact_map.rs` | what each agent touches after a step, from one pass over the engine's pairs |
//! | `accessors.rs` | what the plant tells of itself between steps |
//! | [`no_slip`], [`footprint`], [`proximity`] | the tyre, the sensor's footprint in parry, separations and near pairs |
//!
//! # One step, in order
//!
//! 1. **Target**: its next pose from the track, for the kinematic body.
//! 2. **Engine**: `PhysicsPipeline::step` (K substeps; contacts solved with
//!    the forces set for this step, see 4); collision events are counted as
//!    they come (`contacts.rs`).
//! 3. **Observe** (the pipeline's stages 1–3): the events due; every body
//!    read back in one pass over flat arrays (`read_back.rs`): its motion
//!    over the step from its displacement, in ideal mode held to its
//!    rolling path, its turn rate, its footprint against the target point;
//!    then the detections and the leaders at the new t.
//! 4. **Control** (stages 4–7), planning the *next* step: the law (eq. 5)
//!    against the leaders at the new t, the controller's period and
//!    latency, the safety filter, [`Limits::saturate`](crate::formation::Limits::saturate),
//!    and the actuators (`actuation.rs`, [`drive`](crate::sim::drive)): the
//!    rate loop's Δθ, set as the body's turn rate over the step, and one
//!    tyre force through the friction circle ([`no_slip`]). The law's
//!    formation error (eq. 3) is kept for [`PhysicsPlant::record`]. The law
//!    and the actuators take sin θ and cos θ straight from the body's
//!    rotation, not from θ.
//! 5. **Proximity**: minimum surface separation and near pairs
//!    ([`proximity`]).
//!
//! Building the plant runs 3–5 once, so the first step's effort is ready.
//! Planning at the end of step k is the same computation as planning at
//! the start of step k + 1 (nothing touches the bodies in between), so the
//! order changes no result, only how often the bodies are visited.
//! [`step_with_controls`](PhysicsPlant::step_with_controls) replaces the
//! planned effort with its own before the engine steps (stages 5–7 again,
//! on the given commands).
//!
//! Nothing in the loop allocates once the plant is built (the contact
//! counter's list of touching pairs grows to the most pairs ever in touch,
//! then is reused). Results are deterministic: the same inputs give
//! bit-identical trajectories.
//!
//! What "ideal" grip means under contacts is told in `read_back.rs`.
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

mod accessors;
mod actuation;
mod agent_body;
mod bodies;
pub mod builder;
mod contact_map;
mod contacts;
mod convert;
pub mod footprint;
pub mod no_slip;
mod pair_list;
pub mod proximity;
mod read_back;
mod stages;

pub use crate::sim::drive::{ActuatorSaturation, Drive, DriveKind, DriveTrain};
pub use agent_body::AgentBody;
pub use builder::{BuildError, Obstacle, PhysicsPlantBuilder};
pub use footprint::{EDGE_TOLERANCE, ParrySector, compound, sensor_pose};
pub use no_slip::{GRAVITY, NoSlip, TyreImpulse, tyre_impulse, yaw_grip};
pub use proximity::Proximity;

use super::metrics::{Headings, StepSink, StepView, surface_clearances};
use crate::formation::Controls;
use crate::geometry::Vec2;
use crate::sim::pipeline::{Clock, Pipeline, Stages};
use crate::sim::sight::Sight;
use crate::surveillance::FootprintTest;
use actuation::Actuation;
use bodies::{Agents, Spawn, Target};
use contact_map::ContactMap;
use contacts::ContactCounter;
use convert::vector;
use rapier2d_f64::prelude::*;
use stages::Bodies;

/// N agents under the formation law on Rapier bodies (see the module docs).
pub struct PhysicsPlant {
    world: PhysicsWorld,
    events: ContactCounter,
    /// The stages both plants share: law, timing, noise, sensing, the
    /// ring under events, the safety filter.
    pipeline: Pipeline,
    actuation: Actuation,
    body: AgentBody,
    sensor: Option<FootprintTest>,
    /// What blocks the sensors' lines of sight (None: nothing).
    sight: Option<Sight>,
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
    spawn: Spawn,
    /// Scratch: how far the read-back moves each agent to hold pairs apart.
    apart: Vec<Vec2>,
    /// What each agent touches after the last step.
    contact_map: ContactMap,
    /// The deepest contact between two agents the solver pushed apart in
    /// the last step, m (at most 0; +∞ without one).
    agent_contact_depth: f64,
    /// The world's obstacles, for the clearance metrics.
    obstacles: Vec<crate::world::Obstacle>,
}

impl PhysicsPlant {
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

    /// The pipeline, and the plant's bodies lent to it.
    fn bodies(&mut self, stepped: bool, planning: bool) -> (&mut Pipeline, Bodies<'_>) {
        let bodies = Bodies {
            world: &mut self.world,
            agents: &mut self.agents,
            actuation: &self.actuation,
            apart: &mut self.apart,
            contact_map: &self.contact_map,
            spawn: &self.spawn,
            sensor: self.sensor.as_ref(),
            sight: self.sight.as_ref(),
            target: self.target.as_ref(),
            target_position: self.target.as_ref().map(|t| t.path.at(self.time).position),
            stepped,
            planning,
        };
        (&mut self.pipeline, bodies)
    }

    fn clock(&self) -> Clock {
        Clock { step: self.steps, time: self.time, dt: self.dt }
    }

    fn advance(&mut self, open_loop: Option<&[Controls]>) {
        let dt = self.dt;
        match open_loop {
            // The law's effort is on the bodies already (see `observe`).
            None => std::mem::swap(&mut self.agents.applied, &mut self.agents.planned),
            // The given commands through the pipeline's stages 5–7.
            Some(controls) => {
                let clock = self.clock();
                let (pipeline, mut bodies) = self.bodies(false, false);
                pipeline.control(&mut bodies, clock, Stages::AfterLaw, Some(controls));
            }
        }
        self.pipeline.commit();
        // Target.
        let next_time = (self.steps + 1) as f64 * dt;
        if let Some(target) = &self.target {
            let next = target.path.at(next_time);
            self.world.bodies[target.handle]
                .set_next_kinematic_position(Pose::new(vector(next.position), next.heading));
        }
        // Engine.
        self.world.step_with_events(&(), &self.events);
        (self.contacts_started, self.agent_contact_depth) = self.events.take();
        self.contacts_total += self.contacts_started;
        self.steps += 1;
        self.time = next_time;
        self.observe(true);
    }

    /// Steps 3–5 of the module docs: the pipeline's observing stages (the
    /// bodies read back after a step when `stepped`), then its control
    /// stages, planning the next step's effort, and proximity.
    fn observe(&mut self, stepped: bool) {
        let clock = self.clock();
        if stepped {
            self.contact_map.update(&self.world.narrow_phase, &self.world.colliders, self.agents.handle.len());
        }
        let (pipeline, mut bodies) = self.bodies(stepped, true);
        pipeline.observe(&mut bodies, clock);
        pipeline.control(&mut bodies, clock, Stages::FromLaw, None);
        let a = &self.agents;
        self.proximity.update(&a.x, &a.y, self.body.radius, self.body.safety_distance);
    }

    /// The smallest surface distance between agents over the last step:
    /// at its end, or the deepest contact the solver pushed apart in it (two
    /// agents it pushed apart touched, whatever their distance at the
    /// end). NaN stays NaN (a diverged state).
    fn min_separation(&self) -> f64 {
        let at_end = self.proximity.min_separation();
        if at_end.is_nan() { at_end } else { at_end.min(self.agent_contact_depth) }
    }

    /// Feeds the state after the last step to `recorder` (each agent's
    /// formation error, eq. 3, is the one the law computed from it).
    pub fn record(&mut self, recorder: &mut impl StepSink) {
        let target = self.target_state();
        let min_separation = self.min_separation();
        let a = &mut self.agents;
        for i in 0..a.handle.len() {
            a.saturated[i] = a.applied.command[i].saturation.any() || a.applied.actuator[i].any();
        }
        let has_target = self.target.is_some() && self.sensor.is_some();
        let target_disc = self.target.as_ref().zip(target).map(|(t, now)| (now.position, t.radius));
        let (obstacle_clearance, target_clearance) =
            surface_clearances(&a.x, &a.y, self.body.radius, &self.obstacles, target_disc);
        recorder.record(&StepView {
            time: self.time,
            slot_distance: &a.slot_distance,
            distance_error: &a.distance_error,
            angle_error: &a.angle_error,
            sees_target: has_target.then_some(&a.sees_target[..]),
            blocked: self.sight.as_ref().and(has_target.then_some(&a.blocked[..])),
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
            active: (!self.pipeline.ring.is_still()).then_some(self.pipeline.ring.alive_mask()),
            target,
            leaders: &self.pipeline.leaders,
            estimate: self.pipeline.estimate(),
            agent_estimates: self.pipeline.agent_estimates(),
            min_separation,
            obstacle_clearance,
            target_clearance,
            near_pairs: self.proximity.near_pairs(),
            contacts_started: self.contacts_started,
            filtered: self.pipeline.safety_verdicts(),
            deadlocks_started: self.pipeline.safety_deadlocks(),
        });
    }
}
