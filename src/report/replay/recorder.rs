//! Collects what `replay.html` plays while a run goes: every kept frame's
//! agents, target, estimate and leaders as quantised delta streams, and the
//! contacts as they start.
//!
//! Frames: the run's recorded views (every `record_every`-th step, as in
//! trajectory.csv). While frames × agents stays within
//! [`MAX_AGENT_FRAMES`] every one is kept; above it every k-th, k the
//! smallest that fits, and always the last. Contacts are placed at every
//! step, recorded or not, so the page shows as many as summary.json counts.

use super::encode::{AgentStream, Stream, quantise};
use crate::geometry::{Vec2, wrap_angle};
use crate::sim::{Observer, StepView};
use crate::world::{Obstacle, Scenario};

/// Agent-frames kept at most; above it frames are decimated.
pub const MAX_AGENT_FRAMES: usize = 1_000_000;
/// Contacts kept at most (the count in summary.json stays exact).
pub const MAX_CONTACTS: usize = 20_000;
/// Surfaces within this of each other (m) can be where a contact is drawn.
pub const CONTACT_TOLERANCE: f64 = 0.005;

/// Positions and lengths in mm.
pub const POSITION_QUANTUM: f64 = 1e-3;
/// Headings and angles in 0.1°.
pub const ANGLE_QUANTUM_DEG: f64 = 0.1;
/// Speeds in mm/s.
pub const SPEED_QUANTUM: f64 = 1e-3;
/// Turn rates in 0.1°/s.
pub const TURN_QUANTUM_DEG: f64 = 0.1;
/// Times in µs.
pub const TIME_QUANTUM: f64 = 1e-6;

/// Bits of an agent's status byte.
pub const SEES_TARGET: u8 = 1;
/// The safety filter's code (0, 1 or 2, as trajectory.csv's `filtered`) in bits 1–2.
pub const FILTER_SHIFT: u8 = 1;
/// The agent has failed (its actuators are off).
pub const FAILED: u8 = 8;
/// Its footprint holds the target but the line of sight is blocked.
pub const BLOCKED: u8 = 16;

/// What touched what.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Touching {
    Agents(u32, u32),
    Obstacle(u32, u32),
    Target(u32),
}

/// A contact the plant counted, placed at a pair touching at its step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// The kept frame at or after it.
    pub frame: usize,
    /// s
    pub time: f64,
    /// Where the surfaces met, m.
    pub point: Vec2,
    pub between: Touching,
}

/// Per-agent streams, one value per agent per kept frame.
#[derive(Debug, Default, Clone)]
pub struct AgentStreams {
    /// mm
    pub x: AgentStream,
    pub y: AgentStream,
    /// 0.1°
    pub heading: AgentStream,
    /// mm/s
    pub speed: AgentStream,
    /// 0.1°/s
    pub turn_rate: AgentStream,
    /// mm
    pub distance_error: AgentStream,
    /// 0.1°
    pub angle_error: AgentStream,
    /// Status bytes, raw (not delta-coded).
    pub status: Vec<u8>,
}

/// A moving point's streams: x, y (mm) and heading (0.1°).
#[derive(Debug, Default, Clone)]
pub struct PointStreams {
    pub x: Stream,
    pub y: Stream,
    pub heading: Stream,
}

impl PointStreams {
    fn push(&mut self, p: Vec2, heading: f64) {
        self.x.push(quantise(p.x, POSITION_QUANTUM));
        self.y.push(quantise(p.y, POSITION_QUANTUM));
        self.heading.push(quantise(wrap_angle(heading).to_degrees(), ANGLE_QUANTUM_DEG));
    }
}

/// The estimate's 2σ ellipse: semi-axes (mm) and direction (0.1°).
#[derive(Debug, Default, Clone)]
pub struct EllipseStreams {
    pub major: Stream,
    pub minor: Stream,
    pub angle: Stream,
}

/// Everything the page plays, complete.
#[derive(Debug, Clone)]
pub struct ReplayData {
    pub name: String,
    pub dt: f64,
    pub duration: f64,
    pub settle_time: f64,
    pub record_every: usize,
    /// Every `frame_every`-th recorded view is a frame (1: all of them).
    pub frame_every: usize,
    pub agent_radius: f64,
    pub sensor: Option<crate::surveillance::Sensor>,
    pub target_radius: Option<f64>,
    pub obstacles: Vec<Obstacle>,
    pub events: Vec<(f64, String, Option<usize>)>,
    pub has_filter: bool,
    /// A navigation task's goals: its slot points (the leaders are a
    /// placeholder); None for a formation.
    pub goals: Option<Vec<Vec2>>,
    pub frames: usize,
    /// µs
    pub time: Stream,
    /// Agents in each frame (joins add agents).
    pub agent_count: Stream,
    pub agents: AgentStreams,
    pub target: Option<PointStreams>,
    pub estimate: Option<(PointStreams, EllipseStreams)>,
    /// Each agent's own estimate (x, y, mm), with per-agent estimates.
    pub agent_estimates: Option<(AgentStream, AgentStream)>,
    /// The radio's range (m; None: every pair), with `[communication]`.
    pub radio: Option<Option<f64>>,
    /// VL1 and VL2, positions only (their heading streams stay empty).
    pub leaders: [PointStreams; 2],
    pub contacts: Vec<Contact>,
    /// Contacts seen beyond [`MAX_CONTACTS`].
    pub contacts_dropped: usize,
    /// Contacts the plant counted with no pair within [`CONTACT_TOLERANCE`].
    pub contacts_unplaced: usize,
}

/// An [`Observer`] that fills a [`ReplayData`].
pub struct ReplayRecorder {
    data: ReplayData,
    /// Views seen so far, and the number the run will give.
    seen: usize,
    views: usize,
    /// Pairs touching at the last step and at this one: (pair, gap m, point).
    touching: Vec<(Touching, f64, Vec2)>,
    touching_now: Vec<(Touching, f64, Vec2)>,
    /// This step's candidates for its contacts: (not new, gap, index into touching_now).
    candidates: Vec<(bool, f64, usize)>,
}

impl ReplayRecorder {
    #[must_use]
    pub fn new(s: &Scenario) -> Self {
        let views = crate::sim::run::observed_views(s) as usize;
        // Joined agents count too.
        let agents = s.slots.len()
            + s.events.iter().filter(|e| matches!(e.kind, crate::world::EventKind::AgentJoin { .. })).count();
        let frame_every = (views * agents.max(1)).div_ceil(MAX_AGENT_FRAMES).max(1);
        let data = ReplayData {
            name: s.name.clone(),
            dt: s.dt,
            duration: crate::sim::run::step_count(s) as f64 * s.dt,
            settle_time: s.settle_time,
            record_every: s.record_every,
            frame_every,
            agent_radius: s.agent.radius,
            sensor: s.agent.sensor,
            target_radius: s.target.as_ref().map(|t| t.radius),
            obstacles: s.obstacles.clone(),
            events: s.events.iter().map(|e| (e.at, e.kind.name().to_owned(), e.kind.agent())).collect(),
            has_filter: s.safety.is_some(),
            goals: s.navigation.as_ref().map(|n| n.goals.clone()),
            frames: 0,
            time: Stream::default(),
            agent_count: Stream::default(),
            agents: AgentStreams::default(),
            target: s.target.as_ref().map(|_| PointStreams::default()),
            estimate: s.tracking.as_ref().map(|_| Default::default()),
            agent_estimates: s.tracking.filter(|t| t.fusion.per_agent()).map(|_| Default::default()),
            radio: s.communication.map(|r| match r.topology {
                crate::comms::Topology::Range(range) => Some(range),
                crate::comms::Topology::Complete => None,
            }),
            leaders: Default::default(),
            contacts: Vec::new(),
            contacts_dropped: 0,
            contacts_unplaced: 0,
        };
        Self { data, seen: 0, views, touching: Vec::new(), touching_now: Vec::new(), candidates: Vec::new() }
    }

    /// The replay's data, complete.
    #[must_use]
    pub fn finish(self) -> ReplayData {
        self.data
    }

    /// Pairs within [`CONTACT_TOLERANCE`] of touching at this step, sorted,
    /// each with its surface gap (m) and the point where they meet.
    fn find_touching(&mut self, v: &StepView<'_>) {
        let r = self.data.agent_radius;
        let now = &mut self.touching_now;
        now.clear();
        for &(i, j) in v.near_pairs {
            let (a, b) = (Vec2::new(v.x[i as usize], v.y[i as usize]), Vec2::new(v.x[j as usize], v.y[j as usize]));
            let gap = (a - b).norm() - 2.0 * r;
            if gap <= CONTACT_TOLERANCE {
                now.push((Touching::Agents(i.min(j), i.max(j)), gap, 0.5 * (a + b)));
            }
        }
        for i in 0..v.x.len() {
            let p = Vec2::new(v.x[i], v.y[i]);
            for (k, o) in self.data.obstacles.iter().enumerate() {
                let gap = o.gap(p) - r;
                if gap <= CONTACT_TOLERANCE {
                    now.push((Touching::Obstacle(i as u32, k as u32), gap, p));
                }
            }
            if let (Some(t), Some(tr)) = (&v.target, self.data.target_radius) {
                let d = (t.position - p).norm();
                if d - r - tr <= CONTACT_TOLERANCE {
                    let towards = (t.position - p) / d.max(f64::MIN_POSITIVE);
                    now.push((Touching::Target(i as u32), d - r - tr, p + r * towards));
                }
            }
        }
        now.sort_unstable_by_key(|p| p.0);
    }
}

impl Observer for ReplayRecorder {
    /// Contacts: the plant counts those that started this step
    /// (`contacts_started`); each is drawn at one of the pairs touching now,
    /// those that were not touching at the last step first, closest first.
    fn every_step(&mut self, v: &StepView<'_>) {
        self.find_touching(v);
        if v.contacts_started > 0 {
            self.candidates.clear();
            for (k, &(pair, gap, _)) in self.touching_now.iter().enumerate() {
                let old = self.touching.binary_search_by_key(&pair, |p| p.0).is_ok();
                self.candidates.push((old, gap, k));
            }
            self.candidates.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let shown = (v.contacts_started as usize).min(self.candidates.len());
            for &(_, _, k) in &self.candidates[..shown] {
                let (pair, _, point) = self.touching_now[k];
                if self.data.contacts.len() < MAX_CONTACTS {
                    let frame = self.data.frames;
                    self.data.contacts.push(Contact { frame, time: v.time, point, between: pair });
                } else {
                    self.data.contacts_dropped += 1;
                }
            }
            // A contact with no pair in reach here (the engine's margin is wider) is counted, not drawn.
            self.data.contacts_unplaced += v.contacts_started as usize - shown;
        }
        std::mem::swap(&mut self.touching, &mut self.touching_now);
    }

    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        let index = self.seen;
        self.seen += 1;
        // The run's last view as planned, and no more than the cap's share
        // past it (a Simulation stepped beyond its world's duration).
        let keep = index.is_multiple_of(self.data.frame_every) || index + 1 == self.views;
        if !keep {
            return Ok(());
        }
        let d = &mut self.data;
        d.frames += 1;
        d.time.push(quantise(v.time, TIME_QUANTUM));
        d.agent_count.push(v.x.len() as i64);
        let a = &mut d.agents;
        for i in 0..v.x.len() {
            a.x.push(i, quantise(v.x[i], POSITION_QUANTUM));
            a.y.push(i, quantise(v.y[i], POSITION_QUANTUM));
            a.heading.push(i, quantise(v.heading.angle(i).to_degrees(), ANGLE_QUANTUM_DEG));
            a.speed.push(i, quantise(v.speed[i], SPEED_QUANTUM));
            a.turn_rate.push(i, quantise(v.turn_rate[i].to_degrees(), TURN_QUANTUM_DEG));
            a.distance_error.push(i, quantise(v.distance_error[i], POSITION_QUANTUM));
            a.angle_error.push(i, quantise(v.angle_error[i].to_degrees(), ANGLE_QUANTUM_DEG));
            let sees = v.sees_target.is_some_and(|s| s[i]);
            let filtered = v.filtered.and_then(|f| f.get(i)).copied().unwrap_or(0).min(3);
            let failed = v.active.is_some_and(|alive| !alive[i]);
            let blocked = if v.blocked.is_some_and(|b| b[i]) { BLOCKED } else { 0 };
            a.status.push(u8::from(sees) | (filtered << FILTER_SHIFT) | if failed { FAILED } else { 0 } | blocked);
        }
        if let (Some(streams), Some(t)) = (d.target.as_mut(), &v.target) {
            streams.push(t.position, t.heading);
        }
        if let (Some((x, y)), Some(e)) = (d.agent_estimates.as_mut(), &v.agent_estimates) {
            for i in 0..v.x.len() {
                let p = e.positions.get(i).copied().unwrap_or(Vec2::new(v.x[i], v.y[i]));
                x.push(i, quantise(p.x, POSITION_QUANTUM));
                y.push(i, quantise(p.y, POSITION_QUANTUM));
            }
        }
        if let (Some((point, ellipse)), Some(e)) = (d.estimate.as_mut(), &v.estimate) {
            point.push(e.point.position, e.point.heading);
            let [xx, xy, yy] = e.position_covariance;
            let (major, minor, angle) = crate::tracking::ellipse(&nalgebra::Matrix2::new(xx, xy, xy, yy), 2.0);
            ellipse.major.push(quantise(major, POSITION_QUANTUM));
            ellipse.minor.push(quantise(minor, POSITION_QUANTUM));
            ellipse.angle.push(quantise(angle.to_degrees(), ANGLE_QUANTUM_DEG));
        }
        let leaders = v.leaders_used();
        for (streams, p) in d.leaders.iter_mut().zip([leaders.first.position, leaders.second.position]) {
            streams.x.push(quantise(p.x, POSITION_QUANTUM));
            streams.y.push(quantise(p.y, POSITION_QUANTUM));
        }
        Ok(())
    }
}
