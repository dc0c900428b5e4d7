//! Target motion models: how the shared filter believes the target moves
//! between detections, as a stochastic differential equation driven by
//! white noise, over a step of τ seconds. The means are exact; Q(τ) is the
//! exact covariance of the noise chains linearised about the step's start
//! (for constant turn: a straight track, good while ωτ is small; the
//! filter predicts in steps of dt, ωτ ≤ 0.008 for the shipped worlds).
//!
//! | model | state | between detections |
//! | --- | --- | --- |
//! | [`ConstantVelocity`] | (x, y, vx, vy) | ṙ = v, v̇ = w, w white, PSD q² per axis |
//! | [`ConstantTurn`] | (x, y, ψ, s, ω) | eq. (7) with ṡ = w_t, ω̇ = w_ω, and a lateral white acceleration w_n |
//!
//! q is `process_noise`, the white acceleration's intensity: the square
//! root of its power spectral density, m/s² per √Hz (m/s^{3/2}); over a
//! step of dt it acts as a per-step σ of q/√dt m/s². σ_ω is
//! `turn_noise_deg_s2`, the turn rate's, rad/s² per √Hz. The constant-turn
//! mean follows the target's own eq. (7) exactly (arcs of constant speed and
//! turn rate), so a target between maneuvers is predicted without error.

use nalgebra::{SMatrix, SVector};

use crate::formation::PointState;
use crate::geometry::{Vec2, perp, unit, wrap_angle};

/// Below this speed (m/s) the constant-turn model's heading noise, q²/s²,
/// is that of this speed: a target at rest has a heading, just a poorly
/// known one.
pub const MIN_HEADING_SPEED: f64 = 0.1;

/// A target motion model with an N-dimensional state.
pub trait MotionModel<const N: usize> {
    /// The state after τ seconds without noise, and its Jacobian F = ∂f/∂x.
    fn propagate(&self, x: &SVector<f64, N>, tau: f64) -> (SVector<f64, N>, SMatrix<f64, N, N>);
    /// The covariance of the noise the step adds, Q(τ), linearised at `x`.
    fn process_noise(&self, x: &SVector<f64, N>, tau: f64) -> SMatrix<f64, N, N>;
    /// Position, velocity, acceleration and heading of state `x`.
    fn point(&self, x: &SVector<f64, N>) -> PointState;
    /// The state of a target with `position`, `heading` (rad), `speed`
    /// (m/s) and `turn_rate` (rad/s), and the Jacobian of that map with
    /// respect to (x, y, ψ, s, ω), to carry a covariance over.
    fn state_of_unicycle(
        &self,
        position: Vec2,
        heading: f64,
        speed: f64,
        turn_rate: f64,
    ) -> (SVector<f64, N>, SMatrix<f64, N, 5>);
    /// `a − b`, with angles wrapped.
    fn difference(&self, a: &SVector<f64, N>, b: &SVector<f64, N>) -> SVector<f64, N>;
}

/// Nearly constant velocity: white acceleration of PSD q² on each axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantVelocity {
    /// q, m/s².
    pub process_noise: f64,
}

impl MotionModel<4> for ConstantVelocity {
    fn propagate(&self, x: &SVector<f64, 4>, tau: f64) -> (SVector<f64, 4>, SMatrix<f64, 4, 4>) {
        let next = SVector::<f64, 4>::new(x[0] + tau * x[2], x[1] + tau * x[3], x[2], x[3]);
        let mut f = SMatrix::<f64, 4, 4>::identity();
        f[(0, 2)] = tau;
        f[(1, 3)] = tau;
        (next, f)
    }

    /// ∫₀^τ e^{Fr} G q² Gᵀ e^{Fᵀr} dr: q²·[τ³/3, τ²/2; τ²/2, τ] per axis.
    fn process_noise(&self, _: &SVector<f64, 4>, tau: f64) -> SMatrix<f64, 4, 4> {
        let q2 = self.process_noise * self.process_noise;
        let (pp, pv, vv) = (q2 * tau.powi(3) / 3.0, q2 * tau * tau / 2.0, q2 * tau);
        let mut q = SMatrix::<f64, 4, 4>::zeros();
        for k in 0..2 {
            q[(k, k)] = pp;
            q[(k, k + 2)] = pv;
            q[(k + 2, k)] = pv;
            q[(k + 2, k + 2)] = vv;
        }
        q
    }

    fn point(&self, x: &SVector<f64, 4>) -> PointState {
        let velocity = Vec2::new(x[2], x[3]);
        PointState {
            position: Vec2::new(x[0], x[1]),
            velocity,
            acceleration: Vec2::zeros(),
            heading: velocity.y.atan2(velocity.x),
        }
    }

    fn state_of_unicycle(&self, p: Vec2, heading: f64, speed: f64, _: f64) -> (SVector<f64, 4>, SMatrix<f64, 4, 5>) {
        let (sin, cos) = heading.sin_cos();
        let x = SVector::<f64, 4>::new(p.x, p.y, speed * cos, speed * sin);
        // v = s·(cos ψ, sin ψ): ∂v/∂ψ = s·(−sin ψ, cos ψ), ∂v/∂s = (cos ψ, sin ψ).
        let mut j = SMatrix::<f64, 4, 5>::zeros();
        j[(0, 0)] = 1.0;
        j[(1, 1)] = 1.0;
        j[(2, 2)] = -speed * sin;
        j[(3, 2)] = speed * cos;
        j[(2, 3)] = cos;
        j[(3, 3)] = sin;
        (x, j)
    }

    fn difference(&self, a: &SVector<f64, 4>, b: &SVector<f64, 4>) -> SVector<f64, 4> {
        a - b
    }
}

/// Nearly constant speed and turn rate (the target's own eq. 7), in polar
/// velocity: state (x, y, ψ, s, ω).
///
/// Noise: a tangential white acceleration w_t (ṡ = w_t, PSD q²), a lateral
/// one w_n (ψ̇ = ω + w_n/s, PSD q²), so that with σ_ω = 0 and ω = 0 the
/// position noise is [`ConstantVelocity`]'s, and a white ω̇ = w_ω (PSD σ_ω²)
/// that lets the turn rate change at a maneuver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantTurn {
    /// q, m/s².
    pub process_noise: f64,
    /// σ_ω, rad/s².
    pub turn_noise: f64,
}

/// sin(z)/z and its derivative, accurate near zero.
fn sinc_and_slope(z: f64) -> (f64, f64) {
    if z.abs() < 1e-3 {
        let z2 = z * z;
        (1.0 - z2 / 6.0 + z2 * z2 / 120.0, z * (-1.0 / 3.0 + z2 / 30.0))
    } else {
        let (s, c) = z.sin_cos();
        (s / z, (z * c - s) / (z * z))
    }
}

impl MotionModel<5> for ConstantTurn {
    /// Eq. (7) over τ: the chord s·τ·sinc(ωτ/2) along ψ + ωτ/2, then ψ + ωτ.
    ///
    /// With A = τ·sinc(ωτ/2) and m = ψ + ωτ/2, Δr = s·A·(cos m, sin m), so
    /// ∂Δr/∂ψ = perp(Δr), ∂Δr/∂s = A·(cos m, sin m) and
    /// ∂Δr/∂ω = s·(A'·(cos m, sin m) + A·τ/2·(−sin m, cos m)),
    /// A' = τ²/2·sinc'(ωτ/2).
    fn propagate(&self, x: &SVector<f64, 5>, tau: f64) -> (SVector<f64, 5>, SMatrix<f64, 5, 5>) {
        let (psi, s, w) = (x[2], x[3], x[4]);
        let half = 0.5 * w * tau;
        let (sinc, slope) = sinc_and_slope(half);
        let chord = tau * sinc;
        let chord_rate = 0.5 * tau * tau * slope;
        let along = unit(psi + half);
        let across = perp(along);
        let step = s * chord * along;
        let next = SVector::<f64, 5>::new(x[0] + step.x, x[1] + step.y, psi + w * tau, s, w);
        let mut f = SMatrix::<f64, 5, 5>::identity();
        let d_psi = perp(step);
        let d_s = chord * along;
        let d_w = s * (chord_rate * along + chord * 0.5 * tau * across);
        for (k, (a, b, c)) in [(d_psi.x, d_s.x, d_w.x), (d_psi.y, d_s.y, d_w.y)].into_iter().enumerate() {
            f[(k, 2)] = a;
            f[(k, 3)] = b;
            f[(k, 4)] = c;
        }
        f[(2, 4)] = tau;
        (next, f)
    }

    /// The exact integral for the linearised chains, along h = (cos ψ, sin ψ)
    /// and n = perp(h):
    ///
    /// ```text
    /// w_t → s → along-track position:  q²·[τ, τ²/2, τ³/3]
    /// w_n → lateral position, and ψ through w_n/s:  q²·[τ³/3 (n nᵀ), τ²/(2s), τ/s²]
    /// w_ω → ω → ψ → lateral position (× s):  σ_ω²·[τ, τ²/2, τ³/3, s·τ³/6, s·τ⁴/8, s²·τ⁵/20]
    /// ```
    fn process_noise(&self, x: &SVector<f64, 5>, tau: f64) -> SMatrix<f64, 5, 5> {
        let (psi, s) = (x[2], x[3]);
        let h = unit(psi);
        let n = perp(h);
        let q2 = self.process_noise * self.process_noise;
        let w2 = self.turn_noise * self.turn_noise;
        let s_heading = if s.abs() < MIN_HEADING_SPEED { MIN_HEADING_SPEED.copysign(s) } else { s };
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let mut q = SMatrix::<f64, 5, 5>::zeros();
        // Position block: along-track from w_t, lateral from w_n and w_ω.
        let along = q2 * t3 / 3.0;
        let lateral = q2 * t3 / 3.0 + w2 * s * s * t3 * t2 / 20.0;
        for r in 0..2 {
            for c in 0..2 {
                q[(r, c)] = along * h[r] * h[c] + lateral * n[r] * n[c];
            }
        }
        // Position with ψ (lateral), s (along) and ω (lateral).
        let p_psi = q2 * t2 / (2.0 * s_heading) + w2 * s * t2 * t2 / 8.0;
        let p_s = q2 * t2 / 2.0;
        let p_w = w2 * s * t3 / 6.0;
        for r in 0..2 {
            q[(r, 2)] = p_psi * n[r];
            q[(r, 3)] = p_s * h[r];
            q[(r, 4)] = p_w * n[r];
            q[(2, r)] = q[(r, 2)];
            q[(3, r)] = q[(r, 3)];
            q[(4, r)] = q[(r, 4)];
        }
        q[(2, 2)] = q2 * tau / (s_heading * s_heading) + w2 * t3 / 3.0;
        q[(2, 4)] = w2 * t2 / 2.0;
        q[(4, 2)] = q[(2, 4)];
        q[(3, 3)] = q2 * tau;
        q[(4, 4)] = w2 * tau;
        q
    }

    fn point(&self, x: &SVector<f64, 5>) -> PointState {
        let (psi, s, w) = (x[2], x[3], x[4]);
        let h = unit(psi);
        PointState { position: Vec2::new(x[0], x[1]), velocity: s * h, acceleration: s * w * perp(h), heading: psi }
    }

    fn state_of_unicycle(&self, p: Vec2, heading: f64, speed: f64, turn: f64) -> (SVector<f64, 5>, SMatrix<f64, 5, 5>) {
        (SVector::<f64, 5>::new(p.x, p.y, heading, speed, turn), SMatrix::<f64, 5, 5>::identity())
    }

    fn difference(&self, a: &SVector<f64, 5>, b: &SVector<f64, 5>) -> SVector<f64, 5> {
        let mut d = a - b;
        d[2] = wrap_angle(d[2]);
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// F against central differences of the propagation, at straight and
    /// turning states, for short and long τ.
    fn assert_jacobian<const N: usize>(model: &impl MotionModel<N>, x: SVector<f64, N>, tau: f64) {
        let (_, f) = model.propagate(&x, tau);
        let h = 1e-6;
        for c in 0..N {
            let mut plus = x;
            let mut minus = x;
            plus[c] += h;
            minus[c] -= h;
            let column = (model.propagate(&plus, tau).0 - model.propagate(&minus, tau).0) / (2.0 * h);
            for r in 0..N {
                assert!(
                    (column[r] - f[(r, c)]).abs() < 1e-7 * (1.0 + f[(r, c)].abs()),
                    "F[{r},{c}] = {} vs {} at {x:?}, τ = {tau}",
                    f[(r, c)],
                    column[r]
                );
            }
        }
    }

    #[test]
    fn jacobians_are_derivatives_of_the_propagation() {
        let cv = ConstantVelocity { process_noise: 0.5 };
        assert_jacobian(&cv, SVector::<f64, 4>::new(1.0, -2.0, 0.7, 1.1), 0.05);
        let ct = ConstantTurn { process_noise: 0.5, turn_noise: 0.1 };
        for w in [0.0, 1e-5, 0.03, -0.4, 2.0] {
            for tau in [0.01, 0.3, 2.0] {
                assert_jacobian(&ct, SVector::<f64, 5>::new(1.0, -2.0, 0.6, 1.4, w), tau);
            }
        }
    }

    #[test]
    fn constant_turn_mean_is_the_targets_arc_and_composes() {
        // Eq. (7) in closed form: a full circle returns to its start.
        let ct = ConstantTurn { process_noise: 0.0, turn_noise: 0.0 };
        let period = 10.0;
        let x0 = SVector::<f64, 5>::new(0.0, 0.0, 0.0, 1.0, std::f64::consts::TAU / period);
        let (x1, _) = ct.propagate(&x0, period);
        assert!(x1.fixed_rows::<2>(0).norm() < 1e-12);
        // Two half steps are the whole step.
        let (half, _) = ct.propagate(&x0, 1.7);
        let (two, _) = ct.propagate(&half, 1.7);
        let (one, _) = ct.propagate(&x0, 3.4);
        assert!((two - one).norm() < 1e-12);
        // Its point has the unicycle's velocity and acceleration.
        let p = ct.point(&x0);
        assert!((p.velocity - Vec2::new(1.0, 0.0)).norm() < 1e-15);
        assert!((p.acceleration - Vec2::new(0.0, std::f64::consts::TAU / period)).norm() < 1e-15);
    }

    /// Q(τ) against a Monte Carlo of the linear chains it integrates, fine
    /// Euler–Maruyama steps from the same state: once with the white
    /// accelerations dominating, once with the turn-rate noise dominating
    /// (then the lateral position is mostly its σ_ω²·s²·τ⁵/20 term). Each
    /// element within 5 standard errors of the sample, plus 1 % of its
    /// scale for the Euler steps.
    #[test]
    fn constant_turn_noise_is_the_integrated_chain() {
        for (q_acc, q_turn, speed, tau) in [(0.4, 0.3, 1.5, 0.5), (0.05, 0.8, 2.0, 1.0)] {
            let ct = ConstantTurn { process_noise: q_acc, turn_noise: q_turn };
            let x0 = SVector::<f64, 5>::new(0.0, 0.0, 0.4, speed, 0.0);
            let q = ct.process_noise(&x0, tau);
            // Q is a covariance: symmetric, positive definite.
            assert!((q - q.transpose()).norm() < 1e-15);
            assert!(q.cholesky().is_some());
            let mut rng = crate::rng::Rng::new(3);
            let (runs, sub) = (20_000, 200);
            let h = tau / sub as f64;
            let sq = h.sqrt();
            let (along, across) = (unit(x0[2]), perp(unit(x0[2])));
            let mut sum = SMatrix::<f64, 5, 5>::zeros();
            for _ in 0..runs {
                // Deviations from the mean, linearised: δr, δψ, δs, δω.
                let (mut dr, mut dpsi, mut ds, mut dw) = (Vec2::zeros(), 0.0, 0.0, 0.0);
                let (mut v_along, mut v_across) = (0.0, 0.0);
                for _ in 0..sub {
                    let (wt, wn, ww) = (rng.normal(), rng.normal(), rng.normal());
                    dr += h * (v_along * along + v_across * across);
                    dpsi += h * dw;
                    let lateral_kick = q_acc * wn * sq;
                    v_across += lateral_kick + speed * h * dw;
                    dpsi += lateral_kick / speed;
                    ds += q_acc * wt * sq;
                    v_along += q_acc * wt * sq;
                    dw += q_turn * ww * sq;
                }
                let e = SVector::<f64, 5>::new(dr.x, dr.y, dpsi, ds, dw);
                sum += e * e.transpose();
            }
            let sample = sum / runs as f64;
            for r in 0..5 {
                for c in 0..5 {
                    let scale = (q[(r, r)] * q[(c, c)]).sqrt();
                    let standard_error = ((q[(r, r)] * q[(c, c)] + q[(r, c)] * q[(r, c)]) / runs as f64).sqrt();
                    assert!(
                        (sample[(r, c)] - q[(r, c)]).abs() < 5.0 * standard_error + 0.01 * scale,
                        "q = {q_acc}, σ_ω = {q_turn}: Q[{r},{c}] = {} vs sampled {}",
                        q[(r, c)],
                        sample[(r, c)]
                    );
                }
            }
        }
    }
}
