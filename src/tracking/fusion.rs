//! Covariance intersection (Julier & Uhlmann 1997): one estimate of the
//! target from two whose errors are correlated in a way nobody knows, as
//! two robots' estimates are once they have exchanged detections or
//! estimates before.
//!
//! For estimates (x_a, P_a) and (x_b, P_b) of one state, and a weight
//! ω ∈ [0, 1],
//!
//! ```text
//! P⁻¹ = ω P_a⁻¹ + (1 − ω) P_b⁻¹
//! x   = P (ω P_a⁻¹ x_a + (1 − ω) P_b⁻¹ x_b) = x_a + (1 − ω) P P_b⁻¹ (x_b ⊖ x_a)
//! ```
//!
//! (the second form takes the difference x_b ⊖ x_a with angles wrapped).
//! Whatever the cross-covariance between the two errors, if P_a and P_b
//! bound their own errors' covariances then P bounds the fused error's:
//! the result is *consistent* without the correlation being known, which
//! a Kalman update that assumed independence would not be.
//!
//! ω is chosen to make P small: [`Criterion::Determinant`] minimises
//! det P (the volume of the uncertainty ellipsoid; log det P is convex in
//! ω), [`Criterion::Trace`] minimises tr P (the mean squared error; also
//! convex). Both are found by golden-section search on [0, 1] to 1e-4
//! in ω; ω = 0 or 1 (one estimate alone) when the other adds nothing.

use nalgebra::{SMatrix, SVector};

/// What ω minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criterion {
    /// det P: the uncertainty ellipsoid's volume.
    Determinant,
    /// tr P: the mean squared error.
    Trace,
}

/// A fused estimate and the weight ω it gave the first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intersection<const N: usize> {
    pub state: SVector<f64, N>,
    pub covariance: SMatrix<f64, N, N>,
    /// ω, the first estimate's weight.
    pub weight: f64,
}

/// Golden-section search's tolerance on ω (20 evaluations): near its
/// minimum the criterion is flat in ω, so it is then within ~1e-8 of it
/// relatively.
const WEIGHT_TOLERANCE: f64 = 1e-4;

/// The covariance intersection of (x_a, P_a) and (x_b, P_b) with ω chosen
/// by `criterion`; `difference(b, a)` is b ⊖ a (angles wrapped). None when
/// either covariance is not positive definite.
#[must_use]
pub fn intersect<const N: usize>(
    a: (&SVector<f64, N>, &SMatrix<f64, N, N>),
    b: (&SVector<f64, N>, &SMatrix<f64, N, N>),
    criterion: Criterion,
    difference: impl Fn(&SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
) -> Option<Intersection<N>> {
    let info_a = a.1.cholesky()?.inverse();
    let info_b = b.1.cholesky()?.inverse();
    let size = |w: f64| match criterion {
        // log det P = −log det P⁻¹: the information's LDLᵀ, no inverse.
        Criterion::Determinant => log_det(&(info_a * w + info_b * (1.0 - w))).map_or(f64::INFINITY, |d| -d),
        Criterion::Trace => covariance_at(&info_a, &info_b, w).map_or(f64::INFINITY, |p| p.trace()),
    };
    let weight = golden_minimum(size);
    let covariance = covariance_at(&info_a, &info_b, weight)?;
    let state = a.0 + covariance * (info_b * difference(b.0, a.0)) * (1.0 - weight);
    Some(Intersection { state, covariance, weight })
}

/// P(ω) = (ω P_a⁻¹ + (1 − ω) P_b⁻¹)⁻¹, symmetric to the last bit.
fn covariance_at<const N: usize>(
    info_a: &SMatrix<f64, N, N>,
    info_b: &SMatrix<f64, N, N>,
    weight: f64,
) -> Option<SMatrix<f64, N, N>> {
    let information = info_a * weight + info_b * (1.0 - weight);
    let p = information.cholesky()?.inverse();
    Some((p + p.transpose()) * 0.5)
}

/// ln det M of a symmetric positive definite M, from its LDLᵀ factors
/// (det M = Π Dⱼ; no square roots); None if M is not positive definite.
fn log_det<const N: usize>(m: &SMatrix<f64, N, N>) -> Option<f64> {
    let mut l = SMatrix::<f64, N, N>::zeros();
    let mut d = [0.0; N];
    let mut product = 1.0;
    for j in 0..N {
        let mut dj = m[(j, j)];
        for k in 0..j {
            dj -= l[(j, k)] * l[(j, k)] * d[k];
        }
        if dj.is_nan() || dj <= 0.0 {
            return None;
        }
        d[j] = dj;
        product *= dj;
        for i in j + 1..N {
            let mut v = m[(i, j)];
            for k in 0..j {
                v -= l[(i, k)] * l[(j, k)] * d[k];
            }
            l[(i, j)] = v / dj;
        }
    }
    Some(product.ln())
}

/// The minimiser of a convex `f` on [0, 1] by golden-section search, the
/// ends included (one estimate alone may be best).
fn golden_minimum(f: impl Fn(f64) -> f64) -> f64 {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    let mut c = hi - ratio * (hi - lo);
    let mut d = lo + ratio * (hi - lo);
    let (mut fc, mut fd) = (f(c), f(d));
    while hi - lo > WEIGHT_TOLERANCE {
        if fc <= fd {
            (hi, d, fd) = (d, c, fc);
            c = hi - ratio * (hi - lo);
            fc = f(c);
        } else {
            (lo, c, fc) = (c, d, fd);
            d = lo + ratio * (hi - lo);
            fd = f(d);
        }
    }
    let inside = 0.5 * (lo + hi);
    // The interior minimum, or an end where the function is lower still.
    [inside, 0.0, 1.0]
        .into_iter()
        .map(|w| (f(w), w))
        .fold((f64::INFINITY, inside), |best, x| if x.0 < best.0 { x } else { best })
        .1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};

    /// What the criterion measures of a covariance, computed apart from
    /// `intersect`'s search: log det P from its Cholesky factor (+∞ if not
    /// positive definite), or tr P.
    fn measure<const N: usize>(p: &SMatrix<f64, N, N>, criterion: Criterion) -> f64 {
        match criterion {
            Criterion::Determinant => {
                p.cholesky().map_or(f64::INFINITY, |c| 2.0 * c.l_dirty().diagonal().iter().map(|d| d.ln()).sum::<f64>())
            }
            Criterion::Trace => p.trace(),
        }
    }

    fn plain<const N: usize>(b: &SVector<f64, N>, a: &SVector<f64, N>) -> SVector<f64, N> {
        b - a
    }

    /// A random symmetric positive definite 4×4 matrix.
    fn spd(rng: &mut Rng) -> Matrix4<f64> {
        let m = Matrix4::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        m * m.transpose() + Matrix4::identity() * 0.05
    }

    /// The lower Cholesky factor.
    fn root(p: &Matrix4<f64>) -> Matrix4<f64> {
        p.cholesky().unwrap().l()
    }

    /// ω by brute force: the best of 10,001 evenly spaced weights.
    fn swept(a: &Matrix4<f64>, b: &Matrix4<f64>, criterion: Criterion) -> (f64, f64) {
        let (ia, ib) = (a.try_inverse().unwrap(), b.try_inverse().unwrap());
        (0..=10_000)
            .map(|k| {
                let w = f64::from(k) / 10_000.0;
                (measure(&covariance_at(&ia, &ib, w).unwrap(), criterion), w)
            })
            .fold((f64::INFINITY, 0.0), |best, x| if x.0 < best.0 { x } else { best })
    }

    #[test]
    fn the_weight_is_the_swept_optimum_for_both_criteria() {
        let mut rng = Rng::new(29);
        for trial in 0..40 {
            let (pa, pb) = (spd(&mut rng), spd(&mut rng));
            let x = Vector4::zeros();
            for criterion in [Criterion::Determinant, Criterion::Trace] {
                let fused = intersect((&x, &pa), (&x, &pb), criterion, plain).unwrap();
                let (best, at) = swept(&pa, &pb, criterion);
                let got = measure(&fused.covariance, criterion);
                assert!(got <= best + 1e-9 * best.abs(), "trial {trial} {criterion:?}: {got} vs swept {best} at {at}");
                assert!((fused.weight - at).abs() <= 2e-4 || (got - best).abs() <= 1e-12 * best.abs());
            }
        }
    }

    /// Consistency: for correlated errors of any admissible cross-covariance
    /// C = L_a R L_bᵀ (‖R‖ ≤ 1), the fused P bounds the fused error's true
    /// covariance, which the independent (Kalman) fusion does not.
    #[test]
    fn the_fused_covariance_bounds_the_error_whatever_the_correlation() {
        let mut rng = Rng::new(7);
        let mut kalman_overconfident = 0;
        for trial in 0..200 {
            let (pa, pb) = (spd(&mut rng), spd(&mut rng));
            // A correlation of norm at most 1: a random orthogonal matrix, scaled.
            let q = Matrix4::from_fn(|_, _| rng.uniform(-1.0, 1.0)).qr().q();
            let r = q * rng.uniform(0.0, 1.0);
            let c = root(&pa) * r * root(&pb).transpose();
            let x = Vector4::zeros();
            for criterion in [Criterion::Determinant, Criterion::Trace] {
                let fused = intersect((&x, &pa), (&x, &pb), criterion, plain).unwrap();
                let w = fused.weight;
                let p = fused.covariance;
                let ka = p * pa.try_inverse().unwrap() * w;
                let kb = p * pb.try_inverse().unwrap() * (1.0 - w);
                let truth = ka * pa * ka.transpose()
                    + ka * c * kb.transpose()
                    + kb * c.transpose() * ka.transpose()
                    + kb * pb * kb.transpose();
                let slack = (p - truth).symmetric_eigenvalues().min();
                assert!(slack >= -1e-9 * p.norm(), "trial {trial} {criterion:?}: P − truth has eigenvalue {slack}");
            }
            // The Kalman fusion, (P_a⁻¹ + P_b⁻¹)⁻¹, under the same correlation.
            let (ia, ib) = (pa.try_inverse().unwrap(), pb.try_inverse().unwrap());
            let pk = (ia + ib).try_inverse().unwrap();
            let (ka, kb) = (pk * ia, pk * ib);
            let truth = ka * pa * ka.transpose()
                + ka * c * kb.transpose()
                + kb * c.transpose() * ka.transpose()
                + kb * pb * kb.transpose();
            if (pk - truth).symmetric_eigenvalues().min() < -1e-9 * pk.norm() {
                kalman_overconfident += 1;
            }
        }
        assert!(kalman_overconfident > 50, "the independent fusion was overconfident {kalman_overconfident} times");
    }

    #[test]
    fn log_det_is_the_log_of_the_determinant() {
        let mut rng = Rng::new(2);
        for _ in 0..50 {
            let m = spd(&mut rng);
            assert!((log_det(&m).unwrap() - m.determinant().ln()).abs() < 1e-10);
        }
        assert!(log_det(&Matrix4::<f64>::zeros()).is_none());
        assert!(log_det(&(-Matrix4::<f64>::identity())).is_none());
    }

    #[test]
    fn the_state_weighs_each_estimate_by_its_information() {
        // Two 2-D estimates, one sure along x, the other along y.
        let (xa, pa) = (Vector2::new(0.0, 0.0), Matrix2::new(0.01, 0.0, 0.0, 1.0));
        let (xb, pb) = (Vector2::new(1.0, 1.0), Matrix2::new(1.0, 0.0, 0.0, 0.01));
        let fused = intersect((&xa, &pa), (&xb, &pb), Criterion::Determinant, plain).unwrap();
        // Symmetric problem: ω = ½, and each axis taken mostly from the sure one.
        assert!((fused.weight - 0.5).abs() < 1e-4, "{}", fused.weight);
        assert!(fused.state.x < 0.05 && fused.state.y > 0.95, "{:?}", fused.state);
        assert!(fused.covariance.determinant() < pa.determinant().min(pb.determinant()) * 4.0);
        // One estimate inside the other: the better one alone.
        let tight = Matrix2::identity() * 0.1;
        let loose = Matrix2::identity() * 1.0;
        let fused = intersect((&xa, &tight), (&xb, &loose), Criterion::Trace, plain).unwrap();
        assert_eq!(fused.weight, 1.0);
        assert!((fused.state - xa).norm() < 1e-12 && (fused.covariance - tight).norm() < 1e-12);
        // The same estimate twice: itself (CI never grows more confident from a copy).
        let fused = intersect((&xb, &pb), (&xb, &pb), Criterion::Determinant, plain).unwrap();
        assert!((fused.covariance - pb).norm() < 1e-12 && (fused.state - xb).norm() < 1e-12);
        // Not positive definite: refused.
        assert!(intersect((&xa, &Matrix2::zeros()), (&xb, &pb), Criterion::Trace, plain).is_none());
    }
}
