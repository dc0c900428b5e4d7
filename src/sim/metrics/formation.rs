//! Formation errors and convergence, over the live agents.
//!
//! An agent's errors are the paper's: the distance error ‖rᵢ − r_v1‖ − dᵢ
//! (m) and the angle error e_θ (rad), as the plant computed them.
//!
//! | metric | kept as |
//! | --- | --- |
//! | `converged_at_s` | time of the first step of the current run of steps with every agent within 1 % of dᵢ and 0.5° (null if the last step was not) |
//! | `distance_error_max`, `distance_error_rms` | max and root-mean-square of \|distance error\| over settled agent-steps, m |
//! | `angle_error_max_deg`, `angle_error_rms_deg` | the same of \|e_θ\|, in degrees |

/// An agent is within tolerance when |‖r̃‖ − dᵢ| < this × dᵢ …
pub const DISTANCE_TOLERANCE: f64 = 0.01;
/// … and |e_θ| < this (rad, 0.5°).
pub const ANGLE_TOLERANCE: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// Running formation-error extrema and sums of squares.
#[derive(Debug, Clone, Default)]
pub(super) struct FormationMetrics {
    /// Time of the first step of the current run of steps within tolerance, s.
    converged_since: Option<f64>,
    /// Over settled agent-steps: the largest |error| and the sum of its squares.
    distance_max: f64,
    distance_sq_sum: f64,
    angle_max: f64,
    angle_sq_sum: f64,
}

impl FormationMetrics {
    /// Takes one live agent's errors (m, rad) and its slot distance dᵢ (m);
    /// returns whether it is within tolerance.
    pub fn agent(&mut self, distance_error: f64, angle_error: f64, slot_distance: f64, settled: bool) -> bool {
        let (d, e) = (distance_error.abs(), angle_error.abs());
        let within = d < DISTANCE_TOLERANCE * slot_distance && e < ANGLE_TOLERANCE;
        if settled {
            self.distance_max = self.distance_max.max(d);
            self.distance_sq_sum += d * d;
            self.angle_max = self.angle_max.max(e);
            self.angle_sq_sum += e * e;
        }
        within
    }

    /// Closes the step at `time` (s): whether all of its `live_agents` were
    /// within tolerance.
    pub fn step(&mut self, time: f64, all_within: bool, live_agents: u64) {
        // With no live agent there is no formation to have formed.
        let all_within = all_within && live_agents > 0;
        self.converged_since = match (all_within, self.converged_since) {
            (true, None) => Some(time),
            (true, since) => since,
            (false, _) => None,
        };
    }

    /// `converged_at_s`.
    pub fn converged_at_s(&self) -> Option<f64> {
        self.converged_since
    }

    /// `distance_error_max`, over `samples` settled agent-steps.
    pub fn distance_error_max(&self, samples: u64) -> Option<f64> {
        (samples > 0).then_some(self.distance_max)
    }

    /// `distance_error_rms`, over `samples` settled agent-steps.
    pub fn distance_error_rms(&self, samples: u64) -> Option<f64> {
        (samples > 0).then(|| (self.distance_sq_sum / samples as f64).sqrt())
    }

    /// `angle_error_max_deg`, over `samples` settled agent-steps.
    pub fn angle_error_max_deg(&self, samples: u64) -> Option<f64> {
        (samples > 0).then(|| self.angle_max.to_degrees())
    }

    /// `angle_error_rms_deg`, over `samples` settled agent-steps.
    pub fn angle_error_rms_deg(&self, samples: u64) -> Option<f64> {
        (samples > 0).then(|| (self.angle_sq_sum / samples as f64).sqrt().to_degrees())
    }
}
