//! Run metrics (DESIGN.md, "Metrics"), computed while the run goes.
//!
//! A plant hands the [`MetricsRecorder`] one [`StepView`] per step: per-agent
//! slices of formation errors, footprint hits, saturation, slip and speed,
//! and the step's proximity and contact counts. The recorder passes each
//! quantity to the family of metrics it belongs to; each family keeps
//! running sums, extrema and a few counters, so the recorder's memory does
//! not grow with the number of steps (only the set of distinct near pairs
//! grows, with the pairs; the optional trajectory buffer grows with the
//! steps, and only when asked). [`MetricsRecorder::summary`] turns them into
//! the [`Summary`], the keys of `summary.json`.
//!
//! | file | owns | summary keys |
//! | --- | --- | --- |
//! | `view.rs` | [`StepView`], [`Headings`], [`StepSink`]: what a plant hands over each step | |
//! | `counts.rs` | steps and agent-steps, the denominators the families share | `steps`, `agents`, `agent_steps_per_s` |
//! | `coverage.rs` | whether any footprint holds the target | `coverage`, `coverage_settled`, `longest_gap_s` |
//! | `formation.rs` | distance and angle errors, convergence | `converged_at_s`, `distance_error_*`, `angle_error_*` |
//! | `clearance.rs` | separation, clearance, penetration, contacts, near pairs | `min_separation`, `max_penetration`, `min_clearance_obstacles`, `min_clearance_target`, `contacts`, `near_pairs` |
//! | `driving.rs` | saturation, slip, ground speed, traction, reversing | `saturation`, `max_slip`, `max_ground_speed`, `traction_limited`, `reversed` |
//! | `tracking.rs` | the team's estimate (or the worst agent's) against the target | `track_error_max`, `track_error_rms`, `track_lost_s` |
//! | `estimates.rs` | per-agent estimates: their disagreement, the radio's traffic | `estimate_disagreement_max`, `estimate_disagreement_rms`, `messages_sent`, `messages_delivered`, `link_fraction` |
//! | `occlusion.rs` | footprints holding the target behind something | `occluded_s`, `los_blocked` |
//! | `safety.rs` | the safety filter's verdicts | `filter_active`, `filter_active_settled`, `filter_infeasible`, `filter_deadlocks` |
//! | `events.rs` | coverage around agents failing and joining | `events` |
//! | `trajectory.rs` | the optional in-memory rows ([`TrajectoryRow`]) | |
//! | `kinematic_probe.rs` | [`KinematicProbe`], the [`KinematicPlant`](crate::sim::KinematicPlant)'s views | |
//!
//! How the metrics are defined:
//!
//! - A step is *settled* when its time (after the step) is at least
//!   `settle_time`; the errors, `coverage_settled`, `longest_gap_s`, the
//!   tracking metrics and `filter_active_settled` count settled steps only.
//! - A share is a count over steps or over *agent-steps* (one live agent in
//!   one step); a root-mean-square is √(Σ x² / samples). A failed agent
//!   counts in no formation metric, only in contacts, slip and ground speed.
//! - An agent is *within tolerance* when |‖rᵢ − r_v1‖ − dᵢ| < 1 % of dᵢ and
//!   |e_θ| < 0.5° ([`DISTANCE_TOLERANCE`], [`ANGLE_TOLERANCE`]);
//!   `converged_at_s` is the first time after which every live agent stays
//!   so (null if never).
//! - Metrics that need a target are null in a run without one, and likewise
//!   the tracking, safety and event metrics without `[tracking]`, `[safety]`
//!   or events, and `traction_limited` without a grip model.
//!
//! The recorder does the families' work in one pass over the agents per
//! step, with no dynamic dispatch and no allocation but for a new near
//! pair, a trajectory row, or a word of event bits every 64 steps.

mod arrival;
mod clearance;
mod counts;
mod coverage;
mod driving;
mod estimates;
mod events;
mod formation;
mod kinematic_probe;
mod occlusion;
mod safety;
mod tracking;
mod trajectory;
mod view;

pub use clearance::surface_clearances;
pub use events::{EVENT_WINDOW_S, EventMetric};
pub use formation::{ANGLE_TOLERANCE, DISTANCE_TOLERANCE};
pub use kinematic_probe::KinematicProbe;
pub use trajectory::TrajectoryRow;
pub use view::{AgentEstimates, Headings, StepSink, StepView};

use arrival::ArrivalMetrics;
use clearance::ClearanceMetrics;
use counts::RunCounts;
use coverage::CoverageMetrics;
use driving::DrivingMetrics;
use estimates::EstimateMetrics;
use events::EventCoverage;
use formation::FormationMetrics;
use occlusion::OcclusionMetrics;
pub use safety::InfeasibleAt;
use safety::SafetyFilterCounts;
use serde::Serialize;
use std::time::Instant;
use tracking::TrackingMetrics;
use trajectory::TrajectoryRows;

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
    pub max_penetration: f64,
    pub min_clearance_obstacles: Option<f64>,
    pub min_clearance_target: Option<f64>,
    pub contacts: u64,
    pub near_pairs: u64,
    pub saturation: f64,
    pub max_slip: f64,
    pub max_ground_speed: f64,
    pub traction_limited: Option<f64>,
    pub track_error_max: Option<f64>,
    pub track_error_rms: Option<f64>,
    pub track_lost_s: Option<f64>,
    /// With per-agent estimates (null with one shared filter).
    pub estimate_disagreement_max: Option<f64>,
    pub estimate_disagreement_rms: Option<f64>,
    /// With `[communication]`.
    pub messages_sent: Option<u64>,
    pub messages_delivered: Option<u64>,
    pub link_fraction: Option<f64>,
    /// With occlusion (null without it or without a target).
    pub occluded_s: Option<f64>,
    pub los_blocked: Option<f64>,
    pub filter_active: Option<f64>,
    pub filter_active_settled: Option<f64>,
    pub filter_infeasible: Option<u64>,
    /// Where the first of them was (not in summary.json: the command line
    /// says it on stderr).
    #[serde(skip)]
    pub filter_infeasible_first: Option<InfeasibleAt>,
    pub filter_deadlocks: Option<u64>,
    /// A navigation task's (null for a formation, see `arrival.rs`).
    pub arrived: Option<u64>,
    pub success: Option<bool>,
    pub arrival_time_mean: Option<f64>,
    pub arrival_time_max: Option<f64>,
    pub path_efficiency: Option<f64>,
    /// One entry per `[[event]]` (null without events).
    pub events: Option<Vec<EventMetric>>,
    pub reversed: u64,
    pub steps: u64,
    pub agents: u64,
    pub wall_s: f64,
    pub agent_steps_per_s: f64,
}

/// Running metrics over a run (see the module docs).
#[derive(Debug, Clone)]
pub struct MetricsRecorder {
    dt: f64,
    settle_time: f64,
    started: Instant,
    run: RunCounts,
    coverage: CoverageMetrics,
    formation: FormationMetrics,
    clearance: ClearanceMetrics,
    driving: DrivingMetrics,
    tracking: TrackingMetrics,
    estimates: EstimateMetrics,
    occlusion: OcclusionMetrics,
    /// From the first view with the filter's verdicts (null without `[safety]`).
    safety: Option<SafetyFilterCounts>,
    events: EventCoverage,
    /// A navigation task's arrivals (None: a formation).
    arrival: Option<ArrivalMetrics>,
    trajectory: Option<TrajectoryRows>,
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
            run: RunCounts::default(),
            coverage: CoverageMetrics::default(),
            formation: FormationMetrics::default(),
            clearance: ClearanceMetrics::default(),
            driving: DrivingMetrics::default(),
            tracking: TrackingMetrics::default(),
            estimates: EstimateMetrics::default(),
            occlusion: OcclusionMetrics::default(),
            safety: None,
            events: EventCoverage::default(),
            arrival: None,
            trajectory: None,
        }
    }

    /// A navigation task: agent i from `starts[i]` to `goals[i]`, arrived within `tolerance`
    /// (m). Its distance error is then the distance to its goal, and
    /// `converged_at_s` is when every agent was within the tolerance.
    #[must_use]
    pub fn navigation(
        mut self,
        starts: Vec<crate::geometry::Vec2>,
        goals: Vec<crate::geometry::Vec2>,
        tolerance: f64,
    ) -> Self {
        self.arrival = Some(ArrivalMetrics::new(starts, goals, tolerance));
        self
    }

    /// The world's events (time s, kind, agent), measured in `events`;
    /// coverage counts as recovered once unbroken for `revolution` s.
    #[must_use]
    pub fn events(mut self, events: Vec<(f64, &'static str, Option<usize>)>, revolution: f64) -> Self {
        self.events.set(events, revolution);
        self
    }

    /// The ring's radius (m): settled steps whose estimate is farther than
    /// this from the target count in `track_lost_s` (default +∞).
    #[must_use]
    pub fn ring_radius(mut self, radius: f64) -> Self {
        self.tracking.ring_radius = radius;
        self
    }

    /// Also keep a trajectory row per agent (and the target) every `every` steps.
    #[must_use]
    pub fn with_trajectory(mut self, every: usize) -> Self {
        self.trajectory = Some(TrajectoryRows::new(every));
        self
    }

    /// Takes one step's view into the running metrics.
    pub fn record(&mut self, view: &StepView<'_>) {
        let n = view.distance_error.len();
        self.run.steps += 1;
        self.run.agents = n;
        let settled = view.time >= self.settle_time - 1e-9 * self.dt;
        let covered = self.coverage.record(view.covered(), settled);
        self.occlusion.record(view.sees_target, view.blocked, settled);
        self.events.record(covered, self.run.steps);
        let mut all_within = true;
        let mut live_agents = 0u64;
        self.driving.begin_step();
        let mut filter = view.filtered.map(|verdicts| (verdicts, self.safety.get_or_insert_default()));
        for i in 0..n {
            if !view.live(i) {
                // A failed agent: out of the formation, still a body.
                self.driving.body(view.slip[i], view.ground_speed[i]);
                continue;
            }
            live_agents += 1;
            all_within &= match &self.arrival {
                // Within tolerance of its goal: the same test, d = tolerance / DISTANCE_TOLERANCE.
                Some(a) => {
                    self.formation.agent(view.distance_error[i], 0.0, a.tolerance() / DISTANCE_TOLERANCE, settled)
                }
                None => {
                    self.formation.agent(view.distance_error[i], view.angle_error[i], view.slot_distance[i], settled)
                }
            };
            self.driving.live_agent(view.saturated[i], view.slip[i], view.ground_speed[i], view.speed[i]);
            if let Some((verdicts, counts)) = filter.as_mut() {
                let at = || InfeasibleAt { time: view.time, agent: i, x: view.x[i], y: view.y[i] };
                counts.agent(verdicts.get(i).copied().unwrap_or(0), settled, at);
            }
        }
        if let Some((_, counts)) = filter {
            counts.step(view.deadlocks_started);
        }
        if settled {
            self.run.settled_agent_steps += live_agents;
        }
        let live = |i: usize| view.live(i);
        self.tracking.record(view.estimate, view.agent_estimates.as_ref(), live, view.target, settled);
        self.estimates.record(view.agent_estimates.as_ref(), live, settled);
        if let Some(a) = self.arrival.as_mut() {
            a.record(view.time, view.x, view.y);
        }
        self.driving.traction(view.traction_limited);
        self.run.agent_steps += live_agents;
        self.formation.step(view.time, all_within, live_agents);
        let clearances = (view.min_separation, view.obstacle_clearance, view.target_clearance);
        self.clearance.record(clearances, view.contacts_started, view.near_pairs);
        if let Some(trajectory) = self.trajectory.as_mut() {
            trajectory.record(view, self.run.steps);
        }
    }

    /// The metrics so far (`wall_s` up to now).
    #[must_use]
    pub fn summary(&self) -> Summary {
        let run = &self.run;
        let samples = run.settled_agent_steps;
        let wall_s = self.started.elapsed().as_secs_f64();
        Summary {
            coverage: self.coverage.coverage(run.steps),
            coverage_settled: self.coverage.coverage_settled(),
            longest_gap_s: self.coverage.longest_gap_s(self.dt),
            converged_at_s: self.formation.converged_at_s(),
            distance_error_max: self.formation.distance_error_max(samples),
            distance_error_rms: self.formation.distance_error_rms(samples),
            angle_error_max_deg: self.formation.angle_error_max_deg(samples),
            angle_error_rms_deg: self.formation.angle_error_rms_deg(samples),
            min_separation: self.clearance.min_separation(),
            max_penetration: self.clearance.max_penetration(),
            min_clearance_obstacles: self.clearance.min_clearance_obstacles(),
            min_clearance_target: self.clearance.min_clearance_target(),
            contacts: self.clearance.contacts(),
            near_pairs: self.clearance.near_pairs(),
            saturation: self.driving.saturation(run.agent_steps),
            max_slip: self.driving.max_slip(),
            max_ground_speed: self.driving.max_ground_speed(),
            traction_limited: self.driving.traction_limited(run.agent_steps),
            track_error_max: self.tracking.track_error_max(),
            track_error_rms: self.tracking.track_error_rms(),
            track_lost_s: self.tracking.track_lost_s(self.dt),
            estimate_disagreement_max: self.estimates.disagreement_max(),
            estimate_disagreement_rms: self.estimates.disagreement_rms(),
            messages_sent: self.estimates.radio().0,
            messages_delivered: self.estimates.radio().1,
            link_fraction: self.estimates.radio().2,
            occluded_s: self.occlusion.occluded_s(self.dt),
            los_blocked: self.occlusion.los_blocked(),
            filter_active: self.safety.and_then(|f| f.filter_active(run.agent_steps)),
            filter_active_settled: self.safety.and_then(|f| f.filter_active_settled(samples)),
            filter_infeasible: self.safety.map(|f| f.filter_infeasible()),
            filter_infeasible_first: self.safety.and_then(|f| f.first_infeasible()),
            filter_deadlocks: self.safety.map(|f| f.filter_deadlocks()),
            arrived: self.arrival.as_ref().map(ArrivalMetrics::arrived),
            success: self.arrival.as_ref().map(ArrivalMetrics::success),
            arrival_time_mean: self.arrival.as_ref().and_then(ArrivalMetrics::arrival_time_mean),
            arrival_time_max: self.arrival.as_ref().and_then(ArrivalMetrics::arrival_time_max),
            path_efficiency: self.arrival.as_ref().and_then(ArrivalMetrics::path_efficiency),
            events: self.events.metrics(self.coverage.has_target(), run.steps, self.dt),
            reversed: self.driving.reversed(),
            steps: run.steps,
            agents: run.agents as u64,
            wall_s,
            agent_steps_per_s: if wall_s > 0.0 { run.agent_steps as f64 / wall_s } else { 0.0 },
        }
    }

    /// The trajectory rows, if asked for.
    #[must_use]
    pub fn trajectory(&self) -> Option<&[TrajectoryRow]> {
        self.trajectory.as_ref().map(|t| &t.rows[..])
    }

    /// The summary and the trajectory rows.
    #[must_use]
    pub fn finish(self) -> (Summary, Option<Vec<TrajectoryRow>>) {
        (self.summary(), self.trajectory.map(|t| t.rows))
    }
}

impl StepSink for MetricsRecorder {
    fn record(&mut self, view: &StepView<'_>) {
        MetricsRecorder::record(self, view);
    }
}
