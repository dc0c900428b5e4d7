//! A failed agent (`[[event]] kind = "agent_fail"`): its motors are off and
//! it coasts. Both plants give it [`coast`]'s command in place of the
//! law's, marked [`LawCase::Unpowered`], which the drive train carries out
//! with no motor at all (`sim::drive`), and the safety filter knows a
//! failed neighbour brakes so.
//!
//! # The model
//!
//! Rolling resistance is a force against the rolling, proportional to the
//! load, F = C_rr·N, independent of speed (the standard first model of a
//! tyre's rolling loss; e.g. T. D. Gillespie, *Fundamentals of Vehicle
//! Dynamics*, SAE 1992, ch. 10), with C_rr = [`FAILED_ROLLING_RESISTANCE`].
//! Along the heading it brakes the agent at C_rr·g until it is at rest
//! (never through it). About the centre, the same force at the tyres'
//! yaw lever ℓ (the rim for the paper's unicycle, half the track for a
//! differential drive, whose back-driven wheels roll opposite ways when
//! it spins) is a torque C_rr·m·g·ℓ: the turn rate decays at
//! C_rr·g·ℓ/k² (k² = I/m) to rest ([`coast_turn_decel`]). Contacts add to
//! both; nothing else does. A 0.25 m disc turning at 180°/s when it fails
//! keeps turning for 1.3 s (135°/s², through about 120°), where a powered
//! stop at the motor's 3600°/s² took 0.05 s.

use super::constants::GRAVITY;
use crate::formation::{Command, LawCase, Saturation};

/// Rolling resistance of a failed agent, as a share of its weight: an
/// unpowered robot on rubber wheels on a hard floor (0.01–0.03; carpet is
/// more). It brakes at 0.03·g ≈ 0.29 m/s², so from 1.4 m/s it stops in
/// about 5 s, within 3.4 m.
pub const FAILED_ROLLING_RESISTANCE: f64 = 0.03;

/// A failed agent's command over a step of `dt` (s) from `speed` (m/s): no
/// motor; braking by rolling resistance to rest (never through it), the
/// turn rate decaying to 0 by the same (in the drive train).
#[must_use]
pub fn coast(speed: f64, dt: f64) -> Command {
    let brake = (FAILED_ROLLING_RESISTANCE * GRAVITY).min(speed.abs() / dt);
    Command { turn_rate: 0.0, accel: -brake * speed.signum(), case: LawCase::Unpowered, saturation: Saturation::NONE }
}

/// An unpowered agent's yaw deceleration (rad/s²): its tyres' rolling
/// resistance at the yaw lever `lever` (m), over k² = I/m (`gyration_sq`,
/// m²).
#[must_use]
pub fn coast_turn_decel(lever: f64, gyration_sq: f64) -> f64 {
    FAILED_ROLLING_RESISTANCE * GRAVITY * lever / gyration_sq
}
