//! What the team knows of the target (`[tracking]`): each step, the agents
//! whose footprints hold the true target take detections, drawn from one
//! stream seeded by the world's seed, in agent order; the tracker fuses
//! them and gives the estimate VL1 rides on. Both plants call it at the
//! same point: after reading the agents' state at t, before the law.
//!
//! The filter's prior is the world's `[target]` start, offset by one draw
//! of `initial_sigma` (so the stated σ is how far off the team's belief
//! really is), with that σ as its covariance.

use crate::formation::{Path, PointState};
use crate::geometry::Vec2;
use crate::rng::Rng;
use crate::surveillance::FootprintTest;
use crate::tracking::{Prior, TargetFilter, Tracker, TrackerConfig, TrackingSpec};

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

/// Detections, the tracker and its noise stream.
#[derive(Debug, Clone)]
pub struct TargetSensing {
    tracker: Tracker,
    rng: Rng,
    target: Path,
    footprint: Option<FootprintTest>,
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
        Self { tracker: Tracker::new(config, filter), rng, target, footprint }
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

    /// Makes room for the detections of `agents` agents in flight.
    pub fn reserve_for(&mut self, agents: usize) {
        self.tracker.reserve_for(agents);
    }

    /// Step `step`'s detections of the target at `target` by the agents in
    /// `seen_by` (position, (sin θ, cos θ)), in agent order; returns the
    /// estimate at that step's time.
    pub fn sense(&mut self, step: u64, target: Vec2, seen_by: impl Iterator<Item = (Vec2, (f64, f64))>) -> PointState {
        let model = self.tracker.config().detection;
        for (position, heading) in seen_by {
            if let Some(d) = model.detect(position, heading, target, &mut self.rng) {
                self.tracker.take(step, d);
            }
        }
        self.tracker.advance(step).point()
    }

    /// The estimate now, for the outputs.
    #[must_use]
    pub fn view(&self) -> EstimateView {
        let filter = self.tracker.estimate();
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
