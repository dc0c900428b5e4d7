//! A formation slot: where one agent sits in the leaders' frame B (§2.1).

use super::leaders::LeaderState;
use super::path::PointState;
use crate::geometry::{Vec2, perp, unit};

/// Agent i's place in frame B: distance dᵢ = ‖bᵢ‖ from VL1 (m) and angle
/// αᵢ = ∠(\[bᵢ\]_B) from the VL1→VL2 axis (rad, counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slot {
    pub distance: f64,
    pub alpha: f64,
}

impl Slot {
    #[must_use]
    pub fn new(distance: f64, alpha: f64) -> Self {
        Self { distance, alpha }
    }

    /// The slot's offset from VL1 in the inertial frame, for a frame at angle φ.
    #[must_use]
    pub fn offset(&self, frame_angle: f64) -> Vec2 {
        self.distance * unit(frame_angle + self.alpha)
    }

    /// Where an agent with zero error is: r* = r_v1 + dᵢ·e(φ_B + αᵢ), with
    /// its velocity and acceleration (the frame turning at φ̇_B, φ̈_B).
    #[must_use]
    pub fn point(&self, leaders: &LeaderState) -> PointState {
        let (rate, accel) = (leaders.frame_rate(), leaders.frame_accel());
        let radial = unit(leaders.frame_angle() + self.alpha);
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
