//! A world file's obstacle as the shapes of the layers that meet it:
//!
//! - parry's ([`ObstacleShape`]): what the physics plant's fixed colliders
//!   are made of, and what lines of sight are cast against on both plants
//!   ([`crate::sim::sight`]), so the two agree exactly;
//! - the safety filter's ([`safety_shapes`]), which knows no world file.

use crate::geometry::{Polygon, Vec2};
use crate::safety::obstacle::Shape;
use crate::world::Obstacle;
use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::parry::shape::SharedShape;

/// An obstacle's shape in its own frame, and where that frame is.
#[derive(Clone)]
pub struct ObstacleShape {
    pub shape: SharedShape,
    /// The frame's origin, m.
    pub center: Vec2,
    /// The frame's turn, rad.
    pub angle: f64,
}

impl ObstacleShape {
    /// The shape of `obstacle`.
    #[must_use]
    pub fn of(obstacle: &Obstacle) -> Self {
        match *obstacle {
            Obstacle::Box { center, half_extents, angle } => {
                Self { shape: SharedShape::cuboid(half_extents.x, half_extents.y), center, angle }
            }
            Obstacle::Circle { center, radius } => Self { shape: SharedShape::ball(radius), center, angle: 0.0 },
            Obstacle::Polygon(ref polygon) => {
                if let Some(rectangle) = rectangle(polygon.outline()) {
                    return rectangle;
                }
                // Framed at its bounding box's centre; one convex polygon,
                // or a compound of its convex parts.
                let (lo, hi) = polygon.bounds();
                let center = 0.5 * (lo + hi);
                // (A sliver part of no area, from corners in a line, is no shape.)
                let convex = |corners: &[Vec2]| {
                    let local = corners.iter().map(|c| Vector::new(c.x - center.x, c.y - center.y)).collect();
                    SharedShape::convex_polyline(local)
                };
                let mut shapes: Vec<SharedShape> = polygon.parts().iter().filter_map(|p| convex(p)).collect();
                let shape = if shapes.len() == 1 {
                    shapes.remove(0)
                } else {
                    SharedShape::compound(shapes.into_iter().map(|s| (Pose::IDENTITY, s)).collect())
                };
                Self { shape, center, angle: 0.0 }
            }
        }
    }

    /// The frame as parry's pose.
    #[must_use]
    pub fn pose(&self) -> Pose {
        Pose::new(Vector::new(self.center.x, self.center.y), self.angle)
    }
}

/// The box whose outline is `corners` (counter-clockwise), when they are a
/// rectangle's to within 1e-12 of its size.
///
/// (A rectangle's outline is collided as parry's `Cuboid`, whose contacts
/// with a ball are analytic; a `ConvexPolygon`'s go through GJK, within
/// about a micrometre: the hexagon of obstacles.toml met a polygon wall
/// 1.6 µm off the box wall it outlines, and the contacts that followed
/// made that 5 cm.)
fn rectangle(corners: &[Vec2]) -> Option<ObstacleShape> {
    let [a, b, c, d] = *corners else {
        return None;
    };
    let (along, across) = (b - a, c - b);
    let size = along.norm().max(across.norm());
    let tolerance = 1e-12 * size;
    let square_corner = along.dot(&across).abs() <= tolerance * size;
    let parallelogram = ((a + c) - (b + d)).norm() <= tolerance;
    (square_corner && parallelogram).then(|| ObstacleShape {
        shape: SharedShape::cuboid(0.5 * along.norm(), 0.5 * across.norm()),
        center: 0.25 * (a + b + c + d),
        angle: along.y.atan2(along.x),
    })
}

/// The world file's obstacle as the safety filter's geometry: a concave polygon
/// as its convex parts, each kept away from on its own (one nearest point
/// of the whole outline would let an agent in its notch hit the other wall).
pub fn safety_shapes(obstacle: &Obstacle) -> Vec<Shape> {
    match *obstacle {
        Obstacle::Box { center, half_extents, angle } => vec![Shape::Box { center, half_extents, angle }],
        Obstacle::Circle { center, radius } => vec![Shape::Circle { center, radius }],
        Obstacle::Polygon(ref polygon) if polygon.parts().len() == 1 => vec![Shape::Polygon(polygon.clone())],
        Obstacle::Polygon(ref polygon) => polygon
            .parts()
            .iter()
            .filter_map(|part| Polygon::new(part).ok())
            .map(|part| Shape::Polygon(std::sync::Arc::new(part)))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::safety::obstacle::nearest;

    /// The barrier's h is the obstacle's surface distance (the world's
    /// [`Obstacle::gap`]) less the clearance, everywhere outside it, for
    /// circles, turned boxes and polygons (a concave one's nearest part):
    /// the filter's shapes are the world's.
    #[test]
    fn h_is_the_surface_distance_less_the_clearance() {
        let mut rng = crate::rng::Rng::new(5);
        let obstacles = [
            Obstacle::Circle { center: Vec2::new(1.0, -2.0), radius: 1.5 },
            Obstacle::Box { center: Vec2::new(-1.0, 0.5), half_extents: Vec2::new(0.3, 0.8), angle: 1.0 },
            Obstacle::Polygon(std::sync::Arc::new(
                Polygon::new(&[Vec2::new(2.0, 2.0), Vec2::new(4.0, 2.5), Vec2::new(3.0, 4.0)]).unwrap(),
            )),
            Obstacle::Polygon(std::sync::Arc::new(
                Polygon::new(&[
                    Vec2::new(-5.0, -5.0),
                    Vec2::new(-2.0, -5.0),
                    Vec2::new(-2.0, -2.0),
                    Vec2::new(-3.0, -2.0),
                    Vec2::new(-3.0, -4.0),
                    Vec2::new(-5.0, -4.0),
                ])
                .unwrap(),
            )),
        ];
        for _ in 0..2000 {
            let p = Vec2::new(rng.uniform(-6.0, 6.0), rng.uniform(-6.0, 6.0));
            for o in &obstacles {
                let gap = o.gap(p);
                // The nearest part's barrier is the binding one.
                let nearest = safety_shapes(o)
                    .iter()
                    .filter_map(|s| nearest(s, p, 0.45))
                    .min_by(|a, b| (p - a.point).norm().total_cmp(&(p - b.point).norm()));
                match nearest {
                    Some(_) if gap == 0.0 => {}
                    Some(other) => {
                        let h = (p - other.point).norm() - other.clearance;
                        assert!((h - (gap - 0.45)).abs() < 1e-12, "{o:?} at {p:?}: {h} against {gap}");
                    }
                    None => assert_eq!(gap, 0.0),
                }
            }
        }
    }
}
