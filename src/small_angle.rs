//! sin, cos, tan and atan of the small angles a step turns through.
//!
//! Every agent, every step, rotates its heading by ω·dt and converts its
//! turn rate to and from Rapier's linearised rotation (ω·h in a substep h):
//! angles of a few hundredths of a radian. There the Taylor series reach
//! round-off in a handful of terms, for a fraction of the cost of the
//! general library routines, and they are plain IEEE arithmetic, so on that
//! range they give the same bits on every machine (the platform's
//! `sin_cos`, `tan` and `atan` may not; larger arguments still go to them).
//!
//! For |x| ≤ [`SMALL`] = 1/16 the first omitted term is below 1e-18 of the
//! result; `tests` bounds the difference from the library functions in
//! ulps. Larger arguments go to the library functions.

/// The largest |x| (rad) the series are used for.
pub const SMALL: f64 = 0.0625;

/// (sin x, cos x).
#[must_use]
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() > SMALL || x.is_nan() {
        return x.sin_cos();
    }
    if x == 0.0 {
        return (x, 1.0); // keeps the sign of −0.0
    }
    let x2 = x * x;
    // sin x = x − x³/3! + x⁵/5! − x⁷/7! + x⁹/9!
    let sin = x + x * x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362_880.0))));
    // cos x = 1 − x²/2! + x⁴/4! − x⁶/6! + x⁸/8!
    let cos = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40_320.0))));
    (sin, cos)
}

/// tan x.
#[must_use]
#[inline]
pub fn tan(x: f64) -> f64 {
    if x.abs() > SMALL || x.is_nan() {
        return x.tan();
    }
    if x == 0.0 {
        return x; // keeps the sign of −0.0
    }
    let x2 = x * x;
    // tan x = x + x³/3 + 2x⁵/15 + 17x⁷/315 + 62x⁹/2835 + 1382x¹¹/155925 + 21844x¹³/6081075
    x + x
        * x2
        * (1.0 / 3.0
            + x2 * (2.0 / 15.0
                + x2 * (17.0 / 315.0
                    + x2 * (62.0 / 2835.0 + x2 * (1382.0 / 155_925.0 + x2 * (21_844.0 / 6_081_075.0))))))
}

/// atan x.
#[must_use]
#[inline]
pub fn atan(x: f64) -> f64 {
    if x.abs() > SMALL || x.is_nan() {
        return x.atan();
    }
    if x == 0.0 {
        return x; // keeps the sign of −0.0
    }
    let x2 = x * x;
    // atan x = x − x³/3 + x⁵/5 − x⁷/7 + x⁹/9 − x¹¹/11 + x¹³/13
    x + x
        * x2
        * (-1.0 / 3.0
            + x2 * (1.0 / 5.0 + x2 * (-1.0 / 7.0 + x2 * (1.0 / 9.0 + x2 * (-1.0 / 11.0 + x2 * (1.0 / 13.0))))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// |a − b| in units of the last place of b.
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        (a - b).abs() / ulp
    }

    #[test]
    fn within_one_ulp_of_the_library_on_the_small_range() {
        let mut rng = Rng::new(3);
        let (mut worst_sin, mut worst_cos, mut worst_tan, mut worst_atan) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for k in 0..200_000 {
            // Uniform over the range, and log-uniform down to 1e-12 rad.
            let x = if k % 2 == 0 {
                rng.uniform(-SMALL, SMALL)
            } else {
                SMALL * 10f64.powf(rng.uniform(-11.0, 0.0)) * if k % 4 == 1 { 1.0 } else { -1.0 }
            };
            let (s, c) = sin_cos(x);
            let (ls, lc) = x.sin_cos();
            worst_sin = worst_sin.max(ulps(s, ls));
            worst_cos = worst_cos.max(ulps(c, lc));
            worst_tan = worst_tan.max(ulps(tan(x), x.tan()));
            worst_atan = worst_atan.max(ulps(atan(x), x.atan()));
        }
        for (name, worst) in [("sin", worst_sin), ("cos", worst_cos), ("tan", worst_tan), ("atan", worst_atan)] {
            assert!(worst <= 1.0, "{name}: {worst} ulp");
        }
    }

    #[test]
    fn exact_at_zero_and_the_library_beyond_the_range() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!((tan(0.0), atan(0.0)), (0.0, 0.0));
        for negative_zero in [sin_cos(-0.0).0, tan(-0.0), atan(-0.0)] {
            assert!(negative_zero == 0.0 && negative_zero.is_sign_negative());
        }
        for x in [SMALL * 1.0000001, -0.1, 0.5, 3.0, -100.0] {
            assert_eq!(sin_cos(x), x.sin_cos());
            assert_eq!(tan(x), x.tan());
            assert_eq!(atan(x), x.atan());
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && tan(f64::NAN).is_nan() && atan(f64::NAN).is_nan());
    }
}
