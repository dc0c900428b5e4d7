//! The nearest point of a fixed obstacle to an agent, as the other side of
//! a barrier ([`Other`]).
//!
//! - A circle: its centre, curved, kept at R + r + margin. (The distance to
//!   a circle's surface is the distance to its centre less R, with the
//!   centre's curvature 1/ρ.)
//! - A box: in the box's frame, the agent's centre clamped to the box. Off a
//!   face (one coordinate inside the box's span) that foot is on a flat
//!   face: zero curvature. Off a corner it is the corner: curved. Kept at
//!   r + margin.
//!
//! - A polygon: the nearest point of its outline: on an edge, flat; at a
//!   corner, curved (only a convex corner can be nearest from outside).
//!
//! An agent whose centre is inside the box or polygon has no nearest point
//! outside it to keep away from: none (the engine's contact pushes it out).
//!
//! The filter has its own [`Shape`]: the world file's obstacles are turned
//! into it where the world meets the plants ([`crate::sim::safety`]).

use super::barrier::Other;
use crate::geometry::{Polygon, Vec2};

/// A fixed obstacle's geometry, as the filter keeps away from it.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box of half extents (m) about its centre, turned by `angle` (rad).
    Box { center: Vec2, half_extents: Vec2, angle: f64 },
    /// A circle of `radius` (m).
    Circle { center: Vec2, radius: f64 },
    /// A simple polygon, convex or not.
    Polygon(std::sync::Arc<Polygon>),
}

/// The barrier's other side for `obstacle` seen from an agent's centre
/// `p`, keeping `clearance` (m: the agent's radius and the margin) from
/// its surface.
#[must_use]
pub fn nearest(obstacle: &Shape, p: Vec2, clearance: f64) -> Option<Other> {
    let fixed = |point: Vec2, curved: bool, clearance: f64| Other {
        point,
        velocity: Vec2::zeros(),
        acceleration: Vec2::zeros(),
        curved,
        clearance,
        partner: None,
    };
    match *obstacle {
        Shape::Circle { center, radius } => Some(fixed(center, true, radius + clearance)),
        Shape::Box { center, half_extents, angle } => {
            let (sin, cos) = angle.sin_cos();
            let d = p - center;
            let local = Vec2::new(d.x * cos + d.y * sin, -d.x * sin + d.y * cos);
            let outside_x = local.x.abs() > half_extents.x;
            let outside_y = local.y.abs() > half_extents.y;
            if !outside_x && !outside_y {
                return None;
            }
            let foot = Vec2::new(
                local.x.clamp(-half_extents.x, half_extents.x),
                local.y.clamp(-half_extents.y, half_extents.y),
            );
            let world = center + Vec2::new(foot.x * cos - foot.y * sin, foot.x * sin + foot.y * cos);
            Some(fixed(world, outside_x && outside_y, clearance))
        }
        Shape::Polygon(ref polygon) => {
            if polygon.contains(p) {
                return None;
            }
            let (foot, corner) = polygon.nearest_on_boundary(p);
            Some(fixed(foot, corner, clearance))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_face_is_flat_and_its_corner_curved() {
        let o = Shape::Box { center: Vec2::zeros(), half_extents: Vec2::new(1.0, 1.0), angle: 0.0 };
        let face = nearest(&o, Vec2::new(3.0, 0.5), 0.2).unwrap();
        assert!(!face.curved && (face.point - Vec2::new(1.0, 0.5)).norm() < 1e-15);
        let corner = nearest(&o, Vec2::new(3.0, 2.5), 0.2).unwrap();
        assert!(corner.curved && (corner.point - Vec2::new(1.0, 1.0)).norm() < 1e-15);
        assert!(nearest(&o, Vec2::new(0.5, 0.5), 0.2).is_none());
    }
}
