//! Contacts and clearance between bodies.
//!
//! | metric | kept as |
//! | --- | --- |
//! | `min_separation` | smallest distance between agent surfaces over the run, m (negative: overlap; null with one agent) |
//! | `max_penetration` | deepest overlap of any agent with another agent, an obstacle or the target, m (0 when nothing touches) |
//! | `min_clearance_obstacles` | smallest distance between an agent's surface and an obstacle's, m (negative: overlap; null without obstacles) |
//! | `min_clearance_target` | smallest distance between an agent's surface and the target's, m (negative: overlap; null without a target) |
//! | `contacts` | sum of the contact pairs that started each step (agent–agent, agent–obstacle, agent–target) |
//! | `near_pairs` | distinct agent pairs that came closer than the safety distance |
//!
//! The plant measures each step's separation, contacts and near pairs, and
//! its clearances to the obstacles and the target from positions
//! ([`surface_clearances`]); this keeps their extrema, sum and set. The set is the one part of the
//! metrics whose memory grows, and only with the pairs, not with the steps.

use std::collections::BTreeSet;

use crate::geometry::Vec2;
use crate::world::Obstacle;

/// The smallest distances (m, negative: overlap) between the surfaces of
/// agents of `radius` at (`x`, `y`) and the `obstacles`' (+∞ without any),
/// and the target's, a disc at `target` with its radius (+∞ without one).
#[must_use]
pub fn surface_clearances(
    x: &[f64],
    y: &[f64],
    radius: f64,
    obstacles: &[Obstacle],
    target: Option<(Vec2, f64)>,
) -> (f64, f64) {
    let (mut obstacle, mut target_clearance) = (f64::INFINITY, f64::INFINITY);
    if obstacles.is_empty() && target.is_none() {
        return (obstacle, target_clearance);
    }
    for (&x, &y) in x.iter().zip(y) {
        let p = Vec2::new(x, y);
        for o in obstacles {
            obstacle = obstacle.min(o.signed_gap(p) - radius);
        }
        if let Some((t, t_radius)) = target {
            target_clearance = target_clearance.min((t - p).norm() - radius - t_radius);
        }
    }
    (obstacle, target_clearance)
}

/// Running clearance and contact counts.
#[derive(Debug, Clone)]
pub(super) struct ClearanceMetrics {
    /// m; +∞ until two agents are seen.
    min_separation: f64,
    /// m; +∞ until an obstacle, or a target, is seen.
    min_clearance_obstacles: f64,
    min_clearance_target: f64,
    /// m
    max_penetration: f64,
    contacts: u64,
    near_pairs: BTreeSet<(u32, u32)>,
}

impl Default for ClearanceMetrics {
    fn default() -> Self {
        Self {
            min_separation: f64::INFINITY,
            min_clearance_obstacles: f64::INFINITY,
            min_clearance_target: f64::INFINITY,
            max_penetration: 0.0,
            contacts: 0,
            near_pairs: BTreeSet::new(),
        }
    }
}

impl ClearanceMetrics {
    /// Takes one step's smallest separation and clearances to the
    /// obstacles and the target (m), contacts started and near pairs.
    pub fn record(
        &mut self,
        (min_separation, obstacles, target): (f64, f64, f64),
        contacts_started: u64,
        near_pairs: &[(u32, u32)],
    ) {
        self.min_separation = self.min_separation.min(min_separation);
        self.min_clearance_obstacles = self.min_clearance_obstacles.min(obstacles);
        self.min_clearance_target = self.min_clearance_target.min(target);
        self.max_penetration = self.max_penetration.max(-min_separation).max(-obstacles).max(-target);
        self.contacts += contacts_started;
        self.near_pairs.extend(near_pairs.iter().copied());
    }

    /// `min_separation`.
    pub fn min_separation(&self) -> Option<f64> {
        self.min_separation.is_finite().then_some(self.min_separation)
    }

    /// `max_penetration`.
    pub fn max_penetration(&self) -> f64 {
        self.max_penetration
    }

    /// `min_clearance_obstacles`.
    pub fn min_clearance_obstacles(&self) -> Option<f64> {
        self.min_clearance_obstacles.is_finite().then_some(self.min_clearance_obstacles)
    }

    /// `min_clearance_target`.
    pub fn min_clearance_target(&self) -> Option<f64> {
        self.min_clearance_target.is_finite().then_some(self.min_clearance_target)
    }

    /// `contacts`.
    pub fn contacts(&self) -> u64 {
        self.contacts
    }

    /// `near_pairs`.
    pub fn near_pairs(&self) -> u64 {
        self.near_pairs.len() as u64
    }
}
