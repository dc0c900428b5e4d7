//! An evading target (`[target] behaviour = "evade"`): a unicycle at
//! constant speed V whose turn rate it picks itself, at most ω_max, to run
//! from the robots and stay in its arena.
//!
//! Each decision, from its position p and heading θ:
//!
//! 1. **Arena.** With R = V/ω_max its tightest turning radius, a target
//!    within 2R of a wall and heading out of the arena turns at full rate
//!    towards the arena's centre. Heading straight at a wall from 2R
//!    away, the tightest half turn carries it R further: it never leaves
//!    (tested over seeds and arenas).
//! 2. **Evasion.** Otherwise, the nearest robot within `evade_range`: the
//!    target wants the heading straight away from it.
//! 3. **Wander.** With no robot that near, it wants its own heading plus a
//!    wander angle that the caller draws as a seeded random walk.
//!
//! The turn rate is ω = clamp(k · wrap(wanted − θ), ±ω_max) with k =
//! ω_max / 30°: full rate beyond 30° off. Pure: no engine, no I/O.

use crate::geometry::{Vec2, angle_of, wrap_angle};

/// The evader's rules and bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evasion {
    /// m/s
    pub speed: f64,
    /// rad/s, > 0
    pub turn_rate_max: f64,
    /// Robots nearer than this (m) are run from.
    pub range: f64,
    /// The arena's corners (min, max), m.
    pub arena: (Vec2, Vec2),
    /// σ of the wander angle's random walk, rad/√s.
    pub wander: f64,
}

/// Heading error (rad) beyond which the evader turns at full rate.
const FULL_RATE_ERROR: f64 = std::f64::consts::PI / 6.0;

impl Evasion {
    /// The tightest turning radius, m.
    #[must_use]
    pub fn turning_radius(&self) -> f64 {
        self.speed / self.turn_rate_max
    }

    /// The turn rate (rad/s) at `position` with `heading` (rad), among
    /// robots at `robots`, wandering by `wander` (rad) when none is near.
    #[must_use]
    pub fn turn_rate(&self, position: Vec2, heading: f64, robots: impl Iterator<Item = Vec2>, wander: f64) -> f64 {
        let (low, high) = self.arena;
        let margin = 2.0 * self.turning_radius();
        let centre = 0.5 * (low + high);
        // (Heading along a wall, to round-off, is not heading out.)
        let out = crate::geometry::unit(heading);
        let along = 1e-9;
        let near_wall = (position.x - low.x < margin && out.x < -along)
            || (high.x - position.x < margin && out.x > along)
            || (position.y - low.y < margin && out.y < -along)
            || (high.y - position.y < margin && out.y > along);
        let wanted = if near_wall {
            // Full rate towards the centre (the side it lies on).
            let to_centre = angle_of(centre - position).unwrap_or(heading);
            let turn = wrap_angle(to_centre - heading);
            return if turn >= 0.0 { self.turn_rate_max } else { -self.turn_rate_max };
        } else {
            let nearest = robots
                .map(|r| (r, (r - position).norm_squared()))
                .filter(|&(_, d2)| d2 < self.range * self.range)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match nearest {
                Some((robot, _)) => angle_of(position - robot).unwrap_or(heading),
                None => heading + wander,
            }
        };
        let gain = self.turn_rate_max / FULL_RATE_ERROR;
        (gain * wrap_angle(wanted - heading)).clamp(-self.turn_rate_max, self.turn_rate_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evasion() -> Evasion {
        Evasion {
            speed: 1.0,
            turn_rate_max: 0.5,
            range: 6.0,
            arena: (Vec2::new(-20.0, -20.0), Vec2::new(20.0, 20.0)),
            wander: 0.0,
        }
    }

    #[test]
    fn it_turns_away_from_the_nearest_robot_in_range() {
        let e = evasion();
        // A robot ahead-left: turn right (away), at full rate (it is ~135° off).
        let w = e.turn_rate(Vec2::zeros(), 0.0, [Vec2::new(2.0, 2.0), Vec2::new(-5.9, 9.0)].into_iter(), 0.0);
        assert_eq!(w, -0.5);
        // A robot straight behind: already running from it.
        assert_eq!(e.turn_rate(Vec2::zeros(), 0.0, std::iter::once(Vec2::new(-3.0, 0.0)), 0.0), 0.0);
        // Out of range: wander (here 10° left: a third of full rate).
        let w = e.turn_rate(Vec2::zeros(), 0.0, std::iter::once(Vec2::new(7.0, 0.0)), 10f64.to_radians());
        assert!((w - 0.5 / 3.0).abs() < 1e-12, "{w}");
    }

    #[test]
    fn near_a_wall_heading_out_it_turns_back_whatever_chases_it() {
        let e = evasion();
        // 3 m from the east wall (2R = 4 m), heading east, chased from the west.
        let w = e.turn_rate(Vec2::new(17.0, 1.0), 0.0, std::iter::once(Vec2::new(15.0, 1.0)), 0.0);
        assert_eq!(w, -0.5, "towards the centre, south of east");
        // Heading along the wall: not out of the arena, so it runs.
        let w =
            e.turn_rate(Vec2::new(17.0, 1.0), std::f64::consts::FRAC_PI_2, std::iter::once(Vec2::new(17.0, -1.0)), 0.0);
        assert_eq!(w, 0.0);
    }
}
