//! A navigation task's arrival metrics (`[navigation]`, `[scenario]`),
//! read from the positions at every step.
//!
//! | metric | kept as |
//! | --- | --- |
//! | `arrived` | agents within `tolerance` of their goal at the last step |
//! | `success` | every agent arrived |
//! | `arrival_time_mean`, `arrival_time_max` | over the arrived agents: the first step of the last stretch they stayed within tolerance, s |
//! | `path_efficiency` | mean over the arrived agents of the start-to-goal distance over the path length driven (1 for an agent that started there) |
//!
//! Null for a formation.

use crate::geometry::Vec2;

#[derive(Debug, Clone, Default)]
pub(super) struct ArrivalMetrics {
    goals: Vec<Vec2>,
    tolerance: f64,
    start: Vec<Vec2>,
    last: Vec<Vec2>,
    path: Vec<f64>,
    /// The first step of the current stretch within tolerance, s.
    inside_since: Vec<Option<f64>>,
}

impl ArrivalMetrics {
    /// Agents starting at `starts` (the state before the first step) for
    /// `goals`, arrived within `tolerance` (m).
    pub fn new(starts: Vec<Vec2>, goals: Vec<Vec2>, tolerance: f64) -> Self {
        let n = starts.len();
        Self { goals, tolerance, last: starts.clone(), start: starts, path: vec![0.0; n], inside_since: vec![None; n] }
    }

    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    pub fn record(&mut self, time: f64, x: &[f64], y: &[f64]) {
        let n = x.len().min(self.goals.len()).min(self.start.len());
        for i in 0..n {
            let at = Vec2::new(x[i], y[i]);
            self.path[i] += (at - self.last[i]).norm();
            self.last[i] = at;
            self.inside_since[i] =
                if (at - self.goals[i]).norm() <= self.tolerance { self.inside_since[i].or(Some(time)) } else { None };
        }
    }

    fn arrived_times(&self) -> impl Iterator<Item = f64> + '_ {
        self.inside_since.iter().filter_map(|t| *t)
    }

    pub fn arrived(&self) -> u64 {
        self.arrived_times().count() as u64
    }

    pub fn success(&self) -> bool {
        !self.goals.is_empty() && self.arrived() as usize == self.goals.len()
    }

    pub fn arrival_time_mean(&self) -> Option<f64> {
        let n = self.arrived();
        (n > 0).then(|| self.arrived_times().sum::<f64>() / n as f64)
    }

    pub fn arrival_time_max(&self) -> Option<f64> {
        self.arrived_times().reduce(f64::max)
    }

    pub fn path_efficiency(&self) -> Option<f64> {
        let ratios: Vec<f64> = (0..self.start.len())
            .filter(|&i| self.inside_since[i].is_some())
            .map(|i| {
                let straight = (self.goals[i] - self.start[i]).norm();
                if self.path[i] <= straight { 1.0 } else { straight / self.path[i] }
            })
            .collect();
        (!ratios.is_empty()).then(|| ratios.iter().sum::<f64>() / ratios.len() as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_agent_arrives_when_it_stays_and_its_detour_costs_efficiency() {
        let mut m = ArrivalMetrics::new(vec![Vec2::zeros(); 2], vec![Vec2::new(4.0, 0.0), Vec2::new(0.0, 10.0)], 0.3);
        // Agent 0: out to (2, 1.5), in to (4, 0): path 2.5 + 2.5 against 4.
        // Agent 1 never gets there.
        let path0 = [(2.0, 1.5), (4.0, 0.0), (4.0, 0.0)];
        for (k, p) in path0.iter().enumerate() {
            m.record(k as f64 + 1.0, &[p.0, 0.0], &[p.1, 0.0]);
        }
        assert_eq!((m.arrived(), m.success()), (1, false));
        assert_eq!(m.arrival_time_max(), Some(2.0));
        assert!((m.path_efficiency().unwrap() - 4.0 / 5.0).abs() < 1e-12);
        // Leaving again: not arrived.
        m.record(4.0, &[5.0, 0.0], &[0.0, 0.0]);
        assert_eq!(m.arrived(), 0);
        assert_eq!(m.path_efficiency(), None);
    }
}
