//! Eq. (10): the (V_t, φ̇d) pairs that keep every ring agent's speed inside
//! [V_min, V_max], split into the paper's regions I and II (Fig. 4).
//!
//! On the ring an agent's speed is |V_t − |φ̇d|| at its slowest and
//! V_t + |φ̇d| at its fastest (eq. 9, over all κ), so the pair is feasible
//! when
//!
//! | region | condition |
//! | --- | --- |
//! | I  (V_t ≥ \|φ̇\|d) | V_t − \|φ̇d\| ≥ V_min and V_t + \|φ̇d\| ≤ V_max |
//! | II (\|φ̇\|d > V_t) | \|φ̇d\| − V_t ≥ V_min and V_t + \|φ̇d\| ≤ V_max |
//!
//! Region I is a diamond with corners (V_min, 0), (V_max, 0) and the apexes
//! ((V_max+V_min)/2, ±(V_max−V_min)/2); region II is two triangles with
//! corners (0, ±V_min), (0, ±V_max) and the apexes ((V_max−V_min)/2,
//! ±(V_max+V_min)/2). Both are convex, and they never touch: between them
//! an agent would have to stop.

use serde::Serialize;
use std::fmt;

/// The paper's two operating cases (Fig. 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Case {
    /// V_t ≥ |φ̇|d: the target outruns the spin; β takes every value.
    #[serde(rename = "I")]
    I,
    /// |φ̇|d > V_t: the spin dominates; β stays within ±max|β| (eq. 15).
    #[serde(rename = "II")]
    II,
}

impl fmt::Display for Case {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Case::I => "I",
            Case::II => "II",
        })
    }
}

/// Bad agent speed limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LimitsError {
    /// A limit is NaN or infinite.
    NotFinite,
    /// V_min must be positive: the paper's unicycles never stop (eq. 7).
    MinNotPositive { v_min: f64 },
    /// V_min must be below V_max.
    MinNotBelowMax { v_min: f64, v_max: f64 },
}

impl fmt::Display for LimitsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite => f.write_str("speed limits must be finite numbers"),
            Self::MinNotPositive { v_min } => {
                write!(f, "speed_min must be positive (agents never stop), got {v_min}")
            }
            Self::MinNotBelowMax { v_min, v_max } => {
                write!(f, "speed_min ({v_min}) must be below speed_max ({v_max})")
            }
        }
    }
}

impl std::error::Error for LimitsError {}

/// Why a (V_t, φ̇d) pair is outside both regions of eq. (10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Infeasible {
    /// V_t or φ̇d is NaN or infinite.
    NotFinite,
    /// The target's speed is negative (eq. 7 has V_t > 0).
    NegativeTargetSpeed { v_t: f64 },
    /// Eq. (10), first line: the slowest agent, |V_t − |φ̇d||, is below V_min.
    TooSlow { slowest: f64, v_min: f64 },
    /// Eq. (10), second line: the fastest agent, V_t + |φ̇d|, is above V_max.
    TooFast { fastest: f64, v_max: f64 },
    /// Both lines of eq. (10) fail.
    TooSlowAndTooFast { slowest: f64, v_min: f64, fastest: f64, v_max: f64 },
}

impl fmt::Display for Infeasible {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite => f.write_str("target speed and spin must be finite"),
            Self::NegativeTargetSpeed { v_t } => {
                write!(f, "target speed must not be negative, got {v_t}")
            }
            Self::TooSlow { slowest, v_min } => {
                write!(f, "the slowest ring agent would move at {slowest} m/s, below speed_min {v_min}")
            }
            Self::TooFast { fastest, v_max } => {
                write!(f, "the fastest ring agent would move at {fastest} m/s, above speed_max {v_max}")
            }
            Self::TooSlowAndTooFast { slowest, v_min, fastest, v_max } => write!(
                f,
                "ring agents would move between {slowest} and {fastest} m/s, \
                 outside [{v_min}, {v_max}]"
            ),
        }
    }
}

impl std::error::Error for Infeasible {}

/// The agents' speed bounds [V_min, V_max], validated: 0 < V_min < V_max.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedLimits {
    v_min: f64,
    v_max: f64,
}

impl SpeedLimits {
    /// Validates 0 < V_min < V_max, both finite.
    pub fn new(v_min: f64, v_max: f64) -> Result<Self, LimitsError> {
        if !v_min.is_finite() || !v_max.is_finite() {
            return Err(LimitsError::NotFinite);
        }
        if v_min <= 0.0 {
            return Err(LimitsError::MinNotPositive { v_min });
        }
        if v_min >= v_max {
            return Err(LimitsError::MinNotBelowMax { v_min, v_max });
        }
        Ok(Self { v_min, v_max })
    }

    #[must_use]
    pub fn v_min(&self) -> f64 {
        self.v_min
    }

    #[must_use]
    pub fn v_max(&self) -> f64 {
        self.v_max
    }

    /// ρ = (V_max − V_min)/(V_max + V_min): the largest |φ̇d|/V_t in region I
    /// and the largest V_t/|φ̇d| in region II, both reached at the apexes.
    #[must_use]
    pub fn apex_ratio(&self) -> f64 {
        (self.v_max - self.v_min) / (self.v_max + self.v_min)
    }

    /// The apex of a region with φ̇ > 0, as (V_t, φ̇d): the point that binds
    /// the paper's rules (eqs. 13, 15). Negate φ̇d for the mirror apex.
    #[must_use]
    pub fn apex(&self, case: Case) -> (f64, f64) {
        let mid = 0.5 * (self.v_max + self.v_min);
        let half = 0.5 * (self.v_max - self.v_min);
        match case {
            Case::I => (mid, half),
            Case::II => (half, mid),
        }
    }

    /// Eq. (10): the region (V_t, φ̇d) lies in, or why it lies in neither.
    /// Points on a region's boundary are feasible, up to a relative
    /// [`BOUNDARY_TOLERANCE`] (a speed written in degrees per second and
    /// converted to radians lands a few ulps off the boundary it was meant for).
    pub fn classify(&self, v_t: f64, spin_d: f64) -> Result<Case, Infeasible> {
        if !v_t.is_finite() || !spin_d.is_finite() {
            return Err(Infeasible::NotFinite);
        }
        if v_t < 0.0 {
            return Err(Infeasible::NegativeTargetSpeed { v_t });
        }
        let (slowest, fastest) = ring_speed_range(v_t, spin_d);
        // Eq. (10): (V_t − |φ̇|d)² ≥ V_min², (V_t + |φ̇|d)² ≤ V_max².
        // Relative to the speeds compared, the largest being V_t + |φ̇d|:
        // |V_t − |φ̇d|| loses that much to cancellation.
        let scale = BOUNDARY_TOLERANCE * fastest.max(self.v_max);
        let slow_enough = slowest >= self.v_min - scale;
        let fast_enough = fastest <= self.v_max + scale;
        match (slow_enough, fast_enough) {
            (true, true) if v_t >= spin_d.abs() => Ok(Case::I),
            (true, true) => Ok(Case::II),
            (false, true) => Err(Infeasible::TooSlow { slowest, v_min: self.v_min }),
            (true, false) => Err(Infeasible::TooFast { fastest, v_max: self.v_max }),
            (false, false) => {
                Err(Infeasible::TooSlowAndTooFast { slowest, v_min: self.v_min, fastest, v_max: self.v_max })
            }
        }
    }
}

/// Relative tolerance of eq. (10)'s bounds.
pub const BOUNDARY_TOLERANCE: f64 = 1e-9;

/// Eq. (9) over all κ: the slowest and fastest ring speeds,
/// |V_t − |φ̇d|| and V_t + |φ̇d|.
#[must_use]
pub fn ring_speed_range(v_t: f64, spin_d: f64) -> (f64, f64) {
    let w = spin_d.abs();
    ((v_t - w).abs(), v_t + w)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> SpeedLimits {
        SpeedLimits::new(1.0, 2.0).unwrap()
    }

    #[test]
    fn rejects_bad_limits() {
        assert_eq!(SpeedLimits::new(2.0, 2.0), Err(LimitsError::MinNotBelowMax { v_min: 2.0, v_max: 2.0 }));
        assert_eq!(SpeedLimits::new(0.0, 2.0), Err(LimitsError::MinNotPositive { v_min: 0.0 }));
        assert_eq!(SpeedLimits::new(f64::NAN, 2.0), Err(LimitsError::NotFinite));
    }

    #[test]
    fn classifies_regions_and_reasons() {
        let l = limits();
        assert_eq!(l.classify(1.5, 0.0), Ok(Case::I));
        assert_eq!(l.classify(1.5, -0.5), Ok(Case::I)); // apex, on the boundary
        assert_eq!(l.classify(0.5, 1.5), Ok(Case::II)); // apex
        assert_eq!(l.classify(0.0, 1.2), Ok(Case::II));
        assert!(matches!(l.classify(1.0, 0.2), Err(Infeasible::TooSlow { .. })));
        assert!(matches!(l.classify(1.9, 0.2), Err(Infeasible::TooFast { .. })));
        assert!(matches!(l.classify(0.5, 0.5), Err(Infeasible::TooSlow { .. })));
        assert!(matches!(l.classify(-0.1, 1.5), Err(Infeasible::NegativeTargetSpeed { .. })));
        let both = SpeedLimits::new(1.0, 1.1).unwrap().classify(1.0, 0.5);
        assert!(matches!(both, Err(Infeasible::TooSlowAndTooFast { .. })));
        assert!(both.unwrap_err().to_string().contains("outside [1, 1.1]"));
    }

    #[test]
    fn apexes_are_corners_of_the_regions() {
        let l = limits();
        let (v, w) = l.apex(Case::I);
        assert_eq!((v, w), (1.5, 0.5));
        assert_eq!(l.classify(v, w), Ok(Case::I));
        assert!(l.classify(v, w + 1e-8).is_err());
        // On the boundary up to round-off: 0.5 + 17.188733853925°/s · 5 m.
        let spin_d = 17.188733853925f64.to_radians() * 5.0;
        assert!(0.5 + spin_d > 2.0);
        assert_eq!(l.classify(0.5, spin_d), Ok(Case::II));
        // A refusal shows the numbers it compares in full.
        let e = l.classify(v, w + 1e-8).unwrap_err().to_string();
        assert!(e.contains("2.00000001"), "{e}");
        let (v, w) = l.apex(Case::II);
        assert_eq!((v, w), (0.5, 1.5));
        assert_eq!(l.classify(v, w), Ok(Case::II));
        assert!(l.classify(v + 1e-8, w).is_err());
        assert!((l.apex_ratio() - 1.0 / 3.0).abs() < 1e-15);
    }
}
