//! Tracking in closed loop (`[tracking]`): the ring rides on the team's
//! estimate of the target, on both plants.

use std::path::Path;

use vigil::sim::run::{Observer, kinematic_plant, run};
use vigil::sim::{PlantKind, StepView, Summary};
use vigil::world::{self, Overrides, Scenario};

fn world_text(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name)).unwrap()
}

/// `name` without its `[expect]` and `[tracking]` tables, with `tracking`
/// as its `[tracking]` table (none if empty), run for `duration` s if given.
fn variant(name: &str, tracking: &str, duration: Option<f64>) -> Scenario {
    let text = world_text(name);
    let mut kept = String::new();
    let mut skipping = false;
    for line in text.lines() {
        if line.starts_with('[') {
            skipping = line == "[expect]" || line == "[tracking]";
        }
        if !skipping {
            kept.push_str(line);
            kept.push('\n');
        }
    }
    if !tracking.is_empty() {
        kept.push_str(&format!("\n[tracking]\n{tracking}\n"));
    }
    world::parse(&kept, name, Overrides { duration, ..Overrides::default() }).unwrap()
}

/// Every agent's position, and the estimate's, at every view.
#[derive(Default)]
struct Positions {
    times: Vec<f64>,
    agents: Vec<Vec<(f64, f64)>>,
    estimate: Vec<Option<(f64, f64, f64)>>,
    sees: Vec<Vec<bool>>,
}

impl Observer for Positions {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        self.times.push(v.time);
        self.agents.push(v.x.iter().zip(v.y).map(|(&x, &y)| (x, y)).collect());
        self.estimate.push(v.estimate.map(|e| (e.point.position.x, e.point.position.y, e.position_sigma())));
        self.sees.push(v.sees_target.map(<[bool]>::to_vec).unwrap_or_default());
        Ok(())
    }
}

fn positions(s: &Scenario, plant: PlantKind) -> (Positions, Summary) {
    let mut seen = Positions::default();
    let summary = run(s, plant, &mut seen, &mut |_| true).unwrap();
    (seen, summary)
}

const EXACT_SENSING: &str = "range_sigma = 0.0\nbearing_sigma_deg = 0.0\nlatency = 0.0\ndrop = 0.0\n\
     initial_sigma = { position = 0.0, heading_deg = 0.0, speed = 0.0, turn_rate_deg_s = 0.0 }";

/// Largest distance between the agents of two runs at views from `from` s.
fn largest_gap(a: &Positions, b: &Positions, from: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for (k, t) in a.times.iter().enumerate() {
        assert_eq!(*t, b.times[k]);
        if *t >= from {
            for (p, q) in a.agents[k].iter().zip(&b.agents[k]) {
                worst = worst.max((p.0 - q.0).hypot(p.1 - q.1));
            }
        }
    }
    worst
}

#[test]
fn exact_detections_reproduce_exact_knowledge() {
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let exact = variant("ring-paper.toml", "", None);
        let (truth, truth_summary) = positions(&exact, plant);
        // Known exactly from the start: the estimate never leaves the target.
        let tracked = variant("ring-paper.toml", EXACT_SENSING, None);
        let (seen, summary) = positions(&tracked, plant);
        let gap = largest_gap(&truth, &seen, 0.0);
        assert!(gap < 1e-6, "{plant:?}: agents {gap:e} m from the exact-knowledge run");
        assert_eq!(summary.coverage, truth_summary.coverage, "{plant:?}");
        assert_eq!(summary.coverage_settled, truth_summary.coverage_settled, "{plant:?}");
        assert!(summary.track_error_max.unwrap() < 1e-6, "{plant:?}: {:?}", summary.track_error_max);
        // Known to within 2 m at the start: the filter converges, and so do the agents.
        let offset = EXACT_SENSING.replace(
            "initial_sigma = { position = 0.0, heading_deg = 0.0, speed = 0.0, turn_rate_deg_s = 0.0 }",
            "initial_sigma = { position = 2.0, heading_deg = 20.0, speed = 0.5, turn_rate_deg_s = 2.0 }",
        );
        let (late, late_summary) = positions(&variant("ring-paper.toml", &offset, None), plant);
        let early = largest_gap(&truth, &late, 0.0);
        // Measured on the physics plant: 4e-4 m after 40 s, 3e-6 after 60,
        // 2e-8 after 80, 2e-10 after 100: an exponential, ×1/130 per 20 s.
        let settled = largest_gap(&truth, &late, 80.0);
        assert!(early > 0.1, "{plant:?}: a 2 m error at the start moved the agents only {early} m");
        assert!(settled < 1e-6, "{plant:?}: agents still {settled:e} m from the exact-knowledge run after 80 s");
        assert_eq!(late_summary.coverage_settled, truth_summary.coverage_settled, "{plant:?}");
        // A target that turns hard at 46.6 s for 3 s: only the detections
        // can tell the estimate (dead reckoning ends metres off).
        let turning = variant("ring-paper-tracked.toml", "", None);
        let (truth, truth_summary) = positions(&turning, plant);
        let (seen, summary) = positions(&variant("ring-paper-tracked.toml", EXACT_SENSING, None), plant);
        // The estimate's position stays exact through the turn; its speed and
        // turn rate are learnt from positions over the next steps, so the
        // law's feed-forward (VL1's velocity and acceleration) lags briefly:
        // measured, the agents move up to 0.32 m off the exact-knowledge
        // run, then converge back at the law's rate (2.7e-4 m after 80 s,
        // 2.0e-6 after 100 s).
        assert!(summary.track_error_max.unwrap() < 1e-6, "{plant:?}: {:?}", summary.track_error_max);
        assert!(largest_gap(&truth, &seen, 0.0) < 0.5, "{plant:?}");
        assert!(largest_gap(&truth, &seen, 110.0) < 1e-6, "{plant:?}: {:e}", largest_gap(&truth, &seen, 110.0));
        assert_eq!(summary.coverage_settled, truth_summary.coverage_settled, "{plant:?}");
    }
}

/// χ² quantile (Wilson–Hilferty), as in `tracking_filter.rs`.
fn chi_square(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

#[test]
fn the_closed_loop_filter_is_consistent() {
    // The sensing of ring-paper-tracked.toml round ring-paper's target,
    // which does not manoeuvre: a constant-turn track, exactly the model
    // with no process noise. With that model P must describe the error.
    // (A filter that expects noise the target does not have is
    // conservative: measured mean NEES 2.1 with q = 0.01 m/s², 1.9 with
    // q = 0.5; 4.91 with q = 0.)
    let tracking = "range_sigma = 0.1\nbearing_sigma_deg = 1.0\nlatency = 0.05\ndrop = 0.05\n\
                    model = \"constant_turn\"\nprocess_noise = 0.0\nturn_noise_deg_s2 = 0.0";
    let times = [40.0, 60.0, 80.0, 100.0, 120.0];
    let seeds = 24;
    let (mut sum, mut count) = (0.0, 0);
    for seed in 0..seeds {
        // Other seeds draw other detections (and priors) round the same start.
        let s = Scenario { seed, ..variant("ring-paper.toml", tracking, None) };
        let (mut plant, _) = kinematic_plant(&s);
        let track = s.target.as_ref().unwrap().path.clone();
        let mut next = 0;
        for _ in 0..vigil::sim::run::step_count(&s) {
            plant.step(s.dt);
            if next < times.len() && plant.time() >= times[next] - 1e-9 {
                let truth = track.at(plant.time());
                let speed = truth.velocity.norm();
                let turn = truth.turn_rate();
                let filter = plant.sensing().unwrap().tracker().estimate();
                let (nees, n) = filter.nees(truth.position, truth.heading, speed, turn).unwrap();
                assert_eq!(n, 5);
                sum += nees;
                count += 1;
                next += 1;
            }
        }
    }
    let mean = sum / count as f64;
    let k = (seeds * 5) as f64;
    let (lo, hi) = (chi_square(k, -1.96) / seeds as f64, chi_square(k, 1.96) / seeds as f64);
    eprintln!("closed-loop mean NEES {mean:.3} in [{lo:.3}, {hi:.3}] over {count} samples");
    assert!((lo..=hi).contains(&mean), "closed-loop mean NEES {mean:.3} outside the 95 % band [{lo:.3}, {hi:.3}]");
}

#[test]
fn the_paper_ring_tracks_far_better_than_the_naive_one() {
    let paper = positions(
        &variant("ring-paper-tracked.toml", &tracking_of("ring-paper-tracked.toml"), None),
        PlantKind::Physics,
    )
    .1;
    let naive = positions(
        &variant("ring-naive-tracked.toml", &tracking_of("ring-naive-tracked.toml"), None),
        PlantKind::Physics,
    )
    .1;
    let (p, n) = (paper.track_error_rms.unwrap(), naive.track_error_rms.unwrap());
    // Measured: 0.043 m against 80 m, a ratio of about 1,900.
    assert!(n > 100.0 * p, "naive ring's track error {n} m, N_I* ring's {p} m");
    assert_eq!(paper.track_lost_s, Some(0.0));
    assert!(naive.track_lost_s.unwrap() > 60.0, "{:?}", naive.track_lost_s);
}

/// The `[tracking]` table of a shipped world.
fn tracking_of(name: &str) -> String {
    let text = world_text(name);
    let body = text.split("[tracking]\n").nth(1).unwrap();
    body.lines().take_while(|l| !l.starts_with('[')).collect::<Vec<_>>().join("\n")
}

#[test]
fn tracked_runs_are_deterministic_and_seeded() {
    let s = variant("ring-paper-tracked.toml", &tracking_of("ring-paper-tracked.toml"), Some(20.0));
    let (a, _) = positions(&s, PlantKind::Physics);
    let (b, _) = positions(&s, PlantKind::Physics);
    assert_eq!(a.estimate, b.estimate);
    assert_eq!(a.agents, b.agents);
    // Another seed: other detections (the same initial poses, to isolate them).
    let other = Scenario { seed: s.seed + 1, ..s.clone() };
    let (c, _) = positions(&other, PlantKind::Physics);
    assert_ne!(a.estimate, c.estimate);
    // Every view carries the estimate, and its σ stays that of a seen target.
    assert!(a.estimate.iter().all(Option::is_some));
    let sigma_late = a.estimate.last().unwrap().unwrap().2;
    assert!(sigma_late < 0.2, "{sigma_late}");
}
