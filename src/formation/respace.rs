//! Respacing a ring: after a failure (or a join) the live, seeing agents
//! are spread evenly over the ring, keeping their cyclic order, each slot
//! angle moving the shorter way along a smooth ramp of bounded rate.
//!
//! The new layout ([`even_layout`]) is αₖ' = c + 2πk/M for the M agents in
//! the order of their current α, with the offset c that makes the largest
//! move smallest (the midrange of αₖ − 2πk/M, unwrapped). After one failure
//! in an even ring of N, every slot moves by at most half the new spacing,
//! and no slot crosses another.
//!
//! Each slot moves along a quintic [`AngleRamp`]: α, α̇ and α̈ are continuous
//! (no error steps, no acceleration impulse), from the slot's α, α̇, α̈ now to
//! rest at its new α. From rest, α̇ peaks at 1.875·Δα/T; T is chosen so the
//! peak is the world's `respace_rate_deg_s`.

use std::f64::consts::TAU;

use crate::geometry::wrap_angle;

/// α̇ peaks at this times Δα/T on a ramp from rest to rest.
pub const QUINTIC_PEAK: f64 = 1.875;

/// The longest ramp tried, over the first guess 1.875·|Δ|/rate_max.
const GROWTH_MAX: f64 = 1e3;

/// A slot angle over time: fixed, or moving along a quintic from `start`
/// for `duration` s, then fixed at its end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleRamp {
    /// s
    pub start: f64,
    /// s (0: fixed at `coefficients[0]`).
    pub duration: f64,
    /// α(start + τ) = Σ cₖ τᵏ, rad.
    pub coefficients: [f64; 6],
}

impl AngleRamp {
    /// A fixed angle, rad.
    #[must_use]
    pub fn fixed(alpha: f64) -> Self {
        Self { start: 0.0, duration: 0.0, coefficients: [alpha, 0.0, 0.0, 0.0, 0.0, 0.0] }
    }

    /// From (α, α̇, α̈) at `start` to rest at α + `delta` (rad), over the
    /// shortest time (to 0.1 %) whose quintic keeps |α̇| ≤ `rate_max` (rad/s);
    /// from rest that is 1.875·|Δ|/rate_max. From a start whose acceleration
    /// no quintic can bring within the bound (its least peak is above it),
    /// the quintic with the least peak.
    #[must_use]
    pub fn to(start: f64, (alpha, rate, accel): (f64, f64, f64), delta: f64, rate_max: f64) -> Self {
        if delta == 0.0 && rate == 0.0 && accel == 0.0 {
            return Self::fixed(alpha);
        }
        let make = |t: f64| Self::quintic(start, (alpha, rate, accel), delta, t);
        let peak = |ramp: &Self| {
            (0..=256).map(|k| ramp.at(start + ramp.duration * f64::from(k) / 256.0).1.abs()).fold(0.0, f64::max)
        };
        // Grow the time until the peak rate is within the bound, then bisect.
        // (A start faster than the bound can only slow down from it.)
        let bound = rate_max.max(rate.abs()) * (1.0 + 1e-9);
        let fits = |t: f64| peak(&make(t)) <= bound;
        let first = (QUINTIC_PEAK * delta.abs() / rate_max).max(1e-6);
        let mut hi = first;
        while !fits(hi) {
            hi *= 1.5;
            if hi > GROWTH_MAX * first {
                // A start accelerating the way it must go can overshoot the
                // bound whatever the time: a longer ramp lets the start's
                // acceleration act longer. The quintic with the least peak,
                // over times from 1/64 to GROWTH_MAX of the first guess.
                let least = |t: f64| (peak(&make(t)), t);
                let best = (0..=96)
                    .map(|k| first / 64.0 * (64.0 * GROWTH_MAX).powf(f64::from(k) / 96.0))
                    .map(least)
                    .fold((f64::INFINITY, first), |b, c| if c.0 < b.0 { c } else { b });
                return make(best.1);
            }
        }
        let mut lo = hi / 1.5;
        if fits(lo) {
            lo = 0.0;
        }
        while hi - lo > 1e-3 * hi {
            let mid = 0.5 * (lo + hi);
            if fits(mid) { hi = mid } else { lo = mid }
        }
        make(hi)
    }

    /// The quintic from (α, α̇, α̈) at `start` to rest at α + `delta` in `t` s.
    fn quintic(start: f64, (alpha, rate, accel): (f64, f64, f64), delta: f64, t: f64) -> Self {
        // p(0) = α, p'(0) = v, p''(0) = a, p(T) = α + Δ, p'(T) = p''(T) = 0.
        let (v, a) = (rate, accel);
        let (t2, t3, t4, t5) = (t * t, t * t * t, t.powi(4), t.powi(5));
        let c3 = (20.0 * delta - 12.0 * v * t - 3.0 * a * t2) / (2.0 * t3);
        let c4 = (-30.0 * delta + 16.0 * v * t + 3.0 * a * t2) / (2.0 * t4);
        let c5 = (12.0 * delta - 6.0 * v * t - a * t2) / (2.0 * t5);
        Self { start, duration: t, coefficients: [alpha, v, 0.5 * a, c3, c4, c5] }
    }

    /// (α, α̇, α̈) at time `t` (s).
    #[must_use]
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let c = &self.coefficients;
        if self.duration == 0.0 {
            return (c[0], 0.0, 0.0);
        }
        let tau = (t - self.start).clamp(0.0, self.duration);
        let alpha = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
        if t >= self.start + self.duration {
            return (alpha, 0.0, 0.0);
        }
        let rate = c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
        let accel = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
        (alpha, rate, accel)
    }

    /// Whether the angle is still moving at `t`.
    #[must_use]
    pub fn moving_at(&self, t: f64) -> bool {
        self.duration > 0.0 && t < self.start + self.duration
    }
}

/// The moves (rad, signed) that spread agents at angles `alphas` evenly
/// over the circle, keeping their cyclic order, the largest move as small
/// as it can be (see the module docs); by index of `alphas`.
#[must_use]
pub fn even_layout(alphas: &[f64]) -> Vec<f64> {
    let m = alphas.len();
    if m == 0 {
        return Vec::new();
    }
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| wrap_angle(alphas[a]).total_cmp(&wrap_angle(alphas[b])).then(a.cmp(&b)));
    let spacing = TAU / m as f64;
    // Deviations from the even layout, on the circle; the offset is the
    // middle of the smallest arc holding them all (the complement of the
    // widest gap between them), which makes the largest move smallest.
    let mut deviation: Vec<f64> =
        order.iter().enumerate().map(|(k, &i)| (alphas[i] - spacing * k as f64).rem_euclid(TAU)).collect();
    deviation.sort_by(f64::total_cmp);
    let (mut widest, mut after) = (TAU - deviation[m - 1] + deviation[0], deviation[0]);
    for k in 1..m {
        let gap = deviation[k] - deviation[k - 1];
        if gap > widest {
            (widest, after) = (gap, deviation[k]);
        }
    }
    let offset = after + 0.5 * (TAU - widest);
    let mut moves = vec![0.0; m];
    for (k, &i) in order.iter().enumerate() {
        moves[i] = wrap_angle(offset + spacing * k as f64 - alphas[i]);
    }
    moves
}

/// The angle in the middle of the widest gap between `alphas` (rad): where
/// a newcomer to a held ring goes. An empty ring gives 0.
#[must_use]
pub fn widest_gap_middle(alphas: &[f64]) -> f64 {
    let mut sorted: Vec<f64> = alphas.iter().map(|&a| wrap_angle(a)).collect();
    sorted.sort_by(f64::total_cmp);
    match sorted.len() {
        0 => 0.0,
        1 => wrap_angle(sorted[0] + std::f64::consts::PI),
        n => {
            let (mut best, mut at) = (f64::NEG_INFINITY, 0.0);
            for k in 0..n {
                let (a, b) = (sorted[k], if k + 1 < n { sorted[k + 1] } else { sorted[0] + TAU });
                if b - a > best {
                    best = b - a;
                    at = wrap_angle(a + 0.5 * (b - a));
                }
            }
            at
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A slot still respacing (moving and accelerating) that must move on
    /// the same way: a quintic within the bound may not exist, but the ramp
    /// is finite, starts from the state and ends at rest at its target.
    #[test]
    fn a_ramp_from_a_slot_accelerating_its_way_is_finite() {
        let rate_max = 5f64.to_radians();
        let state = (2.631652511759566, -0.045854855578235536, -0.012358046184205333);
        let ramp = AngleRamp::to(6.0, state, -0.43964615677419516, rate_max);
        assert!(ramp.duration.is_finite() && ramp.coefficients.iter().all(|c| c.is_finite()), "{ramp:?}");
        let (a0, v0, c0) = ramp.at(6.0);
        assert!((a0 - state.0).abs() < 1e-15 && (v0 - state.1).abs() < 1e-15 && (c0 - state.2).abs() < 1e-15);
        let end = ramp.at(6.0 + ramp.duration);
        assert!((end.0 - (state.0 - 0.43964615677419516)).abs() < 1e-9 && end.1 == 0.0);
        let peak = (0..=1000).map(|k| ramp.at(6.0 + ramp.duration * f64::from(k) / 1000.0).1.abs()).fold(0.0, f64::max);
        assert!(peak < 2.0 * rate_max, "peak {peak} rad/s against {rate_max}");
    }

    #[test]
    fn a_ramp_is_smooth_its_derivatives_are_derivatives_and_it_keeps_its_rate() {
        let rate_max = 3f64.to_radians();
        for (state, delta) in [((0.3, 0.0, 0.0), 0.45), ((-1.0, 0.02, -0.001), -0.6), ((2.0, -0.05, 0.0), 0.1)] {
            let ramp = AngleRamp::to(10.0, state, delta, rate_max);
            // Continuous with the state it starts from, at rest at its end.
            let (a0, v0, c0) = ramp.at(10.0);
            assert!((a0 - state.0).abs() < 1e-15 && (v0 - state.1).abs() < 1e-15 && (c0 - state.2).abs() < 1e-15);
            let end = ramp.at(10.0 + ramp.duration);
            assert!((end.0 - (state.0 + delta)).abs() < 1e-12 && end.1 == 0.0 && end.2 == 0.0);
            let h = 1e-5;
            let mut peak: f64 = 0.0;
            for k in 1..200 {
                let t = 10.0 + ramp.duration * f64::from(k) / 200.0;
                let (_, v, c) = ramp.at(t);
                let dv = (ramp.at(t + h).0 - ramp.at(t - h).0) / (2.0 * h);
                let dc = (ramp.at(t + h).1 - ramp.at(t - h).1) / (2.0 * h);
                assert!((dv - v).abs() < 1e-8 && (dc - c).abs() < 1e-7, "at {t}: {v} vs {dv}, {c} vs {dc}");
                peak = peak.max(v.abs());
            }
            if state.1 == 0.0 {
                assert!((peak - rate_max).abs() < 1e-3 * rate_max, "peak rate {peak} against {rate_max}");
            }
            // Just past the end, at the end; before the start, at the start.
            assert_eq!(ramp.at(1e9).0, end.0);
            assert!(ramp.moving_at(10.5) && !ramp.moving_at(10.0 + ramp.duration + 1e-9));
        }
        assert_eq!(AngleRamp::fixed(0.7).at(5.0), (0.7, 0.0, 0.0));
        // Restarted mid-ramp, again and again: never above the bound.
        let mut ramp = AngleRamp::to(0.0, (0.0, 0.0, 0.0), 0.6, rate_max);
        let mut t = 0.0;
        for (k, delta) in [-0.4, 0.5, 0.05, -0.7, 0.3].iter().enumerate() {
            t += 0.7 + 1.3 * k as f64;
            ramp = AngleRamp::to(t, ramp.at(t), *delta, rate_max);
            let peak =
                (0..=1000).map(|j| ramp.at(t + ramp.duration * f64::from(j) / 1000.0).1.abs()).fold(0.0, f64::max);
            assert!(peak <= rate_max * 1.001, "restart {k}: peak {peak} against {rate_max}");
        }
    }

    #[test]
    fn after_one_failure_the_ring_spreads_evenly_moving_each_slot_at_most_half_a_spacing() {
        for n in [3usize, 5, 7, 12, 40] {
            for failed in [0, n / 2, n - 1] {
                let start = 0.37;
                let alphas: Vec<f64> =
                    (0..n).filter(|&k| k != failed).map(|k| wrap_angle(start + TAU * k as f64 / n as f64)).collect();
                let moves = even_layout(&alphas);
                let m = alphas.len();
                let spacing = TAU / m as f64;
                let mut after: Vec<(f64, f64)> =
                    alphas.iter().zip(&moves).map(|(a, d)| (wrap_angle(a + d), *a)).collect();
                assert!(moves.iter().all(|d| d.abs() <= 0.5 * spacing + 1e-12), "n = {n}: moves {moves:?}");
                after.sort_by(|a, b| a.0.total_cmp(&b.0));
                for k in 0..m {
                    let gap = wrap_angle(after[(k + 1) % m].0 - after[k].0).rem_euclid(TAU);
                    let gap = if m == 1 { TAU } else { gap };
                    assert!((gap - spacing).abs() < 1e-9, "n = {n}, failed {failed}: gap {gap} against {spacing}");
                }
                // The cyclic order is kept: sorted by new angle, the old ones are in cyclic order too.
                let old: Vec<f64> = after.iter().map(|p| p.1).collect();
                let turns: f64 = (0..m).map(|k| wrap_angle(old[(k + 1) % m] - old[k]).rem_euclid(TAU)).sum();
                assert!((turns - TAU).abs() < 1e-9 || m == 1, "n = {n}: order changed");
            }
        }
        assert!(even_layout(&[]).is_empty());
        // Bunched: the smallest largest move is 2π/3 − 0.1 (114.3°).
        let moves = even_layout(&[0.0, 0.1, 0.2]);
        let largest = moves.iter().map(|d| d.abs()).fold(0.0, f64::max);
        assert!((largest - (TAU / 3.0 - 0.1)).abs() < 1e-9, "{moves:?}");
        assert!((widest_gap_middle(&[0.0, 1.0, 2.0]) - wrap_angle(2.0 + 0.5 * (TAU - 2.0))).abs() < 1e-12);
    }
}
