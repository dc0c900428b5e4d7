//! Actuators: the controller's (ω, u) as a drive and a turn-rate loop,
//! each bounded by the agent's limits and, with finite grip, by the tyres.
//!
//! | actuator | law | bound |
//! | --- | --- | --- |
//! | drive | u along the heading h, held over the step | \|u\| ≤ u_max (the motor's force m·u_max) |
//! | rate loop | ω ramps to ω_cmd, then holds ([`RateLoop`]) | \|dω/dt\| ≤ min(α_max, yaw grip) |
//!
//! The yaw grip is the largest yaw acceleration the tyres can transmit,
//! μ·m·g·ℓ/I ([`yaw_grip`](super::no_slip::yaw_grip)); a motor torque
//! beyond it spins the wheels and does not turn the body. The drive's
//! force reaches the ground through the tyre's friction circle
//! ([`no_slip`](super::no_slip)).

use crate::formation::Command;
use crate::sim::rate_loop::{RateLoop, RateStep};

/// Which actuator bounds a step's command hit (beyond those of
/// [`Limits::saturate`](crate::formation::Limits::saturate)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct ActuatorSaturation {
    /// |m·u| was clamped to the force limit.
    pub force: bool,
    /// The rate loop ramped at the motor's torque limit I·α_max.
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
    /// The forward acceleration the drive asks of the tyre, m/s².
    pub accel: f64,
    /// The rate loop's step: ω at its end and Δθ over it.
    pub turn: RateStep,
    pub saturation: ActuatorSaturation,
    /// The rate loop ramped at the tyres' yaw grip, below the motor's limit.
    pub yaw_grip_limited: bool,
}

/// The actuator bounds as accelerations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorLimits {
    /// Force limit over mass, m/s².
    pub accel_max: f64,
    /// Motor torque limit over inertia, rad/s².
    pub turn_accel_max: f64,
    /// Largest yaw acceleration the tyres transmit, rad/s² (+∞ with ideal grip).
    pub yaw_grip: f64,
}

impl ActuatorLimits {
    /// The drive for `command` on a body turning at `turn_rate` (rad/s).
    #[must_use]
    pub fn drive(&self, command: &Command, turn_rate: f64, dt: f64) -> Drive {
        let accel = command.accel.clamp(-self.accel_max, self.accel_max);
        let grip_bound = self.yaw_grip < self.turn_accel_max;
        let rate_loop = RateLoop { accel_max: self.turn_accel_max.min(self.yaw_grip) };
        let turn = rate_loop.step(turn_rate, command.turn_rate, dt);
        Drive {
            accel,
            turn,
            saturation: ActuatorSaturation { force: accel != command.accel, torque: turn.limited && !grip_bound },
            yaw_grip_limited: turn.limited && grip_bound,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::{LawCase, Saturation};

    #[test]
    fn bounds_are_applied_and_flagged() {
        let limits = ActuatorLimits { accel_max: 2.0, turn_accel_max: 10.0, yaw_grip: f64::INFINITY };
        let cmd = Command { turn_rate: 1.0, accel: 3.0, case: LawCase::Regular, saturation: Saturation::NONE };
        let d = limits.drive(&cmd, 0.5, 0.01);
        assert_eq!(d.accel, 2.0);
        assert!((d.turn.rate - 0.6).abs() < 1e-12);
        assert_eq!(d.saturation, ActuatorSaturation { force: true, torque: true });
        assert!(!d.yaw_grip_limited);
        let d = limits.drive(&cmd, 0.95, 0.01);
        assert_eq!(d.turn.rate, 1.0);
        assert!(!d.saturation.torque);
        // Tyres that grip less than the motor pushes: the grip bounds the ramp.
        let slippery = ActuatorLimits { yaw_grip: 5.0, ..limits };
        let d = slippery.drive(&cmd, 0.5, 0.01);
        assert!((d.turn.rate - 0.55).abs() < 1e-12);
        assert!(d.yaw_grip_limited && !d.saturation.torque);
    }
}
