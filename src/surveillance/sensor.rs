//! The sensor footprint (Fig. 3): an annular sector fixed to the agent's
//! body, range [L_min, L_max], field of view γ centred on an axis at angle
//! q from the heading (q = π/2: looking left, at the centre of a ring
//! travelled counter-clockwise).
//!
//! A point p is seen from an agent at r with heading θ when
//! L_min ≤ |p − r| ≤ L_max and |∠(p − r) − (θ + q)| ≤ γ/2 (wrapped);
//! points on the edges count as inside. With γ = 2π the sector is a whole
//! annulus.

use crate::geometry::{Vec2, unit, wrap_angle};
use std::f64::consts::{FRAC_PI_2, TAU};
use std::fmt;

/// Points this close (m) to a footprint's boundary count as inside it.
pub const EDGE_TOL: f64 = 1e-9;

/// Bad sensor parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorError {
    /// A parameter is NaN or infinite (`range_max` may be +∞ only in [`Aperture`] use).
    NotFinite(&'static str),
    /// γ ≤ 0.
    FovNotPositive { fov_rad: f64 },
    /// γ > 2π.
    FovAboveFullTurn { fov_rad: f64 },
    /// L_min < 0 or L_min > L_max, or L_max = 0.
    BadRange { range_min: f64, range_max: f64 },
    /// Footprint pieces: k = 0, or each piece would span π or more (not convex).
    BadPieceCount { k: usize },
    /// Footprint pieces with [`PieceFit::Inner`]: the pieces are too coarse to
    /// clear the inner radius inside the outer one.
    TooCoarseForInnerFit { k: usize },
}

impl fmt::Display for SensorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite(what) => write!(f, "sensor {what} must be a finite number"),
            Self::FovNotPositive { fov_rad } => {
                write!(f, "sensor fov must be positive, got {:.4}°", fov_rad.to_degrees())
            }
            Self::FovAboveFullTurn { fov_rad } => {
                write!(f, "sensor fov must be at most 360°, got {:.4}°", fov_rad.to_degrees())
            }
            Self::BadRange { range_min, range_max } => write!(
                f,
                "sensor range must satisfy 0 ≤ range_min ≤ range_max, range_max > 0; \
                 got [{range_min}, {range_max}]"
            ),
            Self::BadPieceCount { k } => {
                write!(f, "cannot split the footprint into {k} convex pieces: need k ≥ 1 and fov/k < 180°")
            }
            Self::TooCoarseForInnerFit { k } => {
                write!(f, "{k} pieces are too coarse for an inner fit of this annulus; use more pieces")
            }
        }
    }
}

impl std::error::Error for SensorError {}

/// The angular part of a sensor: field of view γ and axis q, radians.
/// All that ring sizing needs (the ring radius is assumed in range).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aperture {
    /// γ ∈ (0, 2π].
    pub fov_rad: f64,
    /// q, from the heading, counter-clockwise positive.
    pub axis_rad: f64,
}

impl Aperture {
    /// Validates 0 < γ ≤ 2π and a finite axis.
    pub fn new(fov_rad: f64, axis_rad: f64) -> Result<Self, SensorError> {
        check_fov(fov_rad)?;
        if !axis_rad.is_finite() {
            return Err(SensorError::NotFinite("axis"));
        }
        Ok(Self { fov_rad, axis_rad })
    }

    /// The paper's sensor: axis q = π/2.
    pub fn paper(fov_rad: f64) -> Result<Self, SensorError> {
        Self::new(fov_rad, FRAC_PI_2)
    }

    /// γ = 2π (to 1e-12): every direction is seen.
    #[must_use]
    pub fn is_full_turn(&self) -> bool {
        self.fov_rad >= TAU - 1e-12
    }
}

fn check_fov(fov_rad: f64) -> Result<(), SensorError> {
    if !fov_rad.is_finite() {
        return Err(SensorError::NotFinite("fov"));
    }
    if fov_rad <= 0.0 {
        return Err(SensorError::FovNotPositive { fov_rad });
    }
    if fov_rad > TAU + 1e-12 {
        return Err(SensorError::FovAboveFullTurn { fov_rad });
    }
    Ok(())
}

/// How footprint pieces approximate the curved edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PieceFit {
    /// Pieces lie inside the footprint: outer chords at L_max, inner edge
    /// tangent to the L_min circle.
    Inner,
    /// Pieces cover the footprint: inner chords at L_min, outer edge tangent
    /// to the L_max circle.
    Outer,
}

/// An axis-aligned box, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: Vec2,
    pub max: Vec2,
}

/// A sensor footprint fixed to an agent's body (Fig. 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    /// γ ∈ (0, 2π].
    pub fov_rad: f64,
    /// L_min ≥ 0, m.
    pub range_min: f64,
    /// L_max ≥ L_min, m.
    pub range_max: f64,
    /// q, from the heading, counter-clockwise positive.
    pub axis_rad: f64,
}

impl Sensor {
    /// Validates the parameters (see [`SensorError`]).
    pub fn new(fov_rad: f64, range_min: f64, range_max: f64, axis_rad: f64) -> Result<Self, SensorError> {
        let s = Self { fov_rad, range_min, range_max, axis_rad };
        s.validate()?;
        Ok(s)
    }

    /// Checks a sensor built field by field.
    pub fn validate(&self) -> Result<(), SensorError> {
        Aperture::new(self.fov_rad, self.axis_rad)?;
        if !self.range_min.is_finite() {
            return Err(SensorError::NotFinite("range_min"));
        }
        if !self.range_max.is_finite() {
            return Err(SensorError::NotFinite("range_max"));
        }
        if self.range_min < 0.0 || self.range_min > self.range_max || self.range_max <= 0.0 {
            return Err(SensorError::BadRange { range_min: self.range_min, range_max: self.range_max });
        }
        Ok(())
    }

    #[must_use]
    pub fn aperture(&self) -> Aperture {
        Aperture { fov_rad: self.fov_rad, axis_rad: self.axis_rad }
    }

    fn is_full_turn(&self) -> bool {
        self.aperture().is_full_turn()
    }

    /// How deep `point` lies in the footprint of an agent at
    /// `agent_position` with heading `agent_heading`: its distance to the
    /// footprint's boundary (the two arcs and, below a full turn, the two
    /// edge rays), m; 0 outside. A footprint moved by less than this still
    /// holds the point.
    #[must_use]
    pub fn depth(&self, agent_position: Vec2, agent_heading: f64, point: Vec2) -> f64 {
        let offset = point - agent_position;
        let r = offset.norm();
        if r < self.range_min || r > self.range_max {
            return 0.0;
        }
        let radial = (r - self.range_min).min(self.range_max - r);
        if self.is_full_turn() {
            return radial;
        }
        let half = 0.5 * self.fov_rad;
        let off_axis = crate::geometry::wrap_angle(offset.y.atan2(offset.x) - agent_heading - self.axis_rad).abs();
        if off_axis > half {
            return 0.0;
        }
        // The nearer edge ray: across to it, or to its apex once it points away.
        let to_edge = half - off_axis;
        let edge = if to_edge < FRAC_PI_2 { r * to_edge.sin() } else { r };
        radial.min(edge)
    }

    /// Whether `point` lies in the footprint of an agent at `agent_position`
    /// with heading `agent_heading`. Edges count as inside (to 1e-9).
    #[must_use]
    pub fn contains(&self, agent_position: Vec2, agent_heading: f64, point: Vec2) -> bool {
        FootprintTest::new(self).contains(point - agent_position, agent_heading.sin_cos())
    }

    /// The footprint as `k` convex pieces in the body frame (agent at the
    /// origin, heading along +x), each an isosceles trapezoid listed
    /// counter-clockwise: inner edge at angle a₀, outer at a₀, outer at a₁,
    /// inner at a₁. With L_min = 0 and [`PieceFit::Outer`] the two inner
    /// vertices coincide and the piece is a triangle of three vertices.
    ///
    /// How it works: the sector is cut into k equal wedges of δ = γ/k < π.
    /// A chord at radius R leaves the arc at most R(1 − cos(δ/2)) away, so
    /// [`PieceFit::Outer`] pushes the outer vertices to L_max / cos(δ/2) and
    /// [`PieceFit::Inner`] pushes the inner ones to L_min / cos(δ/2).
    pub fn footprint_pieces(&self, k: usize, fit: PieceFit) -> Result<Vec<Vec<Vec2>>, SensorError> {
        self.validate()?;
        let fov = self.fov_rad.min(TAU);
        let delta = fov / k as f64;
        if k == 0 || delta >= std::f64::consts::PI {
            return Err(SensorError::BadPieceCount { k });
        }
        let stretch = 1.0 / (0.5 * delta).cos();
        let (r_in, r_out) = match fit {
            PieceFit::Outer => (self.range_min, self.range_max * stretch),
            PieceFit::Inner => (self.range_min * stretch, self.range_max),
        };
        if r_in >= r_out {
            return Err(SensorError::TooCoarseForInnerFit { k });
        }
        let first = self.axis_rad - 0.5 * fov;
        Ok((0..k)
            .map(|j| {
                let a0 = first + delta * j as f64;
                let a1 = first + delta * (j + 1) as f64;
                let (u0, u1) = (unit(a0), unit(a1));
                if r_in == 0.0 {
                    vec![Vec2::zeros(), u0 * r_out, u1 * r_out]
                } else {
                    vec![u0 * r_in, u0 * r_out, u1 * r_out, u1 * r_in]
                }
            })
            .collect())
    }

    /// The tight axis-aligned box of the footprint in the world frame.
    ///
    /// How it works: on each ray the footprint spans [L_min, L_max], so the
    /// extremes are the four corners and the points of the outer arc that
    /// face ±x, ±y when those directions are inside the field of view.
    #[must_use]
    pub fn aabb(&self, agent_position: Vec2, agent_heading: f64) -> Aabb {
        let axis = agent_heading + self.axis_rad;
        let half = 0.5 * self.fov_rad.min(TAU);
        let mut pts = Vec::with_capacity(8);
        for a in [axis - half, axis + half] {
            pts.push(unit(a) * self.range_min);
            pts.push(unit(a) * self.range_max);
        }
        for j in 0..4 {
            let a = f64::from(j) * FRAC_PI_2;
            if self.is_full_turn() || wrap_angle(a - axis).abs() <= half {
                pts.push(unit(a) * self.range_max);
            }
        }
        let mut min = Vec2::repeat(f64::INFINITY);
        let mut max = Vec2::repeat(f64::NEG_INFINITY);
        for p in pts {
            min = min.inf(&p);
            max = max.sup(&p);
        }
        Aabb { min: agent_position + min, max: agent_position + max }
    }
}

/// [`Sensor::contains`] with its trigonometry done once, for testing many
/// agents every step: no `atan2`, one sine and cosine of the heading.
///
/// How it works: with the point's offset p in the sensor frame (c along the
/// axis, s across it, r = ‖p‖), the point is inside when L_min ≤ r ≤ L_max
/// and e = |s|·cos(γ/2) − c·sin(γ/2) ≤ 0, which is r·sin(angle − γ/2) ≤ 0.
/// Points within [`EDGE_TOL`] (m) of the boundary count as inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootprintTest {
    inner_sq: f64,
    outer_sq: f64,
    /// (sin q, cos q)
    axis: (f64, f64),
    /// (sin γ/2, cos γ/2), or None when γ = 2π (every bearing).
    half: Option<(f64, f64)>,
}

impl FootprintTest {
    #[must_use]
    pub fn new(sensor: &Sensor) -> Self {
        let inner = (sensor.range_min - EDGE_TOL).max(0.0);
        let outer = sensor.range_max + EDGE_TOL;
        let half = 0.5 * sensor.fov_rad;
        Self {
            inner_sq: inner * inner,
            outer_sq: outer * outer,
            axis: sensor.axis_rad.sin_cos(),
            half: (half < std::f64::consts::PI).then(|| half.sin_cos()),
        }
    }

    /// `offset` from the agent to the point in the world frame; `(sin θ, cos θ)` of the heading.
    #[inline]
    #[must_use]
    pub fn contains(&self, offset: Vec2, (sin_h, cos_h): (f64, f64)) -> bool {
        let r_sq = offset.norm_squared();
        if r_sq > self.outer_sq || r_sq < self.inner_sq {
            return false;
        }
        let Some((sin_half, cos_half)) = self.half else { return true };
        // Axis direction in the world: the heading turned by q.
        let (sin_q, cos_q) = self.axis;
        let ax = cos_h * cos_q - sin_h * sin_q;
        let ay = sin_h * cos_q + cos_h * sin_q;
        let c = offset.x * ax + offset.y * ay; // along the axis
        let s = (offset.y * ax - offset.x * ay).abs(); // across it
        let e = s * cos_half - c * sin_half;
        if e <= 0.0 {
            return true;
        }
        // Outside the wedge: its distance is e when the nearer edge ray is the
        // closest feature, else the distance to the apex.
        let toward_edge = c * cos_half + s * sin_half > 0.0;
        let distance_sq = if toward_edge { e * e } else { r_sq };
        distance_sq <= EDGE_TOL * EDGE_TOL
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::cross;
    use std::f64::consts::PI;

    fn sensor(fov_deg: f64) -> Sensor {
        Sensor::new(fov_deg.to_radians(), 2.0, 8.0, FRAC_PI_2).unwrap()
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(matches!(Sensor::new(0.0, 1.0, 2.0, 0.0), Err(SensorError::FovNotPositive { .. })));
        assert!(matches!(Sensor::new(7.0, 1.0, 2.0, 0.0), Err(SensorError::FovAboveFullTurn { .. })));
        assert!(matches!(Sensor::new(1.0, 3.0, 2.0, 0.0), Err(SensorError::BadRange { .. })));
        assert!(matches!(Sensor::new(1.0, -1.0, 2.0, 0.0), Err(SensorError::BadRange { .. })));
        assert!(matches!(Sensor::new(1.0, 0.0, f64::NAN, 0.0), Err(SensorError::NotFinite("range_max"))));
        assert!(Sensor::new(TAU, 0.0, 1.0, 0.0).is_ok());
    }

    /// The depth is the largest shift that keeps the point inside: moved by
    /// 0.999 of it in any direction the point stays in, and some shift of
    /// 1.02 of it puts it out.
    #[test]
    fn depth_is_the_largest_shift_that_keeps_the_point_inside() {
        let mut rng = crate::rng::Rng::new(9);
        for fov in [60.0, 90.0, 200.0, 360.0] {
            let s = sensor(fov);
            let (at, heading) = (Vec2::new(1.0, -2.0), 0.4);
            let mut checked = 0;
            for _ in 0..300 {
                let p = at + Vec2::new(rng.uniform(-9.0, 9.0), rng.uniform(-9.0, 9.0));
                let d = s.depth(at, heading, p);
                if d == 0.0 {
                    continue;
                }
                checked += 1;
                let directions = (0..360).map(|k| f64::from(k).to_radians()).map(|a| Vec2::new(a.cos(), a.sin()));
                let mut escaped = false;
                for u in directions {
                    assert!(s.contains(at, heading, p + u * (0.999 * d)), "fov {fov}: {p:?} depth {d}");
                    escaped |= !s.contains(at, heading, p + u * (1.02 * d));
                }
                assert!(escaped, "fov {fov}: {p:?} depth {d} is not the largest");
            }
            assert!(checked > 10);
        }
    }

    #[test]
    fn contains_edges_and_outside() {
        let s = sensor(90.0);
        let p = Vec2::new(1.0, -1.0);
        let h = 0.3; // axis at 0.3 + π/2
        let at = |r: f64, off_deg: f64| p + unit(h + FRAC_PI_2 + off_deg.to_radians()) * r;
        assert!(s.contains(p, h, at(5.0, 0.0)));
        assert!(s.contains(p, h, at(2.0, 45.0)), "inner corner");
        assert!(s.contains(p, h, at(8.0, -45.0)), "outer corner");
        assert!(s.contains(p, h, at(5.0, 45.0)), "side edge");
        assert!(!s.contains(p, h, at(5.0, 45.01)));
        assert!(!s.contains(p, h, at(5.0, -45.01)));
        assert!(!s.contains(p, h, at(1.99, 0.0)));
        assert!(!s.contains(p, h, at(8.01, 0.0)));
        assert!(!s.contains(p, h, at(5.0, 180.0)));
        // Wrap-around: axis near π, point just across the branch cut.
        let s2 = Sensor::new(0.2, 0.0, 10.0, PI - 0.05).unwrap();
        assert!(s2.contains(Vec2::zeros(), 0.0, unit(-PI + 0.02) * 3.0));
        assert!(!s2.contains(Vec2::zeros(), 0.0, unit(-PI + 0.1) * 3.0));
    }

    #[test]
    fn full_turn_is_an_annulus() {
        let s = Sensor::new(TAU, 1.0, 2.0, 0.7).unwrap();
        for k in 0..36 {
            let a = f64::from(k) * 10f64.to_radians();
            assert!(s.contains(Vec2::zeros(), 0.0, unit(a) * 1.5));
            assert!(!s.contains(Vec2::zeros(), 0.0, unit(a) * 0.9));
        }
        let apex = Sensor::new(1.0, 0.0, 2.0, 0.0).unwrap();
        assert!(apex.contains(Vec2::zeros(), 0.0, Vec2::zeros()));
    }

    /// Point-in-convex-polygon, counter-clockwise vertices.
    fn in_poly(poly: &[Vec2], p: Vec2) -> bool {
        (0..poly.len()).all(|i| cross(poly[(i + 1) % poly.len()] - poly[i], p - poly[i]) >= -1e-12)
    }

    #[test]
    fn pieces_are_convex_and_bracket_the_footprint() {
        for (fov_deg, r_min) in [(90.0, 2.0), (360.0, 2.0), (200.0, 0.0), (30.0, 7.0)] {
            let s = Sensor::new(f64::to_radians(fov_deg), r_min, 8.0, FRAC_PI_2).unwrap();
            let k = 8;
            let outer = s.footprint_pieces(k, PieceFit::Outer).unwrap();
            let inner = s.footprint_pieces(k, PieceFit::Inner).unwrap();
            assert_eq!(outer.len(), k);
            for poly in outer.iter().chain(&inner) {
                let n = poly.len();
                for i in 0..n {
                    let (a, b, c) = (poly[i], poly[(i + 1) % n], poly[(i + 2) % n]);
                    assert!(cross(b - a, c - b) > 0.0, "{fov_deg}°: not strictly convex CCW");
                }
            }
            // Grid of body-frame points: inside an inner piece ⇒ in the
            // footprint ⇒ inside an outer piece.
            let mut seen = 0;
            for i in -90..=90 {
                for j in -90..=90 {
                    let p = Vec2::new(f64::from(i), f64::from(j)) * 0.1;
                    let inside = s.contains(Vec2::zeros(), 0.0, p);
                    if inner.iter().any(|poly| in_poly(poly, p)) {
                        assert!(inside, "{fov_deg}°: inner piece leaks at {p:?}");
                    }
                    if inside {
                        seen += 1;
                        assert!(outer.iter().any(|poly| in_poly(poly, p)), "{fov_deg}°: {p:?} uncovered");
                    }
                }
            }
            assert!(seen > 100);
        }
        let s = sensor(90.0);
        assert_eq!(s.footprint_pieces(0, PieceFit::Outer), Err(SensorError::BadPieceCount { k: 0 }));
        let wide = Sensor::new(TAU, 2.0, 8.0, 0.0).unwrap();
        assert_eq!(wide.footprint_pieces(2, PieceFit::Outer), Err(SensorError::BadPieceCount { k: 2 }));
        let thin = Sensor::new(3.0, 7.9, 8.0, 0.0).unwrap();
        assert_eq!(thin.footprint_pieces(1, PieceFit::Inner), Err(SensorError::TooCoarseForInnerFit { k: 1 }));
    }

    #[test]
    fn aabb_is_tight() {
        let p = Vec2::new(3.0, -2.0);
        for (fov_deg, axis_deg, heading) in
            [(90.0, 90.0, 0.0), (360.0, 0.0, 1.0), (60.0, 0.0, 2.5), (270.0, 45.0, -0.4)]
        {
            let s = Sensor::new(f64::to_radians(fov_deg), 2.0, 8.0, f64::to_radians(axis_deg)).unwrap();
            let b = s.aabb(p, heading);
            // Every sampled footprint point is in the box, and the samples
            // reach every side of it.
            let mut lo = Vec2::repeat(f64::INFINITY);
            let mut hi = Vec2::repeat(f64::NEG_INFINITY);
            for i in 0..=2000 {
                let a = heading + s.axis_rad + (f64::from(i) / 2000.0 - 0.5) * s.fov_rad;
                for r in [2.0, 5.0, 8.0] {
                    let q = p + unit(a) * r;
                    assert!(s.contains(p, heading, q));
                    assert!(q.x >= b.min.x - 1e-9 && q.y >= b.min.y - 1e-9);
                    assert!(q.x <= b.max.x + 1e-9 && q.y <= b.max.y + 1e-9);
                    lo = lo.inf(&q);
                    hi = hi.sup(&q);
                }
            }
            assert!((lo - b.min).norm() < 1e-4 && (hi - b.max).norm() < 1e-4, "{fov_deg}°: {b:?}");
        }
    }
}
