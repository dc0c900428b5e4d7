//! The optional in-memory trajectory: one row per agent, and one for the
//! target, every `every` steps.
//!
//! The only part of the recorder that grows with the steps, and only when
//! asked for ([`MetricsRecorder::with_trajectory`](super::MetricsRecorder::with_trajectory)).
//! The target's row takes its motion from its track: speed ‖v‖, turn rate
//! (v × a)/‖v‖² and acceleration along the track a·v/‖v‖.

use super::view::StepView;
use crate::geometry::cross;
use serde::Serialize;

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

/// The rows kept so far, and how often.
#[derive(Debug, Clone)]
pub(super) struct TrajectoryRows {
    every: usize,
    pub rows: Vec<TrajectoryRow>,
}

impl TrajectoryRows {
    /// Rows every `every` steps (at least 1).
    pub fn new(every: usize) -> Self {
        Self { every: every.max(1), rows: Vec::new() }
    }

    /// Takes the view of the run's step number `step` (1-based) if it is
    /// one to keep: steps 1, 1 + every, 1 + 2·every, …
    pub fn record(&mut self, view: &StepView<'_>, step: u64) {
        if !(step - 1).is_multiple_of(self.every as u64) {
            return;
        }
        for i in 0..view.distance_error.len() {
            self.rows.push(TrajectoryRow {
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
            self.rows.push(TrajectoryRow {
                t: view.time,
                agent: None,
                x: t.position.x,
                y: t.position.y,
                heading: t.heading,
                speed: t.velocity.norm(),
                turn_rate: cross(t.velocity, t.acceleration) / t.velocity.norm_squared().max(1e-300),
                accel: t.acceleration.dot(&t.velocity) / t.velocity.norm().max(1e-300),
                e_dist: 0.0,
                e_angle: 0.0,
                sees_target: false,
            });
        }
    }
}
