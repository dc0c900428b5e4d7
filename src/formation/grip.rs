//! A law that knows its grip (`[controller] grip = "aware"`): the command
//! (ω, u) brought onto what the tyres can give before the actuators.
//!
//! # What the tyres must give
//!
//! A rolling unicycle at speed v, turning at ω with yaw acceleration ω̇,
//! asks the ground for the force m·(u, v·ω) (drive and centripetal, in the
//! body's axes) and the yaw moment I·ω̇. Its tyres give (see
//! `sim::physics::no_slip`):
//!
//! ```text
//! unicycle, one patch (the limit-surface ellipse):   (u² + (vω)²)/(μg)² + r² ≤ 1
//! differential drive, a circle per wheel:            (|u| + μg·|r|)² + (vω)² ≤ (μg)²
//! with r = ω̇/α_g, α_g = μ·m·g·ℓ/I the yaw moment's bound over the inertia
//! ```
//!
//! # Priority
//!
//! The law (eq. 5) asks for an acceleration a* and makes it with
//! (u, v·ω) = (a*·h, a*·n). The grip-aware law keeps what it asks for as
//! far as the tyres allow, in this order:
//!
//! 1. **the turn, by slowing for it**: when the turn asked, v·|ω|, needs
//!    more than μg, the agent brakes with [`BRAKE_SHARE`] of its grip
//!    (down to the speed at which that turn rate fits, never below
//!    V_min) and turns with the rest: a tighter turn at a lower speed, as
//!    a driver brakes into a bend on a slippery road;
//! 2. **otherwise a*'s direction**: when |a*| > μg, a* is scaled onto the
//!    circle, so both sliding surfaces (distance and angle) lose the same
//!    fraction of their drive;
//! 3. **the turn rate the step can reach**: ω is a state. Within the step
//!    it can only reach the rates whose yaw acceleration and centripetal
//!    force fit together, a·(ω − ω₀)² + b·ω² ≤ 1 (a = 1/(α_g·dt)²,
//!    b = (v/μg)²), an interval about ω₀; ω is clamped into it (to the
//!    least-demanding rate, a·ω₀/(a + b), when the agent is already beyond
//!    its grip);
//! 4. **the speed**: u gets what the turn leaves.
//!
//! Measured on `skid.toml` (μ = 0.1, the ring through ±35°/s target turns;
//! `tests/grip_aware.rs`): coverage_settled 0.960 on the physics plant and
//! 0.966 on the kinematic one, slip at most 3.7 mm/s, where the paper's law
//! as is skids at 1 m/s and keeps 0.50. Other priorities measured there
//! while choosing this one (physics plant): a*'s direction alone (without
//! step 1) 0.925, curvature first without braking 0.767, braking with 20 %
//! / 60 % of the grip 0.943 / 0.952 (40 % is the best of those tried). The
//! lateral grip is what binds: no law that keeps v·|ω| ≤ μg holds the
//! paper's ring there as on ideal grip (`tests/grip_aware.rs`).

use super::command::{Command, Saturation};

/// Standard gravity, m/s²: the grip bound μ·m·g (also a failed agent's
/// rolling resistance, `sim::coast`).
pub const GRAVITY: f64 = 9.81;

/// The share of the grip an agent that asks for a tighter turn than its
/// grip allows spends braking (step 1 of the module's order): the best of
/// 20–70 % on `skid.toml`.
pub const BRAKE_SHARE: f64 = 0.4;

/// What the tyres can give an agent, as accelerations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grip {
    /// μ·g, m/s²: the tyres' horizontal force over mass.
    pub accel: f64,
    /// α_g = μ·m·g·ℓ/I, rad/s²: the yaw moment's bound over inertia.
    pub turn_accel: f64,
    /// How force and yaw moment share the grip.
    pub tyres: Tyres,
}

/// How a drive's tyres share their grip between force and yaw moment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tyres {
    /// One contact patch: force and moment on one ellipse.
    Patch,
    /// Two wheels on an axle, each within its own circle: the moment is
    /// their opposed longitudinal forces.
    Wheels,
}

impl Grip {
    /// The grip of tyres of friction `mu` on a body of yaw gyration
    /// `gyration_sq` = I/m (m²), gripping at `lever` (m) from its centre.
    #[must_use]
    pub fn from_friction(mu: f64, lever: f64, gyration_sq: f64, tyres: Tyres) -> Self {
        Self { accel: mu * GRAVITY, turn_accel: mu * GRAVITY * lever / gyration_sq, tyres }
    }

    /// `command` for an agent at `speed` (m/s) turning at `turn_rate`
    /// (rad/s), for a step of `dt` (s), whose speed may not fall below
    /// `speed_min` (m/s): brought within the grip in the module's order,
    /// [`Saturation::GRIP`] flagged when anything changed.
    #[must_use]
    #[inline]
    pub fn saturate(&self, command: Command, speed: f64, turn_rate: f64, dt: f64, speed_min: f64) -> Command {
        let v = speed.abs();
        let (mut turn, mut accel) = (command.turn_rate, command.accel);
        if self.demand(v, accel, turn, turn_rate, dt) <= 1.0 {
            // Within the grip: as it is (the common case, no square roots).
            return command;
        }
        // The slowest the agent may go: the speed at which the turn asked
        // fits (and never below V_min).
        let floor = speed_min.max(0.0).max(self.accel / turn.abs());
        if v * turn.abs() > self.accel && v > floor {
            // 1. Too tight a turn for the speed: slow for it.
            let brake = (BRAKE_SHARE * self.accel).min((v - floor) / dt);
            let lateral = (self.accel * self.accel - brake * brake).sqrt();
            (turn, accel) = ((lateral / v).copysign(turn), -brake.copysign(speed));
        } else {
            // 2. a* = (u, v·ω) within the circle, its direction kept.
            let asked = (accel * accel + v * v * turn * turn).sqrt();
            if asked > self.accel {
                let k = self.accel / asked;
                (turn, accel) = (turn * k, accel * k);
            }
        }
        // 3. The turn rates the step can reach.
        let (low, high) = self.reachable_turn_rates(v, turn_rate, dt);
        turn = turn.clamp(low, high);
        // 4. The speed, with what the turn leaves.
        let room = self.accel_room(v, turn, turn_rate, dt);
        accel = accel.clamp(-room, room);
        let mut saturation = command.saturation;
        if turn != command.turn_rate || accel != command.accel {
            saturation |= Saturation::GRIP;
        }
        Command { turn_rate: turn, accel, saturation, ..command }
    }

    /// The interval of turn rates ω₁ an agent at speed `v` (m/s, ≥ 0)
    /// turning at `turn_rate` can be at after a step of `dt` with its yaw
    /// acceleration (ω₁ − ω₀)/dt and its centripetal v·ω₁ within the grip;
    /// a single point, the least demanding rate, when none fits.
    #[must_use]
    pub fn reachable_turn_rates(&self, v: f64, turn_rate: f64, dt: f64) -> (f64, f64) {
        if !(self.turn_accel * dt).is_finite() {
            let reach = self.accel / v;
            return (-reach, reach);
        }
        let a = (self.turn_accel * dt).powi(-2);
        let b = (v / self.accel).powi(2);
        let centre = a * turn_rate / (a + b);
        let disc = (a + b) - a * b * turn_rate * turn_rate;
        if disc <= 0.0 {
            return (centre, centre);
        }
        let half = disc.sqrt() / (a + b);
        (centre - half, centre + half)
    }

    /// The largest |u| (m/s²) the tyres still give an agent at speed `v`
    /// reaching `turn` from `turn_rate` over `dt`.
    fn accel_room(&self, v: f64, turn: f64, turn_rate: f64, dt: f64) -> f64 {
        let yaw = ((turn - turn_rate) / (self.turn_accel * dt)).abs().min(1.0);
        let centripetal = v * turn;
        let room = match self.tyres {
            Tyres::Patch => (self.accel * self.accel * (1.0 - yaw * yaw) - centripetal * centripetal).max(0.0).sqrt(),
            Tyres::Wheels => (self.accel * self.accel - centripetal * centripetal).max(0.0).sqrt() - self.accel * yaw,
        };
        room.max(0.0)
    }

    /// The squared share of its grip (0 none, 1 all, above 1 beyond it) a
    /// step of `dt` from `turn_rate` to `turn` at speed `v` with forward
    /// acceleration `accel` asks for.
    #[must_use]
    #[inline]
    pub fn demand(&self, v: f64, accel: f64, turn: f64, turn_rate: f64, dt: f64) -> f64 {
        let yaw = ((turn - turn_rate) / (self.turn_accel * dt)).abs();
        let (u, c) = (accel / self.accel, v * turn / self.accel);
        match self.tyres {
            Tyres::Patch => u * u + c * c + yaw * yaw,
            Tyres::Wheels => (u.abs() + yaw) * (u.abs() + yaw) + c * c,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::LawCase;

    fn cmd(turn_rate: f64, accel: f64) -> Command {
        Command { turn_rate, accel, case: LawCase::Regular, saturation: Saturation::NONE }
    }

    /// skid.toml's agent: μ = 0.1, a disc of radius 0.25 m.
    const PATCH: Grip = Grip { accel: 0.981, turn_accel: 0.981 * 0.25 / 0.031_25, tyres: Tyres::Patch };

    #[test]
    fn within_the_grip_nothing_changes() {
        let c = PATCH.saturate(cmd(0.3, 0.5), 1.5, 0.28, 0.01, 0.0);
        assert_eq!((c.turn_rate, c.accel, c.saturation), (0.3, 0.5, Saturation::NONE));
    }

    #[test]
    fn beyond_it_the_laws_direction_is_kept() {
        // Steady turn (ω₀ = ω): only the circle binds, a* is scaled.
        // The turn itself fits (v·ω = 0.8 < μg); with the drive it does not.
        let (v, w, u): (f64, f64, f64) = (2.0, 0.4, 1.0);
        let k = PATCH.accel / u.hypot(v * w);
        let c = PATCH.saturate(cmd(w, u), v, w * k, 0.01, 0.0);
        assert!((c.accel - u * k).abs() < 1e-12 && (c.turn_rate - w * k).abs() < 1e-12);
        assert!(c.saturation.contains(Saturation::GRIP));
    }

    #[test]
    fn too_tight_a_turn_brakes_for_it() {
        // 2 m/s at 0.9 rad/s asks 1.8 m/s² across: brake with 40 % of the
        // grip, turn with the rest (from a turn rate already there).
        let (v, w) = (2.0, 0.9);
        let lateral = (1.0 - BRAKE_SHARE * BRAKE_SHARE).sqrt() * PATCH.accel;
        let c = PATCH.saturate(cmd(w, 0.5), v, lateral / v, 0.01, 1.0);
        assert!((c.accel + BRAKE_SHARE * PATCH.accel).abs() < 1e-12, "{c:?}");
        assert!((c.turn_rate - lateral / v).abs() < 1e-12, "{c:?}");
        // Never below V_min: at 1.001 m/s only the 1 mm/s left brakes.
        let (v, brake) = (1.001, 0.001 / 0.01);
        let turn = (PATCH.accel * PATCH.accel - brake * brake).sqrt() / v;
        let c = PATCH.saturate(cmd(1.2, 0.5), v, turn, 0.01, 1.0);
        assert!((c.accel + brake).abs() < 1e-9 && (c.turn_rate - turn).abs() < 1e-12, "{c:?}");
        // At V_min, no braking: a*'s direction kept.
        let k = PATCH.accel / 0.5f64.hypot(1.2);
        let c = PATCH.saturate(cmd(1.2, 0.5), 1.0, 1.2 * k, 0.01, 1.0);
        assert!((c.turn_rate - 1.2 * k).abs() < 1e-12 && (c.accel - 0.5 * k).abs() < 1e-6, "{c:?}");
    }

    #[test]
    fn every_command_leaves_within_the_grip() {
        let wheels = Grip { tyres: Tyres::Wheels, turn_accel: 0.981 * 0.15 / 0.031_25, ..PATCH };
        for grip in [PATCH, wheels] {
            for i in 0..2000u32 {
                let f = |k: u32| f64::from((i.wrapping_mul(2_654_435_761).wrapping_add(k * 40_503)) % 1000) / 1000.0;
                let (v, w0) = (3.0 * f(1), 1.0 * (2.0 * f(2) - 1.0));
                let c = grip.saturate(cmd(6.0 * (2.0 * f(3) - 1.0), 8.0 * (2.0 * f(4) - 1.0)), v, w0, 0.01, f(5));
                let (low, high) = grip.reachable_turn_rates(v, w0, 0.01);
                if low < high {
                    let d = grip.demand(v, c.accel, c.turn_rate, w0, 0.01);
                    assert!(d <= 1.0 + 1e-9, "{grip:?} v {v} ω₀ {w0}: {c:?} uses {d}");
                }
            }
        }
    }

    #[test]
    fn the_reachable_interval_is_exactly_where_the_turn_fits() {
        // Brute force: the rates whose yaw and centripetal demand, with no
        // drive, fit; against the closed-form interval.
        for (v, w0) in [(0.0, 0.3), (1.0, 0.0), (2.0, 0.45), (1.5, -0.6), (2.0, 0.9)] {
            let (low, high) = PATCH.reachable_turn_rates(v, w0, 0.01);
            let fits = |w: f64| PATCH.demand(v, 0.0, w, w0, 0.01) <= 1.0;
            let step = 1e-5;
            let mut w = w0 - 1.0;
            let (mut first, mut last) = (f64::NAN, f64::NAN);
            while w < w0 + 1.0 {
                if fits(w) {
                    if first.is_nan() {
                        first = w;
                    }
                    last = w;
                }
                w += step;
            }
            if first.is_nan() {
                // None fits: the least-demanding rate, a minimum of the demand.
                assert_eq!(low, high);
                let d = |w: f64| PATCH.demand(v, 0.0, w, w0, 0.01);
                assert!(d(low) <= d(low + 1e-4) && d(low) <= d(low - 1e-4));
            } else {
                assert!((first - low).abs() < 2.0 * step && (last - high).abs() < 2.0 * step, "v {v} ω₀ {w0}");
            }
        }
    }

    #[test]
    fn an_agent_beyond_its_grip_is_brought_back_toward_it() {
        // Turning at 0.9 rad/s at 2 m/s needs 1.8 m/s² > μg: the step's
        // rate falls toward the least-demanding one, and nothing drives.
        let c = PATCH.saturate(cmd(0.9, 1.0), 2.0, 0.9, 0.01, 1.0);
        assert!(c.turn_rate < 0.9 && c.accel == 0.0);
    }
}
