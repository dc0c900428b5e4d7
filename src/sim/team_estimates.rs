//! Each agent's own estimate of the target (`[tracking] fusion = "local"`
//! or `"ci"`), in place of the team's one filter.
//!
//! Every agent runs the team filter's model on its own: it starts from the
//! same prior (the team's briefing: the world's target start, off by one
//! draw of `initial_sigma`), takes only its own detections, drawn from its
//! own stream (seeded from the world's seed and its index alone, so its
//! draws do not depend on N), and, with `ci`, fuses by covariance
//! intersection each neighbour's filter the radio ([`crate::comms`])
//! brings. What an agent broadcasts is its *fused* filter (the one that
//! has taken its detections up to the detection latency), predicted over
//! the radio's latency once by the sender, with the step it then stands at:
//! the receiver's own fused filter's step when it arrives (the receiver
//! predicts any remainder, early in a run) and intersects the two, so the detections in flight are never fused twice
//! by one filter and the time stamps agree. Its estimate now is its fused
//! filter predicted to the step, as for the shared filter.
//!
//! The spin phase of an agent's leaders is read off its own clock: the
//! shared time exactly (a team on GNSS or a synchronised network), or off
//! by a constant offset drawn once per agent from N(0, `clock_sigma`²)
//! (its own stream, seeded like its detections).

use crate::comms::{Delivery, Radio, RadioSpec};
use crate::formation::PointState;
use crate::geometry::Vec2;
use crate::rng::Rng;
use crate::tracking::{Criterion, DetectionModel, TargetFilter, Tracker, TrackerConfig};
use crate::world::Obstacle;

/// A broadcast: the sender's fused filter and the step it stands at.
type Broadcast = (TargetFilter, u64);

/// Every agent's tracker, detection stream and estimate, and the radio.
#[derive(Debug, Clone)]
pub struct TeamEstimates {
    config: TrackerConfig,
    prior: TargetFilter,
    seed: u64,
    trackers: Vec<Tracker>,
    streams: Vec<Rng>,
    /// Each agent's estimate of the target now, and its position (m) alone.
    points: Vec<PointState>,
    positions: Vec<Vec2>,
    /// With `ci`: what the radio brings is fused by this criterion.
    criterion: Option<Criterion>,
    /// σ of each agent's clock offset, s, and the offsets drawn.
    clock_sigma: f64,
    clock_offsets: Vec<f64>,
    radio: Option<Radio<Broadcast>>,
    obstacles: Vec<Obstacle>,
    /// Scratch: which agents fused something this step.
    heard: Vec<bool>,
}

/// The detection stream of agent `i` for world seed `seed`.
fn stream(seed: u64, i: usize) -> Rng {
    crate::rng::agent_stream(seed, 0x6465_7465_6374_0000, i)
}

impl TeamEstimates {
    /// Per-agent filters starting at `prior`, with detections as `config`
    /// says, from the world's `seed`; `criterion` fuses neighbours'
    /// filters (None: each agent alone); each agent's clock is off the
    /// shared time by a draw of N(0, `clock_sigma`²), s.
    #[must_use]
    pub fn new(
        config: TrackerConfig,
        prior: TargetFilter,
        seed: u64,
        criterion: Option<Criterion>,
        clock_sigma: f64,
    ) -> Self {
        Self {
            config,
            prior,
            seed,
            trackers: Vec::new(),
            streams: Vec::new(),
            points: Vec::new(),
            positions: Vec::new(),
            criterion,
            clock_sigma,
            clock_offsets: Vec::new(),
            radio: None,
            obstacles: Vec::new(),
            heard: Vec::new(),
        }
    }

    /// The radio that carries the agents' filters to each other, among
    /// `obstacles` (for its line of sight).
    pub fn radio(&mut self, spec: RadioSpec, obstacles: Vec<Obstacle>) {
        self.radio = Some(Radio::new(spec, self.seed));
        self.obstacles = obstacles;
    }

    /// Agent `i`'s clock offset, s: one draw from its own stream.
    fn clock_offset_of(&self, i: usize) -> f64 {
        if self.clock_sigma == 0.0 {
            return 0.0;
        }
        self.clock_sigma * crate::rng::agent_stream(self.seed, 0x636C_6F63_6B00_0000, i).normal()
    }

    /// Agent `i`'s clock offset from the shared time, s.
    #[must_use]
    pub fn clock_offset(&self, i: usize) -> f64 {
        self.clock_offsets.get(i).copied().unwrap_or(0.0)
    }

    /// Filters for agents up to `n` (a newcomer starts from the prior).
    pub fn ensure(&mut self, n: usize) {
        while self.trackers.len() < n {
            let i = self.trackers.len();
            let mut tracker = Tracker::new(self.config, self.prior.clone());
            tracker.reserve_for(1);
            self.trackers.push(tracker);
            self.streams.push(stream(self.seed, i));
            let prior = self.prior.point();
            self.points.push(prior);
            self.positions.push(prior.position);
            self.clock_offsets.push(self.clock_offset_of(i));
        }
    }

    /// Agent `i`'s detection of the target at `target` from `position` with
    /// heading (sin θ, cos θ), taken at `step`.
    pub fn detect(
        &mut self,
        i: usize,
        step: u64,
        position: Vec2,
        heading: (f64, f64),
        target: Vec2,
        model: &DetectionModel,
    ) {
        self.ensure(i + 1);
        if let Some(d) = model.detect(position, heading, target, &mut self.streams[i]) {
            self.trackers[i].take(step, d);
        }
    }

    /// Brings every filter of the `n` agents to `step`: each fuses its own
    /// detections that arrive now; then, with `ci`, the live agents
    /// (`alive(i)`, at `position(i)`) broadcast and fuse what arrives.
    pub fn advance(&mut self, step: u64, n: usize, position: impl Fn(usize) -> Vec2, alive: impl Fn(usize) -> bool) {
        self.ensure(n);
        for tracker in &mut self.trackers {
            tracker.advance(step);
        }
        if let (Some(radio), Some(criterion)) = (self.radio.as_mut(), self.criterion) {
            let trackers = &mut self.trackers;
            let obstacles = &self.obstacles;
            let blocked = |a: Vec2, b: Vec2| obstacles.iter().any(|o| o.blocks(a, b));
            // Each sender predicts its filter over the radio's latency once,
            // for all its receivers: it arrives at their fused filters' step.
            // (A receiver's fused filter stands at the arrival step less the
            // detection latency, and at 0 before that.)
            let (dt, detection_latency) = (self.config.dt, self.config.latency_steps);
            let arrival = step + radio.spec().latency_steps;
            let arrives_at = arrival.saturating_sub(detection_latency);
            radio.broadcast(step, n, &position, &alive, blocked, |i| {
                let (filter, at) = trackers[i].fused();
                let mut sent = filter.clone();
                for _ in at..arrives_at {
                    sent.predict(dt);
                }
                (sent, at.max(arrives_at))
            });
            let heard = &mut self.heard;
            heard.clear();
            heard.resize(n, false);
            radio.deliver(step, |d: Delivery, (filter, at): &Broadcast| {
                if alive(d.receiver) && trackers[d.receiver].absorb(filter, *at, criterion) {
                    heard[d.receiver] = true;
                }
            });
            // Each estimate once, after everything its agent heard.
            for (tracker, _) in trackers.iter_mut().zip(heard.iter()).filter(|(_, h)| **h) {
                tracker.refresh(step);
            }
        }
        for ((point, p), tracker) in self.points.iter_mut().zip(&mut self.positions).zip(&self.trackers) {
            *point = tracker.estimate().point();
            *p = point.position;
        }
    }

    /// Agent `i`'s estimate of the target now.
    #[must_use]
    pub fn estimate(&self, i: usize) -> PointState {
        self.points.get(i).copied().unwrap_or_else(|| self.prior.point())
    }

    /// Agent `i`'s tracker.
    #[must_use]
    pub fn tracker(&self, i: usize) -> Option<&Tracker> {
        self.trackers.get(i)
    }

    /// Each agent's estimate of the target's position now, m.
    #[must_use]
    pub fn positions(&self) -> &[Vec2] {
        &self.positions
    }

    /// The radio, with `ci`.
    #[must_use]
    pub fn radio_counts(&self) -> Option<RadioCounts> {
        self.radio.as_ref().map(|r| RadioCounts {
            sent: r.sent(),
            delivered: r.delivered(),
            link_fraction: r.link_fraction(),
        })
    }

    /// Detections fused by every agent's own filter so far.
    #[must_use]
    pub fn detections_fused(&self) -> u64 {
        self.trackers.iter().map(Tracker::fused_count).sum()
    }
}

/// The radio's traffic so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadioCounts {
    pub sent: u64,
    pub delivered: u64,
    /// The share of live agent pairs linked, averaged over the broadcast steps.
    pub link_fraction: Option<f64>,
}
