//! Per-point statistics of every numeric metric over a point's `ok` runs
//! where it is not null: count, mean, sample standard deviation (n − 1; null below two runs),
//! min, the 5th, 50th and 95th percentiles, and max.
//!
//! Percentiles interpolate linearly between order statistics: p at
//! position (n − 1)·p of the sorted values (NumPy's default, "linear").

/// The statistics of one metric at one point; None without values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    pub count: usize,
    pub mean: f64,
    pub std: Option<f64>,
    pub min: f64,
    pub p05: f64,
    pub p50: f64,
    pub p95: f64,
    pub max: f64,
}

/// Names of the statistics, in column order.
pub const STAT_NAMES: [&str; 8] = ["count", "mean", "std", "min", "p05", "p50", "p95", "max"];

/// The p-quantile (0 ≤ p ≤ 1) of sorted values, linear between order statistics.
#[must_use]
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    let at = (sorted.len() - 1) as f64 * p;
    let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (at - lo as f64)
}

/// Statistics of `values` (non-finite ones left out); None when none is left.
#[must_use]
pub fn stats(values: &[f64]) -> Option<Stats> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let std = (n > 1).then(|| (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64).sqrt());
    Some(Stats {
        count: n,
        mean,
        std,
        min: v[0],
        p05: quantile(&v, 0.05),
        p50: quantile(&v, 0.5),
        p95: quantile(&v, 0.95),
        max: v[n - 1],
    })
}

impl Stats {
    /// The statistics in [`STAT_NAMES`] order.
    #[must_use]
    pub fn values(&self) -> [Option<f64>; 8] {
        [
            Some(self.count as f64),
            Some(self.mean),
            self.std,
            Some(self.min),
            Some(self.p05),
            Some(self.p50),
            Some(self.p95),
            Some(self.max),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_like_numpy() {
        // numpy.percentile([1, 2, 3, 4, 10], [5, 50, 95]) = [1.2, 3.0, 8.8]
        let s = stats(&[4.0, 1.0, 10.0, 3.0, 2.0]).unwrap();
        assert!((s.p05 - 1.2).abs() < 1e-12 && s.p50 == 3.0 && (s.p95 - 8.8).abs() < 1e-12);
        assert_eq!((s.min, s.max, s.count), (1.0, 10.0, 5));
        assert!((s.mean - 4.0).abs() < 1e-12);
        // numpy.std(..., ddof=1) = 3.5355339059327378
        assert!((s.std.unwrap() - 3.535_533_905_932_737_8).abs() < 1e-12);
        let one = stats(&[2.5]).unwrap();
        assert_eq!((one.std, one.p05, one.p95), (None, 2.5, 2.5));
        assert!(stats(&[f64::NAN]).is_none());
    }
}
