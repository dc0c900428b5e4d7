//! What the team knows of the target (`[tracking]`): each step, the agents
//! whose footprints hold the true target take detections, drawn from one
//! stream seeded by the world's seed, in agent order; the tracker fuses
//! them and gives the estimate VL1 rides on. Both plants call it at the
//! same point: after reading the agents' state at t, before the law.
//!
//! The filter's prior is the world's `[target]` start, offset by one draw
//! of `initial_sigma` (so the stated σ is how far off the team's belief
//! really is), with that σ as its covariance.
//!
//! With `fusion = "local"` or `"ci"` there is no team filter: each agent
//! keeps its own ([`TeamEstimates`]), and the team's estimate in the
//! outputs is agent 0's.

use super::team_estimates::{RadioCounts, TeamEstimates};
use crate::comms::RadioSpec;
use crate::formation::{Path, PointState};
use crate::geometry::Vec2;
use crate::rng::Rng;
use crate::surveillance::FootprintTest;
use crate::tracking::{Fusion, Prior, TargetFilter, Tracker, TrackerConfig, TrackingSpec};
use crate::world::Obstacle;

/// The estimate at one step, as the outputs see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimateView {
    /// Position, velocity, acceleration and heading of the estimate.
    pub point: PointState,
    /// m/s along the heading (the constant-turn model's s, which may be
    /// negative; |v| for constant velocity).
    pub speed: f64,
    /// rad/s (0 for constant velocity).
    pub turn_rate: f64,
    /// The position block of the covariance (xx, xy, yy), m².
    pub position_covariance: [f64; 3],
}

impl EstimateView {
    /// √ of the larger eigenvalue of the position covariance: the 1σ
    /// ellipse's semi-major axis, m.
    #[must_use]
    pub fn position_sigma(&self) -> f64 {
        let [a, b, c] = self.position_covariance;
        crate::tracking::ellipse(&nalgebra::Matrix2::new(a, b, b, c), 1.0).0
    }
}

/// Detections, the tracker and its noise stream; or, with per-agent
/// fusion, every agent's own.
#[derive(Debug, Clone)]
pub struct TargetSensing {
    tracker: Tracker,
    rng: Rng,
    target: Path,
    footprint: Option<FootprintTest>,
    /// Each agent's own estimate (`fusion` "local" or "ci"; None: shared).
    team: Option<TeamEstimates>,
}

/// The tracking stream for world seed `seed`, apart from every agent's.
fn stream(seed: u64) -> Rng {
    let mut mixer = Rng::new(seed ^ 0x7472_6163_6B00_0000);
    Rng::new(mixer.next_u64())
}

impl TargetSensing {
    /// Tracking of the target on `target` (its true track) with steps of
    /// `dt` (s), from the world's `seed`; `footprint` is the agents' sensor.
    #[must_use]
    pub fn new(spec: &TrackingSpec, target: Path, footprint: Option<FootprintTest>, dt: f64, seed: u64) -> Self {
        let mut rng = stream(seed);
        let start = target.at(0.0);
        let (speed, turn_rate) = (start.velocity.norm(), start.turn_rate());
        let s = spec.initial_sigma;
        let prior = Prior {
            position: start.position + s.position * Vec2::new(rng.normal(), rng.normal()),
            heading: start.heading + s.heading * rng.normal(),
            speed: speed + s.speed * rng.normal(),
            turn_rate: turn_rate + s.turn_rate * rng.normal(),
            sigma: s,
        };
        let filter = TargetFilter::new(spec.model, spec.process_noise, spec.turn_noise, &prior);
        let config = TrackerConfig { detection: spec.detection, latency_steps: spec.latency_steps, dt };
        let own = |criterion| TeamEstimates::new(config, filter.clone(), seed, criterion, spec.clock_sigma);
        let team = match spec.fusion {
            Fusion::Shared => None,
            Fusion::Local => Some(own(None)),
            Fusion::Intersection(criterion) => Some(own(Some(criterion))),
        };
        Self { tracker: Tracker::new(config, filter), rng, target, footprint, team }
    }

    /// The radio that carries each agent's estimate to the others
    /// (`[communication]`, with `fusion = "ci"`), among `obstacles`.
    pub fn radio(&mut self, spec: RadioSpec, obstacles: Vec<Obstacle>) {
        if let Some(team) = &mut self.team {
            team.radio(spec, obstacles);
        }
    }

    /// Each agent's own estimate, with per-agent fusion.
    #[must_use]
    pub fn team(&self) -> Option<&TeamEstimates> {
        self.team.as_ref()
    }

    /// The radio's traffic so far, with `fusion = "ci"`.
    #[must_use]
    pub fn radio_counts(&self) -> Option<RadioCounts> {
        self.team.as_ref().and_then(TeamEstimates::radio_counts)
    }

    /// The true target's position at `time` (s).
    #[must_use]
    pub fn target_position(&self, time: f64) -> Vec2 {
        self.target.at(time).position
    }

    /// Whether an agent at `position` with heading (sin θ, cos θ) sees a
    /// target at `target`.
    #[must_use]
    pub fn sees(&self, position: Vec2, heading: (f64, f64), target: Vec2) -> bool {
        self.footprint.as_ref().is_some_and(|f| f.contains(target - position, heading))
    }

    /// Makes room for the detections of `agents` agents in flight (and,
    /// with per-agent fusion, their filters).
    pub fn reserve_for(&mut self, agents: usize) {
        match &mut self.team {
            Some(team) => team.ensure(agents),
            None => self.tracker.reserve_for(agents),
        }
    }

    /// Step `step`'s detections of the target at `target` by the agents in
    /// `seen_by` (index, position, (sin θ, cos θ)), in agent order; returns
    /// the team's estimate at that step's time (None with per-agent fusion:
    /// see [`advance_team`](Self::advance_team)).
    pub fn sense(
        &mut self,
        step: u64,
        target: Vec2,
        seen_by: impl Iterator<Item = (usize, Vec2, (f64, f64))>,
    ) -> Option<PointState> {
        let model = self.tracker.config().detection;
        if let Some(team) = &mut self.team {
            for (i, position, heading) in seen_by {
                team.detect(i, step, position, heading, target, &model);
            }
            return None;
        }
        for (_, position, heading) in seen_by {
            if let Some(d) = model.detect(position, heading, target, &mut self.rng) {
                self.tracker.take(step, d);
            }
        }
        Some(self.tracker.advance(step).point())
    }

    /// With per-agent fusion, brings every agent's filter to `step` after
    /// [`sense`](Self::sense): its own detections, then what the radio
    /// brings (the `n` agents at `position(i)`, the live ones `alive(i)`);
    /// returns the agents' estimates (None with one shared filter).
    pub fn advance_team(
        &mut self,
        step: u64,
        n: usize,
        position: impl Fn(usize) -> Vec2,
        alive: impl Fn(usize) -> bool,
    ) -> Option<&TeamEstimates> {
        let team = self.team.as_mut()?;
        team.advance(step, n, position, alive);
        Some(team)
    }

    /// The estimate now, for the outputs (agent 0's with per-agent fusion).
    #[must_use]
    pub fn view(&self) -> EstimateView {
        let filter = match self.team.as_ref().and_then(|t| t.tracker(0)) {
            Some(own) => own.estimate(),
            None => self.tracker.estimate(),
        };
        let p = filter.position_covariance();
        EstimateView {
            point: filter.point(),
            speed: filter.speed(),
            turn_rate: filter.turn_rate(),
            position_covariance: [p[(0, 0)], p[(0, 1)], p[(1, 1)]],
        }
    }

    /// The tracker, for inspection.
    #[must_use]
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }
}
