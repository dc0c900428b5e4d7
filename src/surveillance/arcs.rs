//! Closed arcs on the circle of angles, and the gaps their union leaves.
//!
//! Coverage questions reduce to this: agent i at κᵢ = oᵢ + t sees the target
//! when t ∈ S − oᵢ, so a ring layout {oᵢ} sees it for every target heading
//! exactly when the arcs S − oᵢ cover the circle.

use std::f64::consts::TAU;

/// Gaps no wider than this (rad) are treated as closed: arcs are closed
/// sets, and an exact fit such as 2π/N = L must count as covered.
pub const GAP_TOL: f64 = 1e-9;

/// A closed arc [start, start + len] of the circle, len ∈ [0, 2π].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    pub start: f64,
    pub len: f64,
}

impl Span {
    #[must_use]
    pub fn new(start: f64, len: f64) -> Self {
        Self { start, len }
    }

    /// The arc shifted by −offset (the rotations t with t + offset in it).
    #[must_use]
    pub fn shifted_back(self, offset: f64) -> Self {
        Self::new(self.start - offset, self.len)
    }

    /// Whether the angle lies in the arc, to [`GAP_TOL`].
    #[must_use]
    pub fn contains(&self, angle: f64) -> bool {
        self.len >= TAU - GAP_TOL || (angle - self.start + GAP_TOL).rem_euclid(TAU) <= self.len + 2.0 * GAP_TOL
    }
}

/// An open arc (start, start + len) that no span reaches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    pub start: f64,
    pub len: f64,
}

impl Gap {
    /// The gap's midpoint: the witness angle.
    #[must_use]
    pub fn middle(&self) -> f64 {
        self.start + 0.5 * self.len
    }
}

/// Every gap the union of `spans` leaves, in order round the circle from
/// the first span's start (gaps of at most [`GAP_TOL`] ignored); the whole
/// circle when there are no spans, none when one span covers it.
///
/// How it works: sort the spans by start in [0, 2π) and sweep once from the
/// first start s₀ to s₀ + 2π, seeding the reach with the parts of spans
/// that wrap past 2π.
#[must_use]
pub fn gaps(spans: &[Span]) -> Vec<Gap> {
    if spans.iter().any(|s| s.len >= TAU - GAP_TOL) {
        return Vec::new();
    }
    let mut v: Vec<(f64, f64)> =
        spans.iter().filter(|s| s.len >= 0.0).map(|s| (s.start.rem_euclid(TAU), s.len)).collect();
    if v.is_empty() {
        return vec![Gap { start: 0.0, len: TAU }];
    }
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let s0 = v[0].0;
    let mut reach = v.iter().map(|&(s, l)| s + l - TAU).fold(s0 + v[0].1, f64::max);
    let mut out = Vec::new();
    let mut note = |from: f64, to: f64| {
        if to - from > GAP_TOL {
            out.push(Gap { start: from, len: to - from });
        }
    };
    for &(s, l) in &v[1..] {
        if s > reach {
            note(reach, s);
        }
        reach = reach.max(s + l);
    }
    note(reach, s0 + TAU);
    out
}

/// The widest gap left by the union of `spans` (the first of equal ones),
/// or `None` when they cover the whole circle (see [`gaps`]).
#[must_use]
pub fn widest_gap(spans: &[Span]) -> Option<Gap> {
    gaps(spans)
        .into_iter()
        .fold(None, |best: Option<Gap>, g| if best.is_none_or(|b| g.len > b.len) { Some(g) } else { best })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_spans_cover_exactly_when_they_fit() {
        for n in 1..12 {
            let l = TAU / n as f64;
            let exact: Vec<Span> = (0..n).map(|i| Span::new(0.3 + l * i as f64, l)).collect();
            assert_eq!(widest_gap(&exact), None, "n = {n}");
            let short: Vec<Span> = exact.iter().map(|s| Span::new(s.start, s.len - 1e-6)).collect();
            let g = widest_gap(&short).expect("a gap");
            assert!((g.len - 1e-6).abs() < 1e-12);
            assert!(short.iter().all(|s| !s.contains(g.middle())));
        }
    }

    #[test]
    fn wrapping_span_closes_early_gaps() {
        let spans = [Span::new(0.1, 0.1), Span::new(6.0, 1.0), Span::new(3.0, 3.0)];
        // 6.0 + 1.0 − 2π ≈ 0.717 reaches past the first span.
        let g = widest_gap(&spans).unwrap();
        assert!((g.start - (7.0 - TAU)).abs() < 1e-12);
        assert!((g.len - (3.0 - (7.0 - TAU))).abs() < 1e-12);
        assert_eq!(widest_gap(&[]), Some(Gap { start: 0.0, len: TAU }));
        assert_eq!(widest_gap(&[Span::new(-1.0, TAU)]), None);
        let g = widest_gap(&[Span::new(-1.0, 1.0)]).unwrap();
        assert!((g.len - (TAU - 1.0)).abs() < 1e-12);
    }
}
