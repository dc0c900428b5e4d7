//! A recorded path: samples (t, position, and velocity when the log has
//! it) joined by cubic Hermite segments, so position, velocity and
//! acceleration exist at every time, as the law's feed-forward needs them.
//!
//! On [tᵢ, tᵢ₊₁], with h = tᵢ₊₁ − tᵢ and s = (t − tᵢ)/h,
//!
//! ```text
//! p(t) = h₀₀(s) pᵢ + h₁₀(s) h vᵢ + h₀₁(s) pᵢ₊₁ + h₁₁(s) h vᵢ₊₁
//! h₀₀ = 2s³ − 3s² + 1,  h₁₀ = s³ − 2s² + s,  h₀₁ = −2s³ + 3s²,  h₁₁ = s³ − s²
//! ```
//!
//! and ṗ, p̈ are its derivatives (h⁻¹ and h⁻² times the basis's). The path
//! passes through every sample at its time with the sample's velocity:
//! given, or, where the log has none, the central difference of its
//! neighbours (one-sided at the ends; Catmull–Rom). Before the first
//! sample and after the last, the point moves on at the end's velocity.

use crate::formation::PointState;
use crate::geometry::Vec2;

/// One sample of a recorded path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// s
    pub t: f64,
    /// m
    pub position: Vec2,
    /// m/s, when the log gives it.
    pub velocity: Option<Vec2>,
}

/// A path through recorded samples (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedTrack {
    t: Vec<f64>,
    position: Vec<Vec2>,
    velocity: Vec<Vec2>,
}

impl RecordedTrack {
    /// The path through `samples`, at least two, their times finite and
    /// strictly increasing (checked by the reader of the log; here `None`
    /// when not so).
    #[must_use]
    pub fn new(samples: &[Sample]) -> Option<Self> {
        let n = samples.len();
        if n < 2 || samples.windows(2).any(|w| w[1].t.partial_cmp(&w[0].t) != Some(std::cmp::Ordering::Greater)) {
            return None;
        }
        let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
        let position: Vec<Vec2> = samples.iter().map(|s| s.position).collect();
        let velocity = (0..n)
            .map(|i| {
                samples[i].velocity.unwrap_or_else(|| {
                    let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                    (position[b] - position[a]) / (t[b] - t[a])
                })
            })
            .collect();
        Some(Self { t, position, velocity })
    }

    /// The samples' times, s.
    #[must_use]
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// State at time `t` (s).
    #[must_use]
    pub fn at(&self, t: f64) -> PointState {
        let n = self.t.len();
        let state = |position: Vec2, velocity: Vec2, acceleration: Vec2| PointState {
            position,
            velocity,
            acceleration,
            heading: velocity.y.atan2(velocity.x),
        };
        if t <= self.t[0] {
            return state(self.position[0] + (t - self.t[0]) * self.velocity[0], self.velocity[0], Vec2::zeros());
        }
        if t >= self.t[n - 1] {
            let v = self.velocity[n - 1];
            return state(self.position[n - 1] + (t - self.t[n - 1]) * v, v, Vec2::zeros());
        }
        let i = self.t.partition_point(|&ti| ti <= t) - 1;
        let h = self.t[i + 1] - self.t[i];
        let s = (t - self.t[i]) / h;
        let (p0, p1) = (self.position[i], self.position[i + 1]);
        let (m0, m1) = (h * self.velocity[i], h * self.velocity[i + 1]);
        let (s2, s3) = (s * s, s * s * s);
        let position =
            (2.0 * s3 - 3.0 * s2 + 1.0) * p0 + (s3 - 2.0 * s2 + s) * m0 + (-2.0 * s3 + 3.0 * s2) * p1 + (s3 - s2) * m1;
        let velocity = ((6.0 * s2 - 6.0 * s) * p0
            + (3.0 * s2 - 4.0 * s + 1.0) * m0
            + (-6.0 * s2 + 6.0 * s) * p1
            + (3.0 * s2 - 2.0 * s) * m1)
            / h;
        let acceleration =
            ((12.0 * s - 6.0) * p0 + (6.0 * s - 4.0) * m0 + (6.0 - 12.0 * s) * p1 + (6.0 * s - 2.0) * m1) / (h * h);
        state(position, velocity, acceleration)
    }

    /// The slowest and fastest speeds along the path, m/s: over the
    /// samples and, within each segment, at 16 points between them.
    #[must_use]
    pub fn speed_range(&self) -> (f64, f64) {
        let n = self.t.len();
        let speeds = (0..n - 1).flat_map(|i| {
            (0..16).map(move |k| self.at(self.t[i] + (self.t[i + 1] - self.t[i]) * f64::from(k) / 16.0).velocity.norm())
        });
        speeds
            .chain(std::iter::once(self.velocity[n - 1].norm()))
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| (lo.min(v), hi.max(v)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(with_velocity: bool) -> RecordedTrack {
        let samples: Vec<Sample> = (0..12)
            .map(|k| {
                let t = 0.7 * f64::from(k) + 0.05 * f64::from(k * k % 5);
                let position = Vec2::new(1.3 * t + (0.4 * t).sin(), 2.0 * (0.3 * t).cos());
                let velocity = Vec2::new(1.3 + 0.4 * (0.4 * t).cos(), -0.6 * (0.3 * t).sin());
                Sample { t, position, velocity: with_velocity.then_some(velocity) }
            })
            .collect();
        RecordedTrack::new(&samples).unwrap()
    }

    #[test]
    fn it_passes_through_every_sample_and_its_derivatives_are_derivatives() {
        for with_velocity in [true, false] {
            let path = track(with_velocity);
            for (k, &t) in path.t.iter().enumerate() {
                assert_eq!(path.at(t).position, path.position[k], "sample {k}");
                assert!((path.at(t).velocity - path.velocity[k]).norm() < 1e-12);
            }
            // Finite differences inside the segments (and beyond the ends).
            let h = 1e-5;
            for k in 0..200 {
                let t = -1.0 + 0.047 * f64::from(k);
                if path.t.iter().any(|&ti| (ti - t).abs() < 2.0 * h) {
                    continue;
                }
                let (s, p, m) = (path.at(t), path.at(t + h), path.at(t - h));
                let dv = (p.position - m.position) / (2.0 * h);
                let da = (p.velocity - m.velocity) / (2.0 * h);
                assert!((dv - s.velocity).norm() < 1e-7, "velocity at {t}: {dv:?} vs {:?}", s.velocity);
                assert!((da - s.acceleration).norm() < 1e-5, "acceleration at {t}: {da:?} vs {:?}", s.acceleration);
            }
        }
    }

    #[test]
    fn samples_out_of_time_order_make_no_track() {
        let at = |t: f64| Sample { t, position: Vec2::zeros(), velocity: None };
        assert!(RecordedTrack::new(&[at(0.0), at(1.0), at(1.0)]).is_none());
        assert!(RecordedTrack::new(&[at(0.0)]).is_none());
        assert!(RecordedTrack::new(&[at(0.0), at(f64::NAN)]).is_none());
    }
}
