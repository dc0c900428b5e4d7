//! The shared filter on its own, against synthetic targets and detections:
//! consistency (NEES within its χ² band), exact fusion of late detections,
//! and the covariance through a blind gap.

use nalgebra::{SMatrix, SVector};
use vigil::geometry::{Vec2, unit};
use vigil::rng::Rng;
use vigil::tracking::{
    ConstantTurn, ConstantVelocity, Detection, DetectionModel, ModelKind, MotionModel, Prior, PriorSigma, TargetFilter,
    Tracker, TrackerConfig,
};

const DT: f64 = 0.05;

/// χ² quantile of k degrees of freedom at the standard normal quantile z
/// (Wilson–Hilferty; within 0.1 % of the exact value for k ≥ 100).
fn chi_square(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// A sample of N(0, Q).
fn sample<const N: usize>(q: &SMatrix<f64, N, N>, rng: &mut Rng) -> SVector<f64, N> {
    // Q may be singular in its position–heading corner for tiny τ: a
    // little jitter keeps the Cholesky factor defined, far below any σ.
    let l = (q + SMatrix::<f64, N, N>::identity() * 1e-18).cholesky().expect("Q is a covariance").l();
    l * SVector::<f64, N>::from_fn(|_, _| rng.normal())
}

/// Three agents 5 m around the target, turning slowly round it, each
/// looking at it: the detections of one instant.
fn detections(target: Vec2, step: u64, model: &DetectionModel, rng: &mut Rng) -> Vec<Detection> {
    (0..3)
        .filter_map(|j| {
            let bearing = 2.1 * j as f64 + 0.01 * step as f64;
            let from = target + 5.0 * unit(bearing) + Vec2::new(0.3 * rng.normal(), 0.3 * rng.normal());
            let heading = (bearing + std::f64::consts::PI + 0.2).sin_cos();
            model.detect(from, heading, target, rng)
        })
        .collect()
}

const SENSING: DetectionModel = DetectionModel { range_sigma: 0.1, bearing_sigma: 0.02, drop: 0.1 };

/// Truth and detections from the model's own SDE; returns the mean NEES
/// over `runs` runs at each of `times`, and its dimension.
fn mean_nees(kind: ModelKind, runs: usize, steps: u64, times: &[u64]) -> (f64, usize) {
    let (q, turn) = (0.1, 0.05);
    let sigma = PriorSigma { position: 0.5, heading: 0.1, speed: 0.2, turn_rate: 0.02 };
    let ct = ConstantTurn { process_noise: q, turn_noise: turn };
    let cv = ConstantVelocity { process_noise: q };
    let mut rng = Rng::new(11);
    let (mut sum, mut count, mut dim) = (0.0, 0, 0);
    for _ in 0..runs {
        // The truth starts as the prior says, the filter one draw off it.
        let truth_start = (Vec2::new(0.0, 0.0), 0.3, 1.5, 0.05);
        let prior = Prior {
            position: truth_start.0 + sigma.position * Vec2::new(rng.normal(), rng.normal()),
            heading: truth_start.1 + sigma.heading * rng.normal(),
            speed: truth_start.2 + sigma.speed * rng.normal(),
            turn_rate: truth_start.3 + sigma.turn_rate * rng.normal(),
            sigma,
        };
        let mut filter = TargetFilter::new(kind, q, turn, &prior);
        let (mut x_ct, _) = ct.state_of_unicycle(truth_start.0, truth_start.1, truth_start.2, truth_start.3);
        let (mut x_cv, _) = cv.state_of_unicycle(truth_start.0, truth_start.1, truth_start.2, truth_start.3);
        for step in 0..=steps {
            if step > 0 {
                filter.predict(DT);
                match kind {
                    ModelKind::ConstantTurn => {
                        let noise = sample(&ct.process_noise(&x_ct, DT), &mut rng);
                        x_ct = ct.propagate(&x_ct, DT).0 + noise;
                    }
                    ModelKind::ConstantVelocity => {
                        let noise = sample(&cv.process_noise(&x_cv, DT), &mut rng);
                        x_cv = cv.propagate(&x_cv, DT).0 + noise;
                    }
                }
            }
            let target = match kind {
                ModelKind::ConstantTurn => Vec2::new(x_ct[0], x_ct[1]),
                ModelKind::ConstantVelocity => Vec2::new(x_cv[0], x_cv[1]),
            };
            for d in detections(target, step, &SENSING, &mut rng) {
                assert!(filter.update(&d, &SENSING));
            }
            if times.contains(&step) {
                let (n, k) = match kind {
                    ModelKind::ConstantTurn => filter.nees(target, x_ct[2], x_ct[3], x_ct[4]).unwrap(),
                    ModelKind::ConstantVelocity => {
                        let v = Vec2::new(x_cv[2], x_cv[3]);
                        filter.nees(target, v.y.atan2(v.x), v.norm(), 0.0).unwrap()
                    }
                };
                sum += n;
                count += 1;
                dim = k;
            }
        }
    }
    (sum / count as f64, dim)
}

/// The mean NEES over `runs` runs is χ²(runs·n)/runs; averaging over
/// several times of a run as well narrows its spread (the samples are
/// positively correlated), so the single-time band is a conservative test.
fn assert_consistent(kind: ModelKind) {
    let runs = 50;
    let (mean, n) = mean_nees(kind, runs, 600, &[100, 200, 300, 400, 500, 600]);
    let k = (runs * n) as f64;
    let (lo, hi) = (chi_square(k, -1.96) / runs as f64, chi_square(k, 1.96) / runs as f64);
    eprintln!("{kind:?}: mean NEES {mean:.3} in [{lo:.3}, {hi:.3}]");
    assert_eq!(n, kind.dimension());
    assert!((lo..=hi).contains(&mean), "{kind:?}: mean NEES {mean:.3} outside the 95 % band [{lo:.3}, {hi:.3}]");
}

#[test]
fn constant_velocity_filter_is_consistent() {
    assert_consistent(ModelKind::ConstantVelocity);
}

#[test]
fn constant_turn_filter_is_consistent() {
    assert_consistent(ModelKind::ConstantTurn);
}

#[test]
fn chi_square_quantiles_are_right() {
    // Tables: χ²₀.₀₂₅(200) = 162.728, χ²₀.₉₇₅(200) = 241.058.
    assert!((chi_square(200.0, -1.96) - 162.728).abs() < 0.2);
    assert!((chi_square(200.0, 1.96) - 241.058).abs() < 0.2);
}

fn prior() -> Prior {
    Prior {
        position: Vec2::new(0.2, -0.1),
        heading: 0.35,
        speed: 1.3,
        turn_rate: 0.02,
        sigma: PriorSigma { position: 0.5, heading: 0.1, speed: 0.2, turn_rate: 0.02 },
    }
}

/// A circling target's position at `step`.
fn circling(step: u64) -> Vec2 {
    let t = step as f64 * DT;
    Vec2::new(10.0 * (0.1 * t).sin(), 10.0 * (1.0 - (0.1 * t).cos()))
}

#[test]
fn late_detections_give_the_estimate_of_a_filter_fed_on_time_and_predicted() {
    for kind in [ModelKind::ConstantTurn, ModelKind::ConstantVelocity] {
        for latency in [1, 7, 40] {
            let filter = TargetFilter::new(kind, 0.5, 0.1, &prior());
            let config = |latency_steps| TrackerConfig { detection: SENSING, latency_steps, dt: DT };
            let mut late = Tracker::new(config(latency), filter.clone());
            let mut on_time = Tracker::new(config(0), filter.clone());
            let mut rng = Rng::new(5);
            let mut history: Vec<Vec<Detection>> = Vec::new();
            let mut on_time_estimates = Vec::new();
            for step in 0..300u64 {
                // A blind stretch in the middle: nothing taken.
                let taken = if (120..160).contains(&step) {
                    Vec::new()
                } else {
                    detections(circling(step), step, &SENSING, &mut rng)
                };
                for d in &taken {
                    late.take(step, *d);
                    on_time.take(step, *d);
                }
                history.push(taken);
                on_time_estimates.push(on_time.advance(step).clone());
                let estimate = late.advance(step).clone();
                // The same filter fed on time, k steps behind, predicted k steps of dt.
                let behind = step.saturating_sub(latency);
                let mut expected =
                    if step >= latency { on_time_estimates[behind as usize].clone() } else { filter.clone() };
                let ahead = step - if step >= latency { behind } else { 0 };
                for _ in 0..ahead {
                    expected.predict(DT);
                }
                assert_eq!(estimate, expected, "{kind:?}, latency {latency}, step {step}");
                // And a filter that re-runs the whole history from the prior.
                if step % 37 == 0 && step >= latency {
                    let mut replay = filter.clone();
                    for (j, taken) in history.iter().enumerate().take(behind as usize + 1) {
                        if j > 0 {
                            replay.predict(DT);
                        }
                        for d in taken {
                            replay.update(d, &SENSING);
                        }
                    }
                    for _ in 0..latency {
                        replay.predict(DT);
                    }
                    assert_eq!(estimate, replay, "{kind:?}, latency {latency}, step {step}: replay");
                }
            }
            assert_eq!(late.in_flight(), history.iter().rev().take(latency as usize).map(Vec::len).sum::<usize>());
        }
    }
}

#[test]
fn a_blind_gap_grows_the_position_variance_and_a_detection_shrinks_it() {
    for kind in [ModelKind::ConstantTurn, ModelKind::ConstantVelocity] {
        let mut filter = TargetFilter::new(kind, 0.5, 0.1, &prior());
        let mut rng = Rng::new(8);
        for step in 0..200 {
            if step > 0 {
                filter.predict(DT);
            }
            for d in detections(circling(step), step, &SENSING, &mut rng) {
                filter.update(&d, &SENSING);
            }
        }
        let variance = |f: &TargetFilter| f.position_covariance().trace();
        let mut last = variance(&filter);
        let settled = last;
        for step in 200..300 {
            filter.predict(DT);
            let now = variance(&filter);
            assert!(now > last, "{kind:?}: step {step}: position variance {now} after {last}");
            last = now;
        }
        assert!(last > 10.0 * settled, "{kind:?}: 5 s blind grew the variance only from {settled} to {last}");
        // The first detection after the gap.
        let det = loop {
            if let Some(d) = detections(circling(300), 300, &SENSING, &mut rng).first().copied() {
                break d;
            }
        };
        filter.predict(DT);
        let before = variance(&filter);
        assert!(filter.update(&det, &SENSING));
        assert!(variance(&filter) < 0.5 * before, "{kind:?}: one detection left {} of {before}", variance(&filter));
    }
}
