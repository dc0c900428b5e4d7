//! Occlusion: how often a footprint held the target but something stood
//! in the line of sight (`[agent] sensor = { occlusion, occluded_by_agents }`).
//!
//! | metric | kept as |
//! | --- | --- |
//! | `occluded_s` | settled steps in which some footprint holds the target but every such line of sight is blocked (so the target is not covered), × dt |
//! | `los_blocked` | blocked sightings / sightings (a footprint holding the target, blocked or not), over settled agent-steps |
//!
//! Both are null without occlusion or without a target; `los_blocked` is
//! null when no footprint ever held the target in the settled window.

use super::counts::share;

/// Running occlusion counts.
#[derive(Debug, Clone, Default)]
pub(super) struct OcclusionMetrics {
    /// Some view had lines of sight that can be blocked.
    on: bool,
    /// Settled steps covered only by blocked lines.
    occluded_steps: u64,
    /// Settled agent-steps whose footprint held the target: all, blocked.
    sightings: u64,
    blocked: u64,
}

impl OcclusionMetrics {
    /// Takes one step's clear sightings (`seen`) and blocked ones
    /// (`blocked`), by agent (None: no occlusion in this run).
    pub fn record(&mut self, seen: Option<&[bool]>, blocked: Option<&[bool]>, settled: bool) {
        let (Some(seen), Some(blocked)) = (seen, blocked) else {
            return;
        };
        self.on = true;
        if !settled {
            return;
        }
        let clear = seen.iter().filter(|&&s| s).count() as u64;
        let cut = blocked.iter().filter(|&&b| b).count() as u64;
        self.sightings += clear + cut;
        self.blocked += cut;
        self.occluded_steps += u64::from(clear == 0 && cut > 0);
    }

    /// `occluded_s`, for steps of `dt` s.
    pub fn occluded_s(&self, dt: f64) -> Option<f64> {
        self.on.then_some(self.occluded_steps as f64 * dt)
    }

    /// `los_blocked`.
    pub fn los_blocked(&self) -> Option<f64> {
        if self.on { share(self.blocked, self.sightings) } else { None }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_seen_only_through_walls_is_occluded() {
        let mut m = OcclusionMetrics::default();
        m.record(Some(&[false, false]), Some(&[true, false]), true);
        m.record(Some(&[true, false]), Some(&[false, true]), true);
        m.record(Some(&[false, false]), Some(&[true, true]), false);
        assert_eq!(m.occluded_s(0.1), Some(0.1));
        assert_eq!(m.los_blocked(), Some(2.0 / 3.0));
        let off = OcclusionMetrics::default();
        assert_eq!((off.occluded_s(0.1), off.los_blocked()), (None, None));
    }
}
