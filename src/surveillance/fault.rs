//! The fault margin of a ring: how many of its agents may fail and,
//! respaced, still cover the target at every operating point; and, for a
//! ring that holds its slots, what one failure costs.
//!
//! Respaced, the M survivors of a ring sit evenly on the full circle, so
//! the ring covers after k failures exactly when the even ring of N − k
//! covers the envelope ([`envelope_gap`]). In case I coverage only grows
//! with M (a widest spacing ≤ |S| stays so with more agents), so the
//! smallest covering M is found by counting down from N.
//!
//! Held, a failure leaves the survivors' layout with a hole. The target is
//! unseen for the rotations t no surviving footprint holds: that share of
//! each revolution of t = φ + α₁ − θ_t, which turns at φ̇ − θ̇_t, so the gap
//! lasts share · 2π/|φ̇ − θ̇_t| per revolution (at the target's initial turn
//! rate; a manoeuvring target changes it).

use std::f64::consts::TAU;

use serde::Serialize;

use super::arcs::{Span, gaps};
use super::envelope::Envelope;
use super::feasible::SpeedLimits;
use super::sensor::Aperture;
use super::separation::RingMotion;
use super::sizing::{Family, SizingError, envelope_gap};
use super::visibility::visible_set;

/// One failure in a held ring.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HoldGap {
    /// The failing agent that leaves the widest hole (by ring order).
    pub agent: usize,
    /// Share of a revolution of the ring in which no survivor sees the
    /// target, at the worst operating point.
    pub share: f64,
    /// That gap in seconds per revolution (null for a ring that does not spin).
    pub seconds_per_revolution: Option<f64>,
    /// One revolution of the ring, s.
    pub revolution_s: Option<f64>,
}

/// What a ring of N can lose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FaultMargin {
    pub agents: usize,
    /// The fewest agents that, evenly spread, cover every operating point.
    pub respaced_needs: Option<usize>,
    /// N minus that: failures the ring survives when it respaces (None if
    /// the ring does not cover even whole).
    pub margin: Option<usize>,
    /// With `hold`, the worst single failure; None when no single failure
    /// leaves a gap.
    pub hold_gap: Option<HoldGap>,
}

/// The measure of the circle the spans leave uncovered, rad.
#[must_use]
pub fn uncovered(spans: &[Span]) -> f64 {
    gaps(spans).iter().map(|g| g.len).sum()
}

/// The share of rotations no agent of `offsets` sees the target at `motion`.
#[must_use]
pub fn unseen_share(aperture: &Aperture, offsets: &[f64], motion: RingMotion) -> f64 {
    let seen = visible_set(motion, aperture).spans();
    let spans: Vec<Span> = offsets.iter().flat_map(|&o| seen.iter().map(move |s| s.shifted_back(o))).collect();
    uncovered(&spans) / TAU
}

/// The fault margin of the ring whose slot angles are `alphas` (rad, by
/// ring order), whose footprints sweep round the target at `sweep_rate`
/// (rad/s: φ̇ − θ̇_t, the ring's spin less the target's turn rate), at the
/// envelope's operating points `points` (for the held gap; the margin uses
/// the whole envelope). A ring whose own layout covers (a half circle, say)
/// but whose survivors, spread over the full circle, would not has a
/// margin of 0: respacing spreads over the full circle.
pub fn fault_margin(
    aperture: &Aperture,
    limits: &SpeedLimits,
    envelope: &Envelope,
    alphas: &[f64],
    points: &[RingMotion],
    sweep_rate: f64,
) -> Result<FaultMargin, SizingError> {
    let n = alphas.len();
    let covers = |m: usize| -> Result<bool, SizingError> {
        Ok(m > 0 && envelope_gap(aperture, limits, envelope, &Family::FullCircle.offsets(m))?.is_none())
    };
    let mut needs = None;
    let mut m = n;
    while m > 0 && covers(m)? {
        needs = Some(m);
        m -= 1;
    }
    let offsets = |skip: usize| -> Vec<f64> {
        alphas.iter().enumerate().filter(|&(k, _)| k != skip).map(|(_, &a)| a - alphas[0]).collect()
    };
    let mut worst: Option<(usize, f64)> = None;
    for j in 0..n {
        let share = points.iter().map(|&p| unseen_share(aperture, &offsets(j), p)).fold(0.0, f64::max);
        if share > 0.0 && worst.is_none_or(|(_, w)| share > w) {
            worst = Some((j, share));
        }
    }
    let revolution = (sweep_rate != 0.0).then(|| TAU / sweep_rate.abs());
    let own = || -> Result<bool, SizingError> {
        Ok(n > 0 && envelope_gap(aperture, limits, envelope, &offsets(n))?.is_none())
    };
    let margin = match needs {
        Some(k) => Some(n - k),
        None if own()? => Some(0),
        None => None,
    };
    Ok(FaultMargin {
        agents: n,
        respaced_needs: needs,
        margin,
        hold_gap: worst.map(|(agent, share)| HoldGap {
            agent,
            share,
            seconds_per_revolution: revolution.map(|r| share * r),
            revolution_s: revolution,
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncovered_measures_the_union_complement() {
        assert!((uncovered(&[Span::new(0.0, 1.0), Span::new(0.5, 1.0)]) - (TAU - 1.5)).abs() < 1e-12);
        assert!((uncovered(&[Span::new(-0.5, 1.0), Span::new(3.0, 1.0)]) - (TAU - 2.0)).abs() < 1e-12);
        assert_eq!(uncovered(&[Span::new(0.0, TAU)]), 0.0);
        assert_eq!(uncovered(&[]), TAU);
        // Wrapping past 2π: [6, 6 + 1.5] covers [0, 1.217].
        let u = uncovered(&[Span::new(6.0, 1.5), Span::new(1.0, 5.0)]);
        assert!(u.abs() < 1e-12, "{u}");
    }
}
