//! The shared estimate: an extended Kalman filter on a [`MotionModel`],
//! updated by range–bearing [`Detection`]s.
//!
//! ```text
//! predict:  x⁻ = f(x, τ),  P⁻ = F P Fᵀ + Q(τ)
//! update:   y = z − h(x⁻) (bearing wrapped),  H = ∂h/∂x at x⁻,
//!           S = H P⁻ Hᵀ + R,  K = P⁻ Hᵀ S⁻¹,
//!           x = x⁻ + K y,  P = (I − K H) P⁻ (I − K H)ᵀ + K R Kᵀ   (Joseph form)
//! ```
//!
//! The update is `adskalman`'s (a tested Joseph-form update with a Cholesky
//! solve of S) on the measurement linearised at the prior; the prediction
//! is written here because `adskalman`'s transition models are linear and
//! the constant-turn mean is not. Detections of one instant are fused one
//! after another, each linearised at the estimate the previous one left.

use adskalman::{CovarianceUpdateMethod, ObservationModel, StateAndCovariance};
use nalgebra::{Const, Matrix2, SMatrix, SVector, U2, Vector2};

use super::detection::{Detection, DetectionModel};
use super::fusion::{Criterion, intersect};
use super::model::{ConstantTurn, ConstantVelocity, MotionModel};
use crate::formation::PointState;
use crate::geometry::Vec2;

/// An extended Kalman filter with an N-dimensional state; the target's
/// position is always the first two components.
#[derive(Debug, Clone, PartialEq)]
pub struct Ekf<const N: usize, M> {
    model: M,
    state: SVector<f64, N>,
    covariance: SMatrix<f64, N, N>,
}

/// A range–bearing measurement linearised at a prior, for `adskalman`.
struct Linearised<const N: usize> {
    h: SMatrix<f64, 2, N>,
    ht: SMatrix<f64, N, 2>,
    r: Matrix2<f64>,
    predicted: Vector2<f64>,
}

impl<const N: usize> ObservationModel<f64, Const<N>, U2> for Linearised<N> {
    fn predict_observation(&self, _: &SVector<f64, N>) -> Vector2<f64> {
        self.predicted
    }
    fn H(&self) -> &SMatrix<f64, 2, N> {
        &self.h
    }
    fn HT(&self) -> &SMatrix<f64, N, 2> {
        &self.ht
    }
    fn R(&self) -> &Matrix2<f64> {
        &self.r
    }
}

impl<const N: usize, M: MotionModel<N>> Ekf<N, M> {
    /// A filter at `state` with `covariance`.
    pub fn new(model: M, state: SVector<f64, N>, covariance: SMatrix<f64, N, N>) -> Self {
        Self { model, state, covariance }
    }

    /// x⁻ = f(x, τ), P⁻ = F P Fᵀ + Q(τ).
    pub fn predict(&mut self, tau: f64) {
        let q = self.model.process_noise(&self.state, tau);
        let (next, f) = self.model.propagate(&self.state, tau);
        let p = f * self.covariance * f.transpose() + q;
        self.state = next;
        // Symmetric to the last bit, as a covariance is.
        self.covariance = (p + p.transpose()) * 0.5;
    }

    /// Fuses one detection; false if it could not be (the estimate on the
    /// detecting agent, or an innovation covariance not positive definite).
    pub fn update(&mut self, detection: &Detection, noise: &DetectionModel) -> bool {
        let target = Vec2::new(self.state[0], self.state[1]);
        let Some((predicted, jacobian)) = detection.predict(target) else {
            return false;
        };
        let mut h = SMatrix::<f64, 2, N>::zeros();
        h.fixed_view_mut::<2, 2>(0, 0).copy_from(&jacobian);
        let predicted = Vector2::new(predicted.0, predicted.1);
        let observation = predicted + detection.innovation((predicted.x, predicted.y));
        let linear = Linearised { h, ht: h.transpose(), r: noise.covariance(), predicted };
        let prior = StateAndCovariance::new(self.state, self.covariance);
        match linear.update(&prior, &observation, CovarianceUpdateMethod::JosephForm) {
            Ok(posterior) => {
                self.state = *posterior.state();
                let p = *posterior.covariance();
                // Symmetric to the last bit, so the next update's check of P holds.
                self.covariance = (p + p.transpose()) * 0.5;
                true
            }
            Err(_) => false,
        }
    }

    #[must_use]
    pub fn state(&self) -> &SVector<f64, N> {
        &self.state
    }

    #[must_use]
    pub fn covariance(&self) -> &SMatrix<f64, N, N> {
        &self.covariance
    }

    /// The estimate's position, velocity, acceleration and heading.
    #[must_use]
    pub fn point(&self) -> PointState {
        self.model.point(&self.state)
    }

    /// The normalised estimation error squared (x̂ − x)ᵀ P⁻¹ (x̂ − x) of the
    /// estimate against a true state; None if P is singular.
    #[must_use]
    pub fn nees(&self, truth: &SVector<f64, N>) -> Option<f64> {
        let e = self.model.difference(&self.state, truth);
        let chol = self.covariance.cholesky()?;
        Some(e.dot(&chol.solve(&e)))
    }

    /// The motion model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Fuses `other`, an estimate of the same target at the same time whose
    /// correlation with this one is unknown, by covariance intersection
    /// ([`fusion`](super::fusion)); false (and left as is) if either
    /// covariance is not positive definite.
    pub fn intersect(&mut self, other: &Self, criterion: Criterion) -> bool {
        let model = &self.model;
        let fused = intersect((&self.state, &self.covariance), (&other.state, &other.covariance), criterion, |b, a| {
            model.difference(b, a)
        });
        match fused {
            Some(f) => {
                (self.state, self.covariance) = (f.state, f.covariance);
                true
            }
            None => false,
        }
    }
}

/// Which motion model the team's filter assumes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModelKind {
    /// (x, y, vx, vy) with white acceleration.
    ConstantVelocity,
    /// (x, y, ψ, s, ω): the target's own eq. (7) with noise.
    ConstantTurn,
}

impl ModelKind {
    /// The name in a world file.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::ConstantVelocity => "constant_velocity",
            ModelKind::ConstantTurn => "constant_turn",
        }
    }

    /// The state's dimension.
    #[must_use]
    pub fn dimension(self) -> usize {
        match self {
            ModelKind::ConstantVelocity => 4,
            ModelKind::ConstantTurn => 5,
        }
    }
}

/// What the filter knows of the target at the start: its true state,
/// and the σ of each part of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prior {
    pub position: Vec2,
    /// rad
    pub heading: f64,
    /// m/s
    pub speed: f64,
    /// rad/s
    pub turn_rate: f64,
    /// σ of position (m, per axis), heading (rad), speed (m/s), turn rate (rad/s).
    pub sigma: PriorSigma,
}

/// How well the target's start is known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PriorSigma {
    /// m, per axis
    pub position: f64,
    /// rad
    pub heading: f64,
    /// m/s
    pub speed: f64,
    /// rad/s
    pub turn_rate: f64,
}

impl PriorSigma {
    /// The unicycle-space covariance diag(σ_x², σ_y², σ_ψ², σ_s², σ_ω²).
    fn covariance(&self) -> SMatrix<f64, 5, 5> {
        let p = self.position * self.position;
        SMatrix::<f64, 5, 5>::from_diagonal(&SVector::<f64, 5>::new(
            p,
            p,
            self.heading * self.heading,
            self.speed * self.speed,
            self.turn_rate * self.turn_rate,
        ))
    }
}

/// The team's filter on either model.
#[derive(Debug, Clone, PartialEq)]
pub enum TargetFilter {
    ConstantVelocity(Ekf<4, ConstantVelocity>),
    ConstantTurn(Ekf<5, ConstantTurn>),
}

/// Runs `$body` with `$f` bound to the filter whatever its model.
macro_rules! each {
    ($filter:expr, $f:ident => $body:expr) => {
        match $filter {
            TargetFilter::ConstantVelocity($f) => $body,
            TargetFilter::ConstantTurn($f) => $body,
        }
    };
}

impl TargetFilter {
    /// A filter on `kind` with noise `process_noise` (m/s²) and
    /// `turn_noise` (rad/s², constant-turn only), starting at `prior`'s
    /// state and covariance (mean offsets are the caller's to draw).
    #[must_use]
    pub fn new(kind: ModelKind, process_noise: f64, turn_noise: f64, prior: &Prior) -> Self {
        let start = (prior.position, prior.heading, prior.speed, prior.turn_rate);
        let sigma = prior.sigma.covariance();
        match kind {
            ModelKind::ConstantVelocity => {
                let model = ConstantVelocity { process_noise };
                let (x, j) = model.state_of_unicycle(start.0, start.1, start.2, start.3);
                Self::ConstantVelocity(Ekf::new(model, x, j * sigma * j.transpose()))
            }
            ModelKind::ConstantTurn => {
                let model = ConstantTurn { process_noise, turn_noise };
                let (x, j) = model.state_of_unicycle(start.0, start.1, start.2, start.3);
                Self::ConstantTurn(Ekf::new(model, x, j * sigma * j.transpose()))
            }
        }
    }

    pub fn predict(&mut self, tau: f64) {
        each!(self, f => f.predict(tau));
    }

    /// See [`Ekf::update`].
    pub fn update(&mut self, detection: &Detection, noise: &DetectionModel) -> bool {
        each!(self, f => f.update(detection, noise))
    }

    #[must_use]
    pub fn point(&self) -> PointState {
        each!(self, f => f.point())
    }

    /// The estimate's speed along its heading, m/s (signed for constant turn).
    #[must_use]
    pub fn speed(&self) -> f64 {
        match self {
            Self::ConstantVelocity(f) => f.point().velocity.norm(),
            Self::ConstantTurn(f) => f.state()[3],
        }
    }

    /// The estimate's turn rate, rad/s (0 for constant velocity).
    #[must_use]
    pub fn turn_rate(&self) -> f64 {
        match self {
            Self::ConstantVelocity(_) => 0.0,
            Self::ConstantTurn(f) => f.state()[4],
        }
    }

    /// The position block of P, m².
    #[must_use]
    pub fn position_covariance(&self) -> Matrix2<f64> {
        each!(self, f => f.covariance().fixed_view::<2, 2>(0, 0).into_owned())
    }

    /// NEES against the true target with `position`, `heading`, `speed`,
    /// `turn_rate`, and the state's dimension.
    #[must_use]
    pub fn nees(&self, position: Vec2, heading: f64, speed: f64, turn_rate: f64) -> Option<(f64, usize)> {
        each!(self, f => {
            let (truth, _) = f.model().state_of_unicycle(position, heading, speed, turn_rate);
            f.nees(&truth).map(|n| (n, truth.len()))
        })
    }

    /// Covariance intersection with `other` (see [`Ekf::intersect`]);
    /// false if the two are on different models.
    pub fn intersect(&mut self, other: &Self, criterion: Criterion) -> bool {
        match (self, other) {
            (Self::ConstantVelocity(a), Self::ConstantVelocity(b)) => a.intersect(b, criterion),
            (Self::ConstantTurn(a), Self::ConstantTurn(b)) => a.intersect(b, criterion),
            _ => false,
        }
    }

    /// The model's kind.
    #[must_use]
    pub fn kind(&self) -> ModelKind {
        match self {
            Self::ConstantVelocity(_) => ModelKind::ConstantVelocity,
            Self::ConstantTurn(_) => ModelKind::ConstantTurn,
        }
    }
}

/// Semi-axes (m) and direction (rad) of the k-σ ellipse of a 2×2
/// position covariance: √λ·k along its eigenvectors, the larger first.
#[must_use]
pub fn ellipse(covariance: &Matrix2<f64>, k: f64) -> (f64, f64, f64) {
    let (a, b, c) = (covariance[(0, 0)], covariance[(0, 1)], covariance[(1, 1)]);
    let mean = 0.5 * (a + c);
    let spread = (0.25 * (a - c) * (a - c) + b * b).sqrt();
    let (major, minor) = ((mean + spread).max(0.0), (mean - spread).max(0.0));
    (k * major.sqrt(), k * minor.sqrt(), 0.5 * (2.0 * b).atan2(a - c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_update_across_the_bearing_cut_moves_the_estimate_a_little() {
        use crate::tracking::detection::{Detection, DetectionModel};
        // The agent at the origin looking along +x; the target behind it,
        // just above the −x axis (bearing π − ε); the estimate just below
        // (bearing −π + ε).
        let prior = Prior {
            position: Vec2::new(-5.0, -0.02),
            heading: 0.0,
            speed: 1.0,
            turn_rate: 0.0,
            sigma: PriorSigma { position: 0.1, heading: 0.1, speed: 0.1, turn_rate: 0.01 },
        };
        let noise = DetectionModel { range_sigma: 0.05, bearing_sigma: 0.002, drop: 0.0 };
        for kind in [ModelKind::ConstantTurn, ModelKind::ConstantVelocity] {
            let mut filter = TargetFilter::new(kind, 0.5, 0.1, &prior);
            let truth = Vec2::new(-5.0, 0.01);
            let (range, bearing) = crate::tracking::range_bearing(Vec2::zeros(), (0.0, 1.0), truth);
            assert!(bearing > 3.1);
            let det = Detection { from: Vec2::zeros(), heading: (0.0, 1.0), range, bearing };
            assert!(filter.update(&det, &noise));
            let p = filter.point().position;
            assert!((p - truth).norm() < 0.01, "{kind:?}: the estimate went to {p:?}");
        }
    }

    #[test]
    fn ellipse_axes_are_the_eigenvalues() {
        let (major, minor, angle) = ellipse(&Matrix2::new(4.0, 0.0, 0.0, 1.0), 2.0);
        assert_eq!((major, minor, angle), (4.0, 2.0, 0.0));
        // Rotated by 30°: the same axes, the major along 30°.
        let r = nalgebra::Rotation2::new(30f64.to_radians()).into_inner();
        let p = r * Matrix2::new(9.0, 0.0, 0.0, 0.25) * r.transpose();
        let (major, minor, angle) = ellipse(&p, 1.0);
        assert!((major - 3.0).abs() < 1e-12 && (minor - 0.5).abs() < 1e-12);
        assert!((angle - 30f64.to_radians()).abs() < 1e-12);
    }
}
