//! The turn-rate loop both plants share: ω follows the commanded rate with
//! |dω/dt| bounded, at every dt.
//!
//! A robot's yaw actuator is a torque, not a rate: the body's turn rate ω is
//! a state, and the loop drives it to the command ω_c as fast as its torque
//! allows, |dω/dt| ≤ α (rad/s²; the torque limit is I·α). Over one step of
//! the controller's zero-order hold, the time-optimal loop ramps at ±α until
//! it reaches ω_c, then holds it:
//!
//! ```text
//! Δ = ω_c − ω₀,  t* = |Δ|/α
//! t* ≤ dt:  ω(t) = ω₀ + sgn Δ·α·t  (t < t*),  ω_c after;  Δθ = ω_c·dt − Δ·t*/2
//! t* > dt:  ω(t) = ω₀ + sgn Δ·α·t;                        Δθ = (ω₀ + ω(dt))·dt/2
//! ```
//!
//! With α = ∞ the ramp takes no time and this is the paper's eq. (1) with ω
//! held (Δθ = ω_c·dt, bit for bit). The kinematic plant integrates θ(t)
//! exactly from this; the physics plant turns its body by exactly Δθ over
//! the step (see `sim::physics`), so both plants model one robot.

/// A rate loop whose turn acceleration is at most `accel_max` (rad/s², may
/// be +∞).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateLoop {
    pub accel_max: f64,
}

/// One step of the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateStep {
    /// ω at the end of the step, rad/s.
    pub rate: f64,
    /// Δθ over the step, rad.
    pub angle: f64,
    /// Δθ over the first half of the step, rad (for the kinematic plant's
    /// mid-step heading).
    pub half_angle: f64,
    /// The loop spent the whole step ramping (ω_c not reached).
    pub limited: bool,
}

impl RateLoop {
    /// No bound on dω/dt: ω jumps to the command (eq. 1's held ω).
    pub const UNLIMITED: Self = Self { accel_max: f64::INFINITY };

    /// The loop's step from turn rate `rate` toward `command` (rad/s) over `dt` (s).
    #[must_use]
    #[inline]
    pub fn step(&self, rate: f64, command: f64, dt: f64) -> RateStep {
        if dt <= 0.0 {
            return RateStep { rate, angle: 0.0, half_angle: 0.0, limited: false };
        }
        let change = command - rate;
        let reach = self.accel_max * dt;
        let half = 0.5 * dt;
        // Δθ after t while still ramping: ω₀·t + ½·(±α)·t².
        let ramping = |t: f64| rate * t + 0.5 * (self.accel_max * t).copysign(change) * t;
        if change.abs() <= reach {
            // Reached at t* = |Δ|/α ≤ dt (t* = 0 when α = ∞).
            let ramp = if change == 0.0 { 0.0 } else { change.abs() / self.accel_max };
            let deficit = 0.5 * change * ramp;
            let half_angle = if ramp <= half { command * half - deficit } else { ramping(half) };
            RateStep { rate: command, angle: command * dt - deficit, half_angle, limited: false }
        } else {
            let end = rate + reach.copysign(change);
            RateStep { rate: end, angle: 0.5 * (rate + end) * dt, half_angle: ramping(half), limited: true }
        }
    }

    /// Δθ after `t` (s, 0 ≤ t ≤ dt) of the same step: the heading along the ramp.
    #[must_use]
    pub fn angle_at(&self, rate: f64, command: f64, t: f64) -> f64 {
        self.step(rate, command, t).angle
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// θ(dt) by fine quadrature of the loop's ω(t).
    fn integrate(rate_loop: RateLoop, rate: f64, command: f64, dt: f64) -> (f64, f64) {
        let n = 200_000;
        let h = dt / n as f64;
        let (mut w, mut angle) = (rate, 0.0);
        for _ in 0..n {
            let next = w + (command - w).clamp(-rate_loop.accel_max * h, rate_loop.accel_max * h);
            angle += 0.5 * (w + next) * h;
            w = next;
        }
        (w, angle)
    }

    #[test]
    fn ramp_then_hold_matches_quadrature() {
        let rate_loop = RateLoop { accel_max: 20.0 };
        for &(rate, command, dt) in
            &[(0.0, 1.0, 0.1), (0.5, -3.0, 0.1), (-1.0, -0.2, 0.01), (2.0, 2.0, 0.05), (3.0, -3.0, 0.5)]
        {
            let step = rate_loop.step(rate, command, dt);
            let (w, angle) = integrate(rate_loop, rate, command, dt);
            assert!((step.rate - w).abs() < 1e-9, "{rate} → {command}: ω {} vs {w}", step.rate);
            assert!((step.angle - angle).abs() < 1e-9, "{rate} → {command}: Δθ {} vs {angle}", step.angle);
            assert!((step.rate - rate).abs() <= rate_loop.accel_max * dt + 1e-12);
            assert_eq!(step.limited, (command - rate).abs() > rate_loop.accel_max * dt);
            let (_, half) = integrate(rate_loop, rate, command, 0.5 * dt);
            assert!((step.half_angle - half).abs() < 1e-9, "{rate} → {command}: half Δθ {} vs {half}", step.half_angle);
        }
    }

    #[test]
    fn unlimited_is_the_held_rate_bit_for_bit() {
        for &(rate, command, dt) in &[(0.3, -1.7, 0.01), (0.0, 0.1, 0.1), (-2.0, 5.0, 1e-3)] {
            let step = RateLoop::UNLIMITED.step(rate, command, dt);
            assert_eq!((step.rate, step.angle, step.limited), (command, command * dt, false));
            assert_eq!(step.half_angle, command * (0.5 * dt));
        }
    }

    #[test]
    fn a_step_of_no_time_turns_nothing() {
        for rate_loop in [RateLoop::UNLIMITED, RateLoop { accel_max: 3.0 }] {
            let step = rate_loop.step(0.5, 2.0, 0.0);
            assert_eq!((step.rate, step.angle, step.half_angle), (0.5, 0.0, 0.0));
            assert_eq!(rate_loop.angle_at(0.5, 2.0, 0.0), 0.0);
        }
    }

    #[test]
    fn a_loop_that_cannot_turn_holds_the_rate() {
        let frozen = RateLoop { accel_max: 0.0 };
        for (rate, command) in [(0.5, 0.5), (0.5, 2.0), (-1.0, 0.0)] {
            let step = frozen.step(rate, command, 0.1);
            assert_eq!((step.rate, step.angle, step.half_angle), (rate, rate * 0.1, rate * 0.05));
        }
    }

    #[test]
    fn the_heading_along_the_ramp_is_continuous() {
        let rate_loop = RateLoop { accel_max: 10.0 };
        let (rate, command, dt) = (0.0, 0.5, 0.1);
        // t* = 0.05: just before, at and after it.
        let before = rate_loop.angle_at(rate, command, 0.05 - 1e-9);
        let after = rate_loop.angle_at(rate, command, 0.05 + 1e-9);
        assert!((before - after).abs() < 1e-9);
        assert!((rate_loop.angle_at(rate, command, dt) - rate_loop.step(rate, command, dt).angle).abs() == 0.0);
    }
}
