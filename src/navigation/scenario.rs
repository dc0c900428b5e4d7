//! Generated navigation tasks (`[scenario]`) and seeded start jitter
//! (`[initial] jitter`).
//!
//! - **antipodal**: N agents evenly on a circle of radius R about the
//!   origin, agent k at angle 2πk/N, each to the opposite point, heading
//!   for it: every path crosses the centre at once, the standard crowd test
//!   (exactly symmetric without jitter).
//! - **crossing**: two groups crossing at right angles: ⌈N/2⌉ agents on the
//!   line x = −W/2, spread evenly over |y| ≤ W/4, each to x = +W/2 at its
//!   own y; the other ⌊N/2⌋ on y = −W/2 over |x| ≤ W/4, each to y = +W/2.

use std::f64::consts::{FRAC_PI_2, TAU};

use crate::geometry::{Vec2, wrap_angle};
use crate::rng::Rng;

/// One agent's start (position, heading rad) and goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    pub position: Vec2,
    pub heading: f64,
    pub goal: Vec2,
}

/// The antipodal swap of `agents` on a circle of `radius` (m).
#[must_use]
pub fn antipodal(agents: usize, radius: f64) -> Vec<Start> {
    (0..agents)
        .map(|k| {
            let angle = TAU * k as f64 / agents as f64;
            let position = radius * Vec2::new(angle.cos(), angle.sin());
            Start { position, heading: wrap_angle(angle + std::f64::consts::PI), goal: -position }
        })
        .collect()
}

/// Two groups of `agents` in all crossing a square of side `width` (m).
#[must_use]
pub fn crossing(agents: usize, width: f64) -> Vec<Start> {
    let first = agents.div_ceil(2);
    let spread =
        |k: usize, n: usize| if n <= 1 { 0.0 } else { -0.25 * width + 0.5 * width * k as f64 / (n - 1) as f64 };
    let half = 0.5 * width;
    let mut out: Vec<Start> = (0..first)
        .map(|k| {
            let y = spread(k, first);
            Start { position: Vec2::new(-half, y), heading: 0.0, goal: Vec2::new(half, y) }
        })
        .collect();
    let second = agents - first;
    out.extend((0..second).map(|k| {
        let x = spread(k, second);
        Start { position: Vec2::new(x, -half), heading: FRAC_PI_2, goal: Vec2::new(x, half) }
    }));
    out
}

/// `starts` perturbed by Gaussian σ `position` (m, each axis) and
/// `heading` (rad), from `seed`: agent k's draws depend on the seed and k
/// only. Goals are not moved.
#[must_use]
pub fn jitter(starts: &[Start], position: f64, heading: f64, seed: u64) -> Vec<Start> {
    starts
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let mut rng = Rng::new(seed ^ 0x6A17_7E12_0000_0000 ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
            let (dx, dy, dh) = (rng.normal(), rng.normal(), rng.normal());
            Start {
                position: s.position + position * Vec2::new(dx, dy),
                heading: wrap_angle(s.heading + heading * dh),
                ..*s
            }
        })
        .collect()
}

/// The closest two points of `points` come (m), +∞ for fewer than two.
#[must_use]
pub fn closest_pair(points: impl Iterator<Item = Vec2> + Clone) -> f64 {
    let all: Vec<Vec2> = points.collect();
    let mut best = f64::INFINITY;
    for (i, a) in all.iter().enumerate() {
        for b in &all[i + 1..] {
            best = best.min((a - b).norm());
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn antipodal_goals_are_opposite_and_headings_point_at_them() {
        for s in antipodal(7, 4.0) {
            assert!((s.goal + s.position).norm() < 1e-12 && (s.position.norm() - 4.0).abs() < 1e-12);
            let way = s.goal - s.position;
            assert!(wrap_angle(way.y.atan2(way.x) - s.heading).abs() < 1e-12);
        }
    }

    #[test]
    fn crossing_groups_cross_at_right_angles() {
        let s = crossing(5, 8.0);
        assert_eq!(s.iter().filter(|s| s.heading == 0.0).count(), 3);
        for a in &s {
            assert!(((a.goal - a.position).norm() - 8.0).abs() < 1e-12);
        }
        assert!((closest_pair(s.iter().map(|a| a.position)) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn jitter_is_per_agent_and_seeded() {
        let base = antipodal(8, 4.0);
        let (a, b, c) = (jitter(&base, 0.05, 0.05, 1), jitter(&base, 0.05, 0.05, 1), jitter(&base, 0.05, 0.05, 2));
        assert_eq!(a, b);
        assert_ne!(a, c);
        // Agent 0's draws do not depend on how many agents there are.
        assert_eq!(jitter(&base[..3], 0.05, 0.05, 1)[0], a[0]);
        assert!(a.iter().zip(&base).all(|(j, s)| j.goal == s.goal && (j.position - s.position).norm() < 0.5));
    }
}
