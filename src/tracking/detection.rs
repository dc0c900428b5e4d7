//! The detection model: an agent whose footprint holds the target measures
//! its range and bearing from the agent's own pose, with Gaussian noise,
//! and the detection may be lost on the way to the shared estimate.
//!
//! ```text
//! d = r_target − r_agent,  h = (cos θ, sin θ)
//! range   = ‖d‖ + σ_r·n₁
//! bearing = atan2(h × d, h · d) + σ_b·n₂      (in the agent's frame, left positive)
//! ```
//!
//! Its Jacobian with respect to the target's position (the rest of the
//! state does not enter) is
//!
//! ```text
//! ∂range/∂r_target   = dᵀ/‖d‖
//! ∂bearing/∂r_target = perp(d)ᵀ/‖d‖²,  perp(d) = (−d_y, d_x)
//! ```

use crate::geometry::{Vec2, cross, perp, wrap_angle};
use crate::rng::Rng;

/// Below this, a measurement noise σ is taken as this (m for range, rad
/// for bearing): σ = 0 means exact detections, and the filter's innovation
/// covariance must stay invertible when several exact detections of one
/// instant arrive together.
pub const MIN_RANGE_SIGMA: f64 = 1e-7;
/// rad; see [`MIN_RANGE_SIGMA`].
pub const MIN_BEARING_SIGMA: f64 = 1e-8;

/// How detections are made and lost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectionModel {
    /// σ of the range, m.
    pub range_sigma: f64,
    /// σ of the bearing, rad.
    pub bearing_sigma: f64,
    /// Probability that a detection never reaches the estimate, in [0, 1).
    pub drop: f64,
}

/// One detection: who took it, from where, and what it measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// The agent's position, m (its true pose: agents know where they are).
    pub from: Vec2,
    /// The agent's heading as (sin θ, cos θ).
    pub heading: (f64, f64),
    /// m
    pub range: f64,
    /// rad, in the agent's frame, counter-clockwise from its heading.
    pub bearing: f64,
}

impl DetectionModel {
    /// Exact, never lost.
    pub const EXACT: Self = Self { range_sigma: 0.0, bearing_sigma: 0.0, drop: 0.0 };

    /// The detection by an agent at `from` with heading (sin θ, cos θ) of a
    /// target at `target`, or None when it is lost. Three draws from `rng`
    /// whether or not it is lost, so one loss does not shift the noise of
    /// the detections after it.
    pub fn detect(&self, from: Vec2, heading: (f64, f64), target: Vec2, rng: &mut Rng) -> Option<Detection> {
        let lost = rng.unit() < self.drop;
        let (n1, n2) = (rng.normal(), rng.normal());
        let (range, bearing) = range_bearing(from, heading, target);
        (!lost).then_some(Detection {
            from,
            heading,
            range: range + self.range_sigma * n1,
            bearing: wrap_angle(bearing + self.bearing_sigma * n2),
        })
    }

    /// The measurement covariance diag(σ_r², σ_b²), σ floored.
    #[must_use]
    pub fn covariance(&self) -> nalgebra::Matrix2<f64> {
        let r = self.range_sigma.max(MIN_RANGE_SIGMA);
        let b = self.bearing_sigma.max(MIN_BEARING_SIGMA);
        nalgebra::Matrix2::new(r * r, 0.0, 0.0, b * b)
    }
}

/// Range (m) and bearing (rad, agent frame) of `target` seen from `from`
/// with heading (sin θ, cos θ).
#[must_use]
pub fn range_bearing(from: Vec2, (sin, cos): (f64, f64), target: Vec2) -> (f64, f64) {
    let d = target - from;
    let h = Vec2::new(cos, sin);
    (d.norm(), cross(h, d).atan2(h.dot(&d)))
}

impl Detection {
    /// The predicted (range, bearing) of a target at `target`, and the 2×2
    /// Jacobian with respect to its position (see the module docs); None
    /// when the target is on the agent (bearing undefined).
    #[must_use]
    pub fn predict(&self, target: Vec2) -> Option<((f64, f64), nalgebra::Matrix2<f64>)> {
        let d = target - self.from;
        let r2 = d.norm_squared();
        if r2 < 1e-18 {
            return None;
        }
        let r = r2.sqrt();
        let n = perp(d);
        let jacobian = nalgebra::Matrix2::new(d.x / r, d.y / r, n.x / r2, n.y / r2);
        Some((range_bearing(self.from, self.heading, target), jacobian))
    }

    /// The innovation: measured minus predicted, the bearing wrapped.
    #[must_use]
    pub fn innovation(&self, predicted: (f64, f64)) -> nalgebra::Vector2<f64> {
        nalgebra::Vector2::new(self.range - predicted.0, wrap_angle(self.bearing - predicted.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_is_the_derivative_of_range_and_bearing() {
        let det = Detection { from: Vec2::new(1.0, 2.0), heading: 0.7f64.sin_cos(), range: 0.0, bearing: 0.0 };
        let h = 1e-6;
        for target in [Vec2::new(4.0, -1.0), Vec2::new(-3.0, 2.5), Vec2::new(1.2, 2.1)] {
            let (_, j) = det.predict(target).unwrap();
            for c in 0..2 {
                let mut e = Vec2::zeros();
                e[c] = h;
                let (p, m) = (det.predict(target + e).unwrap().0, det.predict(target - e).unwrap().0);
                let dr = (p.0 - m.0) / (2.0 * h);
                let db = wrap_angle(p.1 - m.1) / (2.0 * h);
                assert!((dr - j[(0, c)]).abs() < 1e-7 * (1.0 + j[(0, c)].abs()), "range column {c}");
                assert!((db - j[(1, c)]).abs() < 1e-6 * (1.0 + j[(1, c)].abs()), "bearing column {c}");
            }
        }
        assert!(det.predict(det.from).is_none());
    }

    #[test]
    fn the_bearing_innovation_is_wrapped_across_the_cut() {
        use std::f64::consts::PI;
        let det = Detection { from: Vec2::zeros(), heading: (0.0, 1.0), range: 5.0, bearing: PI - 0.01 };
        let y = det.innovation((5.0, -PI + 0.01));
        assert!((y.y + 0.02).abs() < 1e-12, "{y:?}");
        let y = det.innovation((5.0, PI - 0.03));
        assert!((y.y - 0.02).abs() < 1e-12, "{y:?}");
    }

    #[test]
    fn detections_are_noisy_and_lost_as_asked() {
        let model = DetectionModel { range_sigma: 0.1, bearing_sigma: 0.02, drop: 0.25 };
        let mut rng = Rng::new(9);
        let (from, heading, target) = (Vec2::new(0.0, 0.0), (0.0, 1.0), Vec2::new(0.0, 5.0));
        let (mut kept, mut sum, mut sq) = (0, 0.0, 0.0);
        let n = 40_000;
        for _ in 0..n {
            if let Some(d) = model.detect(from, heading, target, &mut rng) {
                kept += 1;
                let e = d.range - 5.0;
                sum += e;
                sq += e * e;
                assert!((d.bearing - std::f64::consts::FRAC_PI_2).abs() < 0.2);
            }
        }
        let share = kept as f64 / n as f64;
        assert!((share - 0.75).abs() < 0.01, "kept {share}");
        let (mean, var) = (sum / kept as f64, sq / kept as f64 - (sum / kept as f64).powi(2));
        assert!(mean.abs() < 0.003 && (var.sqrt() - 0.1).abs() < 0.003, "range error {mean} ± {}", var.sqrt());
        // Exact detections measure the geometry.
        let exact = DetectionModel::EXACT.detect(from, heading, target, &mut rng).unwrap();
        assert_eq!((exact.range, exact.bearing), (5.0, std::f64::consts::FRAC_PI_2));
    }
}
