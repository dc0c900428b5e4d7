//! A formation slot: where one agent sits in the leaders' frame B (§2.1).
//!
//! A slot's angle may move (a ring respacing after a failure, see
//! [`respace`](super::respace)): the slot then carries α̇ and α̈ at the
//! instant, which enter the error's rate and eq. (4)'s drift.

use super::leaders::LeaderState;
use super::path::PointState;
use crate::geometry::{Vec2, perp, unit};

/// Agent i's place in frame B: distance dᵢ = ‖bᵢ‖ from VL1 (m) and angle
/// αᵢ = ∠(\[bᵢ\]_B) from the VL1→VL2 axis (rad, counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slot {
    pub distance: f64,
    pub alpha: f64,
    /// α̇, rad/s (0 for a fixed slot).
    pub alpha_rate: f64,
    /// α̈, rad/s² (0 for a fixed slot).
    pub alpha_accel: f64,
    /// (sin α, cos α), taken once when the slot is made.
    alpha_sin_cos: (f64, f64),
}

impl Slot {
    /// A fixed slot.
    #[must_use]
    pub fn new(distance: f64, alpha: f64) -> Self {
        Self::moving(distance, alpha, 0.0, 0.0)
    }

    /// A slot whose angle moves at α̇ (rad/s), accelerating at α̈ (rad/s²).
    #[must_use]
    pub fn moving(distance: f64, alpha: f64, alpha_rate: f64, alpha_accel: f64) -> Self {
        Self { distance, alpha, alpha_rate, alpha_accel, alpha_sin_cos: alpha.sin_cos() }
    }

    /// (sin α, cos α).
    #[must_use]
    pub fn alpha_sin_cos(&self) -> (f64, f64) {
        self.alpha_sin_cos
    }

    /// The unit vector from VL1 towards the slot, e(φ_B + αᵢ), for a frame
    /// at (sin φ_B, cos φ_B): the two angles added by rotation.
    #[must_use]
    pub fn direction(&self, frame_sin_cos: (f64, f64)) -> Vec2 {
        let ((sf, cf), (sa, ca)) = (frame_sin_cos, self.alpha_sin_cos);
        Vec2::new(cf * ca - sf * sa, sf * ca + cf * sa)
    }

    /// Whether the angle moves now.
    #[must_use]
    pub fn is_moving(&self) -> bool {
        self.alpha_rate != 0.0 || self.alpha_accel != 0.0
    }

    /// The slot's offset from VL1 in the inertial frame, for a frame at angle φ.
    #[must_use]
    pub fn offset(&self, frame_angle: f64) -> Vec2 {
        self.distance * unit(frame_angle + self.alpha)
    }

    /// Where an agent with zero error is: r* = r_v1 + dᵢ·e(φ_B + αᵢ), with
    /// its velocity and acceleration (the slot turning at φ̇_B + α̇ᵢ,
    /// accelerating at φ̈_B + α̈ᵢ).
    #[must_use]
    pub fn point(&self, leaders: &LeaderState) -> PointState {
        let (rate, accel) = if self.is_moving() {
            (leaders.frame_rate() + self.alpha_rate, leaders.frame_accel() + self.alpha_accel)
        } else {
            (leaders.frame_rate(), leaders.frame_accel())
        };
        let radial = self.direction(leaders.frame_sin_cos());
        let tangent = perp(radial);
        let (d, first) = (self.distance, &leaders.first);
        let velocity = first.velocity + d * rate * tangent;
        PointState {
            position: first.position + d * radial,
            velocity,
            acceleration: first.acceleration + d * (accel * tangent - rate * rate * radial),
            heading: velocity.y.atan2(velocity.x),
        }
    }
}
