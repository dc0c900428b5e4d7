//! The built-in go-to-goal law for a unicycle (`[navigation] law = "goal"`).
//!
//! With e = g − r the way to the goal, ρ = ‖e‖ and β = wrap(∠e − θ) its
//! bearing off the heading:
//!
//! ```text
//! ω  = k_β·β
//! v* = min(V_max, k_ρ·(ρ − ρ_h), √(2·a_b·(ρ − ρ_h))) · max(cos β, c_roll)     (0 within ρ_h)
//! u  = k_v·(v* − v)
//! ```
//!
//! - It **keeps rolling while it turns**: the speed asked falls with the
//!   bearing but not below c_roll of the approach speed, so a goal behind
//!   is reached by a U-turn, never by stopping to spin in place.
//! - It **slows on arrival**: v* ≤ √(2·a_b·(ρ − ρ_h)), the speed from which
//!   braking at a_b stops it at ρ_h from the goal.
//! - It **holds at the goal**: within ρ_h it asks for v* = 0 and ω = 0 and
//!   stays stopped (a unicycle cannot park exactly on a point: ρ_h is half
//!   the arrival tolerance).
//!
//! The limits (ω_max, u_max, the speed window) clamp it as any command.

use crate::formation::{Command, LawCase, Saturation};
use crate::geometry::{Vec2, wrap_angle};

/// The go-to-goal law's gains and bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalLaw {
    /// k_β, 1/s.
    pub heading_gain: f64,
    /// k_ρ, 1/s: the approach speed per metre to go.
    pub approach_gain: f64,
    /// k_v, 1/s: how fast the speed follows v*.
    pub speed_gain: f64,
    /// V_max, m/s.
    pub speed_max: f64,
    /// a_b, m/s²: the deceleration the arrival is planned with.
    pub brake: f64,
    /// ρ_h, m: within it the agent holds.
    pub hold_radius: f64,
    /// c_roll: the least fraction of the approach speed kept while turning.
    pub roll: f64,
}

impl GoalLaw {
    /// The law for agents of `speed_max` (m/s) and `accel_max` (m/s²),
    /// arriving within `tolerance` (m): arrivals planned at half of
    /// accel_max, held within half the tolerance.
    #[must_use]
    pub fn new(speed_max: f64, accel_max: f64, tolerance: f64) -> Self {
        Self {
            heading_gain: 3.0,
            approach_gain: 1.0,
            speed_gain: 2.0,
            speed_max,
            brake: 0.5 * accel_max.min(1e6),
            hold_radius: 0.5 * tolerance,
            roll: 0.3,
        }
    }

    /// The command for an agent at `position` heading (sin θ, cos θ) =
    /// `sin_cos` at `speed` (m/s), to `goal`.
    #[must_use]
    pub fn command(&self, position: Vec2, sin_cos: (f64, f64), speed: f64, goal: Vec2) -> Command {
        let way = goal - position;
        let to_go = way.norm() - self.hold_radius;
        let (sin, cos) = sin_cos;
        if to_go <= 0.0 {
            return Command {
                turn_rate: 0.0,
                accel: -self.speed_gain * speed,
                case: LawCase::Regular,
                saturation: Saturation::NONE,
            };
        }
        // β from the way in the body's axes: (e·h, h × e).
        let bearing = wrap_angle((cos * way.y - sin * way.x).atan2(cos * way.x + sin * way.y));
        let approach = self.speed_max.min(self.approach_gain * to_go).min((2.0 * self.brake * to_go).sqrt());
        let wanted = approach * bearing.cos().max(self.roll);
        Command {
            turn_rate: self.heading_gain * bearing,
            accel: self.speed_gain * (wanted - speed),
            case: LawCase::Regular,
            saturation: Saturation::NONE,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAW: GoalLaw = GoalLaw {
        heading_gain: 3.0,
        approach_gain: 1.0,
        speed_gain: 2.0,
        speed_max: 1.0,
        brake: 1.0,
        hold_radius: 0.15,
        roll: 0.3,
    };

    /// A unicycle under the law, integrated exactly enough (dt 1 ms).
    fn drive(mut p: Vec2, mut theta: f64, goal: Vec2, seconds: f64) -> (Vec2, f64, f64, f64) {
        let (mut v, dt, mut path) = (0.0_f64, 1e-3, 0.0);
        for _ in 0..(seconds / dt) as usize {
            let c = LAW.command(p, theta.sin_cos(), v, goal);
            let (w, u) = (c.turn_rate.clamp(-3.0, 3.0), c.accel.clamp(-2.0, 2.0));
            let step = v * dt * Vec2::new(theta.cos(), theta.sin());
            path += step.norm();
            p += step;
            theta += w * dt;
            v = (v + u * dt).max(0.0);
        }
        (p, theta, v, path)
    }

    #[test]
    fn it_reaches_and_holds_a_goal_ahead_and_behind() {
        let goal = Vec2::new(5.0, 2.0);
        for theta in [0.0, 1.5, 3.1, -2.0] {
            let (p, _, v, path) = drive(Vec2::zeros(), theta, goal, 30.0);
            let miss = (p - goal).norm();
            assert!(miss <= 0.15 + 1e-3 && v < 1e-6, "from θ = {theta}: {miss} m off at {v} m/s");
            // Rolling through the turn: the path is not much longer than the line.
            assert!(path < 1.4 * goal.norm(), "from θ = {theta}: path {path} m");
        }
    }

    #[test]
    fn it_never_spins_in_place_and_slows_on_arrival() {
        // Goal straight behind: the speed asked stays ≥ c_roll of the approach.
        let c = LAW.command(Vec2::zeros(), (0.0, 1.0), 0.0, Vec2::new(-5.0, 1e-9));
        assert!(c.accel > 0.0 && c.turn_rate.abs() > 1.0);
        // Near the goal the speed asked is the one braking at a_b stops from.
        let c = LAW.command(Vec2::zeros(), (0.0, 1.0), 0.0, Vec2::new(0.15 + 0.02, 0.0));
        assert!((c.accel - 2.0 * (2.0 * 1.0 * 0.02f64).sqrt().min(0.02)).abs() < 1e-12, "{c:?}");
    }
}
