//! A formation slot: where one agent sits in the leaders' frame B (§2.1).

use crate::geometry::{Vec2, unit};

/// Agent i's place in frame B: distance dᵢ = ‖bᵢ‖ from VL1 (m) and angle
/// αᵢ = ∠([bᵢ]_B) from the VL1→VL2 axis (rad, counter-clockwise).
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
}
