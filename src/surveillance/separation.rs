//! The separation angle β (eqs. 8, 11, 12) of an agent holding its ring slot
//! around a moving target, and the speed it needs there (eq. 9).
//!
//! The agent sits at r_t + d·(cos ψ, sin ψ), ψ = φ + α, and moves with the
//! ring (eq. 6): v = V_t·(cos θ_t, sin θ_t) + φ̇d·(−sin ψ, cos ψ). Writing
//! w = φ̇d and κ = ψ − θ_t, in the frame of the ring tangent
//!
//! ```text
//! v = (w − V_t sin κ) t̂ − V_t cos κ n̂,   t̂ = (−sin ψ, cos ψ), n̂ = −(cos ψ, sin ψ),
//! ```
//!
//! so |v|² = V_t² + w² − 2V_t·w·sin κ (eq. 9 corrected) and, with q = π/2,
//! β = ∠(w − V_t sin κ, V_t cos κ) (eq. 11, as printed).

use super::sensor::Aperture;
use crate::geometry::{UndefinedAngle, angle_of, wrap_angle};
use std::f64::consts::{FRAC_PI_2, PI};

/// One operating point of the ring: target speed V_t and spin times radius
/// φ̇d (signed, counter-clockwise positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingMotion {
    /// V_t, m/s.
    pub v_t: f64,
    /// φ̇d, m/s (signed).
    pub spin_d: f64,
}

impl RingMotion {
    #[must_use]
    pub fn new(v_t: f64, spin_d: f64) -> Self {
        Self { v_t, spin_d }
    }

    /// Eq. (9), corrected: V_i² = V_t² + (φ̇d)² − 2V_t·φ̇d·sin κ.
    ///
    /// The paper prints `2 V_i φ̇ d sin(θ_t + φ + α)`: the factor is V_t, not
    /// V_i, and the sine is of θ_t − φ − α = −κ.
    #[must_use]
    pub fn agent_speed(&self, kappa: f64) -> f64 {
        let (v, w) = (self.v_t, self.spin_d);
        (v * v + w * w - 2.0 * v * w * kappa.sin()).max(0.0).sqrt()
    }

    /// Eq. (11): β = ∠(φ̇d − V_t sin κ, V_t cos κ), for a sensor axis
    /// q = π/2. Undefined where the agent would stand still.
    pub fn separation(&self, kappa: f64) -> Result<f64, UndefinedAngle> {
        let (s, c) = kappa.sin_cos();
        angle_of(crate::geometry::Vec2::new(self.spin_d - self.v_t * s, self.v_t * c))
    }

    /// β for a sensor axis q: eq. (11) shifted by π/2 − q (see
    /// [`separation_from_pose`]).
    pub fn separation_for(&self, kappa: f64, aperture: &Aperture) -> Result<f64, UndefinedAngle> {
        Ok(wrap_angle(self.separation(kappa)? + FRAC_PI_2 - aperture.axis_rad))
    }

    /// Eq. (12): ∂β/∂κ = (V_t² − V_t φ̇d sin κ)/((φ̇d)² + V_t² − 2V_t φ̇d sin κ).
    /// The same for every q.
    pub fn separation_rate(&self, kappa: f64) -> Result<f64, UndefinedAngle> {
        let (v, w, s) = (self.v_t, self.spin_d, kappa.sin());
        let den = w * w + v * v - 2.0 * v * w * s;
        if den <= 0.0 {
            return Err(UndefinedAngle);
        }
        Ok((v * v - v * w * s) / den)
    }

    /// Eq. (13) at this point, case I: max over κ of |∂β/∂κ| is
    /// V_t/(V_t − |φ̇d|), reached where sin κ = sign(φ̇). `None` outside case I.
    #[must_use]
    pub fn max_separation_rate(&self) -> Option<f64> {
        let w = self.spin_d.abs();
        (self.v_t > w).then(|| self.v_t / (self.v_t - w))
    }

    /// Eq. (15) at this point, case II: β stays within β₀ ± arcsin(V_t/|φ̇d|),
    /// β₀ = 0 for φ̇ > 0 and π for φ̇ < 0 (q = π/2); the extreme is where
    /// sin κ = V_t/φ̇d. Returns the half-width arcsin(V_t/|φ̇d|); `None`
    /// outside case II.
    #[must_use]
    pub fn max_separation(&self) -> Option<f64> {
        let w = self.spin_d.abs();
        (w > self.v_t).then(|| (self.v_t / w).asin())
    }
}

/// Eq. (8), generalised to any sensor axis: β = (φ + α + π) − (θ_i + q),
/// the direction from the agent to the target minus the sensor axis, in
/// (−π, π]. `ring_angle` is φ + α.
///
/// The paper prints β = q − θ_i + (φ + α), which equals this only at
/// q = π/2, the one value it uses.
#[must_use]
pub fn separation_from_pose(agent_heading: f64, ring_angle: f64, axis_rad: f64) -> f64 {
    wrap_angle(ring_angle + PI - agent_heading - axis_rad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq11_zero_spin_is_a_quarter_turn() {
        let m = RingMotion::new(1.5, 0.0);
        for k in -10..10 {
            let kappa = f64::from(k) * 0.3;
            let b = m.separation(kappa).unwrap();
            assert!((wrap_angle(b - kappa - FRAC_PI_2)).abs() < 1e-12);
            assert!((m.separation_rate(kappa).unwrap() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn eq13_and_eq15_at_a_point() {
        let m = RingMotion::new(1.5, -0.5);
        assert!((m.max_separation_rate().unwrap() - 1.5).abs() < 1e-12);
        // The maximum is reached at sin κ = sign(φ̇) = −1.
        assert!((m.separation_rate(-FRAC_PI_2).unwrap() - 1.5).abs() < 1e-12);
        assert_eq!(m.max_separation(), None);
        let m = RingMotion::new(0.5, 1.5);
        let mb = m.max_separation().unwrap();
        assert!((mb - (1.0f64 / 3.0).asin()).abs() < 1e-15);
        assert!((m.separation((1.0f64 / 3.0).asin()).unwrap() - mb).abs() < 1e-12);
        assert_eq!(m.max_separation_rate(), None);
    }

    #[test]
    fn standing_agent_has_no_separation() {
        let m = RingMotion::new(0.0, 0.0);
        assert_eq!(m.separation(0.3), Err(UndefinedAngle));
        assert_eq!(m.separation_rate(0.3), Err(UndefinedAngle));
        // V_t = |φ̇d|: the agent stops at sin κ = 1 (eq. 9).
        assert_eq!(RingMotion::new(1.0, 1.0).agent_speed(FRAC_PI_2), 0.0);
    }
}
