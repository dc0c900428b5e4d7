//! How the agents drove: controls at their bounds, grip, speed over the
//! ground, and driving backwards.
//!
//! | metric | kept as |
//! | --- | --- |
//! | `saturation` | saturated agent-steps / agent-steps (any control at its bound) |
//! | `max_slip`, `max_ground_speed` | max over agent-steps of the step's lateral and whole displacement over dt, m/s |
//! | `traction_limited` | agent-steps on the friction circle / agent-steps (null without a grip model) |
//! | `reversed` | agents with v < 0 in the last view |
//!
//! A failed agent is still a body: it counts in `max_slip` and
//! `max_ground_speed`, and in nothing else here.

use super::counts::share;

/// Running drive counts and extrema.
#[derive(Debug, Clone, Default)]
pub(super) struct DrivingMetrics {
    /// Live agent-steps with any control at its bound.
    saturated: u64,
    /// m/s
    max_slip: f64,
    max_ground_speed: f64,
    /// Agent-steps on the friction circle, once some view models grip.
    traction_steps: Option<u64>,
    /// Live agents with v < 0 in the last view.
    reversed: u64,
}

impl DrivingMetrics {
    /// Opens a step: `reversed` counts this step's agents only.
    pub fn begin_step(&mut self) {
        self.reversed = 0;
    }

    /// Takes any agent's lateral and whole speed over the ground (m/s), failed or live.
    pub fn body(&mut self, slip: f64, ground_speed: f64) {
        self.max_slip = self.max_slip.max(slip.abs());
        self.max_ground_speed = self.max_ground_speed.max(ground_speed);
    }

    /// Takes a live agent's saturation, its speeds over the ground (m/s) and its v (m/s).
    pub fn live_agent(&mut self, saturated: bool, slip: f64, ground_speed: f64, speed: f64) {
        self.saturated += u64::from(saturated);
        self.body(slip, ground_speed);
        self.reversed += u64::from(speed < 0.0);
    }

    /// Takes the step's friction-circle flags, where grip is modelled.
    pub fn traction(&mut self, limited: Option<&[bool]>) {
        if let Some(limited) = limited {
            *self.traction_steps.get_or_insert(0) += limited.iter().filter(|&&l| l).count() as u64;
        }
    }

    /// `saturation`, over `agent_steps` live agent-steps (0 with none).
    pub fn saturation(&self, agent_steps: u64) -> f64 {
        share(self.saturated, agent_steps).unwrap_or(0.0)
    }

    /// `max_slip`.
    pub fn max_slip(&self) -> f64 {
        self.max_slip
    }

    /// `max_ground_speed`.
    pub fn max_ground_speed(&self) -> f64 {
        self.max_ground_speed
    }

    /// `traction_limited`, over `agent_steps` live agent-steps.
    pub fn traction_limited(&self, agent_steps: u64) -> Option<f64> {
        self.traction_steps.and_then(|k| share(k, agent_steps))
    }

    /// `reversed`.
    pub fn reversed(&self) -> u64 {
        self.reversed
    }
}
