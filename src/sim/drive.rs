//! The drive train both plants share: how a clamped command (ω, u) becomes
//! the step's forward acceleration and turn, on the paper's unicycle or on
//! a differential drive.
//!
//! # Unicycle (the paper's model)
//!
//! u is bounded by the drive's force, |u| ≤ u_max; ω follows the command
//! through the [`RateLoop`] with |dω/dt| ≤ min(α_max, yaw grip).
//!
//! # Differential drive, track w
//!
//! Two wheels at ±w/2 on the axle carry the body. Their rim speeds are
//! v ± ω·w/2 and their forces F_R, F_L, with
//!
//! ```text
//! F_R + F_L = m·u,    (F_R − F_L)·w/2 = I·dω/dt,    |F_R|, |F_L| ≤ m·u_max/2,    |v ± ω·w/2| ≤ V_max
//! ```
//!
//! so one budget serves both: turning hard costs forward speed and forward
//! force, as on a real differential-drive robot. The turn is served first:
//!
//! 1. |ω_c| ≤ 2·V_max/w (a wheel at V_max, the other at −V_max);
//! 2. the rate loop ramps at α ≤ min(α_max, yaw grip, u_max·w/(2k²)), k² = I/m,
//!    the most both wheels' opposed forces give;
//! 3. the wheels' forces left over by the step's turn bound u:
//!    |u| ≤ u_max − 2k²·|Δω|/(w·dt), charging the torque the step uses
//!    (its mean yaw acceleration), not the ramp's ceiling α: a step that
//!    changes ω by a little costs the drive a little;
//! 4. the outer wheel within V_max all through the step: |v| ≤ V_max −
//!    |ω₁|·w/2 from the instant t* the turn ω₁ is reached (at the step's
//!    end if it is still ramping). v(t) is linear and |ω(t)| ramps then
//!    holds, so |v(t)| + |ω(t)|·w/2 is convex on [0, t*] and on [t*, dt]:
//!    holding it at 0, t* and dt holds it throughout.
//!
//! If braking cannot make room for the turn, the ramp is slowed (by
//! bisection) until it can. From a state already outside the envelope (a
//! contact spun or pushed the agent there) the loop turns toward the
//! command at the full ramp when that lowers |ω|, and the drive brakes.

use super::rate_loop::{RateLoop, RateStep};
use crate::formation::{Command, LawCase};

pub use crate::world::DriveKind;

/// One agent's drive train: its kind and bounds, as accelerations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveTrain {
    pub kind: DriveKind,
    /// The drive's force limit over mass, u_max, m/s².
    pub accel_max: f64,
    /// The yaw motor's torque limit over inertia, α_max, rad/s².
    pub turn_accel_max: f64,
    /// The largest yaw acceleration the tyres transmit, rad/s² (+∞: ideal grip).
    pub yaw_grip: f64,
    /// V_max, m/s: a differential drive's wheel-speed bound.
    pub speed_max: f64,
    /// k² = I/m, m².
    pub gyration_sq: f64,
    /// How fast an unpowered agent's turn rate decays, rad/s²: its tyres'
    /// rolling resistance about its centre ([`coast_turn_decel`](crate::sim::coast::coast_turn_decel)).
    pub coast_turn_decel: f64,
}

/// Which of the drive train's own bounds a step hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct ActuatorSaturation {
    /// The drive's force bound cut u.
    pub force: bool,
    /// The rate loop ramped at the motor's (or, differential, the wheels')
    /// torque bound.
    pub torque: bool,
    /// Differential drive: the outer wheel's speed bound cut the speed or the turn.
    pub wheel_speed: bool,
}

impl ActuatorSaturation {
    #[must_use]
    pub fn any(self) -> bool {
        self.force || self.torque || self.wheel_speed
    }
}

/// What the drive train delivers over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// The forward acceleration asked of the tyre, m/s².
    pub accel: f64,
    /// The rate loop's step: ω at its end and Δθ over it.
    pub turn: RateStep,
    pub saturation: ActuatorSaturation,
    /// The rate loop ramped at the tyres' yaw grip, below the motor's bound.
    pub yaw_grip_limited: bool,
    /// The bound the rate loop ramped at, rad/s².
    pub turn_accel: f64,
}

impl DriveTrain {
    /// The paper's unicycle with no bounds: u and ω as commanded (eq. 1).
    pub const IDEAL: Self = Self {
        kind: DriveKind::Unicycle,
        accel_max: f64::INFINITY,
        turn_accel_max: f64::INFINITY,
        yaw_grip: f64::INFINITY,
        speed_max: f64::INFINITY,
        gyration_sq: 1.0,
        // No inertia in eq. (1): an agent's ω is its command, 0 without one.
        coast_turn_decel: f64::INFINITY,
    };

    /// The effective lever of the tyres' yaw torque about the centre, m: the
    /// body's `radius` for a unicycle (its tyre grips at the rim), half the
    /// track for a differential drive.
    #[must_use]
    pub fn yaw_lever(kind: DriveKind, radius: f64) -> f64 {
        match kind {
            DriveKind::Unicycle => radius,
            DriveKind::Differential { track } => 0.5 * track,
        }
    }

    /// The step for `command` on an agent at speed `speed` (m/s) turning at
    /// `turn_rate` (rad/s), over `dt` (s).
    #[must_use]
    #[inline]
    pub fn step(&self, command: &Command, speed: f64, turn_rate: f64, dt: f64) -> Drive {
        if command.case == LawCase::Unpowered {
            return self.unpowered(command, turn_rate, dt);
        }
        match self.kind {
            DriveKind::Unicycle => self.unicycle(command, turn_rate, dt),
            DriveKind::Differential { track } => self.differential(track, command, speed, turn_rate, dt),
        }
    }

    /// Motors off (a failed agent): the command's rolling-resistance
    /// braking as it is, and ω decaying to 0 at the tyres' coast rate.
    fn unpowered(&self, command: &Command, turn_rate: f64, dt: f64) -> Drive {
        let rate_loop = RateLoop { accel_max: self.coast_turn_decel };
        Drive {
            accel: command.accel,
            turn: rate_loop.step(turn_rate, 0.0, dt),
            saturation: ActuatorSaturation::default(),
            yaw_grip_limited: false,
            turn_accel: rate_loop.accel_max,
        }
    }

    #[inline]
    fn unicycle(&self, command: &Command, turn_rate: f64, dt: f64) -> Drive {
        let accel = command.accel.clamp(-self.accel_max, self.accel_max);
        let grip_bound = self.yaw_grip < self.turn_accel_max;
        let rate_loop = RateLoop { accel_max: self.turn_accel_max.min(self.yaw_grip) };
        let turn = rate_loop.step(turn_rate, command.turn_rate, dt);
        Drive {
            turn_accel: rate_loop.accel_max,
            accel,
            turn,
            saturation: ActuatorSaturation {
                force: accel != command.accel,
                torque: turn.limited && !grip_bound,
                wheel_speed: false,
            },
            yaw_grip_limited: turn.limited && grip_bound,
        }
    }

    fn differential(&self, track: f64, command: &Command, speed: f64, turn_rate: f64, dt: f64) -> Drive {
        let half = 0.5 * track;
        // 1. Both wheels within ±V_max.
        let turn_max = self.speed_max / half;
        let turn_command = command.turn_rate.clamp(-turn_max, turn_max);
        let mut wheel_speed = turn_command != command.turn_rate;
        // 2. The ramp: motor, tyres, and the wheels' opposed forces.
        let wheel_torque = self.accel_max * half / self.gyration_sq;
        let alpha = self.turn_accel_max.min(self.yaw_grip).min(wheel_torque);
        // 3–4. For a ramp at s·α, the range of u the leftover force and the
        // outer wheel allow (empty if braking cannot make room for the turn).
        let allowed = |s: f64| {
            let rate_loop = RateLoop { accel_max: s * alpha };
            let turn = rate_loop.step(turn_rate, turn_command, dt);
            // The wheels' opposed forces give the step's mean yaw
            // acceleration Δω/dt: what is left drives.
            let force = (self.accel_max - self.gyration_sq * (turn.rate - turn_rate).abs() / (dt * half)).max(0.0);
            let room = (self.speed_max - turn.rate.abs() * half).max(0.0);
            let (mut low, mut high) = (((-room - speed) / dt).max(-force), ((room - speed) / dt).min(force));
            if !turn.limited && turn.rate != turn_rate {
                // The turn is reached at t* < dt and held: the speed must
                // be within the room by then, not only at the step's end.
                let reached = (turn.rate - turn_rate).abs() / rate_loop.accel_max;
                if reached > 0.0 {
                    (low, high) = (low.max((-room - speed) / reached), high.min((room - speed) / reached));
                } else if speed.abs() > room {
                    (low, high) = (force, -force);
                }
            }
            (rate_loop, turn, force, low, high)
        };
        let (mut rate_loop, mut turn, mut force, mut low, mut high) = allowed(1.0);
        if low > high {
            // Turn less, by bisection on the ramp, until the wheels can hold it.
            wheel_speed = true;
            let (mut feasible, mut infeasible) = (0.0, 1.0);
            for _ in 0..40 {
                let mid = 0.5 * (feasible + infeasible);
                let (_, _, _, l, h) = allowed(mid);
                if l <= h { feasible = mid } else { infeasible = mid }
            }
            (rate_loop, turn, force, low, high) = allowed(feasible);
            if low > high {
                // Outside the wheels' envelope already (a contact spun or
                // pushed it): turn toward the command at the full ramp if
                // that lowers |ω|, and brake with what is left.
                let toward = allowed(1.0);
                if toward.1.rate.abs() < turn_rate.abs() {
                    (rate_loop, turn, force) = (toward.0, toward.1, toward.2);
                }
                let brake = if speed < 0.0 { force } else { -force };
                (low, high) = (brake, brake);
            }
        }
        let accel = command.accel.clamp(low, high);
        wheel_speed |= accel != command.accel.clamp(-force, force);
        let grip_bound = self.yaw_grip < self.turn_accel_max.min(wheel_torque);
        Drive {
            accel,
            turn,
            saturation: ActuatorSaturation {
                force: command.accel.abs() > force,
                torque: turn.limited && !grip_bound,
                wheel_speed,
            },
            yaw_grip_limited: turn.limited && grip_bound,
            turn_accel: rate_loop.accel_max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::Saturation;

    fn cmd(turn_rate: f64, accel: f64) -> Command {
        Command { turn_rate, accel, case: LawCase::Regular, saturation: Saturation::NONE }
    }

    const UNICYCLE: DriveTrain = DriveTrain {
        kind: DriveKind::Unicycle,
        accel_max: 2.0,
        turn_accel_max: 10.0,
        yaw_grip: f64::INFINITY,
        speed_max: 2.0,
        gyration_sq: 0.03125,
        coast_turn_decel: 2.0,
    };

    #[test]
    fn unicycle_bounds_are_applied_and_flagged() {
        let d = UNICYCLE.step(&cmd(1.0, 3.0), 1.0, 0.5, 0.01);
        assert_eq!(d.accel, 2.0);
        assert!((d.turn.rate - 0.6).abs() < 1e-12);
        assert!(d.saturation.force && d.saturation.torque && !d.yaw_grip_limited);
        let d = UNICYCLE.step(&cmd(1.0, 3.0), 1.0, 0.95, 0.01);
        assert_eq!(d.turn.rate, 1.0);
        assert!(!d.saturation.torque);
        // Tyres that grip less than the motor pushes: the grip bounds the ramp.
        let slippery = DriveTrain { yaw_grip: 5.0, ..UNICYCLE };
        let d = slippery.step(&cmd(1.0, 0.0), 1.0, 0.5, 0.01);
        assert!((d.turn.rate - 0.55).abs() < 1e-12);
        assert!(d.yaw_grip_limited && !d.saturation.torque);
    }

    #[test]
    fn the_ideal_train_is_eq_1() {
        let d = DriveTrain::IDEAL.step(&cmd(-3.0, 7.0), 1.0, 2.0, 0.01);
        assert_eq!((d.accel, d.turn.rate, d.turn.angle), (7.0, -3.0, -3.0 * 0.01));
        assert!(!d.saturation.any());
    }

    /// Over a grid of states and commands the differential drive's outer
    /// wheel ends every step within V_max, each wheel's force within
    /// m·u_max/2 (checked through u and dω/dt), from any state within it.
    #[test]
    fn differential_wheels_share_one_budget() {
        let train = DriveTrain { kind: DriveKind::Differential { track: 0.4 }, turn_accel_max: 100.0, ..UNICYCLE };
        let half = 0.2;
        let dt = 0.02;
        let mut checked = 0;
        for i in 0..=20 {
            let speed = -2.0 + 0.2 * f64::from(i);
            for j in 0..=20 {
                let rate = -10.0 + 1.0 * f64::from(j);
                if speed.abs() + rate.abs() * half > train.speed_max {
                    continue;
                }
                for (w, u) in [(12.0, 3.0), (-12.0, 3.0), (0.0, -3.0), (5.0, 0.5), (-1.0, -1.0), (10.0, 0.0)] {
                    let d = train.step(&cmd(w, u), speed, rate, dt);
                    let next = speed + d.accel * dt;
                    let outer = next.abs() + d.turn.rate.abs() * half;
                    assert!(
                        outer <= train.speed_max + 1e-12,
                        "v {speed}, ω {rate}, cmd ({w}, {u}): outer wheel {outer}"
                    );
                    // Wheel forces while ramping at the loop's α (the average
                    // Δω/dt is a lower bound of it): |m·u/2| + I·α/w ≤ m·u_max/2.
                    if d.turn.rate != rate {
                        let ramp = d.turn_accel;
                        let per_wheel = 0.5 * d.accel.abs() + train.gyration_sq * ramp / (2.0 * half);
                        assert!(per_wheel <= 0.5 * train.accel_max + 1e-12, "wheel force {per_wheel}");
                        assert!((d.turn.rate - rate).abs() / dt <= ramp + 1e-9);
                    }
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000);
        // Turning hard costs forward speed: at V_max straight, a hard turn
        // slows it, and turns no harder than braking makes room for.
        let d = train.step(&cmd(8.0, 0.0), 2.0, 0.0, dt);
        assert!(d.accel < 0.0 && d.turn.rate > 0.0 && d.saturation.wheel_speed, "{d:?}");
        assert!((2.0 + d.accel * dt + d.turn.rate * half - 2.0).abs() < 1e-9);
    }

    /// Spun past its wheels' limit (v = 1.5, ω = 15, ω·w/2 = 3 > V_max),
    /// the drive brings ω down at its full ramp while braking, step after
    /// step, until the outer wheel is within V_max again.
    #[test]
    fn differential_spun_outside_its_envelope_spins_down() {
        let train = DriveTrain { kind: DriveKind::Differential { track: 0.4 }, turn_accel_max: 100.0, ..UNICYCLE };
        let (mut speed, mut rate, dt): (f64, f64, f64) = (1.5, 15.0, 0.02);
        let ramp = 100f64.min(train.accel_max * 0.2 / train.gyration_sq);
        let mut steps = 0;
        while speed.abs() + rate.abs() * 0.2 > train.speed_max + 1e-12 {
            let d = train.step(&cmd(0.0, 0.0), speed, rate, dt);
            assert!((rate - d.turn.rate - ramp * dt).abs() < 1e-9, "ω {rate} → {}", d.turn.rate);
            assert!(d.accel <= 0.0);
            (speed, rate) = (speed + d.accel * dt, d.turn.rate);
            steps += 1;
            assert!(steps < 100, "still outside after {steps} steps: v {speed}, ω {rate}");
        }
        assert!(steps > 1);
    }
}
