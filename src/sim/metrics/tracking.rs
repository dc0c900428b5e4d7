//! Tracking: how far the team's estimate of the target is from the target.
//!
//! With `[tracking]` the team steers around its estimate, not the truth;
//! these measure e = ‖estimate − target‖ (m) over the settled steps.
//!
//! | metric | kept as |
//! | --- | --- |
//! | `track_error_max`, `track_error_rms` | max and root-mean-square of e over settled steps |
//! | `track_lost_s` | settled steps with e above the ring's radius, × dt |
//!
//! All three are null without `[tracking]` (or a target). With per-agent
//! estimates (`fusion` "local" or "ci") e is the worst live agent's.

use super::view::AgentEstimates;
use crate::formation::PointState;
use crate::sim::sensing::EstimateView;

/// Running estimate-error extrema and sums.
#[derive(Debug, Clone)]
pub(super) struct TrackingMetrics {
    /// m: an estimate farther than this from the target has lost it.
    pub ring_radius: f64,
    /// Some view had both an estimate and a target.
    tracked: bool,
    /// Settled steps with both, the largest e, the sum of e², and those with e > the ring radius.
    samples: u64,
    max: f64,
    sq_sum: f64,
    lost: u64,
}

impl Default for TrackingMetrics {
    fn default() -> Self {
        Self { ring_radius: f64::INFINITY, tracked: false, samples: 0, max: 0.0, sq_sum: 0.0, lost: 0 }
    }
}

impl TrackingMetrics {
    /// Takes one step's estimate and target, if it has both; with per-agent
    /// estimates (`agents`, the live ones `live(i)`), the worst of them.
    pub fn record(
        &mut self,
        estimate: Option<EstimateView>,
        agents: Option<&AgentEstimates<'_>>,
        live: impl Fn(usize) -> bool,
        target: Option<PointState>,
        settled: bool,
    ) {
        if let (Some(estimate), Some(target)) = (estimate, target) {
            self.tracked = true;
            if settled {
                let t = target.position;
                let e = match agents {
                    Some(a) => {
                        let live = a.positions.iter().enumerate().filter(|&(i, _)| live(i));
                        live.map(|(_, p)| (p - t).norm()).fold(0.0, f64::max)
                    }
                    None => (estimate.point.position - t).norm(),
                };
                self.samples += 1;
                self.max = self.max.max(e);
                self.sq_sum += e * e;
                self.lost += u64::from(e > self.ring_radius);
            }
        }
    }

    /// There are settled samples to measure.
    fn measured(&self) -> bool {
        self.tracked && self.samples > 0
    }

    /// `track_error_max`.
    pub fn track_error_max(&self) -> Option<f64> {
        self.measured().then_some(self.max)
    }

    /// `track_error_rms`.
    pub fn track_error_rms(&self) -> Option<f64> {
        self.measured().then(|| (self.sq_sum / self.samples as f64).sqrt())
    }

    /// `track_lost_s`, for steps of `dt` s.
    pub fn track_lost_s(&self, dt: f64) -> Option<f64> {
        self.measured().then_some(self.lost as f64 * dt)
    }
}
