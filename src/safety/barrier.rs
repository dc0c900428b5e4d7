//! Barrier constraints on one agent's (ω, u): exponential control barrier
//! functions on surface distances, at the acceleration level.
//!
//! For a distance h(r) ≥ 0 to keep (m between surfaces, less the margin),
//! distance is of relative degree 2 in (ω, u): the controls reach it
//! through the agent's acceleration r̈ = u·h_θ + v·ω·n_θ (h_θ the heading,
//! n_θ its left normal). The exponential CBF
//!
//! ```text
//! ḧ + 2γ ḣ + γ² h ≥ 0
//! ```
//!
//! (both roots at −γ, γ the world's `gain`) keeps h ≥ 0 from any start with
//! h ≥ 0 and ḣ + γh ≥ 0, and it is affine in (ω, u):
//!
//! ```text
//! ḣ = ∇h·ṙ_rel,   ḧ = ṙ_relᵀ H ṙ_rel + ∇h·(r̈ − r̈_other)
//! ∇h = e (the unit vector from the nearest point),  H = (I − e eᵀ)/ρ near a point, 0 along a flat face
//! ```
//!
//! so the constraint is  e·r̈ ≥ R + e·r̈_other  with R = −ṙᵀHṙ − 2γḣ − γ²h,
//! against an obstacle (fixed) or the target (whose acceleration is known).
//!
//! # Two agents
//!
//! Neither knows the other's acceleration, so the pair splits R: agent i
//! asks itself for Rᵢ and assumes the other's r̈ is 0, the other does the
//! same, and Rᵢ + Rⱼ = R keeps the pair's condition when both meet
//! theirs. Robotarium's decentralised certificates split it in half, and
//! so does Vigil while each can do its half. cᵢ, the agent's *capability*,
//! is the most e·r̈ᵢ its limits allow this step; when one cannot do its
//! half (stopped with no reverse, or at its lowest speed and pointed at the
//! other), the other takes what it cannot:
//!
//! ```text
//! Rᵢ = R/2 + δᵢ,   δᵢ = max(R/2 − cⱼ, min(0, cᵢ − R/2))
//! ```
//!
//! δᵢ = 0 while R/2 ≤ cᵢ and R/2 ≤ cⱼ; δⱼ = −δᵢ, so Rᵢ + Rⱼ = R; and both
//! constraints are feasible exactly when the pair's is (R ≤ cᵢ + cⱼ), where
//! a fixed half would leave the pair short. Both compute the same cᵢ, cⱼ
//! from the same states, so the split is consistent without a message.
//! Rᵢ ≤ max(R/2, R − cⱼ) bounds it from the pair's distance and speeds
//! alone, which is what lets far neighbours be passed over cheaply
//! ([`filter`](super::filter)).

use super::qp::Constraint;
use crate::geometry::Vec2;

/// The other side of a distance: where its nearest point is and how it moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Other {
    /// The point nearest the agent, m.
    pub point: Vec2,
    /// Its velocity and acceleration (zero for an obstacle), m/s and m/s².
    pub velocity: Vec2,
    pub acceleration: Vec2,
    /// The distance's curvature: true near a point (another disc, a circle
    /// obstacle, a box's corner), false along a flat face.
    pub curved: bool,
    /// Radii (and margin) to keep between the point and the agent's centre, m.
    pub clearance: f64,
    /// Another agent sharing the barrier: its capability cⱼ (m/s², see the
    /// module docs). None: the agent keeps the barrier alone.
    pub partner: Option<f64>,
}

/// The agent's state as the barrier sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Agent {
    pub position: Vec2,
    /// Over the ground, m/s: v·h_θ when it rolls, plus any slip.
    pub velocity: Vec2,
    /// v, m/s, along the heading.
    pub speed: f64,
    /// (sin θ, cos θ)
    pub heading: (f64, f64),
}

impl Agent {
    /// An agent rolling at `speed` along `heading` (sin θ, cos θ).
    #[must_use]
    pub fn rolling(position: Vec2, speed: f64, heading: (f64, f64)) -> Self {
        Self { position, velocity: speed * Vec2::new(heading.1, heading.0), speed, heading }
    }
}

/// h, ḣ and the constraint a·(ω, u) ≥ b with the whole of R (see
/// [`shared`] for a partner's split); None when the agent sits on the
/// other's nearest point (no direction to keep).
#[must_use]
pub fn constraint(agent: &Agent, other: &Other, gain: f64) -> Option<(f64, f64, Constraint)> {
    let d = agent.position - other.point;
    let rho = d.norm();
    if rho < 1e-12 {
        return None;
    }
    let e = d / rho;
    let (sin, cos) = agent.heading;
    let (heading, normal) = (Vec2::new(cos, sin), Vec2::new(-sin, cos));
    let rel_velocity = agent.velocity - other.velocity;
    let h = rho - other.clearance;
    let h_rate = e.dot(&rel_velocity);
    // ṙᵀ H ṙ: the part of ḧ from the direction e turning.
    let curvature = if other.curved { (rel_velocity.norm_squared() - h_rate * h_rate) / rho } else { 0.0 };
    let a = [agent.speed * e.dot(&normal), e.dot(&heading)];
    let b = (-curvature - 2.0 * gain * h_rate - gain * gain * h) + e.dot(&other.acceleration);
    Some((h, h_rate, Constraint { a, b }))
}

/// The agent's part of a barrier shared with a partner: b = R becomes
/// Rᵢ = R/2 + δᵢ, with `own` = cᵢ and `partner` = cⱼ (module docs).
#[must_use]
pub fn shared(c: Constraint, own: f64, partner: f64) -> Constraint {
    let half = 0.5 * c.b;
    let shift = (half - partner).max((own - half).min(0.0));
    Constraint { a: c.a, b: half + shift }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The agent under constant (ω, u), in closed form (eq. 1).
    fn agent_at(start: Agent, heading: f64, w: f64, u: f64, t: f64) -> (Vec2, f64) {
        // Fine Euler steps are enough for a central difference at h = 1e-4.
        let steps = 2000;
        let dt = t / steps as f64;
        let (mut p, mut th, mut v) = (start.position, heading, start.speed);
        for _ in 0..steps {
            let mid_th = th + 0.5 * w * dt;
            let mid_v = v + 0.5 * u * dt;
            p += dt * mid_v * Vec2::new(mid_th.cos(), mid_th.sin());
            th += w * dt;
            v += u * dt;
        }
        (p, th)
    }

    /// Kept alone, a·x − b is exactly ḧ + 2γḣ + γ²h along the
    /// motion: checked against central differences of the distance, near
    /// a moving point (curved) and along a flat face.
    #[test]
    fn the_constraint_is_the_exponential_barrier_condition() {
        let mut rng = crate::rng::Rng::new(21);
        let gain = 1.7;
        for _ in 0..300 {
            let heading = rng.uniform(-3.1, 3.1);
            let agent = Agent::rolling(
                Vec2::new(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)),
                rng.uniform(0.2, 2.0),
                heading.sin_cos(),
            );
            let (w, u) = (rng.uniform(-1.0, 1.0), rng.uniform(-2.0, 2.0));
            let curved = rng.unit() < 0.5;
            // A point moving with constant acceleration, or a fixed face (the line y = −5).
            let (p0, v0, a0) = if curved {
                (Vec2::new(4.0, 1.0), Vec2::new(rng.uniform(-1.0, 1.0), 0.5), Vec2::new(0.3, rng.uniform(-0.5, 0.5)))
            } else {
                (Vec2::new(0.0, -5.0), Vec2::zeros(), Vec2::zeros())
            };
            let distance = |t: f64| {
                let (p, _) = agent_at(agent, heading, w, u, t);
                if curved { (p - (p0 + v0 * t + 0.5 * a0 * t * t)).norm() - 0.5 } else { p.y + 5.0 - 0.5 }
            };
            let other = |t: f64| Other {
                point: if curved { p0 + v0 * t + 0.5 * a0 * t * t } else { Vec2::new(agent.position.x, -5.0) },
                velocity: if curved { v0 + a0 * t } else { Vec2::zeros() },
                acceleration: a0,
                curved,
                clearance: 0.5,
                partner: None,
            };
            let (h, h_rate, c) = constraint(&agent, &other(0.0), gain).unwrap();
            let step = 1e-3;
            let (plus, minus, now) = (distance(step), distance(-step), distance(0.0));
            let d1 = (plus - minus) / (2.0 * step);
            let d2 = (plus - 2.0 * now + minus) / (step * step);
            assert!((h - now).abs() < 1e-9, "h {h} against {now}");
            assert!((h_rate - d1).abs() < 1e-5, "ḣ {h_rate} against {d1}");
            let condition = d2 + 2.0 * gain * d1 + gain * gain * now;
            let ours = c.a[0] * w + c.a[1] * u - c.b;
            assert!((ours - condition).abs() < 1e-3, "a·x − b = {ours}, ḧ + 2γḣ + γ²h = {condition} (curved {curved})");
        }
    }
}
