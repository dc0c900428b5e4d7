//! Navigation tasks (issue 25, item 1): `[navigation]` goals or a
//! `[scenario]`, seeded `[initial] jitter`, the go-to-goal law on both
//! plants, and the arrival metrics, checked against the positions of every
//! step.

use std::path::Path;

mod common;

use common::poses::Poses;
use vigil::sim::Summary;
use vigil::sim::run::{PlantKind, run};
use vigil::world::{Overrides, Scenario};

fn world(text: &str) -> Scenario {
    vigil::world::parse(text, "nav.toml", Overrides::default()).unwrap()
}

fn antipodal(agents: usize, radius: f64, dt: f64, extra: &str) -> String {
    format!(
        "[world]\nduration = 60.0\ndt = {dt}\nseed = 0\nrecord_every = 1\n\
         [agent]\nradius = 0.25\nspeed_max = 1.0\naccel_max = 2.0\nturn_rate_max_deg_s = 180.0\n\
         [scenario]\nkind = \"antipodal\"\nagents = {agents}\nradius = {radius}\n\
         [safety]\nfilter = \"cbf\"\nmargin = 0.2\n{extra}"
    )
}

fn record(s: &Scenario, plant: PlantKind) -> (Summary, Poses) {
    let mut poses = Poses::default();
    let summary = run(s, plant, &mut poses, &mut |_| true).unwrap();
    (summary, poses)
}

#[test]
fn the_symmetric_antipodal_swap_succeeds_with_the_margin_kept() {
    for (agents, radius) in [(8, 4.0), (16, 4.0)] {
        for dt in [0.01, 0.1] {
            let s = world(&antipodal(agents, radius, dt, ""));
            for plant in [PlantKind::Physics, PlantKind::Kinematic] {
                let (summary, _) = record(&s, plant);
                println!(
                    "antipodal N = {agents}, dt {dt}, {}: {} arrived, mean {:.1} s, max {:.1} s, efficiency {:.3}, \
                     closest {:.4} m, {} contacts, {} deadlocks broken",
                    plant.name(),
                    summary.arrived.unwrap(),
                    summary.arrival_time_mean.unwrap_or(f64::NAN),
                    summary.arrival_time_max.unwrap_or(f64::NAN),
                    summary.path_efficiency.unwrap_or(f64::NAN),
                    summary.min_separation.unwrap(),
                    summary.contacts,
                    summary.filter_deadlocks.unwrap()
                );
                assert_eq!(summary.success, Some(true), "N = {agents}, dt {dt}, {}", plant.name());
                assert_eq!(summary.contacts, 0);
                assert!(summary.min_separation.unwrap() >= 0.95 * 0.2);
            }
        }
    }
}

#[test]
fn arrival_metrics_are_what_the_positions_show() {
    let s = world(&antipodal(8, 4.0, 0.01, "[initial]\njitter = { position = 0.05, heading_deg = 3.0 }\n"));
    let n = s.navigation.as_ref().unwrap();
    let (goals, tolerance) = (n.goals.clone(), n.tolerance);
    let (summary, poses) = record(&s, PlantKind::Physics);
    let mut last_out = vec![0.0_f64; goals.len()];
    let mut path = vec![0.0_f64; goals.len()];
    for w in poses.0.windows(2) {
        let [(_, a), (t, b)] = w else { unreachable!() };
        for i in 0..goals.len() {
            path[i] += (b[i].0 - a[i].0).hypot(b[i].1 - a[i].1);
            if (b[i].0 - goals[i].x).hypot(b[i].1 - goals[i].y) > tolerance {
                last_out[i] = *t;
            }
        }
    }
    let dt = s.dt;
    let arrivals: Vec<f64> = last_out.iter().map(|t| t + dt).collect();
    let start = &poses.0[0].1;
    // Straight over driven, at most 1: an agent can stop within tolerance
    // having driven less than the straight line to the goal point.
    let efficiency: f64 = (0..goals.len())
        .map(|i| ((goals[i].x - start[i].0).hypot(goals[i].y - start[i].1) / path[i]).min(1.0))
        .sum::<f64>()
        / goals.len() as f64;
    let max = arrivals.iter().copied().fold(0.0, f64::max);
    let mean = arrivals.iter().sum::<f64>() / arrivals.len() as f64;
    assert_eq!(summary.success, Some(true));
    assert!((summary.arrival_time_max.unwrap() - max).abs() < 1e-9, "{:?} vs {max}", summary.arrival_time_max);
    assert!((summary.arrival_time_mean.unwrap() - mean).abs() < 1e-9);
    assert!((summary.path_efficiency.unwrap() - efficiency).abs() < 1e-9);
    // Every agent held at its goal once there: it never left it again.
    assert!(summary.converged_at_s.unwrap() <= max + 1e-9);
}

#[test]
fn jitter_moves_the_starts_by_the_seed() {
    let text = antipodal(8, 4.0, 0.01, "[initial]\njitter = { position = 0.05, heading_deg = 3.0 }\n");
    let starts = |seed: u64| {
        vigil::world::parse(&text, "nav.toml", Overrides { seed: Some(seed), duration: None }).unwrap().initial
    };
    let (a, b, c) = (starts(1), starts(1), starts(2));
    assert_eq!(a, b, "one seed, the same starts");
    assert_ne!(a, c, "two seeds, different starts");
    let exact = world(&antipodal(8, 4.0, 0.01, "")).initial;
    for (j, e) in a.iter().zip(&exact) {
        let moved = (j.x - e.x).hypot(j.y - e.y);
        assert!(moved > 0.0 && moved < 0.3, "moved {moved} m");
    }
    // The same bytes out, run twice with one seed.
    let s = vigil::world::parse(&text, "nav.toml", Overrides { seed: Some(3), duration: Some(5.0) }).unwrap();
    assert_eq!(
        record(&s, PlantKind::Physics).1.0.last().map(|p| p.1.clone()),
        record(&s, PlantKind::Physics).1.0.last().map(|p| p.1.clone())
    );
}

#[test]
fn explicit_goals_take_explicit_or_random_starts() {
    let base = "[world]\nduration = 30.0\ndt = 0.01\n[agent]\nspeed_max = 1.0\naccel_max = 2.0\n";
    let s = world(&format!(
        "{base}[navigation]\ngoals = [[5.0, 0.0], [0.0, 5.0]]\ntolerance = 0.2\n\
         [initial]\nposes = [{{ x = 0.0, y = 0.0 }}, {{ x = 2.0, y = 0.0, heading_deg = 90.0 }}]\n"
    ));
    assert_eq!(s.agent.limits.speed_min, 0.0, "a navigation task's agents may stop");
    let (summary, _) = record(&s, PlantKind::Kinematic);
    assert_eq!((summary.arrived, summary.success), (Some(2), Some(true)));
    let s = world(&format!(
        "{base}[navigation]\ngoals = [[5.0, 0.0], [0.0, 5.0], [3.0, 3.0]]\n[initial]\nregion = {{ x = [-5.0, -1.0], y = [-5.0, -1.0] }}\n"
    ));
    assert_eq!(s.initial.len(), 3);
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
}

#[test]
fn navigation_errors_are_located() {
    let base = "[world]\nduration = 30.0\ndt = 0.01\n";
    let formation = "[formation]\nleader = \"path\"\nslots = [{ d = 1.0, alpha_deg = 0.0 }]\npath = { kind = \"line\", start = [0.0, 0.0], velocity = [1.0, 0.0] }\n";
    let cases = [
        (
            format!(
                "{base}[navigation]\ngoals = [[1.0, 0.0], [2.0, 0.0]]\n[initial]\nposes = [{{ x = 0.0, y = 0.0 }}]\n"
            ),
            "initial.poses",
            "one pose per agent (2)",
        ),
        (format!("{base}{formation}[navigation]\ngoals = [[1.0, 0.0]]\n"), "navigation", "not both"),
        (
            format!("{base}[scenario]\nkind = \"spiral\"\nagents = 4\nradius = 3.0\n"),
            "scenario.kind",
            "\"antipodal\" or \"crossing\"",
        ),
        (
            format!(
                "{base}[scenario]\nkind = \"antipodal\"\nagents = 4\nradius = 3.0\n[navigation]\ntolerance = 0.0\n"
            ),
            "navigation.tolerance",
            "> 0",
        ),
        (format!("{base}[scenario]\nkind = \"antipodal\"\nagents = 40\nradius = 1.0\n"), "scenario.radius", "overlap"),
        (format!("{base}[scenario]\nkind = \"crossing\"\nagents = 4\nradius = 3.0\n"), "scenario.width", "missing key"),
        (format!("{base}[navigation]\ngoals = [[1.0, 0.0]]\n"), "initial", "goals need starts"),
        (format!("{base}{formation}[initial]\njitter = {{ position = 0.1 }}\n"), "initial.jitter", "navigation task"),
    ];
    for (text, key, message) in cases {
        let e = vigil::world::parse(&text, "nav.toml", Overrides::default()).unwrap_err();
        let shown = e.to_string();
        assert_eq!(e.key, key, "{shown}");
        assert!(shown.contains(message), "{shown}");
        assert!(e.line > 0, "not located: {shown}");
    }
}

#[test]
fn the_shipped_antipodal_world_keeps_its_word() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/antipodal-16.toml");
    let s = vigil::world::load(&path).unwrap();
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let summary = run(&s, plant, &mut vigil::sim::run::NoObserver, &mut |_| true).unwrap();
        let checked = vigil::report::summary::check_expectations(&summary, &s.expect);
        assert!(checked.iter().all(|c| c.met), "{}: {checked:?}", plant.name());
    }
}
