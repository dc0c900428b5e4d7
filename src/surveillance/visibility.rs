//! The exact set S of κ at which a ring agent sees the target:
//! S = {κ : |β(κ) − c| ≤ γ/2}, c = q − π/2, β from eq. (11).
//!
//! How it works: P(κ) = (w − V_t sin κ, V_t cos κ) runs round a circle of
//! radius V_t centred at (w, 0), w = φ̇d, and β is the direction of P. With
//! ζ = κ + π/2 the direction of P seen from that centre, the law of sines
//! in the triangle (origin, centre, P) gives
//!
//! ```text
//! sin(ζ − β) = R sin(β − β₀),   R = |w|/V_t,  β₀ = 0 (w ≥ 0) or π (w < 0).
//! ```
//!
//! - Case I (R < 1): one branch, κ(β) = β − π/2 + arcsin(r sin β) with
//!   r = w/V_t, increasing; S is the single arc [κ(c − γ/2), κ(c + γ/2)].
//!   At q = π/2 its length is L = γ + 2 arcsin(r sin(γ/2)): wider than γ
//!   for φ̇ > 0, narrower for φ̇ < 0.
//! - Case II (R > 1): β stays in β₀ ± μ, μ = arcsin(1/R) (eq. 15), and each
//!   β there has two preimages, ζ_A = β₀ + δ + arcsin(R sin δ) (far side,
//!   increasing) and ζ_B = β₀ + δ + π − arcsin(R sin δ) (near side,
//!   decreasing), δ = β − β₀. Each piece [δ_a, δ_b] of the sensor interval
//!   inside [−μ, μ] gives one arc on each branch. At q = π/2, φ̇ > 0 these are
//!   the paper's arcs about κ = −π/2 and κ = π/2, of widths
//!   Δ₁ = γ + 2 arcsin(R sin(γ/2)) and Δ₂ = 2 arcsin(R sin(γ/2)) − γ (eq. 16).

use super::arcs::{GAP_TOL, Span};
use super::sensor::Aperture;
use super::separation::RingMotion;
use crate::geometry::wrap_angle;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The κ at which the target is seen, for one ring motion and aperture.
#[derive(Debug, Clone, PartialEq)]
pub enum Visible {
    /// Seen at every κ.
    Everywhere,
    /// Seen on these disjoint closed arcs (none: never seen).
    Arcs(Vec<Span>),
}

impl Visible {
    /// The measure of S, in [0, 2π].
    #[must_use]
    pub fn measure(&self) -> f64 {
        match self {
            Visible::Everywhere => TAU,
            Visible::Arcs(a) => a.iter().map(|s| s.len).sum::<f64>().min(TAU),
        }
    }

    /// The arcs, with [`Visible::Everywhere`] as one full arc.
    #[must_use]
    pub fn spans(&self) -> Vec<Span> {
        match self {
            Visible::Everywhere => vec![Span::new(0.0, TAU)],
            Visible::Arcs(a) => a.clone(),
        }
    }

    fn from_spans(spans: Vec<Span>) -> Self {
        let spans: Vec<Span> = spans.into_iter().filter(|s| s.len > 0.0).collect();
        if spans.iter().map(|s| s.len).sum::<f64>() >= TAU - GAP_TOL {
            Visible::Everywhere
        } else {
            Visible::Arcs(spans)
        }
    }
}

/// See the tangent note in [`visible_set`].
const TANGENT_SNAP: f64 = 1e-12;

fn asin_clamped(x: f64) -> f64 {
    x.clamp(-1.0, 1.0).asin()
}

/// The set S for `motion` (V_t ≥ 0, not both V_t and φ̇d zero) and `aperture`.
#[must_use]
pub fn visible_set(motion: RingMotion, aperture: &Aperture) -> Visible {
    if aperture.is_full_turn() {
        return Visible::Everywhere;
    }
    let (v, w) = (motion.v_t, motion.spin_d);
    let half = 0.5 * aperture.fov_rad;
    let c = aperture.axis_rad - FRAC_PI_2;
    if v > w.abs() {
        // Case I: κ(β) = β − π/2 + arcsin(r sin β).
        let r = w / v;
        let kappa = |b: f64| b - FRAC_PI_2 + asin_clamped(r * b.sin());
        let lo = kappa(c - half);
        return Visible::from_spans(vec![Span::new(lo, kappa(c + half) - lo)]);
    }
    let beta0 = if w >= 0.0 { 0.0 } else { PI };
    let centre = wrap_angle(c - beta0);
    if v == 0.0 {
        // β ≡ β₀: seen everywhere or nowhere.
        return if centre.abs() <= half + GAP_TOL { Visible::Everywhere } else { Visible::Arcs(Vec::new()) };
    }
    // Case II (and the boundary R = 1).
    let big_r = w.abs() / v;
    let mu = asin_clamped(1.0 / big_r);
    // arcsin(R sin δ) is ill-conditioned at the tangents δ = ±μ (an error ε
    // in δ moves it by ~√ε), so δ within TANGENT_SNAP of ±μ is taken as ±μ,
    // where the term is exactly ±π/2.
    let branch = |d: f64| {
        if d >= mu - TANGENT_SNAP {
            FRAC_PI_2
        } else if d <= -mu + TANGENT_SNAP {
            -FRAC_PI_2
        } else {
            asin_clamped(big_r * d.sin())
        }
    };
    let zeta_a = |d: f64| beta0 + d + branch(d);
    let zeta_b = |d: f64| beta0 + d + PI - branch(d);
    let mut spans = Vec::new();
    for k in [-1.0, 0.0, 1.0] {
        let da = (centre - half + k * TAU).max(-mu);
        let db = (centre + half + k * TAU).min(mu);
        if da > db {
            continue;
        }
        let a0 = zeta_a(da);
        spans.push(Span::new(a0 - FRAC_PI_2, zeta_a(db) - a0));
        let b0 = zeta_b(db);
        spans.push(Span::new(b0 - FRAC_PI_2, zeta_b(da) - b0));
    }
    Visible::from_spans(spans)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: fraction of κ samples with |β − c| ≤ γ/2, and agreement
    /// of every sample with the arcs.
    fn check(motion: RingMotion, ap: Aperture) {
        let s = visible_set(motion, &ap);
        let spans = s.spans();
        let n = 20_000;
        let mut hits = 0;
        for i in 0..n {
            let kappa = TAU * (f64::from(i) + 0.5) / f64::from(n);
            let Ok(b) = motion.separation_for(kappa, &ap) else {
                continue;
            };
            let seen = b.abs() <= 0.5 * ap.fov_rad;
            let in_arcs = spans.iter().any(|sp| sp.contains(kappa));
            if (b.abs() - 0.5 * ap.fov_rad).abs() > 1e-6 {
                assert_eq!(seen, in_arcs, "{motion:?} {ap:?} κ = {kappa}");
            }
            hits += usize::from(seen);
        }
        let frac = hits as f64 / f64::from(n) * TAU;
        assert!((frac - s.measure()).abs() < 1e-3, "{motion:?}: {frac} vs {}", s.measure());
    }

    #[test]
    fn matches_sampled_separation() {
        for (v, w) in [(1.5, 0.5), (1.5, -0.5), (1.2, 0.0), (0.5, 1.5), (0.5, -1.5), (0.2, 1.1), (0.3, -1.4)] {
            for fov_deg in [30.0, 90.0, 170.0, 300.0] {
                for axis_deg in [90.0, 60.0, -90.0, 180.0, 10.0] {
                    let ap = Aperture::new(f64::to_radians(fov_deg), f64::to_radians(axis_deg)).unwrap();
                    check(RingMotion::new(v, w), ap);
                }
            }
        }
    }

    #[test]
    fn paper_widths_in_case_ii() {
        let (v, w, g) = (0.5, 1.5, 20f64.to_radians());
        let Visible::Arcs(a) = visible_set(RingMotion::new(v, w), &Aperture::paper(g).unwrap()) else {
            panic!("partial visibility expected")
        };
        let x = (w / v * (0.5 * g).sin()).asin();
        let mut lens: Vec<f64> = a.iter().map(|s| s.len).collect();
        lens.sort_by(f64::total_cmp);
        assert!((lens[0] - (2.0 * x - g)).abs() < 1e-12, "Δ₂");
        assert!((lens[1] - (2.0 * x + g)).abs() < 1e-12, "Δ₁");
        // Δ₁ centred on κ = −π/2, Δ₂ on κ = π/2.
        for s in &a {
            let mid = wrap_angle(s.start + 0.5 * s.len);
            let want = if s.len > 2.0 * x - g + 1e-9 { -FRAC_PI_2 } else { FRAC_PI_2 };
            assert!((mid - want).abs() < 1e-12);
        }
    }

    #[test]
    fn standing_target() {
        let ap = Aperture::paper(0.5).unwrap();
        assert_eq!(visible_set(RingMotion::new(0.0, 1.0), &ap), Visible::Everywhere);
        assert_eq!(visible_set(RingMotion::new(0.0, -1.0), &ap), Visible::Arcs(vec![]));
    }
}
