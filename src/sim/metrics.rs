//! Run metrics (DESIGN.md, "Metrics"), computed while the run goes.
//!
//! A plant hands the recorder one [`StepView`] per step: per-agent slices of
//! formation errors, footprint hits, saturation, slip and speed, and the
//! step's proximity and contact counts. The recorder keeps running sums,
//! extrema and a few counters, so its memory does not grow with the number
//! of steps (only the set of distinct near pairs grows, with the pairs; the
//! optional trajectory buffer grows with the steps, and only when asked).
//!
//! | metric | kept as |
//! | --- | --- |
//! | `coverage`, `coverage_settled` | steps with any footprint holding the target / steps (settled: t ≥ settle_time) |
//! | `longest_gap_s` | longest run of settled steps with no footprint holding it, × dt |
//! | `converged_at_s` | time of the first step of the current run of steps with every agent within 1 % of dᵢ and 0.5° |
//! | `distance_error_*`, `angle_error_*` | max and root-mean-square over settled agent-steps |
//! | `min_separation`, `contacts`, `near_pairs` | minimum, sum of contacts started, distinct pairs closer than the safety distance |
//! | `saturation`, `reversed` | saturated agent-steps / agent-steps, agents with v < 0 in the last view |
//! | `max_slip`, `max_ground_speed` | max over agent-steps of the step's lateral and whole displacement over dt |
//! | `traction_limited` | agent-steps on the friction circle / agent-steps (null without a grip model) |
//! | `track_error_max`, `track_error_rms` | max and root-mean-square of ‖estimate − target‖ over settled steps (null without `[tracking]`) |
//! | `track_lost_s` | settled steps with that distance above the ring's radius, × dt |
//! | `filter_active`, `filter_active_settled` | agent-steps whose command the safety filter changed / agent-steps, over the run and over settled steps (null without `[safety]`) |
//! | `filter_infeasible` | agent-steps with no command meeting every barrier: the braking fallback (null without `[safety]`) |
//! | `filter_deadlocks` | deadlocks detected and broken by a detour (null without `[safety]`) |
//!
//! [`KinematicProbe`] feeds the recorder from the [`KinematicPlant`].

use super::KinematicPlant;
use super::physics::proximity::Proximity;
use super::sensing::EstimateView;
use crate::formation::{AgentState, Path, PointState, formation_error};
use crate::geometry::Vec2;
use crate::surveillance::{FootprintTest, Sensor};
use crate::world::Obstacle;
use serde::Serialize;
use std::collections::BTreeSet;
use std::time::Instant;

/// An agent is within tolerance when |‖r̃‖ − dᵢ| < this × dᵢ …
pub const DISTANCE_TOLERANCE: f64 = 0.01;
/// … and |e_θ| < this (rad, 0.5°).
pub const ANGLE_TOLERANCE: f64 = 0.5 * std::f64::consts::PI / 180.0;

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
    /// Footprint holds the target point; None without a target.
    pub sees_target: Option<&'a [bool]>,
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
    /// The team's estimate of the target, with `[tracking]`.
    pub estimate: Option<EstimateView>,
    /// Smallest surface distance between agents, m (+∞ for one agent).
    pub min_separation: f64,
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
    /// The leaders the law used at this step: `leaders` around the team's
    /// estimate of the target when tracking, on their own path otherwise.
    #[must_use]
    pub fn leaders_used(&self, leaders: &crate::formation::Leaders) -> crate::formation::LeaderState {
        match &self.estimate {
            Some(e) => leaders.around(e.point, self.time),
            None => leaders.at(self.time),
        }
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
/// [`MetricsRecorder`], or a run's outputs beside it.
pub trait StepSink {
    fn record(&mut self, view: &StepView<'_>);
}

impl StepSink for MetricsRecorder {
    fn record(&mut self, view: &StepView<'_>) {
        MetricsRecorder::record(self, view);
    }
}

/// One trajectory row; `agent` is None for the target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrajectoryRow {
    pub t: f64,
    pub agent: Option<u32>,
    pub x: f64,
    pub y: f64,
    /// rad
    pub heading: f64,
    pub speed: f64,
    /// rad/s
    pub turn_rate: f64,
    pub accel: f64,
    pub e_dist: f64,
    /// rad
    pub e_angle: f64,
    pub sees_target: bool,
}

/// The summary keys of DESIGN.md; `None` serialises as null.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub coverage: Option<f64>,
    pub coverage_settled: Option<f64>,
    pub longest_gap_s: Option<f64>,
    pub converged_at_s: Option<f64>,
    pub distance_error_max: Option<f64>,
    pub distance_error_rms: Option<f64>,
    pub angle_error_max_deg: Option<f64>,
    pub angle_error_rms_deg: Option<f64>,
    pub min_separation: Option<f64>,
    pub contacts: u64,
    pub near_pairs: u64,
    pub saturation: f64,
    pub max_slip: f64,
    pub max_ground_speed: f64,
    pub traction_limited: Option<f64>,
    pub track_error_max: Option<f64>,
    pub track_error_rms: Option<f64>,
    pub track_lost_s: Option<f64>,
    pub filter_active: Option<f64>,
    pub filter_active_settled: Option<f64>,
    pub filter_infeasible: Option<u64>,
    pub filter_deadlocks: Option<u64>,
    /// One entry per `[[event]]` (null without events).
    pub events: Option<Vec<EventMetric>>,
    pub reversed: u64,
    pub steps: u64,
    pub agents: u64,
    pub wall_s: f64,
    pub agent_steps_per_s: f64,
}

/// What an event did to coverage.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventMetric {
    /// s
    pub time: f64,
    pub kind: &'static str,
    pub agent: Option<usize>,
    /// Share of steps with the target seen over the 30 s before and after
    /// the event (clipped to the run; null if the window is empty).
    pub coverage_before: Option<f64>,
    pub coverage_after: Option<f64>,
    /// s from the event until coverage is unbroken for a whole ring
    /// revolution (null if never, or if the run ends less than a
    /// revolution after coverage became whole again: it cannot be judged).
    pub recovered_after_s: Option<f64>,
}

/// Seconds either side of an event over which its coverage is measured.
pub const EVENT_WINDOW_S: f64 = 30.0;

#[derive(Debug, Clone, Copy, Default)]
struct FilterCounts {
    changed: u64,
    changed_settled: u64,
    infeasible: u64,
    deadlocks: u64,
}

/// Running metrics over a run (see the module docs).
#[derive(Debug, Clone)]
pub struct MetricsRecorder {
    dt: f64,
    settle_time: f64,
    started: Instant,
    steps: u64,
    agents: usize,
    has_target: bool,
    covered: u64,
    settled_steps: u64,
    covered_settled: u64,
    gap: u64,
    longest_gap: u64,
    converged_since: Option<f64>,
    settled_samples: u64,
    distance_max: f64,
    distance_sq_sum: f64,
    angle_max: f64,
    angle_sq_sum: f64,
    min_separation: f64,
    contacts: u64,
    near_pairs: BTreeSet<(u32, u32)>,
    agent_steps: u64,
    saturated: u64,
    max_slip: f64,
    max_ground_speed: f64,
    traction_steps: Option<u64>,
    /// m: an estimate farther than this from the target has lost it.
    ring_radius: f64,
    tracked: bool,
    /// Per step, whether anyone saw the target (bit k of word k/64), kept
    /// only when there are events to measure.
    covered_bits: Option<Vec<u64>>,
    /// The events, and one ring revolution, s.
    events: Vec<(f64, &'static str, Option<usize>)>,
    revolution: f64,
    track_samples: u64,
    track_max: f64,
    track_sq_sum: f64,
    track_lost: u64,
    /// Agent-steps the filter changed, all and settled, and with no feasible command.
    filter: Option<FilterCounts>,
    reversed: u64,
    trajectory: Option<(usize, Vec<TrajectoryRow>)>,
}

impl MetricsRecorder {
    /// A recorder for steps of `dt` (s), settled from `settle_time` (s). The
    /// wall clock for `wall_s` starts now.
    #[must_use]
    pub fn new(dt: f64, settle_time: f64) -> Self {
        Self {
            dt,
            settle_time,
            started: Instant::now(),
            steps: 0,
            agents: 0,
            has_target: false,
            covered: 0,
            settled_steps: 0,
            covered_settled: 0,
            gap: 0,
            longest_gap: 0,
            converged_since: None,
            settled_samples: 0,
            distance_max: 0.0,
            distance_sq_sum: 0.0,
            angle_max: 0.0,
            angle_sq_sum: 0.0,
            min_separation: f64::INFINITY,
            contacts: 0,
            near_pairs: BTreeSet::new(),
            agent_steps: 0,
            saturated: 0,
            max_slip: 0.0,
            max_ground_speed: 0.0,
            traction_steps: None,
            ring_radius: f64::INFINITY,
            tracked: false,
            covered_bits: None,
            events: Vec::new(),
            revolution: 30.0,
            track_samples: 0,
            track_max: 0.0,
            track_sq_sum: 0.0,
            track_lost: 0,
            filter: None,
            reversed: 0,
            trajectory: None,
        }
    }

    /// The world's events (time s, kind, agent), measured in `events`;
    /// coverage counts as recovered once unbroken for `revolution` s.
    #[must_use]
    pub fn events(mut self, events: Vec<(f64, &'static str, Option<usize>)>, revolution: f64) -> Self {
        if !events.is_empty() {
            self.covered_bits = Some(Vec::new());
        }
        self.events = events;
        self.revolution = revolution;
        self
    }

    /// The ring's radius (m): settled steps whose estimate is farther than
    /// this from the target count in `track_lost_s` (default +∞).
    #[must_use]
    pub fn ring_radius(mut self, radius: f64) -> Self {
        self.ring_radius = radius;
        self
    }

    /// Also keep a trajectory row per agent (and the target) every `every` steps.
    #[must_use]
    pub fn with_trajectory(mut self, every: usize) -> Self {
        self.trajectory = Some((every.max(1), Vec::new()));
        self
    }

    /// Takes one step's view into the running metrics.
    pub fn record(&mut self, view: &StepView<'_>) {
        let n = view.distance_error.len();
        self.steps += 1;
        self.agents = n;
        let settled = view.time >= self.settle_time - 1e-9 * self.dt;
        if let Some(sees) = view.sees_target {
            self.has_target = true;
            let covered = sees.iter().any(|&s| s);
            self.covered += u64::from(covered);
            if settled {
                self.settled_steps += 1;
                self.covered_settled += u64::from(covered);
                self.gap = if covered { 0 } else { self.gap + 1 };
                self.longest_gap = self.longest_gap.max(self.gap);
            }
        } else if settled {
            self.settled_steps += 1;
        }
        if let Some(bits) = self.covered_bits.as_mut() {
            let covered = view.sees_target.is_some_and(|s| s.iter().any(|&x| x));
            let k = (self.steps - 1) as usize;
            if k / 64 >= bits.len() {
                bits.push(0);
            }
            bits[k / 64] |= u64::from(covered) << (k % 64);
        }
        let mut all_within = true;
        let mut reversed = 0;
        let mut active_agents = 0u64;
        let mut filter = view.filtered.map(|_| self.filter.unwrap_or_default());
        for i in 0..n {
            if view.active.is_some_and(|a| !a[i]) {
                // A failed agent: out of the formation, still a body.
                self.max_slip = self.max_slip.max(view.slip[i].abs());
                self.max_ground_speed = self.max_ground_speed.max(view.ground_speed[i]);
                continue;
            }
            active_agents += 1;
            let (d, e) = (view.distance_error[i].abs(), view.angle_error[i].abs());
            all_within &= d < DISTANCE_TOLERANCE * view.slot_distance[i] && e < ANGLE_TOLERANCE;
            if settled {
                self.distance_max = self.distance_max.max(d);
                self.distance_sq_sum += d * d;
                self.angle_max = self.angle_max.max(e);
                self.angle_sq_sum += e * e;
            }
            self.saturated += u64::from(view.saturated[i]);
            self.max_slip = self.max_slip.max(view.slip[i].abs());
            self.max_ground_speed = self.max_ground_speed.max(view.ground_speed[i]);
            reversed += u64::from(view.speed[i] < 0.0);
            if let (Some(f), Some(codes)) = (filter.as_mut(), view.filtered) {
                let code = codes.get(i).copied().unwrap_or(0);
                f.changed += u64::from(code != 0);
                f.changed_settled += u64::from(code != 0 && settled);
                f.infeasible += u64::from(code == 2);
            }
        }
        if let Some(mut f) = filter {
            f.deadlocks += view.deadlocks_started;
            self.filter = Some(f);
        }
        if settled {
            self.settled_samples += active_agents;
        }
        if let (Some(estimate), Some(target)) = (view.estimate, view.target) {
            self.tracked = true;
            if settled {
                let e = (estimate.point.position - target.position).norm();
                self.track_samples += 1;
                self.track_max = self.track_max.max(e);
                self.track_sq_sum += e * e;
                self.track_lost += u64::from(e > self.ring_radius);
            }
        }
        if let Some(limited) = view.traction_limited {
            *self.traction_steps.get_or_insert(0) += limited.iter().filter(|&&l| l).count() as u64;
        }
        self.reversed = reversed;
        self.agent_steps += active_agents;
        // With no live agent there is no formation to have formed.
        let all_within = all_within && active_agents > 0;
        self.converged_since = match (all_within, self.converged_since) {
            (true, None) => Some(view.time),
            (true, since) => since,
            (false, _) => None,
        };
        self.min_separation = self.min_separation.min(view.min_separation);
        self.contacts += view.contacts_started;
        self.near_pairs.extend(view.near_pairs.iter().copied());
        let steps = self.steps;
        if let Some((_, rows)) = self.trajectory.as_mut().filter(|(every, _)| (steps - 1).is_multiple_of(*every as u64))
        {
            for i in 0..n {
                rows.push(TrajectoryRow {
                    t: view.time,
                    agent: Some(i as u32),
                    x: view.x[i],
                    y: view.y[i],
                    heading: view.heading.angle(i),
                    speed: view.speed[i],
                    turn_rate: view.turn_rate[i],
                    accel: view.accel[i],
                    e_dist: view.distance_error[i],
                    e_angle: view.angle_error[i],
                    sees_target: view.sees_target.is_some_and(|s| s[i]),
                });
            }
            if let Some(t) = view.target {
                rows.push(TrajectoryRow {
                    t: view.time,
                    agent: None,
                    x: t.position.x,
                    y: t.position.y,
                    heading: t.heading,
                    speed: t.velocity.norm(),
                    turn_rate: crate::geometry::cross(t.velocity, t.acceleration)
                        / t.velocity.norm_squared().max(1e-300),
                    accel: t.acceleration.dot(&t.velocity) / t.velocity.norm().max(1e-300),
                    e_dist: 0.0,
                    e_angle: 0.0,
                    sees_target: false,
                });
            }
        }
    }

    /// The metrics so far (`wall_s` up to now).
    #[must_use]
    pub fn summary(&self) -> Summary {
        let ratio = |a: u64, b: u64| (b > 0).then(|| a as f64 / b as f64);
        let target = |v: Option<f64>| if self.has_target { v } else { None };
        let samples = self.settled_samples;
        let wall_s = self.started.elapsed().as_secs_f64();
        Summary {
            coverage: target(ratio(self.covered, self.steps)),
            coverage_settled: target(ratio(self.covered_settled, self.settled_steps)),
            longest_gap_s: target((self.settled_steps > 0).then_some(self.longest_gap as f64 * self.dt)),
            converged_at_s: self.converged_since,
            distance_error_max: (samples > 0).then_some(self.distance_max),
            distance_error_rms: (samples > 0).then(|| (self.distance_sq_sum / samples as f64).sqrt()),
            angle_error_max_deg: (samples > 0).then(|| self.angle_max.to_degrees()),
            angle_error_rms_deg: (samples > 0).then(|| (self.angle_sq_sum / samples as f64).sqrt().to_degrees()),
            min_separation: self.min_separation.is_finite().then_some(self.min_separation),
            contacts: self.contacts,
            near_pairs: self.near_pairs.len() as u64,
            saturation: ratio(self.saturated, self.agent_steps).unwrap_or(0.0),
            max_slip: self.max_slip,
            max_ground_speed: self.max_ground_speed,
            traction_limited: self.traction_steps.and_then(|k| ratio(k, self.agent_steps)),
            track_error_max: (self.tracked && self.track_samples > 0).then_some(self.track_max),
            track_error_rms: (self.tracked && self.track_samples > 0)
                .then(|| (self.track_sq_sum / self.track_samples as f64).sqrt()),
            track_lost_s: (self.tracked && self.track_samples > 0).then_some(self.track_lost as f64 * self.dt),
            filter_active: self.filter.and_then(|f| ratio(f.changed, self.agent_steps)),
            filter_active_settled: self.filter.and_then(|f| ratio(f.changed_settled, self.settled_samples)),
            filter_infeasible: self.filter.map(|f| f.infeasible),
            filter_deadlocks: self.filter.map(|f| f.deadlocks),
            events: self.covered_bits.as_ref().map(|bits| self.event_metrics(bits)),
            reversed: self.reversed,
            steps: self.steps,
            agents: self.agents as u64,
            wall_s,
            agent_steps_per_s: if wall_s > 0.0 { self.agent_steps as f64 / wall_s } else { 0.0 },
        }
    }

    fn event_metrics(&self, bits: &[u64]) -> Vec<EventMetric> {
        let has_target = self.has_target;
        let steps = self.steps as usize;
        let covered = |k: usize| bits[k / 64] >> (k % 64) & 1 == 1;
        let share = |from: usize, to: usize| {
            (to > from).then(|| (from..to).filter(|&k| covered(k)).count() as f64 / (to - from) as f64)
        };
        let window = (EVENT_WINDOW_S / self.dt).round() as usize;
        let revolution = ((self.revolution / self.dt).round() as usize).max(1);
        self.events
            .iter()
            .map(|&(time, kind, agent)| {
                // Sample k (0-based) is the state at (k + 1)·dt; the event acts
                // from the sample at its time, k = t/dt − 1.
                let at = ((time / self.dt).round() as usize).saturating_sub(1).min(steps);
                let mut run = 0;
                let mut recovered = None;
                for k in at..steps {
                    run = if covered(k) { run + 1 } else { 0 };
                    if run >= revolution {
                        recovered = Some((k + 1 - revolution - at) as f64 * self.dt);
                        break;
                    }
                }
                EventMetric {
                    time,
                    kind,
                    agent,
                    coverage_before: share(at.saturating_sub(window), at).filter(|_| has_target),
                    coverage_after: share(at, (at + window).min(steps)).filter(|_| has_target),
                    recovered_after_s: recovered.filter(|_| has_target),
                }
            })
            .collect()
    }

    /// The trajectory rows, if asked for.
    #[must_use]
    pub fn trajectory(&self) -> Option<&[TrajectoryRow]> {
        self.trajectory.as_ref().map(|(_, rows)| &rows[..])
    }

    /// The summary and the trajectory rows.
    #[must_use]
    pub fn finish(self) -> (Summary, Option<Vec<TrajectoryRow>>) {
        (self.summary(), self.trajectory.map(|(_, rows)| rows))
    }
}

/// Feeds a [`MetricsRecorder`] from the [`KinematicPlant`]: the exact sector
/// test against the target's track, proximity by the same grid as the
/// physics plant, no slip. The kinematic plant resolves no contact: bodies
/// pass through each other. The probe counts overlaps as contacts, with the
/// physics plant's definition (a pair that starts touching: agent–agent,
/// agent–obstacle, agent–target).
#[derive(Debug, Clone)]
pub struct KinematicProbe {
    radius: f64,
    safety_distance: f64,
    sensor: Option<FootprintTest>,
    target: Option<Path>,
    target_radius: f64,
    obstacles: Vec<Obstacle>,
    /// Pairs touching at the last record, sorted: (agent, other), other an
    /// agent index, `OBSTACLE + k`, or `TARGET`.
    touching: Vec<(u32, u32)>,
    touching_now: Vec<(u32, u32)>,
    proximity: Proximity,
    slot_distance: Vec<f64>,
    distance_error: Vec<f64>,
    angle_error: Vec<f64>,
    sees_target: Vec<bool>,
    saturated: Vec<bool>,
    slip: Vec<f64>,
    ground_speed: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    heading: Vec<f64>,
    speed: Vec<f64>,
    turn_rate: Vec<f64>,
    accel: Vec<f64>,
}

impl KinematicProbe {
    /// Agents are discs of `radius` (m); near pairs are closer than `safety_distance`.
    #[must_use]
    pub fn new(radius: f64, safety_distance: f64) -> Self {
        Self {
            radius,
            safety_distance,
            sensor: None,
            target: None,
            target_radius: 0.0,
            obstacles: Vec::new(),
            touching: Vec::new(),
            touching_now: Vec::new(),
            proximity: Proximity::new(),
            slot_distance: Vec::new(),
            distance_error: Vec::new(),
            angle_error: Vec::new(),
            sees_target: Vec::new(),
            saturated: Vec::new(),
            slip: Vec::new(),
            ground_speed: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            heading: Vec::new(),
            speed: Vec::new(),
            turn_rate: Vec::new(),
            accel: Vec::new(),
        }
    }

    #[must_use]
    pub fn sensor(mut self, sensor: Sensor) -> Self {
        self.sensor = Some(FootprintTest::new(&sensor));
        self
    }

    #[must_use]
    pub fn target(mut self, path: Path) -> Self {
        self.target = Some(path);
        self
    }

    /// The target's disc radius, m, for contacts (default 0: a point).
    #[must_use]
    pub fn target_radius(mut self, radius: f64) -> Self {
        self.target_radius = radius;
        self
    }

    /// Obstacles the agents may overlap (counted as contacts, not resolved).
    #[must_use]
    pub fn obstacles(mut self, obstacles: &[Obstacle]) -> Self {
        self.obstacles = obstacles.to_vec();
        self
    }

    /// The pairs touching now, into `touching_now`; returns how many started.
    fn contacts(&mut self, target: Option<Vec2>) -> u64 {
        let (x, y, r) = (&self.x, &self.y, self.radius);
        let now = &mut self.touching_now;
        now.clear();
        for &(i, j) in self.proximity.near_pairs() {
            let (i, j) = (i as usize, j as usize);
            if (x[i] - x[j]).hypot(y[i] - y[j]) <= 2.0 * r {
                now.push((i as u32, j as u32));
            }
        }
        for i in 0..x.len() {
            let p = Vec2::new(x[i], y[i]);
            for (k, o) in self.obstacles.iter().enumerate() {
                if o.gap(p) <= r {
                    now.push((i as u32, OBSTACLE + k as u32));
                }
            }
            if let Some(t) = target
                && (t - p).norm() <= r + self.target_radius
            {
                now.push((i as u32, TARGET));
            }
        }
        now.sort_unstable();
        let started = now.iter().filter(|p| self.touching.binary_search(p).is_err()).count() as u64;
        std::mem::swap(&mut self.touching, &mut self.touching_now);
        started
    }

    /// Feeds the plant's state now (after its last step) to `recorder`.
    pub fn record(&mut self, plant: &KinematicPlant, recorder: &mut impl StepSink) {
        let n = plant.len();
        for v in [
            &mut self.slot_distance,
            &mut self.distance_error,
            &mut self.angle_error,
            &mut self.slip,
            &mut self.ground_speed,
            &mut self.x,
            &mut self.y,
            &mut self.heading,
            &mut self.speed,
            &mut self.turn_rate,
            &mut self.accel,
        ] {
            v.resize(n, 0.0);
        }
        self.sees_target.resize(n, false);
        self.saturated.resize(n, false);
        let leaders = plant.leader_state();
        let target = self.target.as_ref().map(|p| p.at(plant.time()));
        let ring = plant.ring();
        let still = ring.is_still();
        for i in 0..n {
            let z: AgentState = plant.agent(i);
            let slot = plant.slot_now(i);
            let command = plant.commands()[i];
            let (d, e) = match formation_error(&slot, &z, &leaders) {
                _ if !still && !ring.alive(i) => (0.0, 0.0),
                Ok(e) => (e.distance, e.angle),
                Err(_) => (-slot.distance, std::f64::consts::PI),
            };
            self.slot_distance[i] = slot.distance;
            self.distance_error[i] = d;
            self.angle_error[i] = e;
            self.x[i] = z.x;
            self.y[i] = z.y;
            self.heading[i] = z.heading;
            self.speed[i] = z.speed;
            self.turn_rate[i] = plant.turn_rate(i);
            // Rolling exactly: the ground speed is the speed, at its largest over the step.
            self.ground_speed[i] = z.speed.abs().max((z.speed - command.accel * plant.last_dt()).abs());
            self.accel[i] = command.accel;
            self.saturated[i] = command.saturation.any() || plant.actuator_saturation(i).any();
            self.sees_target[i] = match (&self.sensor, &target) {
                (Some(s), Some(t)) => {
                    (still || plant.can_see(i)) && s.contains(t.position - Vec2::new(z.x, z.y), z.heading.sin_cos())
                }
                _ => false,
            };
        }
        self.proximity.update(&self.x, &self.y, self.radius, self.safety_distance);
        let contacts_started = self.contacts(target.map(|t| t.position));
        let has_target = self.sensor.is_some() && target.is_some();
        recorder.record(&StepView {
            time: plant.time(),
            slot_distance: &self.slot_distance,
            distance_error: &self.distance_error,
            angle_error: &self.angle_error,
            sees_target: has_target.then_some(&self.sees_target[..]),
            saturated: &self.saturated,
            slip: &self.slip,
            ground_speed: &self.ground_speed,
            traction_limited: None,
            x: &self.x,
            y: &self.y,
            heading: Headings::Angles(&self.heading),
            speed: &self.speed,
            turn_rate: &self.turn_rate,
            accel: &self.accel,
            active: (!still).then_some(ring.alive_mask()),
            target,
            estimate: plant.estimate(),
            min_separation: self.proximity.min_separation(),
            near_pairs: self.proximity.near_pairs(),
            contacts_started,
            filtered: plant.safety_verdicts(),
            deadlocks_started: plant.safety_deadlocks(),
        });
    }
}

/// Other-body codes of [`KinematicProbe`]'s touching pairs.
const OBSTACLE: u32 = 1 << 31;
const TARGET: u32 = u32::MAX;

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
