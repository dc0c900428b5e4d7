//! Actuators: the controller's (ω, u) as a forward force and a turn-rate
//! loop, each bounded by the agent's limits.
//!
//! | actuator | law | bound |
//! | --- | --- | --- |
//! | drive | F = m·u along the heading h, held over the step | \|F\| ≤ m·u_max |
//! | rate loop | τ = I·(ω_cmd − ω)/dt, so ω reaches ω_cmd within the step | \|τ\| ≤ I·α_max |
//!
//! The rate loop's torque is delivered as its impulse τ·dt at the start of
//! the step: the body then turns at the new rate for the whole step, which
//! is the zero-order hold the kinematic model (eq. 1) assumes. (Held as a
//! constant torque over Rapier's K substeps instead, the heading would lag
//! by (K−1)/(2K)·Δω·dt every step.)

use crate::formation::Command;

/// Which actuator bounds a step's command hit (beyond those of
/// [`Limits::saturate`](crate::formation::Limits::saturate)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct ActuatorSaturation {
    /// |m·u| was clamped to the force limit.
    pub force: bool,
    /// |I·Δω/dt| was clamped to the torque limit.
    pub torque: bool,
}

impl ActuatorSaturation {
    #[must_use]
    pub fn any(self) -> bool {
        self.force || self.torque
    }
}

/// What the actuators deliver over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// The forward acceleration the drive force produces, F/m, m/s².
    pub accel: f64,
    /// The body's turn rate over the step, after the rate loop, rad/s.
    pub turn_rate: f64,
    pub saturation: ActuatorSaturation,
}

/// The actuator bounds as accelerations: u_max (m/s²) and α_max (rad/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorLimits {
    /// Force limit over mass, m/s².
    pub accel_max: f64,
    /// Torque limit over inertia, rad/s².
    pub turn_accel_max: f64,
}

impl ActuatorLimits {
    /// The drive for `command` on a body turning at `turn_rate` (rad/s).
    #[must_use]
    pub fn drive(&self, command: &Command, turn_rate: f64, dt: f64) -> Drive {
        let accel = command.accel.clamp(-self.accel_max, self.accel_max);
        // Δω = clamp(ω_cmd − ω, ±α_max·dt): the impulse of τ = I·Δω/dt, |τ| ≤ I·α_max.
        let wanted = command.turn_rate - turn_rate;
        let reach = self.turn_accel_max * dt;
        let change = wanted.clamp(-reach, reach);
        Drive {
            accel,
            turn_rate: turn_rate + change,
            saturation: ActuatorSaturation { force: accel != command.accel, torque: change != wanted },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::{LawCase, Saturation};

    #[test]
    fn bounds_are_applied_and_flagged() {
        let limits = ActuatorLimits { accel_max: 2.0, turn_accel_max: 10.0 };
        let cmd = Command { turn_rate: 1.0, accel: 3.0, case: LawCase::Regular, saturation: Saturation::NONE };
        let d = limits.drive(&cmd, 0.5, 0.01);
        assert_eq!(d.accel, 2.0);
        assert!((d.turn_rate - 0.6).abs() < 1e-12);
        assert_eq!(d.saturation, ActuatorSaturation { force: true, torque: true });
        let d = limits.drive(&cmd, 0.95, 0.01);
        assert_eq!(d.turn_rate, 1.0);
        assert!(!d.saturation.torque);
    }
}
