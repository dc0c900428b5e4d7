//! The tyre: the one horizontal force through which the ground drives,
//! turns and holds a wheeled robot, and its friction circle.
//!
//! # The force a rolling step needs
//!
//! A rolling unicycle's velocity stays along its heading: V = v·h(θ). Over
//! one step the rate loop turns the body from h₀ to h₁ (see
//! [`RateLoop`](crate::sim::rate_loop::RateLoop)) and the drive asks for
//! v₁ = v₀ + u·dt, v₀ = V₀·h₀. The ground must then deliver
//!
//! ```text
//! D = m·(v₁·h₁ − V₀)
//!   = m·u·dt·h₀            drive
//!   + m·v₁·(h₁ − h₀)       centripetal: turns the velocity with the body (≈ m·v·ω·dt along n)
//!   − m·(V₀·n₀)·n₀         removes any lateral (slip) velocity
//! ```
//!
//! applied as the constant force D/dt over the step, before the engine
//! steps, so the solver sees it alongside the contacts.
//!
//! # Grip
//!
//! - [`NoSlip::Ideal`]: D as is: infinite grip (the plant also keeps
//!   contacts from moving the body sideways, see `sim::physics`).
//! - [`NoSlip::Friction`]: the friction circle. The tyre's whole horizontal
//!   force, drive and lateral together, is at most μ·m·g. D is the impulse
//!   that brings the contact patch to rest relative to a wheel rolling at
//!   v₁ along h₁; when it needs more than μ·m·g·dt the patch slides, and
//!   Coulomb friction acts against the sliding, at μ·m·g along D. The
//!   part of the drive the circle does not carry spins the wheel instead of
//!   pushing the body. (This is the combined-slip friction circle with the
//!   force along the slip direction: a wheel asked to brake or accelerate
//!   hard in a turn loses lateral grip in proportion, as a real one does.)
//! - Force and yaw moment share the grip. A unicycle's patch carries both
//!   on one ellipse, the ellipsoidal limit surface of planar sliding with
//!   dry friction (Goyal, Ruina & Papadopoulos, "Planar sliding with dry
//!   friction, Part 1: limit surface and moment function", *Wear* 143,
//!   1991; its ellipsoid approximation as in Howe & Cutkosky, "Practical
//!   force-motion models for sliding manipulation", *IJRR* 15(6), 1996):
//!
//!   ```text
//!   (|D|/(μ·m·g·dt))² + (M/(μ·m·g·ℓ))² ≤ 1,    M = I·Δω/dt
//!   ```
//!
//!   with ℓ the patch's effective lever ([`yaw_grip`] is the moment's bound
//!   over I). The turn is served first (the rate loop keeps M within its
//!   bound), and D is cut to the circle of radius μ·m·g·dt·√(1 − (M/M_max)²)
//!   that it leaves. A differential drive's two wheels each have their own
//!   circle instead (`actuation::wheel_scale`). Without a law that knows
//!   its grip the shared budget starves the paper's law on ice (skid.toml:
//!   coverage_settled 0.50); with `[controller] grip = "aware"` (the
//!   default with friction, `formation::grip`) the law asks only for what
//!   the ellipse gives.
//!
//! The body's velocity after the step is V₁ = V₀ + D/m with D scaled by
//! c ∈ [0, 1]: a point between V₀ and v₁·h₁, so without contacts
//! |V₁| ≤ max(|V₀|, |v₁|) and no agent ever goes faster over the ground
//! than its drive alone could take it (|v₁| is within the speed window or
//! below |v₀| ≤ |V₀|).

use crate::geometry::Vec2;

pub use crate::sim::constants::GRAVITY;

pub use crate::world::NoSlip;

/// What the tyre delivers over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreImpulse {
    /// N·s, in world axes.
    pub impulse: Vec2,
    /// The friction circle cut it (the patch slid or the wheel spun).
    pub on_circle: bool,
}

/// The tyre impulse for one step (see the module docs): from velocity V₀
/// (m/s) to rolling at `speed_next` (m/s) along the unit `heading_next`,
/// with the step's turn using the fraction `yaw_used` (0–1) of the
/// patch's yaw moment bound.
#[must_use]
pub fn tyre_impulse(
    mode: NoSlip,
    mass: f64,
    velocity: Vec2,
    (heading_next, speed_next): (Vec2, f64),
    yaw_used: f64,
    dt: f64,
) -> TyreImpulse {
    let wanted = mass * (speed_next * heading_next - velocity);
    match mode {
        NoSlip::Ideal => TyreImpulse { impulse: wanted, on_circle: false },
        NoSlip::Friction { mu } => {
            let yaw = yaw_used.min(1.0);
            let grip = mu * mass * GRAVITY * dt * (1.0 - yaw * yaw).sqrt();
            let size = wanted.norm();
            if size > grip {
                TyreImpulse { impulse: wanted * (grip / size), on_circle: true }
            } else {
                TyreImpulse { impulse: wanted, on_circle: false }
            }
        }
    }
}

/// The largest yaw acceleration (rad/s²) the tyres can give a body of
/// `mass` (kg) and yaw inertia `inertia` (kg·m²): μ·m·g·ℓ/I, the grip
/// acting at the effective lever `lever` (m) from the body's centre.
#[must_use]
pub fn yaw_grip(mode: NoSlip, mass: f64, inertia: f64, lever: f64) -> f64 {
    match mode {
        NoSlip::Ideal => f64::INFINITY,
        NoSlip::Friction { mu } => mu * mass * GRAVITY * lever / inertia,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_circle_bounds_drive_and_lateral_together() {
        let (m, dt) = (2.0, 0.01);
        let mode = NoSlip::Friction { mu: 0.5 };
        // Asked for 20 m/s² straight ahead from rest: the wheel spins, the body gets μg.
        let t = tyre_impulse(mode, m, Vec2::zeros(), (Vec2::new(1.0, 0.0), 0.2), 0.0, dt);
        assert!(t.on_circle);
        assert!((t.impulse.norm() - 0.5 * m * GRAVITY * dt).abs() < 1e-15);
        assert!(t.impulse.y == 0.0 && t.impulse.x > 0.0);
        // Within grip, exactly the rolling impulse.
        let v0 = Vec2::new(1.0, 0.01);
        let h1 = Vec2::new(0.01f64.cos(), 0.01f64.sin());
        let t = tyre_impulse(mode, m, v0, (h1, 1.01), 0.0, dt);
        assert!(!t.on_circle);
        assert!((v0 + t.impulse / m - 1.01 * h1).norm() < 1e-15);
        // Ideal grip is never cut.
        let t = tyre_impulse(NoSlip::Ideal, m, Vec2::new(0.0, 5.0), (Vec2::new(1.0, 0.0), 3.0), 0.0, dt);
        assert!(!t.on_circle && (t.impulse - m * Vec2::new(3.0, -5.0)).norm() < 1e-15);
    }

    #[test]
    fn a_turn_leaves_the_force_the_rest_of_the_ellipse() {
        let (m, dt) = (1.0, 0.01);
        let mode = NoSlip::Friction { mu: 0.1 };
        for yaw in [0.0, 0.3, 0.6, 0.8, 1.0] {
            // Far beyond the grip: the impulse sits on the ellipse's section.
            let t = tyre_impulse(mode, m, Vec2::zeros(), (Vec2::new(1.0, 0.0), 5.0), yaw, dt);
            let force = t.impulse.norm() / (0.1 * m * GRAVITY * dt);
            assert!((force * force + yaw * yaw - 1.0).abs() < 1e-12, "yaw {yaw}: force {force}");
        }
    }

    #[test]
    fn the_speed_after_a_cut_step_lies_between_before_and_wanted() {
        let mode = NoSlip::Friction { mu: 0.1 };
        let v0 = Vec2::new(0.5, 1.5);
        for k in 0..64 {
            let a = f64::from(k) * std::f64::consts::TAU / 64.0;
            let t = tyre_impulse(mode, 1.0, v0, (Vec2::new(a.cos(), a.sin()), 1.2), 0.0, 0.05);
            let v1 = v0 + t.impulse;
            assert!(v1.norm() <= v0.norm().max(1.2) + 1e-15);
        }
    }
}
