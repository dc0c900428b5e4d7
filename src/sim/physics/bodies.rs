//! The plant's bodies: every agent's state as flat arrays (structure of
//! arrays, by agent index), how an agent's body is made (at the start, or
//! when it joins), and the target's kinematic body.
//!
//! The law reads an agent's heading as (sin θ, cos θ) straight from its
//! body's rotation (a unit complex number, cos θ + i sin θ), not as θ: θ
//! itself (one `atan2`) is computed only where it is read.

use super::actuation::{Effort, rotated_trig};
use super::agent_body::AgentBody;
use super::convert::vector;
use crate::formation::agent::HeadingVectorState;
use crate::formation::{AgentState, Path, PointState, Slot};
use crate::geometry::Vec2;
use crate::sim::noise::Errors;
use crate::sim::pipeline::AgentView;
use crate::sim::safety::Surroundings;
use rapier2d_f64::prelude::*;

/// The target's kinematic body, following its analytic track.
pub(super) struct Target {
    pub path: Path,
    pub handle: RigidBodyHandle,
    pub radius: f64,
}

/// Structure of arrays, by agent index.
#[derive(Default)]
pub(super) struct Agents {
    pub handle: Vec<RigidBodyHandle>,
    pub collider: Vec<ColliderHandle>,
    pub slot: Vec<Slot>,
    pub slot_distance: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// (sin θ, cos θ): the body's rotation. θ itself is computed only when
    /// read ([`PhysicsPlant::agent`], [`Headings`]): nothing in the step needs it.
    pub trig: Vec<(f64, f64)>,
    /// v = V·h, m/s.
    pub speed: Vec<f64>,
    /// World velocity V, m/s.
    pub velocity: Vec<Vec2>,
    /// ω, rad/s: the rate loop's, plus whatever contacts added.
    pub turn_rate: Vec<f64>,
    /// Lateral speed over the ground (m/s, signed, left positive): the
    /// last step's displacement across the mid-step heading, over dt.
    pub slip: Vec<f64>,
    /// The last step's displacement over dt, m/s.
    pub ground_speed: Vec<f64>,
    /// What the actuators did over the last step.
    pub applied: Effort,
    /// What the law asks of them over the next step, already set on the bodies.
    pub planned: Effort,
    pub sees_target: Vec<bool>,
    /// The footprint holds the target but the line of sight is blocked.
    pub blocked: Vec<bool>,
    /// ‖r̃‖ − dᵢ (m) and e_θ (rad) now, from the law's evaluation.
    pub distance_error: Vec<f64>,
    pub angle_error: Vec<f64>,
    // Filled when recording.
    pub saturated: Vec<bool>,
}

impl Agents {
    /// The safety filter's view of everyone now: `alive` agents, the target.
    pub fn surroundings<'a>(&'a self, alive: Option<&'a [bool]>, target: Option<PointState>) -> Surroundings<'a> {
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
pub(super) struct Spawn {
    pub body: AgentBody,
    pub ccd: bool,
    /// Soft-CCD prediction distance, m.
    pub soft_ccd: f64,
}

impl Spawn {
    /// Inserts an agent's body and its state; returns the body's mass (kg)
    /// and moment of inertia (kg·m²) from its collider.
    pub fn insert(&self, world: &mut PhysicsWorld, agents: &mut Agents, slot: Slot, state: AgentState) -> (f64, f64) {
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
            .user_data(AGENT_COLLIDER | agents.handle.len() as u128);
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
        agents.blocked.push(false);
        agents.distance_error.push(0.0);
        agents.angle_error.push(0.0);
        agents.saturated.push(false);
        (props.mass(), props.principal_inertia())
    }
}

impl AgentView for Agents {
    #[inline]
    fn agent_count(&self) -> usize {
        self.handle.len()
    }

    #[inline]
    fn fixed_slot(&self, i: usize) -> Slot {
        self.slot[i]
    }

    /// θ as (sin θ, cos θ), straight from the rotation.
    #[inline]
    fn law_state(&self, i: usize) -> HeadingVectorState {
        HeadingVectorState { position: Vec2::new(self.x[i], self.y[i]), speed: self.speed[i], sin_cos: self.trig[i] }
    }

    fn believed_state(&self, i: usize, e: &Errors) -> HeadingVectorState {
        HeadingVectorState {
            position: Vec2::new(self.x[i], self.y[i]) + Vec2::new(e.x, e.y),
            speed: self.speed[i] + e.speed,
            sin_cos: rotated_trig(self.trig[i], e.heading),
        }
    }

    #[inline]
    fn speed(&self, i: usize) -> f64 {
        self.speed[i]
    }

    #[inline]
    fn turn_rate(&self, i: usize) -> f64 {
        self.turn_rate[i]
    }
}

/// `user_data` of agent i's collider: this bit, and i below it.
const AGENT_COLLIDER: u128 = 1 << 64;

/// The agent a collider's `user_data` names, if it is an agent's.
#[inline]
pub(super) fn agent_index(user_data: u128) -> Option<usize> {
    (user_data & AGENT_COLLIDER != 0).then_some(user_data as u64 as usize)
}
