//! Line of sight: whether anything stands between a sensor and the target.
//!
//! A footprint holding the target is a sighting only when the segment from
//! the sensor (the agent's centre) to the target's point is clear
//! (`[agent] sensor = { occlusion, occluded_by_agents }`):
//!
//! - of every obstacle: a parry ray cast from the sensor, of length the
//!   segment's, against the obstacle's shape ([`ObstacleShape`], the physics
//!   plant's collider), solid (a sensor inside an obstacle sees nothing).
//!   A cheap box test first skips obstacles whose bounding box the segment
//!   misses;
//! - with `occluded_by_agents`, of every other robot's body: a disc of the
//!   agent radius, blocking when the segment passes strictly inside it.
//!
//! Both plants ask the same [`Sight`] with the same positions, so they
//! agree to the bit; detections (`[tracking]`) obey the same rule.

use super::obstacle_shape::ObstacleShape;
use crate::geometry::{Vec2, segment_meets_disc};
use crate::world::{Obstacle, Occlusion};
use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::parry::query::Ray;
use rapier2d_f64::parry::shape::SharedShape;

/// One obstacle as lines of sight meet it.
#[derive(Clone)]
struct Occluder {
    shape: SharedShape,
    pose: Pose,
    /// The shape's bounding box, world frame: (min, max), m.
    low: Vec2,
    high: Vec2,
}

/// What blocks a sensor's line of sight (see the module docs).
#[derive(Clone)]
pub struct Sight {
    occluders: Vec<Occluder>,
    /// m: the robots' radius, when they occlude each other.
    agent_radius: Option<f64>,
}

impl std::fmt::Debug for Sight {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sight")
            .field("occluders", &self.occluders.len())
            .field("agent_radius", &self.agent_radius)
            .finish()
    }
}

impl Sight {
    /// The sight among `obstacles` for agents of `agent_radius` (m) under
    /// `occlusion`; None when nothing can block a line (no occlusion asked,
    /// or no obstacle and robots do not occlude).
    #[must_use]
    pub fn new(obstacles: &[Obstacle], occlusion: Occlusion, agent_radius: f64) -> Option<Self> {
        let occluders: Vec<Occluder> = if occlusion.by_obstacles {
            obstacles
                .iter()
                .map(|o| {
                    let of = ObstacleShape::of(o);
                    let (pose, shape) = (of.pose(), of.shape);
                    let aabb = shape.compute_aabb(&pose);
                    Occluder {
                        shape,
                        pose,
                        low: Vec2::new(aabb.mins.x, aabb.mins.y),
                        high: Vec2::new(aabb.maxs.x, aabb.maxs.y),
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        let agent_radius = occlusion.by_agents.then_some(agent_radius);
        (!occluders.is_empty() || agent_radius.is_some()).then_some(Self { occluders, agent_radius })
    }

    /// Whether an obstacle stands between `sensor` and `target`.
    #[must_use]
    pub fn blocked_by_obstacles(&self, sensor: Vec2, target: Vec2) -> bool {
        let ray = Ray::new(Vector::new(sensor.x, sensor.y), Vector::new(target.x - sensor.x, target.y - sensor.y));
        self.occluders
            .iter()
            .any(|o| segment_meets_aabb(sensor, target, o.low, o.high) && o.shape.intersects_ray(&o.pose, &ray, 1.0))
    }

    /// Whether the line from agent `seer`'s sensor at `sensor` to `target`
    /// is blocked: by an obstacle, or (with `occluded_by_agents`) by the
    /// body of another of the `agents` robots at `position(j)`.
    #[must_use]
    pub fn blocked(
        &self,
        sensor: Vec2,
        target: Vec2,
        seer: usize,
        agents: usize,
        position: impl Fn(usize) -> Vec2,
    ) -> bool {
        if self.blocked_by_obstacles(sensor, target) {
            return true;
        }
        self.agent_radius
            .is_some_and(|r| (0..agents).any(|j| j != seer && segment_meets_disc(sensor, target, position(j), r)))
    }
}

/// Whether the segment from `a` to `b` meets the closed box [low, high]:
/// the slab test, a conservative first cut.
fn segment_meets_aabb(a: Vec2, b: Vec2, low: Vec2, high: Vec2) -> bool {
    let d = b - a;
    let (mut enter, mut leave) = (0.0_f64, 1.0_f64);
    for (start, step, lo, hi) in [(a.x, d.x, low.x, high.x), (a.y, d.y, low.y, high.y)] {
        if step == 0.0 {
            if start < lo || start > hi {
                return false;
            }
        } else {
            let (t0, t1) = ((lo - start) / step, (hi - start) / step);
            enter = enter.max(t0.min(t1));
            leave = leave.min(t0.max(t1));
            if enter > leave {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walls() -> Vec<Obstacle> {
        vec![
            Obstacle::Box { center: Vec2::new(5.0, 0.0), half_extents: Vec2::new(0.1, 2.0), angle: 0.0 },
            Obstacle::Circle { center: Vec2::new(0.0, 5.0), radius: 1.0 },
        ]
    }

    #[test]
    fn a_wall_blocks_what_is_behind_it_only() {
        let sight = Sight::new(&walls(), Occlusion { by_obstacles: true, by_agents: false }, 0.25).unwrap();
        assert!(sight.blocked_by_obstacles(Vec2::zeros(), Vec2::new(10.0, 0.0)));
        assert!(!sight.blocked_by_obstacles(Vec2::zeros(), Vec2::new(4.0, 0.0)), "short of the wall");
        assert!(!sight.blocked_by_obstacles(Vec2::zeros(), Vec2::new(10.0, 5.0)), "past its end");
        assert!(sight.blocked_by_obstacles(Vec2::zeros(), Vec2::new(0.0, 10.0)), "behind the pillar");
        assert!(sight.blocked_by_obstacles(Vec2::new(5.0, 0.0), Vec2::new(0.0, 0.0)), "from inside the wall");
    }

    #[test]
    fn robots_block_only_when_asked_and_never_themselves() {
        let both = Occlusion { by_obstacles: true, by_agents: true };
        let sight = Sight::new(&[], both, 0.25).unwrap();
        let positions = [Vec2::zeros(), Vec2::new(2.0, 0.1), Vec2::new(2.0, 1.0)];
        let at = |j: usize| positions[j];
        assert!(sight.blocked(Vec2::zeros(), Vec2::new(4.0, 0.0), 0, 3, at), "agent 1 in the way");
        assert!(!sight.blocked(Vec2::zeros(), Vec2::new(4.0, -2.0), 0, 3, at));
        assert!(sight.blocked(Vec2::zeros(), Vec2::new(4.0, 2.0), 0, 3, at), "agent 2 in the way");
        assert!(!sight.blocked(positions[1], Vec2::new(4.0, 0.1), 1, 3, at), "its own body");
        assert!(Sight::new(&[], Occlusion { by_obstacles: true, by_agents: false }, 0.25).is_none());
        assert!(Sight::new(&walls(), Occlusion { by_obstacles: false, by_agents: false }, 0.25).is_none());
    }
}
