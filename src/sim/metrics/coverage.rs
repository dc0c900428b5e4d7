//! Coverage: whether any footprint holds the target point, step by step.
//!
//! | metric | kept as |
//! | --- | --- |
//! | `coverage` | steps with any footprint holding the target / steps |
//! | `coverage_settled` | the same over the settled steps (t ≥ settle_time) |
//! | `longest_gap_s` | longest run of settled steps with no footprint holding it, × dt |
//!
//! All three are null in a run without a target.

use super::counts::share;

/// Running coverage counts.
#[derive(Debug, Clone, Default)]
pub(super) struct CoverageMetrics {
    /// Some view had a target.
    has_target: bool,
    /// Steps with the target seen, all and settled.
    covered: u64,
    covered_settled: u64,
    /// Settled steps, target or not.
    settled_steps: u64,
    /// Settled steps since the target was last seen, and the most of them.
    gap: u64,
    longest_gap: u64,
}

impl CoverageMetrics {
    /// Takes whether some footprint held the target this step (None
    /// without a target); returns it.
    pub fn record(&mut self, covered: Option<bool>, settled: bool) -> bool {
        let Some(covered) = covered else {
            self.settled_steps += u64::from(settled);
            return false;
        };
        self.has_target = true;
        self.covered += u64::from(covered);
        if settled {
            self.settled_steps += 1;
            self.covered_settled += u64::from(covered);
            self.gap = if covered { 0 } else { self.gap + 1 };
            self.longest_gap = self.longest_gap.max(self.gap);
        }
        covered
    }

    /// Some view had a target: metrics about seeing it are not null.
    pub fn has_target(&self) -> bool {
        self.has_target
    }

    /// `v`, or None (null) in a run without a target.
    fn with_target(&self, v: Option<f64>) -> Option<f64> {
        if self.has_target { v } else { None }
    }

    /// `coverage` over `steps` steps.
    pub fn coverage(&self, steps: u64) -> Option<f64> {
        self.with_target(share(self.covered, steps))
    }

    /// `coverage_settled`.
    pub fn coverage_settled(&self) -> Option<f64> {
        self.with_target(share(self.covered_settled, self.settled_steps))
    }

    /// `longest_gap_s`, for steps of `dt` s.
    pub fn longest_gap_s(&self, dt: f64) -> Option<f64> {
        self.with_target((self.settled_steps > 0).then_some(self.longest_gap as f64 * dt))
    }
}
