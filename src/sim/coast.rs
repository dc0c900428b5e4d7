//! A failed agent's command (`[[event]] kind = "agent_fail"`): its
//! actuators stop and it coasts, braking by rolling resistance
//! ([`FAILED_ROLLING_RESISTANCE`]) until it is at rest. Both plants give it
//! to a failed agent in place of the law's, and the safety filter knows a
//! failed neighbour brakes so.

use super::constants::GRAVITY;
use crate::formation::{Command, LawCase, Saturation};

/// Rolling resistance of a failed agent, as a share of its weight: an
/// unpowered robot on rubber wheels on a hard floor (0.01–0.03; carpet is
/// more). It brakes at 0.03·g ≈ 0.29 m/s², so from 1.4 m/s it stops in
/// about 5 s, within 3.4 m.
pub const FAILED_ROLLING_RESISTANCE: f64 = 0.03;

/// A failed agent's command over a step of `dt` (s) from `speed` (m/s): no
/// turn, braking by rolling resistance to rest (never through it).
#[must_use]
pub fn coast(speed: f64, dt: f64) -> Command {
    let brake = (FAILED_ROLLING_RESISTANCE * GRAVITY).min(speed.abs() / dt);
    Command { turn_rate: 0.0, accel: -brake * speed.signum(), case: LawCase::Regular, saturation: Saturation::NONE }
}
