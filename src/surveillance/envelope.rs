//! The operating envelope a ring must handle: the set of (V_t, φ̇d) pairs.
//!
//! β depends on (V_t, φ̇d) only through their direction η = atan2(φ̇d, V_t)
//! (scale both and β(κ) is unchanged), so an envelope matters to sizing
//! through the interval of η it spans. Every envelope here is convex, so
//! that interval runs between two of its points, `low` and `high`, and the
//! segment between them sweeps it.

use super::feasible::{Case, Infeasible, SpeedLimits};
use super::separation::RingMotion;
use std::fmt;

/// The (V_t, φ̇d) pairs a ring must handle; φ̇ is signed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Envelope {
    /// One operating point.
    Point { v_t: f64, spin_d: f64 },
    /// The closed box [v_t.0, v_t.1] × [spin_d.0, spin_d.1]; it must lie
    /// inside one region of eq. (10).
    Range { v_t: (f64, f64), spin_d: (f64, f64) },
    /// A whole region of Fig. 4: region I with φ̇ of either sign, region II
    /// with φ̇ > 0 (the paper's case-II requirement; use a `Range` for
    /// φ̇ < 0).
    Region(Case),
}

impl fmt::Display for Envelope {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Point { v_t, spin_d } => write!(f, "V_t = {v_t} m/s, φ̇d = {spin_d} m/s"),
            Self::Range { v_t, spin_d } => {
                write!(f, "V_t ∈ [{}, {}] m/s, φ̇d ∈ [{}, {}] m/s", v_t.0, v_t.1, spin_d.0, spin_d.1)
            }
            Self::Region(Case::I) => f.write_str("all of region I (φ̇ either sign)"),
            Self::Region(Case::II) => f.write_str("all of region II (φ̇ > 0)"),
        }
    }
}

/// Why an envelope cannot be sized.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EnvelopeError {
    /// A range with lo > hi, or a NaN bound.
    BadRange,
    /// A point of the envelope is outside both regions of eq. (10).
    Infeasible { v_t: f64, spin_d: f64, reason: Infeasible },
    /// The envelope reaches into both regions, or both signs of φ̇ in region
    /// II: the ring speeds would have to pass through an infeasible band.
    Straddles,
}

impl fmt::Display for EnvelopeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadRange => f.write_str("envelope ranges must be finite with lo ≤ hi"),
            Self::Infeasible { v_t, spin_d, reason } => {
                write!(f, "(V_t = {v_t}, φ̇d = {spin_d}) is infeasible: {reason}")
            }
            Self::Straddles => f.write_str(
                "the envelope must stay inside one region of eq. (10) (case I, or case II with one sign of φ̇)",
            ),
        }
    }
}

impl std::error::Error for EnvelopeError {}

/// An envelope checked against the limits: its case and the two points
/// with the smallest and largest η.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    pub case: Case,
    /// Smallest η = atan2(φ̇d, V_t).
    pub low: RingMotion,
    /// Largest η.
    pub high: RingMotion,
}

impl Resolved {
    /// The point at fraction s ∈ [0, 1] of the segment low → high; η runs
    /// monotonically from low's to high's.
    #[must_use]
    pub fn along(&self, s: f64) -> RingMotion {
        RingMotion::new(
            self.low.v_t + s * (self.high.v_t - self.low.v_t),
            self.low.spin_d + s * (self.high.spin_d - self.low.spin_d),
        )
    }
}

fn eta(m: &RingMotion) -> f64 {
    m.spin_d.atan2(m.v_t)
}

impl Envelope {
    /// Checks feasibility (every corner in the same region) and finds the
    /// η extremes.
    pub fn resolve(&self, limits: &SpeedLimits) -> Result<Resolved, EnvelopeError> {
        let corners: Vec<RingMotion> = match *self {
            Self::Point { v_t, spin_d } => vec![RingMotion::new(v_t, spin_d)],
            Self::Range { v_t, spin_d } => {
                let ok = |r: (f64, f64)| r.0.is_finite() && r.1.is_finite() && r.0 <= r.1;
                if !ok(v_t) || !ok(spin_d) {
                    return Err(EnvelopeError::BadRange);
                }
                [(v_t.0, spin_d.0), (v_t.1, spin_d.0), (v_t.0, spin_d.1), (v_t.1, spin_d.1)]
                    .map(|(v, w)| RingMotion::new(v, w))
                    .to_vec()
            }
            Self::Region(Case::I) => {
                let (v, w) = limits.apex(Case::I);
                vec![RingMotion::new(v, -w), RingMotion::new(v, w)]
            }
            Self::Region(Case::II) => {
                let (v, w) = limits.apex(Case::II);
                // The segment from the apex to V_t = 0 at the same φ̇d lies in
                // region II and sweeps η from the apex's up to π/2.
                vec![RingMotion::new(v, w), RingMotion::new(0.0, w)]
            }
        };
        let mut case = None;
        let mut sign = 0.0;
        for m in &corners {
            let c = limits.classify(m.v_t, m.spin_d).map_err(|reason| EnvelopeError::Infeasible {
                v_t: m.v_t,
                spin_d: m.spin_d,
                reason,
            })?;
            if case.is_some_and(|k| k != c) {
                return Err(EnvelopeError::Straddles);
            }
            if c == Case::II {
                if sign * m.spin_d < 0.0 {
                    return Err(EnvelopeError::Straddles);
                }
                sign = m.spin_d.signum();
            }
            case = Some(c);
        }
        let by_eta = |a: &&RingMotion, b: &&RingMotion| eta(a).total_cmp(&eta(b));
        let low = *corners.iter().min_by(by_eta).expect("at least one corner");
        let high = *corners.iter().max_by(by_eta).expect("at least one corner");
        Ok(Resolved { case: case.expect("at least one corner"), low, high })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_resolve_to_their_apexes() {
        let l = SpeedLimits::new(1.0, 2.0).unwrap();
        let r = Envelope::Region(Case::I).resolve(&l).unwrap();
        assert_eq!(r.case, Case::I);
        assert_eq!((r.low.v_t, r.low.spin_d), (1.5, -0.5));
        assert_eq!((r.high.v_t, r.high.spin_d), (1.5, 0.5));
        let r = Envelope::Region(Case::II).resolve(&l).unwrap();
        assert_eq!(r.case, Case::II);
        assert_eq!((r.low.v_t, r.low.spin_d), (0.5, 1.5));
        assert_eq!(r.high.v_t, 0.0);
        for i in 0..=10 {
            let m = r.along(f64::from(i) / 10.0);
            assert_eq!(l.classify(m.v_t, m.spin_d), Ok(Case::II));
        }
    }

    #[test]
    fn ranges_must_stay_in_one_region() {
        let l = SpeedLimits::new(1.0, 2.0).unwrap();
        let r = Envelope::Range { v_t: (1.4, 1.6), spin_d: (-0.2, 0.3) }.resolve(&l).unwrap();
        assert_eq!((r.low.v_t, r.low.spin_d), (1.4, -0.2));
        assert_eq!((r.high.v_t, r.high.spin_d), (1.4, 0.3));
        assert!(matches!(
            Envelope::Range { v_t: (1.5, 1.6), spin_d: (0.0, 0.45) }.resolve(&l),
            Err(EnvelopeError::Infeasible { v_t: 1.6, spin_d: 0.45, reason: Infeasible::TooFast { .. } })
        ));
        assert_eq!(Envelope::Range { v_t: (0.1, 0.2), spin_d: (-1.5, 1.5) }.resolve(&l), Err(EnvelopeError::Straddles));
        assert_eq!(Envelope::Range { v_t: (0.2, 0.1), spin_d: (1.5, 1.5) }.resolve(&l), Err(EnvelopeError::BadRange));
        let e = Envelope::Point { v_t: 1.0, spin_d: 1.0 }.resolve(&l).unwrap_err();
        assert!(e.to_string().contains("below speed_min"), "{e}");
    }
}
