//! A sensor footprint: the annular sector an agent's sensor sees.
//!
//! The sensor sits at the agent's centre. Its footprint, in the agent's
//! frame (x along the heading), is the set of points at range
//! ρ ∈ [L_min, L_max] whose bearing lies within γ/2 of the sensor axis,
//! which points at angle q from the heading (q = 90°: looking left).
//!
//! # How membership is decided
//!
//! - [`SectorSpec::contains`], used every step, is exact and analytic. With
//!   the point's offset p in the sensor frame (c along the axis, s across it,
//!   r = ‖p‖), the point is inside when L_min ≤ r ≤ L_max and its angle from
//!   the axis is at most γ/2, decided without `atan2`: the signed distance
//!   to the nearer edge line is e = |s|·cos(γ/2) − c·sin(γ/2), and e ≤ 0
//!   exactly when the angle is within γ/2.
//! - [`ParrySector`] builds the same set from parry primitives. An annular
//!   sector is not convex and parry's `Compound` can only express unions,
//!   so it is the CSG (ball of radius L_max) ∩ wedge ∖ (open ball of radius
//!   L_min), where the wedge is a convex polygon for γ ≤ 180° and the union
//!   of two above. Every piece answers parry's `PointQuery`, so the two
//!   tests agree (tested at random poses and on the edges), and the parry
//!   form serves parry calls on posed shapes.
//! - [`SectorSpec::compound`] is an inscribed `Compound` of convex
//!   trapezoids, for parry queries against shapes with extent (its outer arc
//!   is a polygon, off by at most L_max·(1 − cos(γ/2k)) for k pieces).
//!
//! The footprint is closed: points within [`EDGE_TOLERANCE`] of an edge count
//! as inside, so a point computed to lie on an edge is inside whatever the
//! round-off.

use crate::geometry::{Vec2, unit};
use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::parry::query::PointQuery;
use rapier2d_f64::parry::shape::{Ball, Compound, ConvexPolygon, SharedShape};
use std::f64::consts::{PI, TAU};

/// Points within this distance (m) of the footprint's boundary are inside.
pub const EDGE_TOLERANCE: f64 = 1e-9;

/// An annular-sector footprint: field of view γ, range [L_min, L_max], axis q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectorSpec {
    /// γ, rad, in (0, 2π].
    pub fov: f64,
    /// L_min, m, ≥ 0.
    pub range_min: f64,
    /// L_max, m, > L_min.
    pub range_max: f64,
    /// q, rad: the axis's angle from the heading, counter-clockwise.
    pub axis: f64,
}

impl SectorSpec {
    /// The footprint with the default axis q = 90° (looking left of the heading).
    #[must_use]
    pub fn new(fov: f64, range_min: f64, range_max: f64) -> Self {
        Self { fov, range_min, range_max, axis: PI / 2.0 }
    }

    #[must_use]
    pub fn axis(mut self, axis: f64) -> Self {
        self.axis = axis;
        self
    }

    /// True when the parameters describe a non-empty sector.
    #[must_use]
    pub fn is_valid(&self) -> bool {
        self.fov > 0.0
            && self.fov <= TAU
            && self.range_min >= 0.0
            && self.range_max > self.range_min
            && self.range_max.is_finite()
            && self.axis.is_finite()
    }

    /// Is `point` inside the footprint of a sensor on an agent at `position`
    /// with `heading` (rad)? Exact, closed (see the module docs).
    ///
    /// ```
    /// use vigil::geometry::Vec2;
    /// use vigil::sim::physics::SectorSpec;
    /// let sensor = SectorSpec::new(90f64.to_radians(), 2.0, 8.0); // looks left
    /// assert!(sensor.contains(Vec2::zeros(), 0.0, Vec2::new(0.0, 5.0)));
    /// assert!(!sensor.contains(Vec2::zeros(), 0.0, Vec2::new(5.0, 0.0)));
    /// assert!(sensor.contains(Vec2::zeros(), 0.0, Vec2::new(0.0, 8.0))); // on the outer arc
    /// ```
    #[must_use]
    pub fn contains(&self, position: Vec2, heading: f64, point: Vec2) -> bool {
        SectorTest::new(self).contains(point - position, heading.sin_cos())
    }

    /// Is `offset`, given in the agent's frame (x along the heading), inside?
    #[must_use]
    pub fn contains_local(&self, offset: Vec2) -> bool {
        SectorTest::new(self).contains(offset, (0.0, 1.0))
    }

    /// The pose of the sensor frame (x along the axis) for an agent pose.
    #[must_use]
    pub fn sensor_pose(&self, position: Vec2, heading: f64) -> Pose {
        Pose::new(Vector::new(position.x, position.y), heading + self.axis)
    }

    /// The footprint as parry primitives (exact; see [`ParrySector`]).
    #[must_use]
    pub fn parry_shape(&self) -> ParrySector {
        ParrySector::new(self)
    }

    /// The footprint as a `Compound` of `pieces` convex trapezoids in the
    /// sensor frame (x along the axis), inscribed in the arcs.
    #[must_use]
    pub fn compound(&self, pieces: usize) -> Compound {
        let pieces = pieces.max(1);
        let half = 0.5 * self.fov;
        let step = self.fov / pieces as f64;
        let point = |r: f64, a: f64| Vector::new(r * a.cos(), r * a.sin());
        let shapes = (0..pieces)
            .filter_map(|k| {
                let (a0, a1) = (-half + step * k as f64, -half + step * (k + 1) as f64);
                let mut corners = vec![point(self.range_max, a0), point(self.range_max, a1)];
                if self.range_min > 0.0 {
                    corners.extend([point(self.range_min, a1), point(self.range_min, a0)]);
                } else {
                    corners.push(Vector::ZERO);
                }
                ConvexPolygon::from_convex_hull(&corners).map(|p| (Pose::identity(), SharedShape::new(p)))
            })
            .collect();
        Compound::new(shapes)
    }
}

/// The analytic test with its trigonometry done once: what the plant runs
/// for every agent every step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SectorTest {
    inner_sq: f64,
    outer_sq: f64,
    /// (sin q, cos q)
    axis: (f64, f64),
    /// (sin γ/2, cos γ/2), or None when γ = 2π (every bearing).
    half: Option<(f64, f64)>,
}

impl SectorTest {
    pub(crate) fn new(spec: &SectorSpec) -> Self {
        let inner = (spec.range_min - EDGE_TOLERANCE).max(0.0);
        let outer = spec.range_max + EDGE_TOLERANCE;
        let half = 0.5 * spec.fov;
        Self {
            inner_sq: inner * inner,
            outer_sq: outer * outer,
            axis: spec.axis.sin_cos(),
            half: (half < PI).then(|| half.sin_cos()),
        }
    }

    /// `offset` from the sensor in the world frame; `(sin θ, cos θ)` of the heading.
    #[inline]
    pub(crate) fn contains(&self, offset: Vec2, (sin_h, cos_h): (f64, f64)) -> bool {
        let r_sq = offset.norm_squared();
        if r_sq > self.outer_sq || r_sq < self.inner_sq {
            return false;
        }
        let Some((sin_half, cos_half)) = self.half else { return true };
        // Axis direction in the world: heading rotated by q.
        let (sin_q, cos_q) = self.axis;
        let ax = cos_h * cos_q - sin_h * sin_q;
        let ay = sin_h * cos_q + cos_h * sin_q;
        let c = offset.x * ax + offset.y * ay; // along the axis
        let s = (offset.y * ax - offset.x * ay).abs(); // across it
        // e = r·sin(angle − γ/2): ≤ 0 inside the wedge.
        let e = s * cos_half - c * sin_half;
        if e <= 0.0 {
            return true;
        }
        // Outside the wedge: distance to it is e if the nearer edge ray is
        // the closest feature, else the distance to the apex.
        let toward_edge = c * cos_half + s * sin_half > 0.0;
        let distance_sq = if toward_edge { e * e } else { r_sq };
        distance_sq <= EDGE_TOLERANCE * EDGE_TOLERANCE
    }
}

/// The footprint as parry shapes in the sensor frame (x along the axis):
/// (ball L_max) ∩ wedge ∖ (open ball L_min). Exact: each piece is a parry
/// primitive answering `PointQuery`.
#[derive(Debug, Clone)]
pub struct ParrySector {
    pub outer: Ball,
    /// None when L_min = 0.
    pub inner: Option<Ball>,
    /// Convex polygons whose union is the wedge |bearing| ≤ γ/2 (within
    /// L_max): one for γ ≤ 180°, two halves above, none for γ = 360°.
    pub wedge: Vec<ConvexPolygon>,
}

impl ParrySector {
    #[must_use]
    pub fn new(spec: &SectorSpec) -> Self {
        let half = 0.5 * spec.fov;
        let wedge = if half >= PI {
            Vec::new()
        } else if half <= PI / 2.0 {
            vec![wedge_polygon(0.0, half, spec.range_max)]
        } else {
            // A reflex wedge is not convex: two convex halves, split at the axis.
            let quarter = 0.5 * half;
            vec![wedge_polygon(-quarter, quarter, spec.range_max), wedge_polygon(quarter, quarter, spec.range_max)]
        };
        Self {
            outer: Ball::new(spec.range_max),
            inner: (spec.range_min > 0.0).then(|| Ball::new(spec.range_min)),
            wedge,
        }
    }

    /// Is the world point `point` inside, for the sensor frame `sensor` (see
    /// [`SectorSpec::sensor_pose`])? Closed within [`EDGE_TOLERANCE`].
    ///
    /// Only solid distances (zero inside) and the ball's analytic projection
    /// are used: parry's GJK-based projection of a point lying on a
    /// polygon's edge onto that polygon's boundary can land on a far vertex.
    #[must_use]
    pub fn contains(&self, sensor: &Pose, point: Vector) -> bool {
        let in_closed = |shape: &dyn PointQuery| shape.distance_to_point(sensor, point, true) <= EDGE_TOLERANCE;
        if !in_closed(&self.outer) {
            return false;
        }
        if let Some(inner) = &self.inner {
            // Inside the open inner disc by more than the tolerance: excluded.
            let p = inner.project_point(sensor, point, false);
            if p.is_inside && (p.point - point).length() > EDGE_TOLERANCE {
                return false;
            }
        }
        self.wedge.is_empty() || self.wedge.iter().any(|w| in_closed(w))
    }
}

/// Convex polygon: apex at the origin, bearings `centre ± half` (half ≤ 90°),
/// far side at radius 2·reach so that it covers the disc of radius `reach`.
fn wedge_polygon(centre: f64, half: f64, reach: f64) -> ConvexPolygon {
    // Four arcs of at most 45° on radius 2·reach: the chords stay beyond
    // 2·reach·cos(22.5°) > reach.
    let far = 2.0 * reach;
    let mut points = vec![Vector::ZERO];
    for k in 0..=4 {
        let v: Vec2 = far * unit(centre - half + 0.5 * half * f64::from(k));
        points.push(Vector::new(v.x, v.y));
    }
    ConvexPolygon::from_convex_hull(&points).expect("a wedge of positive angle is a polygon")
}
