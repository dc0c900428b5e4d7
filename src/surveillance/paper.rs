//! The paper's closed-form agent counts (eqs. 13–16) and the naive count.
//!
//! | rule | count | layout |
//! | --- | --- | --- |
//! | naive | ⌈2π/γ⌉ | full circle, 2π/N |
//! | case I, eq. (14) | N_I* = ⌈π(V_max + V_min)/(γ V_min)⌉ | full circle, 2π/N |
//! | case II, eq. (16) | 1 if γ/2 ≥ max\|β\|, else ⌈π/Δ₂⌉ | half circle, π/N |
//!
//! with max\|β\| = arctan((V_max − V_min)/(2√(V_max V_min))) over region II
//! (eq. 15) and Δ₂ = 2 arcsin((φ̇d/V_t) sin(γ/2)) − γ.
//!
//! Checked against the derivation (see the module docs of
//! [`super::visibility`]):
//!
//! - Eq. (13) holds: over κ, ∂β/∂κ peaks at V_t/(V_t − |φ̇d|), and over
//!   region I at the apexes, (V_max + V_min)/(2V_min). It prints |φ| for
//!   |φ̇|. Eq. (14) follows and is valid for any sensor axis q.
//! - Eq. (15)'s first line holds; its closed form is printed as
//!   (V_max − V_min)/(2√V_max · V_min), with the root over V_max only. The
//!   right value, arcsin(ρ) for ρ = (V_max − V_min)/(V_max + V_min), is
//!   arctan((V_max − V_min)/(2√(V_max V_min))), as the paper's next
//!   paragraph prints it.
//! - Eq. (16) holds for q = π/2 and φ̇ > 0, with Δ₂ taken where it is
//!   smallest: it grows with φ̇d/V_t, so over region II at the apex. The half
//!   circle works because the arc Δ₂ about κ = π/2, shifted by π, lies inside
//!   the arc Δ₁ about κ = −π/2: modulo π the N agents are π/N apart, so one
//!   of them always falls in an arc of width Δ₂ ≥ π/N.
//! - The text's "β ≤ γ/2" means |β| ≤ γ/2.

use super::feasible::{Case, SpeedLimits};
use super::layout::{Family, ceil_count};
use super::sensor::Aperture;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Naive count ⌈2π/γ⌉: right only when φ̇ = 0 (then β = κ + π/2).
#[must_use]
pub fn naive_count(aperture: &Aperture) -> usize {
    ceil_count(TAU / aperture.fov_rad).unwrap_or(usize::MAX)
}

/// Eq. (13): max over region I of |∂β/∂κ| = (V_max + V_min)/(2V_min).
#[must_use]
pub fn max_separation_rate_case_i(limits: &SpeedLimits) -> f64 {
    (limits.v_max() + limits.v_min()) / (2.0 * limits.v_min())
}

/// Eq. (14): N_I* = ⌈2π·max|∂β/∂κ|/γ⌉ = ⌈π(V_max + V_min)/(γ V_min)⌉.
#[must_use]
pub fn count_case_i(aperture: &Aperture, limits: &SpeedLimits) -> usize {
    ceil_count(TAU * max_separation_rate_case_i(limits) / aperture.fov_rad).unwrap_or(usize::MAX)
}

/// Eq. (15), corrected: max over region II of |β| (q = π/2, φ̇ > 0) is
/// arctan((V_max − V_min)/(2√(V_max V_min))) = arcsin(ρ).
#[must_use]
pub fn max_separation_case_ii(limits: &SpeedLimits) -> f64 {
    let (a, b) = (limits.v_min(), limits.v_max());
    ((b - a) / (2.0 * (a * b).sqrt())).atan()
}

/// Eq. (16): Δ₂ = 2 arcsin((φ̇d/V_t) sin(γ/2)) − γ, the width of the arc of
/// κ about π/2 where the target is seen (q = π/2, φ̇ > 0). `None` unless
/// 0 < V_t < φ̇d and (φ̇d/V_t) sin(γ/2) < 1 (otherwise the target is seen at
/// every κ, or Δ₂ is not defined).
#[must_use]
pub fn delta_two(aperture: &Aperture, v_t: f64, spin_d: f64) -> Option<f64> {
    let x = spin_d / v_t * (0.5 * aperture.fov_rad).sin();
    (v_t > 0.0 && spin_d > v_t && x < 1.0 && aperture.fov_rad < PI).then(|| 2.0 * x.asin() - aperture.fov_rad)
}

/// A count from one of the paper's rules and its ring spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperCount {
    /// N.
    pub count: usize,
    /// α_{i+1} − α_i: 2π/N (full circle) or π/N (half circle), rad.
    pub spacing: f64,
    /// The layout family the rule prescribes.
    pub family: Family,
    /// The equation used.
    pub rule: &'static str,
}

/// Eq. (14) with its full-circle layout.
#[must_use]
pub fn paper_case_i(aperture: &Aperture, limits: &SpeedLimits) -> PaperCount {
    let count = count_case_i(aperture, limits);
    PaperCount { count, spacing: TAU / count as f64, family: Family::FullCircle, rule: "eq. (14)" }
}

/// Eq. (16) with its half-circle layout, for a case-II point (V_t, φ̇d).
/// `region_max_separation` is the max|β| the rule compares γ/2 with: the
/// point's own arcsin(V_t/φ̇d), or eq. (15) over region II. `None` where the
/// paper's rule does not apply: q ≠ π/2 or φ̇ ≤ 0 (the paper requires φ̇ > 0).
#[must_use]
pub fn paper_case_ii(aperture: &Aperture, v_t: f64, spin_d: f64, region_max_separation: f64) -> Option<PaperCount> {
    if (aperture.axis_rad - FRAC_PI_2).abs() > 1e-12 || spin_d <= v_t {
        return None;
    }
    // Equality (to rounding) counts: the footprint's edges are inside.
    if 0.5 * aperture.fov_rad >= region_max_separation - 1e-12 {
        return Some(PaperCount {
            count: 1, spacing: PI, family: Family::HalfCircle, rule: "eq. (16), γ/2 ≥ max|β|"
        });
    }
    // The point's own max|β| may be below γ/2 while the region's is not;
    // then the point is seen at every κ and one agent suffices there.
    let count = match delta_two(aperture, v_t, spin_d) {
        Some(d2) => ceil_count(PI / d2)?,
        None => 1,
    };
    Some(PaperCount { count, spacing: PI / count as f64, family: Family::HalfCircle, rule: "eq. (16), ⌈π/Δ₂⌉" })
}

/// The paper's count for a case and a worst point of the envelope: eq. (14)
/// in case I (it depends on the limits alone), eq. (16) in case II at
/// (V_t, φ̇d) compared with that point's max|β|.
#[must_use]
pub fn paper_count(aperture: &Aperture, limits: &SpeedLimits, case: Case, v_t: f64, spin_d: f64) -> Option<PaperCount> {
    match case {
        Case::I => Some(paper_case_i(aperture, limits)),
        Case::II => {
            let own = if spin_d > 0.0 { (v_t / spin_d).clamp(0.0, 1.0).asin() } else { PI };
            paper_case_ii(aperture, v_t, spin_d, own)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ap(deg: f64) -> Aperture {
        Aperture::paper(deg.to_radians()).unwrap()
    }

    #[test]
    fn naive_and_case_i() {
        assert_eq!(naive_count(&ap(90.0)), 4);
        assert_eq!(naive_count(&ap(120.0)), 3);
        assert_eq!(naive_count(&ap(100.0)), 4);
        assert_eq!(naive_count(&ap(360.0)), 1);
        let l = SpeedLimits::new(1.0, 2.0).unwrap();
        assert_eq!(max_separation_rate_case_i(&l), 1.5);
        // ⌈π·3/(π/2)⌉ = 6.
        assert_eq!(count_case_i(&ap(90.0), &l), 6);
        assert_eq!(count_case_i(&ap(60.0), &l), 9);
        assert_eq!(count_case_i(&ap(50.0), &l), 11);
    }

    #[test]
    fn eq15_corrected_equals_the_apex_arcsine() {
        for (a, b) in [(1.0, 2.0), (0.5, 3.0), (1.0, 1.1)] {
            let l = SpeedLimits::new(a, b).unwrap();
            let m = max_separation_case_ii(&l);
            assert!((m - l.apex_ratio().asin()).abs() < 1e-14);
            // The printed form, with √ over V_max only, differs.
            let printed = ((b - a) / (2.0 * b.sqrt() * a)).atan();
            if a != 1.0 {
                assert!((printed - m).abs() > 1e-3);
            }
        }
    }

    #[test]
    fn case_ii_rule() {
        let l = SpeedLimits::new(1.0, 2.0).unwrap();
        let (v, w) = l.apex(Case::II);
        let mb = max_separation_case_ii(&l); // 19.47°
        assert_eq!(paper_case_ii(&ap(40.0), v, w, mb).unwrap().count, 1);
        let d2 = delta_two(&ap(20.0), v, w).unwrap();
        assert!((d2 - (2.0 * (3.0 * 10f64.to_radians().sin()).asin() - 20f64.to_radians())).abs() < 1e-15);
        let p = paper_case_ii(&ap(20.0), v, w, mb).unwrap();
        assert_eq!(p.count, ceil_count(PI / d2).unwrap());
        assert!((p.spacing - PI / p.count as f64).abs() < 1e-15);
        assert_eq!(paper_case_ii(&ap(20.0), v, -w, mb), None);
        let off_axis = Aperture::new(0.3, 1.0).unwrap();
        assert_eq!(paper_case_ii(&off_axis, v, w, mb), None);
    }
}
