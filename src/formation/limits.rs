//! Saturation of a command to an agent's actuator and speed limits.

use super::command::{Command, Saturation};

/// An agent's limits: |ω| ≤ ω_max, |u| ≤ u_max, V_min ≤ v ≤ V_max.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// ω_max, rad/s.
    pub turn_rate_max: f64,
    /// u_max, m/s².
    pub accel_max: f64,
    /// V_min, m/s.
    pub speed_min: f64,
    /// V_max, m/s.
    pub speed_max: f64,
}

impl Limits {
    /// No limits at all: saturation leaves every command as it is.
    pub const NONE: Self = Self {
        turn_rate_max: f64::INFINITY,
        accel_max: f64::INFINITY,
        speed_min: f64::NEG_INFINITY,
        speed_max: f64::INFINITY,
    };

    /// Clamps `command` for an agent moving at `speed` (m/s) whose controls
    /// are held for `dt` (s), and records which bounds were hit.
    ///
    /// The speed window is enforced through u: over one step the speed may
    /// move to V_min or V_max but not past them. The acceleration bound is
    /// the actuator's and wins when the two disagree (an agent below V_min
    /// that cannot reach it in one step accelerates at u_max).
    #[must_use]
    pub fn saturate(&self, command: Command, speed: f64, dt: f64) -> Command {
        let mut hit = Saturation::NONE;
        let mut turn_rate = command.turn_rate;
        if turn_rate.abs() > self.turn_rate_max {
            turn_rate = self.turn_rate_max.copysign(turn_rate);
            hit |= Saturation::TURN_RATE;
        }
        let mut accel = command.accel;
        let accel_to_min = (self.speed_min - speed) / dt;
        let accel_to_max = (self.speed_max - speed) / dt;
        if accel < accel_to_min {
            accel = accel_to_min;
            hit |= Saturation::SPEED_MIN;
        } else if accel > accel_to_max {
            accel = accel_to_max;
            hit |= Saturation::SPEED_MAX;
        }
        if accel.abs() > self.accel_max {
            accel = self.accel_max.copysign(accel);
            hit |= Saturation::ACCEL;
        }
        Command { turn_rate, accel, saturation: command.saturation | hit, ..command }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::command::LawCase;

    fn cmd(turn_rate: f64, accel: f64) -> Command {
        Command { turn_rate, accel, case: LawCase::Regular, saturation: Saturation::NONE }
    }

    const LIMITS: Limits = Limits { turn_rate_max: 2.0, accel_max: 3.0, speed_min: 1.0, speed_max: 2.0 };

    #[test]
    fn inside_the_limits_nothing_changes() {
        let c = LIMITS.saturate(cmd(1.5, -2.0), 1.5, 0.1);
        assert_eq!((c.turn_rate, c.accel, c.saturation), (1.5, -2.0, Saturation::NONE));
        let c = Limits::NONE.saturate(cmd(1e9, -1e9), -5.0, 0.01);
        assert_eq!((c.turn_rate, c.accel, c.saturation), (1e9, -1e9, Saturation::NONE));
    }

    #[test]
    fn each_bound_is_flagged() {
        let c = LIMITS.saturate(cmd(-5.0, 0.0), 1.5, 0.1);
        assert_eq!((c.turn_rate, c.saturation), (-2.0, Saturation::TURN_RATE));
        let c = LIMITS.saturate(cmd(0.0, 2.9), 1.9, 0.1);
        assert!((c.accel - 1.0).abs() < 1e-12 && c.saturation == Saturation::SPEED_MAX);
        let c = LIMITS.saturate(cmd(0.0, -2.9), 1.1, 0.1);
        assert!((c.accel + 1.0).abs() < 1e-12 && c.saturation == Saturation::SPEED_MIN);
        let c = LIMITS.saturate(cmd(0.0, 9.0), 1.5, 1.0);
        assert_eq!((c.accel, c.saturation), (0.5, Saturation::SPEED_MAX));
        let c = LIMITS.saturate(cmd(0.0, 4.0), 1.5, 10.0);
        assert_eq!((c.accel, c.saturation), (0.05, Saturation::SPEED_MAX));
        // From rest, V_min is out of reach in one step: u_max wins, both flagged.
        let c = LIMITS.saturate(cmd(0.0, 0.0), 0.0, 0.01);
        assert_eq!(c.accel, 3.0);
        assert!(c.saturation.contains(Saturation::SPEED_MIN | Saturation::ACCEL));
        let c = LIMITS.saturate(cmd(0.0, -50.0), 1.5, 1.0);
        assert_eq!((c.accel, c.saturation), (-0.5, Saturation::SPEED_MIN));
    }
}
