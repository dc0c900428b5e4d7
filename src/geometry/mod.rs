//! Plane geometry shared by every layer: angle wrapping, the paper's angle
//! function ∠ (Def. 2.2), small 2-D helpers, and simple polygons
//! ([`polygon`]).
//!
//! Angles are radians inside the library; degrees appear only at the edges
//! (world files, command line, outputs), in names that end in `_deg`.

pub mod polygon;

pub use polygon::{Polygon, PolygonError};

use std::f64::consts::{PI, TAU};
use std::fmt;

/// A point or vector in the plane, metres (or m/s, m/s²).
pub type Vec2 = nalgebra::Vector2<f64>;

/// Wraps an angle to (−π, π].
///
/// ```
/// use std::f64::consts::PI;
/// use vigil::geometry::wrap_angle;
/// assert_eq!(wrap_angle(PI), PI);
/// assert_eq!(wrap_angle(-PI), PI);
/// assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
/// ```
#[must_use]
pub fn wrap_angle(angle: f64) -> f64 {
    if angle > -PI && angle <= PI {
        return angle;
    }
    let r = (angle + PI).rem_euclid(TAU) - PI;
    // rem_euclid maps to [−π, π); move the closed end to +π.
    if r <= -PI { r + TAU } else { r }
}

/// The origin has no direction: ∠(0, 0) is undefined (Def. 2.2, last case).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UndefinedAngle;

impl fmt::Display for UndefinedAngle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("the angle of the zero vector is undefined")
    }
}

impl std::error::Error for UndefinedAngle {}

/// Def. 2.2: ∠([x, y]) ∈ (−π, π], the direction of a vector.
///
/// The paper's case table is `atan2(y, x)` except on the negative x axis,
/// where both give +π. At the origin it returns an error, never NaN.
///
/// ```
/// use vigil::geometry::{angle_of, Vec2};
/// assert_eq!(angle_of(Vec2::new(0.0, 2.0)), Ok(std::f64::consts::FRAC_PI_2));
/// assert!(angle_of(Vec2::zeros()).is_err());
/// ```
pub fn angle_of(v: Vec2) -> Result<f64, UndefinedAngle> {
    if v.x == 0.0 && v.y == 0.0 {
        return Err(UndefinedAngle);
    }
    // atan2 returns −π for (x < 0, y = −0.0); the paper's table gives +π.
    Ok(wrap_angle(v.y.atan2(v.x)))
}

/// The unit vector at angle `angle` from the x axis.
#[must_use]
pub fn unit(angle: f64) -> Vec2 {
    let (s, c) = angle.sin_cos();
    Vec2::new(c, s)
}

/// The vector turned a quarter turn counter-clockwise: (x, y) → (−y, x).
#[must_use]
pub fn perp(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// The z component of the cross product, x₁y₂ − y₁x₂.
#[must_use]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Whether the segment from `a` to `b` passes within `radius` of `center`
/// (strictly inside the disc).
#[must_use]
pub fn segment_meets_disc(a: Vec2, b: Vec2, center: Vec2, radius: f64) -> bool {
    let ab = b - a;
    let length_sq = ab.norm_squared();
    let t = if length_sq > 0.0 { ((center - a).dot(&ab) / length_sq).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * t - center).norm_squared() < radius * radius
}

/// Whether the segment from `a` to `b` passes through the box of
/// `half_extents` centred at `center`, turned by `angle` (rad): the
/// segment in the box's frame, clipped against its two slabs.
#[must_use]
pub fn segment_meets_box(a: Vec2, b: Vec2, center: Vec2, half_extents: Vec2, angle: f64) -> bool {
    let (sin, cos) = angle.sin_cos();
    let local = |p: Vec2| {
        let d = p - center;
        Vec2::new(d.x * cos + d.y * sin, -d.x * sin + d.y * cos)
    };
    let (p, q) = (local(a), local(b));
    let d = q - p;
    let (mut enter, mut leave) = (0.0_f64, 1.0_f64);
    for (start, step, half) in [(p.x, d.x, half_extents.x), (p.y, d.y, half_extents.y)] {
        if step == 0.0 {
            if start.abs() >= half {
                return false;
            }
        } else {
            let (t0, t1) = ((-half - start) / step, (half - start) / step);
            enter = enter.max(t0.min(t1));
            leave = leave.min(t0.max(t1));
            if enter >= leave {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_lands_in_half_open_interval() {
        for k in -2000..=2000 {
            let a = f64::from(k) * 0.01 * PI;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} wrapped to {w}");
            let turns = (a - w) / TAU;
            assert!((turns - turns.round()).abs() < 1e-9, "{a} → {w} is not a whole number of turns");
        }
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(3.0 * PI), PI);
        assert_eq!(wrap_angle(0.0), 0.0);
    }

    #[test]
    fn angle_matches_the_paper_case_table() {
        // Def. 2.2 case by case.
        let paper = |x: f64, y: f64| -> Option<f64> {
            if x > 0.0 {
                Some((y / x).atan())
            } else if x < 0.0 && y >= 0.0 {
                Some((y / x).atan() + PI)
            } else if x < 0.0 {
                Some((y / x).atan() - PI)
            } else if y > 0.0 {
                Some(PI / 2.0)
            } else if y < 0.0 {
                Some(-PI / 2.0)
            } else {
                None
            }
        };
        let values = [-3.0, -1.0, -0.5, 0.0, 0.25, 1.0, 7.0];
        for &x in &values {
            for &y in &values {
                match (paper(x, y), angle_of(Vec2::new(x, y))) {
                    (Some(p), Ok(a)) => assert!((p - a).abs() < 1e-15, "({x}, {y}): {p} vs {a}"),
                    (None, Err(UndefinedAngle)) => {}
                    (p, a) => panic!("({x}, {y}): paper {p:?}, ours {a:?}"),
                }
            }
        }
        assert_eq!(angle_of(Vec2::new(-1.0, -0.0)), Ok(PI));
    }

    #[test]
    fn segments_meet_discs_and_boxes_where_they_cross_them() {
        let (a, b) = (Vec2::new(-5.0, 0.0), Vec2::new(5.0, 0.0));
        assert!(segment_meets_disc(a, b, Vec2::new(0.0, 0.5), 1.0));
        assert!(!segment_meets_disc(a, b, Vec2::new(0.0, 1.5), 1.0));
        assert!(!segment_meets_disc(a, b, Vec2::new(6.5, 0.0), 1.0), "beyond the end");
        assert!(segment_meets_box(a, b, Vec2::zeros(), Vec2::new(0.5, 0.5), 0.0));
        assert!(!segment_meets_box(a, b, Vec2::new(0.0, 1.0), Vec2::new(0.5, 0.5), 0.0));
        // A thin wall across the segment, then turned along it beside it.
        assert!(segment_meets_box(a, b, Vec2::new(2.0, 0.0), Vec2::new(0.05, 3.0), 0.0));
        assert!(!segment_meets_box(a, b, Vec2::new(0.0, 0.5), Vec2::new(0.05, 3.0), std::f64::consts::FRAC_PI_2));
        assert!(segment_meets_box(a, b, Vec2::new(0.0, 0.5), Vec2::new(0.05, 3.0), 0.3));
        // Short of the box.
        assert!(!segment_meets_box(a, Vec2::new(-1.0, 0.0), Vec2::zeros(), Vec2::new(0.5, 0.5), 0.0));
        // Vertical segment through a box, and a degenerate one inside it.
        assert!(segment_meets_box(Vec2::new(0.0, -3.0), Vec2::new(0.0, 3.0), Vec2::zeros(), Vec2::new(0.5, 0.5), 0.0));
        assert!(segment_meets_box(Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), Vec2::new(0.5, 0.5), 0.0));
    }
}
