//! The lateral no-slip constraint of a wheeled robot, as an impulse.
//!
//! # How it works
//!
//! A rolling unicycle's velocity stays along its heading: V = v·h(θ).
//! Over one step with the body turning at ω and the drive giving u, the
//! constraint must deliver whatever impulse takes the velocity from V₀ to
//! the rolling velocity at the step's end, beyond what the drive gives:
//!
//! ```text
//! J = m·[(v₀ + u·dt)·h(θ₀ + ω·dt) − V₀] − m·u·dt·h(θ₀),   v₀ = V₀·h(θ₀)
//!   = m·(v₀ + u·dt)·(h₁ − h₀) − m·(V₀·n₀)·n₀
//! ```
//!
//! the centripetal part (turning the velocity with the body, ≈ m·v·ω·dt
//! along the left normal n) plus the removal of any lateral velocity. It is
//! applied as the constant force J/dt together with the drive, before the
//! engine steps, so the engine's solver sees it alongside the contacts.
//!
//! - `Ideal`: J as is. After the step the velocity is also projected onto
//!   the new heading (V ← (V·h)h), which takes whatever the contacts added
//!   sideways and leaves the lateral speed at round-off: the constraint's
//!   infinite grip. The projection changes only the velocity, never the
//!   pose.
//! - `Friction { mu }`: a tyre's grip is bounded, |J| ≤ μ·m·g·dt with
//!   g = 9.81 m/s². An agent asked to turn harder than μg/v allows, or
//!   pushed sideways by a contact, skids, and rolls again once grip
//!   suffices.
//!
//! (Applying only the slip removal, −m(V₀·n₀)n₀, lets the velocity lag the
//! heading by ω·dt within every step: a lateral speed of v·ω·dt and a
//! position error of order v·dt. The centripetal term removes both.)

use crate::geometry::Vec2;

/// Standard gravity, m/s², for the friction bound μ·m·g.
pub const GRAVITY: f64 = 9.81;

pub use crate::world::NoSlip;

/// The constraint impulse (N·s) for one step (see the module docs), and
/// whether the friction bound cut it.
///
/// `headings` are the unit vectors (h₀, h₁) at the step's start and end,
/// `velocity` is V₀ and `accel` the drive's u.
#[must_use]
pub fn constraint_impulse(
    mode: NoSlip,
    mass: f64,
    velocity: Vec2,
    (heading_now, heading_next): (Vec2, Vec2),
    accel: f64,
    dt: f64,
) -> (Vec2, bool) {
    let speed_next = velocity.dot(&heading_now) + accel * dt;
    // J = m·(v₁ h₁ − V₀) − m·u·dt·h₀
    let j = mass * (speed_next * heading_next - velocity - accel * dt * heading_now);
    match mode {
        NoSlip::Ideal => (j, false),
        NoSlip::Friction { mu } => {
            let grip = mu * mass * GRAVITY * dt;
            let size = j.norm();
            if size > grip { (j * (grip / size), true) } else { (j, false) }
        }
    }
}
