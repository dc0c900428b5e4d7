//! Reading the bodies back after the engine's step (the pipeline's stage
//! 2): each agent's pose and velocity, its motion over the step measured
//! from its displacement (slip: the lateral part against the mid-step
//! heading; ground speed), its turn rate (the rate loop's plus whatever a
//! contact added), and whether its footprint holds the target.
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

use super::actuation::{Actuation, body_rate};
use super::bodies::{AGENT_COLLIDER, Agents};
use super::convert::{vec2, vector};
use super::no_slip::NoSlip;
use crate::geometry::Vec2;
use crate::sim::ring::LiveRing;
use crate::surveillance::FootprintTest;
use rapier2d_f64::prelude::*;

/// m: an ideal agent's sideways displacement in a step above this is a
/// contact's and is taken back.
const IDEAL_LATERAL_TOLERANCE: f64 = 1e-9;

/// Each body's state, after a step when `stepped` (see the module docs),
/// and whether its `sensor`'s footprint holds the target at `target` (an
/// agent whose sensor works, by the `ring`).
pub(super) fn read_back(
    world: &mut PhysicsWorld,
    a: &mut Agents,
    actuation: &Actuation,
    sensor: Option<&FootprintTest>,
    target: Option<Vec2>,
    ring: &LiveRing,
    stepped: bool,
) {
    let dt = actuation.dt;
    let substep = actuation.substep;
    let ideal = actuation.no_slip == NoSlip::Ideal;
    let PhysicsWorld { bodies, narrow_phase, colliders, .. } = world;
    let (w0, w1) = actuation.rolling_weights;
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
                if lateral.abs() > IDEAL_LATERAL_TOLERANCE && !touches_agent(narrow_phase, colliders, a.collider[i]) {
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
        a.sees_target[i] = match (sensor, target) {
            (Some(sensor), Some(t)) => sensor.contains(t - p, (sin, cos)) && ring.can_see(i),
            _ => false,
        };
    }
}

/// Whether `collider` is in contact with another agent's collider.
fn touches_agent(narrow_phase: &NarrowPhase, colliders: &ColliderSet, collider: ColliderHandle) -> bool {
    narrow_phase.contact_pairs_with(collider).any(|pair| {
        let other = if pair.collider1 == collider { pair.collider2 } else { pair.collider1 };
        pair.has_any_active_contact() && colliders.get(other).is_some_and(|c| c.user_data == AGENT_COLLIDER)
    })
}
