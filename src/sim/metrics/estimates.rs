//! Per-agent estimates (`[tracking] fusion = "local"` or `"ci"`): how far
//! the agents' estimates of the target are from each other, and what the
//! radio carried.
//!
//! | metric | kept as |
//! | --- | --- |
//! | `estimate_disagreement_max`, `estimate_disagreement_rms` | the largest distance between two live agents' estimates of the target's position (m): its max and root-mean-square over settled steps |
//! | `messages_sent`, `messages_delivered` | the radio's messages (one per link of each broadcast) and those that arrived |
//! | `link_fraction` | the share of live agent pairs linked, averaged over the broadcast steps |
//!
//! Null with one shared filter; the radio's keys are null without
//! `[communication]`. The tracking metrics (`tracking.rs`) then measure the
//! worst live agent's estimate each step.

use super::view::AgentEstimates;
use crate::geometry::{Vec2, cross};

/// Running disagreement extrema and sums, and the radio's last counts.
#[derive(Debug, Clone, Default)]
pub(super) struct EstimateMetrics {
    /// Some view carried per-agent estimates.
    seen: bool,
    samples: u64,
    max: f64,
    sq_sum: f64,
    sent: Option<u64>,
    delivered: Option<u64>,
    link_fraction: Option<f64>,
    /// Scratch: the live agents' estimates, and their hull.
    points: Vec<Vec2>,
    hull: Vec<Vec2>,
}

impl EstimateMetrics {
    /// Takes one step's estimates of the live agents (`live(i)`).
    pub fn record(&mut self, estimates: Option<&AgentEstimates<'_>>, live: impl Fn(usize) -> bool, settled: bool) {
        let Some(e) = estimates else { return };
        self.seen = true;
        if let Some(r) = e.radio {
            (self.sent, self.delivered, self.link_fraction) = (Some(r.sent), Some(r.delivered), r.link_fraction);
        }
        if settled {
            self.points.clear();
            self.points.extend(e.positions.iter().enumerate().filter(|&(i, _)| live(i)).map(|(_, p)| *p));
            let d = diameter(&mut self.points, &mut self.hull);
            self.samples += 1;
            self.max = self.max.max(d);
            self.sq_sum += d * d;
        }
    }

    fn measured(&self) -> bool {
        self.seen && self.samples > 0
    }

    /// `estimate_disagreement_max`.
    pub fn disagreement_max(&self) -> Option<f64> {
        self.measured().then_some(self.max)
    }

    /// `estimate_disagreement_rms`.
    pub fn disagreement_rms(&self) -> Option<f64> {
        self.measured().then(|| (self.sq_sum / self.samples as f64).sqrt())
    }

    /// `messages_sent`, `messages_delivered`, `link_fraction`.
    pub fn radio(&self) -> (Option<u64>, Option<u64>, Option<f64>) {
        (self.sent, self.delivered, self.link_fraction)
    }
}

/// The largest distance between two of `points` (0 for fewer than two):
/// the farthest pair lies on the convex hull (Andrew's monotone chain,
/// into `hull`), whose pairs are then all compared (a hull of a few points).
fn diameter(points: &mut [Vec2], hull: &mut Vec<Vec2>) -> f64 {
    if points.len() < 2 {
        return 0.0;
    }
    points.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    hull.clear();
    half_hull(hull, points.iter());
    half_hull(hull, points.iter().rev());
    let mut best_sq: f64 = 0.0;
    for (k, a) in hull.iter().enumerate() {
        for b in &hull[k + 1..] {
            best_sq = best_sq.max((a - b).norm_squared());
        }
    }
    // A hull of collinear points may be empty of pairs: the ends are the sorted extremes.
    best_sq = best_sq.max((points[points.len() - 1] - points[0]).norm_squared());
    best_sq.sqrt()
}

/// One chain of Andrew's monotone hull over `ordered` (sorted points, or
/// the same reversed), appended to `hull`, its last point left for the
/// other chain to start from.
fn half_hull<'p>(hull: &mut Vec<Vec2>, ordered: impl Iterator<Item = &'p Vec2>) {
    let start = hull.len();
    for &p in ordered {
        while hull.len() >= start + 2
            && cross(hull[hull.len() - 1] - hull[hull.len() - 2], p - hull[hull.len() - 1]) <= 0.0
        {
            hull.pop();
        }
        hull.push(p);
    }
    hull.pop();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn the_diameter_is_the_farthest_pair() {
        let mut rng = Rng::new(4);
        let mut hull = Vec::new();
        for trial in 0..200 {
            let n = (rng.next_u64() % 40) as usize;
            let mut points: Vec<Vec2> = (0..n)
                .map(|_| Vec2::new(rng.uniform(-5.0, 5.0), rng.uniform(-1.0, 1.0) * (trial % 3) as f64))
                .collect();
            let mut brute: f64 = 0.0;
            for a in &points {
                for b in &points {
                    brute = brute.max((a - b).norm());
                }
            }
            let d = diameter(&mut points, &mut hull);
            assert!((d - brute).abs() < 1e-12, "trial {trial}: {d} vs {brute}");
        }
    }
}
