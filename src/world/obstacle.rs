//! A fixed obstacle as the world file gives it: a box, a circle or a
//! simple polygon (a polyline is its boxes; a map, merged boxes), with the
//! distances and the segment test the metrics and the radio use.

use crate::geometry::Vec2;

/// A static obstacle.
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    Box {
        center: Vec2,
        half_extents: Vec2,
        angle: f64,
    },
    Circle {
        center: Vec2,
        radius: f64,
    },
    /// A simple polygon, convex or not (its convex parts make the collider).
    Polygon(std::sync::Arc<crate::geometry::Polygon>),
}

impl Obstacle {
    /// Signed distance from `p` to the obstacle's surface, m: negative
    /// inside, as deep as `p` is below the nearest face.
    #[must_use]
    pub fn signed_gap(&self, p: Vec2) -> f64 {
        match *self {
            Obstacle::Circle { center, radius } => (p - center).norm() - radius,
            Obstacle::Box { center, half_extents, angle } => {
                let (sin, cos) = angle.sin_cos();
                let d = p - center;
                let local = Vec2::new(d.x * cos + d.y * sin, -d.x * sin + d.y * cos);
                let q = Vec2::new(local.x.abs() - half_extents.x, local.y.abs() - half_extents.y);
                Vec2::new(q.x.max(0.0), q.y.max(0.0)).norm() + q.x.max(q.y).min(0.0)
            }
            Obstacle::Polygon(ref polygon) => polygon.signed_distance(p),
        }
    }

    /// Whether the obstacle stands between `a` and `b` (cuts the segment).
    #[must_use]
    pub fn blocks(&self, a: Vec2, b: Vec2) -> bool {
        match *self {
            Obstacle::Circle { center, radius } => crate::geometry::segment_meets_disc(a, b, center, radius),
            Obstacle::Box { center, half_extents, angle } => {
                crate::geometry::segment_meets_box(a, b, center, half_extents, angle)
            }
            Obstacle::Polygon(ref polygon) => polygon.meets_segment(a, b),
        }
    }

    /// Distance from `p` to the obstacle's surface, m (0 inside).
    #[must_use]
    pub fn gap(&self, p: Vec2) -> f64 {
        match *self {
            Obstacle::Circle { center, radius } => ((p - center).norm() - radius).max(0.0),
            Obstacle::Box { center, half_extents, angle } => {
                let (sin, cos) = angle.sin_cos();
                let d = p - center;
                let local = Vec2::new(d.x * cos + d.y * sin, -d.x * sin + d.y * cos);
                Vec2::new((local.x.abs() - half_extents.x).max(0.0), (local.y.abs() - half_extents.y).max(0.0)).norm()
            }
            Obstacle::Polygon(ref polygon) => polygon.signed_distance(p).max(0.0),
        }
    }
}
