//! Between Vigil's vectors (nalgebra's `Vector2<f64>`) and Rapier's.

use crate::geometry::Vec2;
use rapier2d_f64::prelude::Vector;

pub(super) fn vector(v: Vec2) -> Vector {
    Vector::new(v.x, v.y)
}

pub(super) fn vec2(v: Vector) -> Vec2 {
    Vec2::new(v.x, v.y)
}
