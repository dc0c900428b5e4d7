//! One agent's state in the paper's model (eq. 1): z = (x, y, θ, v).

use crate::geometry::{Vec2, unit};

/// Eq. (1): position (m), heading θ (rad) and forward speed v (m/s, signed:
/// negative drives backwards).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AgentState {
    pub x: f64,
    pub y: f64,
    pub heading: f64,
    pub speed: f64,
}

impl AgentState {
    #[must_use]
    pub fn new(x: f64, y: f64, heading: f64, speed: f64) -> Self {
        Self { x, y, heading, speed }
    }

    /// r = h(z) = (x, y).
    #[must_use]
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// ṙ = v·(cos θ, sin θ).
    #[must_use]
    pub fn velocity(&self) -> Vec2 {
        self.speed * unit(self.heading)
    }
}

/// The controls of eq. (1): turn rate ω (rad/s) and forward acceleration u (m/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    pub turn_rate: f64,
    pub accel: f64,
}
