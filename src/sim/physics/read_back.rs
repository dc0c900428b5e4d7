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
//! - **against an obstacle or the target only**, bodies that do not give,
//!   the agent is held to its rolling path and clear of them: the part of
//!   the step's displacement across the mid-step heading beyond rolling is
//!   taken back, and any overlap that leaves (beyond 1 mm, the contact
//!   solver's own) is undone by rolling along the heading, forward or back
//!   ([`hold_clear`]): it stalls against a wall or rolls out of the
//!   target's way, and its speed into the surface is cut to the surface's.
//!   Only where rolling cannot clear it (its heading within about 6° of
//!   the surface, or a roll faster than `speed_max`) is it pushed across
//!   its heading, and `max_slip` shows it. Measured (`tests/physics_walls.rs`):
//!   into a wall at 0°–89° from its normal, dt 0.01–0.1, up to 12 m/s, at
//!   most 1.0 mm of overlap and the centre never inside;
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
//! In either mode, two agents the step left overlapping by more than 1 mm
//! are moved apart, half each, along the line of their centres
//! ([`hold_apart`]): at a long step the solver's soft contact leaves
//! centimetres (12 cm at dt 0.1, 32 cm at dt 0.2 for driven head-on pairs;
//! `tests/physics_driven_pairs.rs` measures 1.0 mm and 1.7 cm now).

use super::actuation::{Actuation, body_rate};
use super::bodies::{Agents, agent_index};
use super::contact_map::ContactMap;
use super::convert::{vec2, vector};
use super::no_slip::NoSlip;
use crate::geometry::Vec2;
use crate::sim::ring::LiveRing;
use crate::sim::sight::Sight;
use crate::surveillance::FootprintTest;
use rapier2d_f64::parry::query;
use rapier2d_f64::parry::shape::Ball;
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
    (sensor, sight): (Option<&FootprintTest>, Option<&Sight>),
    target: Option<Vec2>,
    ring: &LiveRing,
    (stepped, map, apart): (bool, &ContactMap, &mut Vec<Vec2>),
) {
    let dt = actuation.dt;
    let substep = actuation.substep;
    let ideal = actuation.no_slip == NoSlip::Ideal;
    let PhysicsWorld { bodies, narrow_phase, colliders, .. } = world;
    let (w0, w1) = actuation.rolling_weights;
    if stepped {
        hold_apart(map, colliders, bodies, a, apart);
    }
    for i in 0..a.handle.len() {
        let body = &bodies[a.handle[i]];
        let rot = *body.rotation();
        let (sin, cos) = (rot.sin(), rot.cos());
        let mut velocity = vec2(body.linvel());
        let mut speed = velocity.x * cos + velocity.y * sin;
        let mut p = vec2(body.translation());
        let angvel = body.angvel();
        let held_apart = stepped && apart[i] != Vec2::zeros();
        if held_apart {
            p += apart[i];
        }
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
            let start = Vec2::new(a.x[i], a.y[i]);
            let mut moved = p - start;
            let rolling = dt * (w0 * a.speed[i] * h0 + w1 * speed * h1);
            let mut lateral = (moved - rolling).dot(&normal);
            if ideal {
                // Infinite grip: after a step in which only obstacles or
                // the target pushed the body (see the module docs), take
                // back its sideways part and hold it clear of what it
                // touches by rolling; the lateral velocity goes with the
                // next step's effort. Without a contact the step is rolling
                // to round-off (~1e-14 m), left alone so the body is not
                // marked moved.
                if (lateral.abs() > IDEAL_LATERAL_TOLERANCE || map.near_fixed(i))
                    && !held_apart
                    && !map.touches_agent(i)
                {
                    let before = p;
                    if lateral.abs() > IDEAL_LATERAL_TOLERANCE {
                        p -= lateral * normal;
                    }
                    let roll_max = actuation.train.speed_max;
                    hold_clear(
                        narrow_phase,
                        colliders,
                        bodies,
                        a.collider[i],
                        &mut p,
                        (h1, roll_max * dt),
                        &mut speed,
                        roll_max,
                    );
                    if p != before {
                        moved = p - start;
                        let rolling = dt * (w0 * a.speed[i] * h0 + w1 * speed * h1);
                        lateral = (moved - rolling).dot(&normal);
                        if lateral.abs() <= IDEAL_LATERAL_TOLERANCE {
                            lateral = 0.0;
                        }
                        bodies[a.handle[i]].set_translation(vector(p), false);
                    }
                }
                velocity = Vec2::new(speed * cos, speed * sin);
            }
            if held_apart {
                bodies[a.handle[i]].set_translation(vector(p), false);
            }
            a.slip[i] = lateral / dt;
            a.ground_speed[i] = moved.norm() / dt;
            // The rate loop's ω, plus what contacts added to the body's.
            let e = &a.applied;
            turn_rate = e.turn_rate[i] + (body_rate(angvel, substep) - body_rate(e.engine_rate[i], substep));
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
    if let (Some(sight), Some(t)) = (sight, target) {
        block_sightings(sight, a, t);
    }
}

/// Takes back the sightings whose line to the target at `target` is
/// blocked, once every agent is where the step left it (robots occlude).
fn block_sightings(sight: &Sight, a: &mut Agents, target: Vec2) {
    let n = a.handle.len();
    let (x, y) = (&a.x, &a.y);
    for i in 0..n {
        let blocked = a.sees_target[i] && sight.blocked(Vec2::new(x[i], y[i]), target, i, n, |j| Vec2::new(x[j], y[j]));
        a.blocked[i] = blocked;
        a.sees_target[i] &= !blocked;
    }
}

/// How far each agent must move for the pairs the step left overlapping
/// by more than [`OVERLAP_KEPT`] to be held apart, into `apart` (by agent):
/// each of a touching pair half the excess, along the line of their
/// centres. The engine's resolution stands up to there; a soft contact at
/// a long step leaves centimetres, and a drive can press on into it. Each
/// pair once, from the engine's positions, so the order of agents does not
/// matter (a chain is held a pair at a time).
fn hold_apart(map: &ContactMap, colliders: &ColliderSet, bodies: &RigidBodySet, a: &Agents, apart: &mut Vec<Vec2>) {
    apart.clear();
    apart.resize(a.handle.len(), Vec2::zeros());
    let radius = |k: usize| colliders.get(a.collider[k]).and_then(|c| c.shape().as_ball()).map_or(0.0, |b| b.radius);
    for &(i, j) in map.agent_pairs() {
        let (i, j) = (i as usize, j as usize);
        let centres = vec2(bodies[a.handle[j]].translation()) - vec2(bodies[a.handle[i]].translation());
        let distance = centres.norm();
        let excess = radius(i) + radius(j) - OVERLAP_KEPT - distance;
        if excess > 0.0 && distance > 0.0 {
            let shift = (0.5 * excess / distance) * centres;
            apart[i] -= shift;
            apart[j] += shift;
        }
    }
}

/// m: the overlap an ideal agent is left with against a fixed body, as
/// the contact solver keeps one (a contact pushed out to nothing would
/// come and go from step to step).
const OVERLAP_KEPT: f64 = 1e-3;

/// Below this |h·n| (the cosine between an ideal agent's heading and a
/// surface's normal, about 84° off it) rolling cannot hold the agent clear:
/// the surface pushes it across its heading instead.
const GRAZING: f64 = 0.1;

/// The deepest contact of `ball` at `at` with `shape` at `pose`, within 0
/// (touching or overlapping): of the shape itself, or of the part of a
/// compound (a concave polygon's convex parts) it overlaps most.
fn deepest_contact(at: &Pose, ball: &Ball, pose: &Pose, shape: &dyn Shape) -> Option<query::Contact> {
    match shape.as_compound() {
        None => query::contact(at, ball, pose, shape, 0.0).ok().flatten(),
        Some(compound) => compound
            .shapes()
            .iter()
            .filter_map(|(part_pose, part)| {
                query::contact(at, ball, &(*pose * *part_pose), &**part, 0.0).ok().flatten()
            })
            .min_by(|a, b| a.dist.total_cmp(&b.dist)),
    }
}

/// Holds an ideal agent at `p` (its `collider` a ball) clear of the fixed
/// bodies and the target it touches. Each overlap of depth δ (beyond
/// [`OVERLAP_KEPT`]) with escape direction n (out of the other body) is
/// undone by rolling δ/(h·n) along its heading h (forward or back) when
/// that is at most `roll_step` (m) and |h·n| ≥ [`GRAZING`]; otherwise the
/// other body pushes it across its heading by δ (its slip shows it). Its
/// `speed` into a surface it touches is cut to the surface's own, (v·h −
/// V)·n ≥ 0, when that speed is within `speed_max` (m/s). Two passes, for
/// a corner's two faces.
#[allow(clippy::too_many_arguments)]
fn hold_clear(
    narrow_phase: &NarrowPhase,
    colliders: &ColliderSet,
    bodies: &RigidBodySet,
    collider: ColliderHandle,
    p: &mut Vec2,
    (heading, roll_step): (Vec2, f64),
    speed: &mut f64,
    speed_max: f64,
) {
    let Some(radius) = colliders.get(collider).and_then(|c| c.shape().as_ball()).map(|b| b.radius) else {
        return;
    };
    let ball = Ball::new(radius);
    for _ in 0..2 {
        let mut clear = true;
        for pair in narrow_phase.contact_pairs_with(collider) {
            let other = if pair.collider1 == collider { pair.collider2 } else { pair.collider1 };
            let Some(surface) = colliders.get(other) else { continue };
            if agent_index(surface.user_data).is_some() {
                continue;
            }
            let at = Pose::from_translation(vector(*p));
            let Some(c) = deepest_contact(&at, &ball, surface.position(), surface.shape()) else { continue };
            let escape = -vec2(c.normal1);
            let along = heading.dot(&escape);
            let rolls = along.abs() >= GRAZING;
            if c.dist < -OVERLAP_KEPT {
                clear = false;
                let depth = -c.dist - OVERLAP_KEPT;
                if rolls && depth <= roll_step * along.abs() {
                    *p += (depth / along) * heading;
                } else {
                    *p += depth * escape;
                }
            }
            if c.dist <= 0.0 && rolls {
                let other_velocity =
                    surface.parent().and_then(|h| bodies.get(h)).map_or(Vec2::zeros(), |b| vec2(b.linvel()));
                let held = other_velocity.dot(&escape) / along;
                if (*speed * heading - other_velocity).dot(&escape) < 0.0 && held.abs() <= speed_max {
                    *speed = held;
                }
            }
        }
        if clear {
            break;
        }
    }
}
