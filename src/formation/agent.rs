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

/// z with the heading carried as its unit vector h = (cos θ, sin θ), not as
/// θ: what the law reads. A rigid body's rotation gives h directly, so the
/// physics plant never needs θ to plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingVectorState {
    pub position: Vec2,
    /// v, m/s.
    pub speed: f64,
    /// (sin θ, cos θ)
    pub sin_cos: (f64, f64),
}

impl HeadingVectorState {
    /// θ, rad, in (−π, π].
    #[must_use]
    pub fn heading(&self) -> f64 {
        self.sin_cos.0.atan2(self.sin_cos.1)
    }
}

impl From<&AgentState> for HeadingVectorState {
    #[inline]
    fn from(z: &AgentState) -> Self {
        Self { position: z.position(), speed: z.speed, sin_cos: z.heading.sin_cos() }
    }
}
