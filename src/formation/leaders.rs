//! The two virtual leaders that define the formation's frame B (§2.1).
//!
//! VL1 follows a [`Path`]; VL2 sits at distance b1 from it in the direction
//! φ(t) = φ₀ + φ̇·t, so the frame spins at φ̇:
//!
//! ```text
//! r_v2 = r_v1 + b1·(cos φ, sin φ)
//! ṙ_v2 = ṙ_v1 + b1·φ̇·(−sin φ, cos φ)
//! r̈_v2 = r̈_v1 − b1·φ̇²·(cos φ, sin φ)
//! ```
//!
//! For surveillance VL1 rides on the target (its path is the target's
//! track) and agents ring it.

use super::path::{Path, PointState};
use crate::geometry::{UndefinedAngle, angle_of, cross, perp, unit, wrap_angle};

/// Both leaders at one instant: what the law of every agent reads.
///
/// Besides the two points it carries the frame's direction
/// ∠(r_v2 − r_v1) and its first two time derivatives, computed once per
/// instant rather than once per agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeaderState {
    /// VL1, the origin of the formation frame.
    pub first: PointState,
    /// VL2, on the frame's x axis.
    pub second: PointState,
    frame_angle: f64,
    /// (sin, cos) of `frame_angle`.
    frame_sin_cos: (f64, f64),
    frame_rate: f64,
    frame_accel: f64,
}

impl LeaderState {
    /// Builds the state from the two leaders' points, differentiating
    /// ∠(r_v2 − r_v1) along their motion; fails if they coincide.
    pub fn from_points(first: PointState, second: PointState) -> Result<Self, UndefinedAngle> {
        let rel = second.position - first.position;
        let rel_vel = second.velocity - first.velocity;
        let rel_acc = second.acceleration - first.acceleration;
        let angle = angle_of(rel)?;
        let range_sq = rel.norm_squared();
        // d/dt ∠ = (x̃ỹ' − ỹx̃')/(x̃² + ỹ²) = N/R
        let n = cross(rel, rel_vel);
        let rate = n / range_sq;
        // d²/dt² ∠ = N'/R − N·R'/R², with N' = x̃ỹ'' − ỹx̃'' and R' = 2 r̃·r̃'
        let accel = cross(rel, rel_acc) / range_sq - n * 2.0 * rel.dot(&rel_vel) / (range_sq * range_sq);
        let range = range_sq.sqrt();
        let frame_sin_cos = (rel.y / range, rel.x / range);
        Ok(Self { first, second, frame_angle: angle, frame_sin_cos, frame_rate: rate, frame_accel: accel })
    }

    /// ∠(r_v2 − r_v1), rad, in (−π, π].
    #[must_use]
    pub fn frame_angle(&self) -> f64 {
        self.frame_angle
    }

    /// (sin, cos) of ∠(r_v2 − r_v1): the frame's x axis.
    #[must_use]
    pub fn frame_sin_cos(&self) -> (f64, f64) {
        self.frame_sin_cos
    }

    /// d/dt ∠(r_v2 − r_v1), rad/s.
    #[must_use]
    pub fn frame_rate(&self) -> f64 {
        self.frame_rate
    }

    /// d²/dt² ∠(r_v2 − r_v1), rad/s².
    #[must_use]
    pub fn frame_accel(&self) -> f64 {
        self.frame_accel
    }
}

/// How the two virtual leaders move.
#[derive(Debug, Clone, PartialEq)]
pub struct Leaders {
    /// VL1's path.
    pub path: Path,
    /// |r_v2 − r_v1|, m.
    pub b1: f64,
    /// φ at t = 0, rad.
    pub phase: f64,
    /// φ̇, rad/s, counter-clockwise positive.
    pub spin: f64,
}

impl Leaders {
    /// Leader state at time `t` (s), all analytic.
    #[must_use]
    pub fn at(&self, t: f64) -> LeaderState {
        self.around(self.path.at(t), t)
    }

    /// Leader state at time `t` (s) with VL1 at `first` instead of on its
    /// path: the frame around an estimate of the target.
    #[must_use]
    pub fn around(&self, first: PointState, t: f64) -> LeaderState {
        let phi = self.frame_angle(t);
        let axis = unit(phi);
        let velocity = first.velocity + self.b1 * self.spin * perp(axis);
        let second = PointState {
            position: first.position + self.b1 * axis,
            velocity,
            acceleration: first.acceleration - self.b1 * self.spin * self.spin * axis,
            heading: velocity.y.atan2(velocity.x),
        };
        // The frame's direction is φ itself: exact, and defined even for b1 = 0.
        LeaderState {
            first,
            second,
            frame_angle: wrap_angle(phi),
            frame_sin_cos: (axis.y, axis.x),
            frame_rate: self.spin,
            frame_accel: 0.0,
        }
    }

    /// φ(t), rad (not wrapped).
    #[must_use]
    pub fn frame_angle(&self, t: f64) -> f64 {
        self.phase + self.spin * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    #[test]
    fn second_leader_derivatives_match_finite_differences() {
        let leaders = Leaders {
            path: Path::Circle { center: Vec2::new(1.0, 2.0), radius: 6.0, speed: 1.5, phase: 0.2 },
            b1: 2.0,
            phase: 0.7,
            spin: 0.3,
        };
        let h = 1e-4;
        for t in [0.0, 1.0, 7.5, 30.0] {
            let s = leaders.at(t);
            let (p, m) = (leaders.at(t + h), leaders.at(t - h));
            let v = (p.second.position - m.second.position) / (2.0 * h);
            let a = (p.second.velocity - m.second.velocity) / (2.0 * h);
            assert!((v - s.second.velocity).norm() < 1e-7);
            assert!((a - s.second.acceleration).norm() < 1e-7);
            assert!(((s.second.position - s.first.position).norm() - 2.0).abs() < 1e-12);
            // The analytic frame agrees with the one differentiated from the points.
            let general = LeaderState::from_points(s.first, s.second).unwrap();
            assert!((general.frame_angle() - s.frame_angle()).abs() < 1e-12);
            assert!((general.frame_rate() - s.frame_rate()).abs() < 1e-12);
            assert!((general.frame_accel() - s.frame_accel()).abs() < 1e-12);
        }
    }
}
