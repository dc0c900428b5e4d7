//! Ring layouts: the families N agents are placed in on the ring (the full
//! circle, spacing 2π/N, of eq. 14 and the naive rule; the half circle,
//! π/N, of eq. 16), and how a real bound on N rounds up to a count.
//!
//! Both the paper's counts ([`paper`](super::paper)) and the exact sizing
//! ([`sizing`](super::sizing)) lay rings out and round with this file;
//! neither reads the other.

use serde::Serialize;
use std::f64::consts::{PI, TAU};
use std::fmt;

/// Ratios within this of an integer round down: S is closed, so an exact
/// fit (e.g. 2π/N = γ) already covers.
const CEIL_TOL: f64 = 1e-9;

/// ⌈x⌉ with [`CEIL_TOL`] slack, at least 1; `None` when not finite or huge.
pub(crate) fn ceil_count(x: f64) -> Option<usize> {
    let n = (x - CEIL_TOL).ceil().max(1.0);
    (n.is_finite() && n <= 1e9).then_some(n as usize)
}

/// A family of ring layouts, one per N (up to rotation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// N agents 2π/N apart (eq. 14, and the naive rule).
    FullCircle,
    /// N agents π/N apart on a half circle (eq. 16).
    HalfCircle,
}

impl Family {
    /// Both families, the full circle first (preferred on ties).
    pub const ALL: [Family; 2] = [Family::FullCircle, Family::HalfCircle];

    /// α_{i+1} − α_i for N agents, rad.
    #[must_use]
    pub fn spacing(self, n: usize) -> f64 {
        match self {
            Family::FullCircle => TAU / n as f64,
            Family::HalfCircle => PI / n as f64,
        }
    }

    /// The spacing in degrees, 360/N or 180/N (exact for whole divisors).
    #[must_use]
    pub fn spacing_deg(self, n: usize) -> f64 {
        match self {
            Family::FullCircle => 360.0 / n as f64,
            Family::HalfCircle => 180.0 / n as f64,
        }
    }

    /// The offsets αᵢ − α₁, i = 1..N, rad.
    #[must_use]
    pub fn offsets(self, n: usize) -> Vec<f64> {
        let h = self.spacing(n);
        (0..n).map(|i| h * i as f64).collect()
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Family::FullCircle => "full circle",
            Family::HalfCircle => "half circle",
        })
    }
}
