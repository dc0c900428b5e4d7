//! What a plant hands the metrics each step: a [`StepView`] of borrowed
//! per-agent slices, consumed by any [`StepSink`].
//!
//! The view borrows the plant's own buffers (structure of arrays, one slice
//! per quantity, indexed by agent), so handing it over costs no copy and no
//! allocation. Headings come as the plant keeps them ([`Headings`]): as
//! angles, or as a rigid body's (sin θ, cos θ), turned into θ only where
//! someone reads it.

use crate::formation::{LeaderState, Leaders, PointState};
use crate::geometry::Vec2;
use crate::sim::sensing::EstimateView;
use crate::sim::team_estimates::RadioCounts;

/// With per-agent fusion: each agent's estimate of the target's position,
/// by agent index, and the radio's traffic so far.
#[derive(Debug, Clone, Copy)]
pub struct AgentEstimates<'a> {
    /// m
    pub positions: &'a [Vec2],
    /// None without `[communication]`.
    pub radio: Option<RadioCounts>,
}

/// One step of a run as the recorder sees it; every slice is by agent index.
#[derive(Debug, Clone, Copy)]
pub struct StepView<'a> {
    /// s, after the step.
    pub time: f64,
    /// dᵢ, m.
    pub slot_distance: &'a [f64],
    /// ‖rᵢ − r_v1‖ − dᵢ, m.
    pub distance_error: &'a [f64],
    /// e_θ, rad.
    pub angle_error: &'a [f64],
    /// Footprint holds the target point and the line of sight to it is
    /// clear; None without a target.
    pub sees_target: Option<&'a [bool]>,
    /// The footprint holds the target but its line of sight is blocked;
    /// None without occlusion (or without a target).
    pub blocked: Option<&'a [bool]>,
    /// Any control at its bound this step.
    pub saturated: &'a [bool],
    /// Lateral speed over the ground, m/s.
    pub slip: &'a [f64],
    /// Speed over the ground, m/s.
    pub ground_speed: &'a [f64],
    /// The tyre was on its friction circle this step; None where grip is
    /// not modelled (ideal no-slip, the kinematic plant).
    pub traction_limited: Option<&'a [bool]>,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub heading: Headings<'a>,
    /// v, m/s.
    pub speed: &'a [f64],
    /// ω, rad/s.
    pub turn_rate: &'a [f64],
    /// u, m/s².
    pub accel: &'a [f64],
    /// Which agents are alive (None: all): a failed agent counts in no
    /// formation metric, only in contacts, slip and ground speed.
    pub active: Option<&'a [bool]>,
    pub target: Option<PointState>,
    /// The leaders the plant runs (an evader's ride on its live path).
    pub leaders: &'a Leaders,
    /// The team's estimate of the target, with `[tracking]` (agent 0's
    /// with per-agent fusion).
    pub estimate: Option<EstimateView>,
    /// Each agent's own estimate, with per-agent fusion.
    pub agent_estimates: Option<AgentEstimates<'a>>,
    /// Smallest surface distance between agents, m (+∞ for one agent;
    /// negative: overlap, at most the deepest contact the solver resolved
    /// in the step).
    pub min_separation: f64,
    /// Smallest surface distance from an agent to an obstacle, m (+∞
    /// without obstacles; negative: overlap).
    pub obstacle_clearance: f64,
    /// Smallest surface distance from an agent to the target, m (+∞
    /// without a target; negative: overlap).
    pub target_clearance: f64,
    /// Agent pairs closer than the safety distance this step.
    pub near_pairs: &'a [(u32, u32)],
    /// Contact pairs that started this step.
    pub contacts_started: u64,
    /// What the safety filter did to each agent's command this step (0 left
    /// alone, 1 changed, 2 no feasible command); None without `[safety]`.
    pub filtered: Option<&'a [u8]>,
    /// Deadlocks the safety filter detected this step.
    pub deadlocks_started: u64,
}

impl StepView<'_> {
    /// The leaders the law used at this step: the plant's around the team's
    /// estimate of the target when tracking, on their own path otherwise.
    #[must_use]
    pub fn leaders_used(&self) -> LeaderState {
        match &self.estimate {
            Some(e) => self.leaders.around(e.point, self.time),
            None => self.leaders.at(self.time),
        }
    }

    /// How far agent `i`'s own estimate is from the target, m, with
    /// per-agent estimates and a target.
    #[must_use]
    pub fn estimate_error(&self, i: usize) -> Option<f64> {
        let (estimates, target) = (self.agent_estimates.as_ref()?, self.target.as_ref()?);
        estimates.positions.get(i).map(|p| (p - target.position).norm())
    }

    /// Whether agent `i` is alive (every agent without an alive mask).
    #[must_use]
    pub fn live(&self, i: usize) -> bool {
        self.active.is_none_or(|a| a.get(i).copied().unwrap_or(true))
    }

    /// Whether some footprint holds the target (`coverage`'s test; None
    /// without a target or sensors).
    #[must_use]
    pub fn covered(&self) -> Option<bool> {
        self.sees_target.map(|s| s.iter().any(|&seen| seen))
    }
}

/// The agents' headings θ in the form the plant keeps them.
#[derive(Debug, Clone, Copy)]
pub enum Headings<'a> {
    /// θ, rad.
    Angles(&'a [f64]),
    /// (sin θ, cos θ), as a rigid body's rotation holds them: θ is computed
    /// (one `atan2`) only for the agents whose heading is read.
    SinCos(&'a [(f64, f64)]),
}

impl Headings<'_> {
    /// Agent `i`'s θ, rad (in [−π, π] when computed from a rotation).
    #[must_use]
    pub fn angle(&self, i: usize) -> f64 {
        match self {
            Self::Angles(a) => a[i],
            Self::SinCos(t) => t[i].0.atan2(t[i].1),
        }
    }
}

/// Anything that consumes one [`StepView`] per step: the
/// [`MetricsRecorder`](super::MetricsRecorder), or a run's outputs beside it.
pub trait StepSink {
    fn record(&mut self, view: &StepView<'_>);
}

#[cfg(test)]
mod tests {
    use super::Headings;

    #[test]
    fn headings_from_a_rotation_read_back_the_angle() {
        let angles: Vec<f64> =
            (0..=64).map(|k| -std::f64::consts::PI + k as f64 * std::f64::consts::TAU / 64.0).collect();
        let trig: Vec<(f64, f64)> = angles.iter().map(|a| a.sin_cos()).collect();
        let (from_angles, from_trig) = (Headings::Angles(&angles), Headings::SinCos(&trig));
        for (i, &a) in angles.iter().enumerate() {
            assert_eq!(from_angles.angle(i), a);
            // −π and +π are the same heading; atan2 gives one of them.
            let d = (from_trig.angle(i) - a).abs();
            assert!(d < 1e-15 || (d - std::f64::consts::TAU).abs() < 1e-15, "{i}: {} vs {a}", from_trig.angle(i));
        }
    }
}
