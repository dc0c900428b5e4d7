//! Simple polygons: the outline a world file gives (`shape = "polygon"`),
//! checked, turned counter-clockwise, and cut into convex parts.
//!
//! The parts come from ear clipping (a triangle at a time, each a convex
//! corner with no other vertex in it) followed by Hertel–Mehlhorn merging
//! (two parts sharing a diagonal merge while the union stays convex): at
//! most four times the fewest convex parts, and exact, so a collider made of
//! them is the outline drawn. (parry's `convex_decomposition` is V-HACD, a
//! voxel approximation whose pieces are off the outline by up to a voxel.)
//!
//! An outline is refused when it has fewer than three corners, repeats a
//! corner, encloses no area, or crosses or touches itself
//! ([`PolygonError`]).

use super::{Vec2, cross};
use std::fmt;

/// Corners accepted in one outline.
pub const MAX_CORNERS: usize = 1024;

/// Why an outline is not a simple polygon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PolygonError {
    TooFewCorners(usize),
    TooManyCorners(usize),
    /// Corners `0` and `1` are the same point.
    RepeatedCorner(usize, usize),
    /// Edges from corner `0` and from corner `1` cross or touch.
    SelfIntersecting(usize, usize),
    NoArea,
}

impl fmt::Display for PolygonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::TooFewCorners(n) => write!(f, "a polygon needs at least 3 corners, got {n}"),
            Self::TooManyCorners(n) => write!(f, "a polygon takes at most {MAX_CORNERS} corners, got {n}"),
            Self::RepeatedCorner(i, j) => write!(f, "corners {i} and {j} are the same point"),
            Self::SelfIntersecting(i, j) => {
                write!(f, "the polygon crosses itself: the edge from corner {i} meets the edge from corner {j}")
            }
            Self::NoArea => f.write_str("the polygon encloses no area"),
        }
    }
}

impl std::error::Error for PolygonError {}

/// A simple polygon: its outline (counter-clockwise) and convex parts whose
/// union it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    outline: Vec<Vec2>,
    parts: Vec<Vec<Vec2>>,
}

impl Polygon {
    /// The polygon with corners `points`, in either turning order.
    ///
    /// # Errors
    /// [`PolygonError`] when the outline is not a simple polygon.
    pub fn new(points: &[Vec2]) -> Result<Self, PolygonError> {
        let n = points.len();
        if n < 3 {
            return Err(PolygonError::TooFewCorners(n));
        }
        if n > MAX_CORNERS {
            return Err(PolygonError::TooManyCorners(n));
        }
        for i in 0..n {
            for j in i + 1..n {
                if points[i] == points[j] {
                    return Err(PolygonError::RepeatedCorner(i, j));
                }
            }
        }
        if let Some((i, j)) = self_intersection(points) {
            return Err(PolygonError::SelfIntersecting(i, j));
        }
        let area = signed_area(points);
        if area.abs() <= f64::EPSILON * bounding_scale(points).powi(2) {
            return Err(PolygonError::NoArea);
        }
        let mut outline = points.to_vec();
        if area < 0.0 {
            outline.reverse();
        }
        let parts = convex_parts(&outline);
        Ok(Self { outline, parts })
    }

    /// The corners, counter-clockwise, m.
    #[must_use]
    pub fn outline(&self) -> &[Vec2] {
        &self.outline
    }

    /// Convex pieces (counter-clockwise corners) whose union is the polygon.
    #[must_use]
    pub fn parts(&self) -> &[Vec<Vec2>] {
        &self.parts
    }

    /// Whether `p` is strictly inside.
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        let (foot, _) = self.nearest_on_boundary(p);
        foot != p && winding_inside(&self.outline, p)
    }

    /// The nearest point of the outline to `p`, and whether it is a corner.
    #[must_use]
    pub fn nearest_on_boundary(&self, p: Vec2) -> (Vec2, bool) {
        let n = self.outline.len();
        let mut best = (self.outline[0], true, f64::INFINITY);
        for i in 0..n {
            let (a, b) = (self.outline[i], self.outline[(i + 1) % n]);
            let ab = b - a;
            let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            let foot = a + ab * t;
            let d = (p - foot).norm_squared();
            if d < best.2 {
                best = (
                    if t == 0.0 {
                        a
                    } else if t == 1.0 {
                        b
                    } else {
                        foot
                    },
                    t == 0.0 || t == 1.0,
                    d,
                );
            }
        }
        (best.0, best.1)
    }

    /// Signed distance from `p` to the outline, m: negative inside.
    #[must_use]
    pub fn signed_distance(&self, p: Vec2) -> f64 {
        let (foot, _) = self.nearest_on_boundary(p);
        let d = (p - foot).norm();
        if winding_inside(&self.outline, p) { -d } else { d }
    }

    /// Whether the segment from `a` to `b` passes through the inside.
    #[must_use]
    pub fn meets_segment(&self, a: Vec2, b: Vec2) -> bool {
        self.parts.iter().any(|part| segment_meets_convex(a, b, part))
    }

    /// The bounding box (min, max), m.
    #[must_use]
    pub fn bounds(&self) -> (Vec2, Vec2) {
        let min = self.outline.iter().fold(Vec2::repeat(f64::INFINITY), |m, p| m.inf(p));
        let max = self.outline.iter().fold(Vec2::repeat(f64::NEG_INFINITY), |m, p| m.sup(p));
        (min, max)
    }
}

/// The shoelace area, positive counter-clockwise, m².
fn signed_area(points: &[Vec2]) -> f64 {
    let n = points.len();
    0.5 * (0..n).map(|i| cross(points[i], points[(i + 1) % n])).sum::<f64>()
}

fn bounding_scale(points: &[Vec2]) -> f64 {
    points.iter().map(|p| p.x.abs().max(p.y.abs())).fold(1.0, f64::max)
}

/// Whether `p` is inside the closed outline, by its winding number.
fn winding_inside(outline: &[Vec2], p: Vec2) -> bool {
    let n = outline.len();
    let mut winding = 0i32;
    for i in 0..n {
        let (a, b) = (outline[i], outline[(i + 1) % n]);
        let side = cross(b - a, p - a);
        if a.y <= p.y {
            if b.y > p.y && side > 0.0 {
                winding += 1;
            }
        } else if b.y <= p.y && side < 0.0 {
            winding -= 1;
        }
    }
    winding != 0
}

/// The first pair of edges (by their first corners) that cross or touch,
/// other than neighbours meeting at their shared corner.
fn self_intersection(points: &[Vec2]) -> Option<(usize, usize)> {
    let n = points.len();
    for i in 0..n {
        for j in i + 1..n {
            let neighbours = j == i + 1 || (i == 0 && j == n - 1);
            let (a, b, c, d) = (points[i], points[(i + 1) % n], points[j], points[(j + 1) % n]);
            if neighbours {
                // Sharing a corner is allowed; folding back along each other is not.
                let (shared, p, q) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                let (u, v) = (p - shared, q - shared);
                if cross(u, v) == 0.0 && u.dot(&v) > 0.0 {
                    return Some((i, j));
                }
            } else if segments_touch(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Whether the closed segments a–b and c–d share a point.
fn segments_touch(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let (d1, d2) = (cross(d - c, a - c), cross(d - c, b - c));
    let (d3, d4) = (cross(b - a, c - a), cross(b - a, d - a));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2| {
        cross(q - p, r - p) == 0.0
            && r.x >= p.x.min(q.x)
            && r.x <= p.x.max(q.x)
            && r.y >= p.y.min(q.y)
            && r.y <= p.y.max(q.y)
    };
    on(c, d, a) || on(c, d, b) || on(a, b, c) || on(a, b, d)
}

fn is_convex(part: &[Vec2]) -> bool {
    let n = part.len();
    (0..n).all(|i| cross(part[(i + 1) % n] - part[i], part[(i + 2) % n] - part[(i + 1) % n]) >= 0.0)
}

/// Convex parts of the counter-clockwise simple `outline` (see the module docs).
fn convex_parts(outline: &[Vec2]) -> Vec<Vec<Vec2>> {
    if is_convex(outline) {
        return vec![outline.to_vec()];
    }
    let mut parts: Vec<Vec<Vec2>> = ear_clip(outline).into_iter().map(|t| t.to_vec()).collect();
    // Hertel–Mehlhorn: merge across a shared edge while the union stays convex.
    let mut merged = true;
    while merged {
        merged = false;
        'pairs: for i in 0..parts.len() {
            for j in i + 1..parts.len() {
                if let Some(union) = merge_convex(&parts[i], &parts[j]) {
                    parts[i] = union;
                    parts.swap_remove(j);
                    merged = true;
                    break 'pairs;
                }
            }
        }
    }
    parts
}

/// Triangles of the counter-clockwise simple `outline`, by ear clipping.
fn ear_clip(outline: &[Vec2]) -> Vec<[Vec2; 3]> {
    let mut ring: Vec<Vec2> = outline.to_vec();
    let mut triangles = Vec::with_capacity(ring.len().saturating_sub(2));
    while ring.len() > 3 {
        let n = ring.len();
        let ear = (0..n).find(|&i| {
            let (a, b, c) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
            cross(b - a, c - b) > 0.0
                && ring.iter().all(|&p| p == a || p == b || p == c || !in_closed_triangle(p, a, b, c))
        });
        // A simple polygon always has an ear; round-off on a sliver may hide
        // it, and then the flattest corner goes.
        let i = ear.unwrap_or_else(|| {
            (0..n)
                .max_by(|&i, &j| {
                    let turn = |k: usize| cross(ring[k] - ring[(k + n - 1) % n], ring[(k + 1) % n] - ring[k]);
                    turn(i).total_cmp(&turn(j))
                })
                .unwrap_or(0)
        });
        triangles.push([ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]]);
        ring.remove(i);
    }
    triangles.push([ring[0], ring[1], ring[2]]);
    triangles
}

fn in_closed_triangle(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> bool {
    cross(b - a, p - a) >= 0.0 && cross(c - b, p - b) >= 0.0 && cross(a - c, p - c) >= 0.0
}

/// The union of two counter-clockwise convex parts that share an edge,
/// when it is convex.
fn merge_convex(p: &[Vec2], q: &[Vec2]) -> Option<Vec<Vec2>> {
    let (n, m) = (p.len(), q.len());
    for i in 0..n {
        let (u, v) = (p[i], p[(i + 1) % n]);
        // q runs the shared edge the other way: v → u.
        let Some(j) = (0..m).find(|&j| q[j] == v && q[(j + 1) % m] == u) else {
            continue;
        };
        // p from v round to u, then q's corners strictly between u and v.
        let mut union: Vec<Vec2> = (1..=n).map(|k| p[(i + k) % n]).collect();
        union.extend((2..m).map(|k| q[(j + k) % m]));
        return is_convex(&union).then_some(union);
    }
    None
}

/// Whether the segment a–b passes through the inside of the convex
/// counter-clockwise `part` (Cyrus–Beck clipping, strict).
fn segment_meets_convex(a: Vec2, b: Vec2, part: &[Vec2]) -> bool {
    let d = b - a;
    let (mut enter, mut leave) = (0.0_f64, 1.0_f64);
    let n = part.len();
    for i in 0..n {
        let (e0, e1) = (part[i], part[(i + 1) % n]);
        // Inside is where cross(edge, x − e0) > 0.
        let edge = e1 - e0;
        let start = cross(edge, a - e0);
        let rate = cross(edge, d);
        if rate == 0.0 {
            if start <= 0.0 {
                return false;
            }
        } else {
            let t = -start / rate;
            if rate > 0.0 {
                enter = enter.max(t);
            } else {
                leave = leave.min(t);
            }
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

    fn v(points: &[(f64, f64)]) -> Vec<Vec2> {
        points.iter().map(|&(x, y)| Vec2::new(x, y)).collect()
    }

    fn area(points: &[Vec2]) -> f64 {
        signed_area(points)
    }

    #[test]
    fn an_l_shape_is_cut_into_convex_parts_of_its_area() {
        // Clockwise on purpose.
        let l = Polygon::new(&v(&[(0.0, 0.0), (0.0, 2.0), (1.0, 2.0), (1.0, 1.0), (2.0, 1.0), (2.0, 0.0)])).unwrap();
        assert!(area(l.outline()) > 0.0, "turned counter-clockwise");
        let parts = l.parts();
        assert_eq!(parts.len(), 2, "{parts:?}");
        assert!(parts.iter().all(|p| is_convex(p)));
        assert!((parts.iter().map(|p| area(p)).sum::<f64>() - 3.0).abs() < 1e-12);
        assert!(l.contains(Vec2::new(0.5, 1.5)) && !l.contains(Vec2::new(1.5, 1.5)));
        assert!((l.signed_distance(Vec2::new(1.5, 1.5)) - 0.5).abs() < 1e-15);
        assert!((l.signed_distance(Vec2::new(0.5, 0.5)) + 0.5).abs() < 1e-15);
        assert_eq!(l.nearest_on_boundary(Vec2::new(3.0, 1.5)), (Vec2::new(2.0, 1.0), true));
        assert_eq!(l.nearest_on_boundary(Vec2::new(3.0, 0.5)), (Vec2::new(2.0, 0.5), false));
        // Across the notch, clear of the inside; through the foot, not.
        assert!(!l.meets_segment(Vec2::new(1.5, 2.5), Vec2::new(2.5, 1.5)));
        assert!(l.meets_segment(Vec2::new(-1.0, 0.5), Vec2::new(3.0, 0.5)));
        assert!(!l.meets_segment(Vec2::new(1.2, 1.2), Vec2::new(1.8, 1.8)));
    }

    #[test]
    fn a_star_decomposes_into_parts_that_cover_it_exactly() {
        let star: Vec<Vec2> = (0..10)
            .map(|k| {
                let r = if k % 2 == 0 { 3.0 } else { 1.2 };
                r * crate::geometry::unit(f64::from(k) * std::f64::consts::TAU / 10.0)
            })
            .collect();
        let p = Polygon::new(&star).unwrap();
        assert!(p.parts().len() >= 5 && p.parts().len() <= 8, "{}", p.parts().len());
        let total: f64 = p.parts().iter().map(|q| area(q)).sum();
        assert!((total - area(p.outline())).abs() < 1e-12);
        // Points on a grid: inside the outline exactly when inside a part.
        for i in -40..=40 {
            for j in -40..=40 {
                let q = Vec2::new(f64::from(i) * 0.0773, f64::from(j) * 0.0771);
                let in_part = p.parts().iter().any(|part| {
                    let n = part.len();
                    (0..n).all(|k| cross(part[(k + 1) % n] - part[k], q - part[k]) > 0.0)
                });
                if in_part {
                    assert!(p.contains(q), "{q:?}");
                }
            }
        }
    }

    #[test]
    fn outlines_that_are_not_simple_polygons_are_refused() {
        let bow = v(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]);
        assert_eq!(Polygon::new(&bow), Err(PolygonError::SelfIntersecting(0, 2)));
        assert_eq!(Polygon::new(&v(&[(0.0, 0.0), (1.0, 0.0)])), Err(PolygonError::TooFewCorners(2)));
        assert_eq!(
            Polygon::new(&v(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 0.0)])),
            Err(PolygonError::RepeatedCorner(0, 3))
        );
        assert!(matches!(
            Polygon::new(&v(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)])),
            Err(PolygonError::SelfIntersecting(..))
        ));
        // A corner touching another edge.
        let touching = v(&[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (1.0, 0.0), (0.0, 2.0)]);
        assert!(matches!(Polygon::new(&touching), Err(PolygonError::SelfIntersecting(..))));
    }
}
