//! A sensor footprint: the annular sector an agent's sensor sees.
//!
//! The sensor sits at the agent's centre. Its footprint, in the agent's
//! frame (x along the heading), is the set of points at range
//! ρ ∈ [L_min, L_max] whose bearing lies within γ/2 of the sensor axis,
//! which points at angle q from the heading (q = 90°: looking left).
//!
//! # How membership is decided
//!
//! - [`FootprintTest`](crate::surveillance::FootprintTest), used every step,
//!   is exact and analytic, without `atan2` (pure math, in `surveillance`).
//! - [`ParrySector`] builds the same set from parry primitives. An annular
//!   sector is not convex and parry's `Compound` can only express unions,
//!   so it is the CSG (ball of radius L_max) ∩ wedge ∖ (open ball of radius
//!   L_min), where the wedge is a convex polygon for γ ≤ 180° and the union
//!   of two above. Every piece answers parry's `PointQuery`, so the two
//!   tests agree (tested at random poses and on the edges), and the parry
//!   form serves parry calls on posed shapes.
//! - [`compound`] is an inscribed `Compound` of convex
//!   trapezoids, for parry queries against shapes with extent (its outer arc
//!   is a polygon, off by at most L_max·(1 − cos(γ/2k)) for k pieces).
//!
//! The footprint is closed: points within [`EDGE_TOLERANCE`] of an edge count
//! as inside, so a point computed to lie on an edge is inside whatever the
//! round-off.

use crate::geometry::{Vec2, unit};
use crate::surveillance::{EDGE_TOL, PieceFit, Sensor, SensorError};
use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::parry::query::PointQuery;
use rapier2d_f64::parry::shape::{Ball, Compound, ConvexPolygon, SharedShape};
use std::f64::consts::PI;

/// Points within this distance (m) of the footprint's boundary are inside.
pub const EDGE_TOLERANCE: f64 = EDGE_TOL;

/// The pose of the sensor frame (x along the axis) for an agent pose.
#[must_use]
pub fn sensor_pose(sensor: &Sensor, position: Vec2, heading: f64) -> Pose {
    Pose::new(Vector::new(position.x, position.y), heading + sensor.axis_rad)
}

/// The footprint as a `Compound` of `pieces` convex trapezoids in the
/// agent's body frame, inscribed in the arcs ([`Sensor::footprint_pieces`]).
pub fn compound(sensor: &Sensor, pieces: usize) -> Result<Compound, SensorError> {
    let shapes = sensor
        .footprint_pieces(pieces, PieceFit::Inner)?
        .into_iter()
        .filter_map(|corners| {
            let corners: Vec<Vector> = corners.iter().map(|c| Vector::new(c.x, c.y)).collect();
            ConvexPolygon::from_convex_hull(&corners).map(|p| (Pose::identity(), SharedShape::new(p)))
        })
        .collect();
    Ok(Compound::new(shapes))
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
    pub fn new(spec: &Sensor) -> Self {
        let half = 0.5 * spec.fov_rad;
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
    /// [`sensor_pose`])? Closed within [`EDGE_TOLERANCE`].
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
