//! A world file's obstacle as parry's shapes: what the physics plant's
//! fixed colliders are made of, and what lines of sight are cast against
//! on both plants ([`crate::sim::sight`]), so the two agree exactly.

use crate::geometry::Vec2;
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
        }
    }

    /// The frame as parry's pose.
    #[must_use]
    pub fn pose(&self) -> Pose {
        Pose::new(Vector::new(self.center.x, self.center.y), self.angle)
    }
}
