//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod cli;
pub mod mutate;
pub mod poses;
pub mod tyre;

use vigil::formation::{AgentState, Leaders, Maneuver, Path, UnicycleTrack};
use vigil::geometry::Vec2;
use vigil::rng::Rng;

/// Eq. (1) solved in closed form for constant (ω, u) over τ (either sign).
pub fn exact_unicycle(z: AgentState, turn_rate: f64, accel: f64, tau: f64) -> AgentState {
    let (w, u) = (turn_rate, accel);
    let theta = z.heading + w * tau;
    let v = z.speed + u * tau;
    let (dx, dy) = if w == 0.0 {
        let s = z.speed * tau + 0.5 * u * tau * tau;
        (s * z.heading.cos(), s * z.heading.sin())
    } else {
        // ∫(v₀+us)cos(θ₀+ωs) ds = (v₀+us) sin(θ₀+ωs)/ω + u cos(θ₀+ωs)/ω²
        // ∫(v₀+us)sin(θ₀+ωs) ds = −(v₀+us) cos(θ₀+ωs)/ω + u sin(θ₀+ωs)/ω²
        let fx = |s: f64, th: f64| (z.speed + u * s) * th.sin() / w + u * th.cos() / (w * w);
        let fy = |s: f64, th: f64| -(z.speed + u * s) * th.cos() / w + u * th.sin() / (w * w);
        (fx(tau, theta) - fx(0.0, z.heading), fy(tau, theta) - fy(0.0, z.heading))
    };
    AgentState::new(z.x + dx, z.y + dy, theta, v)
}

/// Leaders of a random kind (line, circle or unicycle track with a
/// maneuver), random frame length, phase and spin.
pub fn random_leaders(rng: &mut Rng) -> Leaders {
    let path = match rng.next_u64() % 3 {
        0 => Path::Line {
            start: Vec2::new(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)),
            velocity: Vec2::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)),
        },
        1 => Path::Circle {
            center: Vec2::new(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)),
            radius: rng.uniform(2.0, 20.0),
            speed: rng.uniform(-2.0, 2.0),
            phase: rng.uniform(-3.0, 3.0),
        },
        _ => Path::Unicycle(UnicycleTrack::new(
            Vec2::new(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)),
            rng.uniform(-3.0, 3.0),
            rng.uniform(0.5, 2.0),
            rng.uniform(-0.5, 0.5),
            &[Maneuver { at: 50.0, speed: rng.uniform(0.5, 2.0), turn_rate: rng.uniform(-0.5, 0.5) }],
        )),
    };
    Leaders { path, b1: rng.uniform(0.5, 3.0), phase: rng.uniform(-3.0, 3.0), spin: rng.uniform(-0.6, 0.6) }
}
