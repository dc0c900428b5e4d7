//! The team's tracker: detections in flight, the filter they are fused
//! into at the time they were taken, and the estimate now.
//!
//! Every detection takes the same `latency` of L steps to arrive. At step
//! k the team therefore holds exactly the detections taken at steps ≤ k − L,
//! and no later ones. The tracker keeps one filter at step k − L (the
//! *fused* filter), which has taken every detection of steps ≤ k − L in
//! time order, and predicts a copy of it L steps of dt forward, without
//! detections, for the estimate at step k. That is the estimate a filter
//! fed on time and then re-predicted from its history would give, by
//! construction: nothing taken after k − L has arrived, and nothing taken
//! before has been left out. Each step costs one prediction of the fused
//! filter, one update per arriving detection, and L predictions of the
//! copy (5×5 products: about 2 µs for L = 5).
//!
//! Before step L nothing has arrived: the estimate is the prior, predicted.

use std::collections::VecDeque;

use super::detection::{Detection, DetectionModel};
use super::filter::{ModelKind, PriorSigma, TargetFilter};
use super::fusion::Criterion;

/// Who fuses which detections (`[tracking] fusion`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Fusion {
    /// One filter for the team, fed every agent's detections.
    #[default]
    Shared,
    /// Each agent its own filter on its own detections.
    Local,
    /// Each agent its own filter, fusing its neighbours' filters as the
    /// radio brings them by covariance intersection.
    Intersection(Criterion),
}

impl Fusion {
    /// Whether each agent keeps its own estimate.
    #[must_use]
    pub fn per_agent(self) -> bool {
        self != Self::Shared
    }

    /// `fusion`'s value in a world file.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Shared => "shared",
            Self::Local => "local",
            Self::Intersection(_) => "ci",
        }
    }
}

/// How the team tracks: the `[tracking]` table, resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingSpec {
    pub detection: DetectionModel,
    /// Steps from taking a detection to fusing it.
    pub latency_steps: u64,
    pub model: ModelKind,
    /// q, m/s².
    pub process_noise: f64,
    /// σ_ω, rad/s² (constant turn only).
    pub turn_noise: f64,
    /// How well the target's start is known.
    pub initial_sigma: PriorSigma,
    /// One team filter, or one per agent.
    pub fusion: Fusion,
    /// σ of each agent's clock offset, s (per-agent estimates only): the
    /// spin phase of its leaders is read off its own clock.
    pub clock_sigma: f64,
}

/// What the tracker needs of a [`TrackingSpec`], and the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerConfig {
    pub detection: DetectionModel,
    /// Steps from taking a detection to fusing it.
    pub latency_steps: u64,
    /// s
    pub dt: f64,
}

/// Detections in flight, the fused filter and the estimate now (see the
/// module docs).
#[derive(Debug, Clone)]
pub struct Tracker {
    config: TrackerConfig,
    fused: TargetFilter,
    fused_step: u64,
    in_flight: VecDeque<(u64, Detection)>,
    estimate: TargetFilter,
    fused_count: u64,
    refused_count: u64,
    /// Another agent's filter, predicted to the fused filter's step.
    scratch: TargetFilter,
    absorbed_count: u64,
    /// The step the estimate is the fused filter predicted to, with nothing
    /// fused since (None: it must be made afresh).
    estimate_step: Option<u64>,
}

impl Tracker {
    /// A tracker at step 0 whose filter starts as `prior`.
    #[must_use]
    pub fn new(config: TrackerConfig, prior: TargetFilter) -> Self {
        Self {
            config,
            fused: prior.clone(),
            fused_step: 0,
            in_flight: VecDeque::new(),
            scratch: prior.clone(),
            estimate: prior,
            fused_count: 0,
            refused_count: 0,
            absorbed_count: 0,
            estimate_step: None,
        }
    }

    /// Room for the detections of `agents` agents over the latency (at
    /// most 65,536), so that steady steps do not allocate.
    pub fn reserve_for(&mut self, agents: usize) {
        let most = (self.config.latency_steps as usize + 1).saturating_mul(agents).min(1 << 16);
        self.in_flight.reserve(most.saturating_sub(self.in_flight.len()));
    }

    /// A detection taken at `step` (the step being sensed).
    pub fn take(&mut self, step: u64, detection: Detection) {
        debug_assert!(self.in_flight.back().is_none_or(|&(s, _)| s <= step));
        self.in_flight.push_back((step, detection));
    }

    /// Brings the estimate to `step`: fuses what arrives now at the time it
    /// was taken, and predicts to `step`. Call once per step, after the
    /// step's detections are taken.
    pub fn advance(&mut self, step: u64) -> &TargetFilter {
        let dt = self.config.dt;
        if let Some(taken) = step.checked_sub(self.config.latency_steps) {
            while self.fused_step < taken {
                self.fused.predict(dt);
                self.fused_step += 1;
            }
            while let Some(&(at, detection)) = self.in_flight.front().filter(|(at, _)| *at <= taken) {
                debug_assert_eq!(at, taken);
                self.in_flight.pop_front();
                self.estimate_step = None;
                if self.fused.update(&detection, &self.config.detection) {
                    self.fused_count += 1;
                } else {
                    self.refused_count += 1;
                }
            }
        }
        // Nothing fused since the last step's estimate, which was the fused
        // filter predicted there: one more prediction is the same estimate,
        // operation for operation, as predicting the fused filter anew.
        if step > 0 && self.estimate_step == Some(step - 1) {
            self.estimate.predict(dt);
            self.estimate_step = Some(step);
            return &self.estimate;
        }
        self.refresh(step)
    }

    /// The estimate at `step`: the fused filter predicted there.
    pub fn refresh(&mut self, step: u64) -> &TargetFilter {
        self.estimate.clone_from(&self.fused);
        // Step by step, as a filter fed on time would have predicted (the
        // constant-turn covariance over L·dt in one go is not the same).
        for _ in self.fused_step..step {
            self.estimate.predict(self.config.dt);
        }
        self.estimate_step = Some(step);
        &self.estimate
    }

    /// Fuses another agent's filter, as it stood after `at_step` steps, into
    /// the fused filter by covariance intersection (`criterion`). The other
    /// filter is predicted to the fused filter's step first; one newer than
    /// the fused filter (which has not yet taken the detections of the
    /// steps between) is refused. Returns whether it was fused; after the
    /// last of a step's, [`refresh`](Self::refresh) brings the estimate to
    /// the step again.
    pub fn absorb(&mut self, other: &TargetFilter, at_step: u64, criterion: Criterion) -> bool {
        if at_step > self.fused_step {
            return false;
        }
        self.scratch.clone_from(other);
        for _ in at_step..self.fused_step {
            self.scratch.predict(self.config.dt);
        }
        let fused = self.fused.intersect(&self.scratch, criterion);
        self.absorbed_count += u64::from(fused);
        if fused {
            self.estimate_step = None;
        }
        fused
    }

    /// Other agents' filters fused so far.
    #[must_use]
    pub fn absorbed_count(&self) -> u64 {
        self.absorbed_count
    }

    /// The estimate at the last [`advance`](Self::advance)'s step.
    #[must_use]
    pub fn estimate(&self) -> &TargetFilter {
        &self.estimate
    }

    /// The filter at the step whose detections were fused last.
    #[must_use]
    pub fn fused(&self) -> (&TargetFilter, u64) {
        (&self.fused, self.fused_step)
    }

    /// Detections fused so far.
    #[must_use]
    pub fn fused_count(&self) -> u64 {
        self.fused_count
    }

    /// Detections that arrived but could not be fused (the estimate on the
    /// detecting agent, or an innovation covariance not positive definite).
    #[must_use]
    pub fn refused_count(&self) -> u64 {
        self.refused_count
    }

    /// Detections taken and not yet arrived.
    #[must_use]
    pub fn in_flight(&self) -> usize {
        self.in_flight.len()
    }

    #[must_use]
    pub fn config(&self) -> &TrackerConfig {
        &self.config
    }
}
