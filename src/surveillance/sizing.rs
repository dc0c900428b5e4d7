//! Exact ring sizing: the fewest agents, and a layout, such that for every
//! target heading and every envelope point some agent sees the target.
//!
//! How it works. Agent i sits at κᵢ = oᵢ + t, where oᵢ = αᵢ − α₁ is its
//! layout offset and t = φ + α₁ − θ_t sweeps every value as the target
//! turns. It sees the target when κᵢ ∈ S (see [`super::visibility`]), so a
//! layout works at one envelope point exactly when the arcs S − oᵢ cover
//! the circle ([`layout_gap`]). Over the envelope:
//!
//! - Case I: S is one arc, and a layout works iff its widest spacing is at
//!   most |S|. |S| is monotone in φ̇d/V_t (its derivative has the sign of
//!   cos(q − π/2) for every ratio), so the binding point is an η extreme of
//!   the envelope. The equally spaced full circle with ⌈2π/min|S|⌉ agents is
//!   then optimal over *every* layout: N points on a circle leave a spacing
//!   of at least 2π/N.
//! - Case II: when the sensor interval contains β₀ (the centre direction;
//!   always at q = π/2, φ̇ > 0), |β(κ)| shrinks towards β₀ as φ̇d/V_t grows,
//!   so S only grows: the point with the smallest ratio binds (certificate
//!   [`Certificate::Exact`]). Otherwise the envelope is checked at sampled
//!   points only ([`Certificate::Sampled`]).
//!
//! Families searched: the full circle (spacing 2π/N) and the paper's half
//! circle (π/N). Any layout needs N·min|S| ≥ 2π, so N is searched upward
//! from that bound, and every smaller N in each family is shown to leave a
//! gap (a witness heading is kept for N − 1).

use super::arcs::{Gap, widest_gap};
use super::envelope::{Envelope, EnvelopeError, Resolved};
use super::feasible::{Case, SpeedLimits};
use super::layout::ceil_count;
use super::sensor::Aperture;
use super::separation::RingMotion;
use super::visibility::{Visible, visible_set};
use crate::geometry::wrap_angle;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::fmt;

/// The layouts searched, also at their old path.
pub use super::layout::Family;

/// No ring needs more agents than this; a search beyond it is an error.
pub const MAX_AGENTS: usize = 10_000;

/// Points sampled along the envelope when no monotonicity argument applies.
const ENVELOPE_SAMPLES: usize = 512;

/// How much of the envelope the result was proven on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Certificate {
    /// Proven for every envelope point (monotonicity in φ̇d/V_t).
    Exact,
    /// Checked at this many envelope points only.
    Sampled { points: usize },
}

/// Why a ring cannot be sized.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SizingError {
    /// The envelope is malformed or infeasible.
    Envelope(EnvelopeError),
    /// At this envelope point no agent anywhere on the ring sees the target
    /// (e.g. case II, φ̇ < 0, q = π/2: β stays near π).
    Unobservable { v_t: f64, spin_d: f64 },
    /// More than [`MAX_AGENTS`] would be needed.
    TooManyAgents,
}

impl fmt::Display for SizingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Envelope(e) => e.fmt(f),
            Self::Unobservable { v_t, spin_d } => write!(
                f,
                "at V_t = {v_t} m/s, φ̇d = {spin_d} m/s no ring agent ever sees the target \
                 (the sensor axis points away from it)"
            ),
            Self::TooManyAgents => write!(f, "more than {MAX_AGENTS} agents would be needed"),
        }
    }
}

impl std::error::Error for SizingError {}

impl From<EnvelopeError> for SizingError {
    fn from(e: EnvelopeError) -> Self {
        Self::Envelope(e)
    }
}

/// A layout one agent short, and where it fails.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shortfall {
    pub family: Family,
    pub count: usize,
    /// The envelope point at which it fails.
    pub motion: RingMotion,
    /// Rotations t = φ + α₁ − θ_t at which no agent sees the target.
    pub gap: Gap,
}

/// The exact answer for one aperture, limits and envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSizing {
    pub case: Case,
    /// The smallest N in the searched families.
    pub count: usize,
    pub family: Family,
    /// α_{i+1} − α_i, rad.
    pub spacing: f64,
    /// The envelope point with the smallest visible set |S| (it binds in case I).
    pub worst: RingMotion,
    /// ⌈2π/min|S|⌉: no layout of any shape does with fewer agents.
    pub lower_bound: usize,
    pub certificate: Certificate,
    /// For N − 1 agents, one failure per family (empty when N − 1 is below
    /// the lower bound, which already rules every layout out, or N = 1).
    pub shortfalls: Vec<Shortfall>,
}

impl ExactSizing {
    /// The ring offsets αᵢ − α₁, rad.
    #[must_use]
    pub fn offsets(&self) -> Vec<f64> {
        self.family.offsets(self.count)
    }

    /// Whether no layout of any shape can do with fewer agents.
    #[must_use]
    pub fn optimal_over_all_layouts(&self) -> bool {
        self.count == self.lower_bound
    }
}

/// The widest set of rotations t at which no agent of the layout `offsets`
/// sees the target at `motion`, or `None` when some agent always does.
#[must_use]
pub fn layout_gap(aperture: &Aperture, offsets: &[f64], motion: RingMotion) -> Option<Gap> {
    let seen = visible_set(motion, aperture).spans();
    let spans: Vec<_> = offsets.iter().flat_map(|&o| seen.iter().map(move |s| s.shifted_back(o))).collect();
    widest_gap(&spans)
}

/// The envelope points that decide coverage, and whether they prove it.
fn check_points(aperture: &Aperture, r: &Resolved) -> (Vec<RingMotion>, Certificate) {
    let ends = || vec![r.low, r.high];
    if r.case == Case::I || r.low == r.high {
        return (ends(), Certificate::Exact);
    }
    let beta0 = if r.low.spin_d > 0.0 { 0.0 } else { PI };
    let centre = wrap_angle(aperture.axis_rad - FRAC_PI_2 - beta0);
    if centre.abs() <= 0.5 * aperture.fov_rad {
        return (ends(), Certificate::Exact);
    }
    let pts = (0..=ENVELOPE_SAMPLES).map(|i| r.along(i as f64 / ENVELOPE_SAMPLES as f64)).collect();
    (pts, Certificate::Sampled { points: ENVELOPE_SAMPLES + 1 })
}

/// Whether the layout `offsets` sees the target for every heading and every
/// envelope point; if not, one failing point and its gap.
pub fn envelope_gap(
    aperture: &Aperture,
    limits: &SpeedLimits,
    envelope: &Envelope,
    offsets: &[f64],
) -> Result<Option<(RingMotion, Gap)>, SizingError> {
    let r = envelope.resolve(limits)?;
    let (pts, _) = check_points(aperture, &r);
    Ok(pts.into_iter().find_map(|m| layout_gap(aperture, offsets, m).map(|g| (m, g))))
}

/// The smallest N, over the full- and half-circle families, that sees the
/// target for every heading and envelope point.
pub fn size_exact(aperture: &Aperture, limits: &SpeedLimits, envelope: &Envelope) -> Result<ExactSizing, SizingError> {
    let r = envelope.resolve(limits)?;
    let (pts, certificate) = check_points(aperture, &r);
    let sets: Vec<(RingMotion, Visible)> = pts.iter().map(|&m| (m, visible_set(m, aperture))).collect();
    let (worst, worst_set) =
        sets.iter().min_by(|a, b| a.1.measure().total_cmp(&b.1.measure())).expect("at least one point");
    let min_measure = worst_set.measure();
    if min_measure <= 0.0 {
        return Err(SizingError::Unobservable { v_t: worst.v_t, spin_d: worst.spin_d });
    }
    // Measure bound: N translates of S cover the circle only if N·|S| ≥ 2π.
    let lower_bound = ceil_count(TAU / min_measure).ok_or(SizingError::TooManyAgents)?;
    let fails = |family: Family, n: usize| -> Option<(RingMotion, Gap)> {
        let offsets = family.offsets(n);
        pts.iter().find_map(|&m| layout_gap(aperture, &offsets, m).map(|g| (m, g)))
    };
    for n in lower_bound..=MAX_AGENTS {
        let Some(family) = Family::ALL.into_iter().find(|&f| fails(f, n).is_none()) else {
            continue;
        };
        let shortfalls = if n > lower_bound {
            Family::ALL
                .into_iter()
                .map(|f| {
                    let (motion, gap) = fails(f, n - 1).expect("searched and failed");
                    Shortfall { family: f, count: n - 1, motion, gap }
                })
                .collect()
        } else {
            Vec::new()
        };
        return Ok(ExactSizing {
            case: r.case,
            count: n,
            family,
            spacing: family.spacing(n),
            worst: *worst,
            lower_bound,
            certificate,
            shortfalls,
        });
    }
    Err(SizingError::TooManyAgents)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_i_closed_form() {
        // q = π/2, worst at φ̇ < 0 apex: L = γ − 2 arcsin(ρ sin(γ/2)).
        let l = SpeedLimits::new(1.0, 2.0).unwrap();
        for deg in [30.0, 45.0, 60.0, 90.0, 120.0, 170.0] {
            let g = f64::to_radians(deg);
            let ap = Aperture::paper(g).unwrap();
            let s = size_exact(&ap, &l, &Envelope::Region(Case::I)).unwrap();
            let len = g - 2.0 * (l.apex_ratio() * (0.5 * g).sin()).asin();
            assert_eq!(s.count, ceil_count(TAU / len).unwrap(), "{deg}°");
            assert_eq!(s.family, Family::FullCircle);
            assert!(s.optimal_over_all_layouts());
            assert_eq!(s.certificate, Certificate::Exact);
            assert!(s.worst.spin_d < 0.0);
        }
    }

    #[test]
    fn unobservable_and_full_turn() {
        let l = SpeedLimits::new(1.0, 2.0).unwrap();
        let ap = Aperture::paper(1.0).unwrap();
        let neg = Envelope::Point { v_t: 0.5, spin_d: -1.5 };
        assert!(matches!(size_exact(&ap, &l, &neg), Err(SizingError::Unobservable { .. })));
        let full = Aperture::paper(TAU).unwrap();
        assert_eq!(size_exact(&full, &l, &neg).unwrap().count, 1);
    }

    #[test]
    fn off_axis_case_ii_is_sampled() {
        let l = SpeedLimits::new(1.0, 2.0).unwrap();
        // Axis 60° off the centre direction, γ/2 = 20°: β₀ outside the sensor.
        let ap = Aperture::new(40f64.to_radians(), 150f64.to_radians()).unwrap();
        let env = Envelope::Range { v_t: (0.3, 0.5), spin_d: (1.5, 1.5) };
        let s = size_exact(&ap, &l, &env);
        // |β| ≤ arcsin(1/3) < 40°: the sensor never reaches the target.
        assert!(matches!(s, Err(SizingError::Unobservable { .. })), "{s:?}");
        let ap = Aperture::new(40f64.to_radians(), 120f64.to_radians()).unwrap();
        let s = size_exact(&ap, &l, &env).unwrap();
        assert!(matches!(s.certificate, Certificate::Sampled { .. }));
    }
}
