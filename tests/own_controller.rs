//! Controllers of the user's own (issue 27): a `Controller` sits at stage
//! 4 of the pipeline, on both plants. The built-in laws through the trait
//! give the built-in runs bit for bit — with period, latency, noise,
//! tracking, events, the safety filter and grip — and a controller's
//! commands reach the plant through the limits.

use std::path::Path;

use vigil::control::{Controller, GoalSeeking, PaperLaw, TeamView};
use vigil::formation::Controls;
use vigil::sim::StepView;
use vigil::sim::run::{Observer, PlantKind, goal_law, run, run_with};
use vigil::world::{Overrides, Scenario};

/// Every observed step's state, as bits.
#[derive(Default)]
struct Digest(Vec<u64>);

impl Observer for Digest {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        self.0.push(v.time.to_bits());
        for i in 0..v.x.len() {
            for value in [
                v.x[i],
                v.y[i],
                v.heading.angle(i),
                v.speed[i],
                v.turn_rate[i],
                v.accel[i],
                v.distance_error[i],
                v.angle_error[i],
            ] {
                self.0.push(value.to_bits());
            }
            self.0.push(u64::from(v.sees_target.is_some_and(|s| s[i])));
            self.0.push(u64::from(v.filtered.and_then(|f| f.get(i)).copied().unwrap_or(0)));
        }
        Ok(())
    }
}

fn world(name: &str, seconds: f64) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(format!("{name}.toml"));
    vigil::world::load_with(&path, Overrides { duration: Some(seconds), ..Overrides::default() }).unwrap()
}

fn digest(s: &Scenario, plant: PlantKind, controller: Option<Box<dyn Controller>>) -> (Vec<u64>, String) {
    let mut d = Digest::default();
    let summary = run_with(s, plant, controller, &mut d, &mut |_| true).unwrap();
    let mut metrics = vigil::report::summary::metrics_json(&summary);
    // The run's own speed is not a result.
    metrics.remove("wall_s");
    metrics.remove("agent_steps_per_s");
    (d.0, serde_json::Value::Object(metrics).to_string())
}

#[test]
fn the_built_in_laws_through_the_trait_give_the_built_in_runs_bit_for_bit() {
    for (name, seconds) in [
        ("hexagon", 6.0),
        ("ring-paper-real", 6.0),
        ("ring-paper-tracked", 6.0),
        ("ring-fault-respace", 62.0),
        ("obstacles-safe", 6.0),
        ("ring-ice", 6.0),
        ("antipodal-16", 6.0),
    ] {
        let s = world(name, seconds);
        for plant in [PlantKind::Physics, PlantKind::Kinematic] {
            let own: Box<dyn Controller> = match goal_law(&s) {
                Some(goal) => Box::new(GoalSeeking(goal)),
                None => Box::new(PaperLaw(s.law)),
            };
            let built_in = digest(&s, plant, None);
            let through = digest(&s, plant, Some(own));
            assert!(built_in.0.len() > 100, "{name}: something recorded");
            assert!(built_in == through, "{name} on {}: the trait's run differs from the built-in one", plant.name());
        }
    }
}

/// Drives every agent at a constant (ω, u).
struct Constant(Controls);

impl Controller for Constant {
    fn commands(&mut self, _view: &TeamView<'_>, out: &mut [Controls]) {
        out.fill(self.0);
    }
}

/// Records what the view held at the first tick.
#[derive(Default)]
struct FirstView {
    positions: Vec<(f64, f64)>,
    target: Option<(f64, f64)>,
    neighbours: Vec<Vec<usize>>,
}

struct Watch(std::sync::Arc<std::sync::Mutex<FirstView>>);

impl Controller for Watch {
    fn commands(&mut self, view: &TeamView<'_>, _out: &mut [Controls]) {
        let mut seen = self.0.lock().unwrap();
        if seen.positions.is_empty() {
            seen.positions = view.agents.iter().map(|a| (a.position.x, a.position.y)).collect();
            seen.target = view.target.map(|t| (t.position.x, t.position.y));
            seen.neighbours = (0..view.len()).map(|i| view.neighbours(i).collect()).collect();
        }
    }
}

#[test]
fn a_controllers_commands_drive_the_plant_through_the_limits() {
    // hexagon: ω_max 180°/s, u_max 3 m/s², V_max 3 m/s.
    let s = world("hexagon", 3.0);
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        // Read the commanded turn rate back from the recorded headings:
        // clamped to 180°/s = π rad/s, every agent turning left.
        let mut poses = common::poses::Poses::default();
        let controller = Box::new(Constant(Controls { turn_rate: 10.0, accel: 0.5 }));
        run_with(&s, plant, Some(controller), &mut poses, &mut |_| true).unwrap();
        let (t0, first) = &poses.0[poses.0.len() / 2];
        let (t1, second) = &poses.0[poses.0.len() / 2 + 1];
        for (a, b) in first.iter().zip(second) {
            let rate = vigil::geometry::wrap_angle(b.2 - a.2) / (t1 - t0);
            assert!((rate - std::f64::consts::PI).abs() < 1e-6, "{}: turn rate {rate} rad/s, not ω_max", plant.name());
        }
    }
}

#[test]
fn the_view_holds_the_team_the_target_and_neighbours_in_range() {
    let s = world("ring-paper", 0.5);
    let range = s.agent.sensor.unwrap().range_max;
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let seen = std::sync::Arc::new(std::sync::Mutex::new(FirstView::default()));
        run_with(&s, plant, Some(Box::new(Watch(seen.clone()))), &mut vigil::sim::run::NoObserver, &mut |_| true)
            .unwrap();
        let seen = seen.lock().unwrap();
        let truth: Vec<(f64, f64)> = s.initial.iter().map(|z| (z.x, z.y)).collect();
        assert_eq!(seen.positions, truth, "{}: the first view is the start", plant.name());
        let target = s.target.as_ref().unwrap().path.at(0.0).position;
        assert_eq!(seen.target, Some((target.x, target.y)), "{}: the target's truth", plant.name());
        for (i, near) in seen.neighbours.iter().enumerate() {
            let expected: Vec<usize> = (0..truth.len())
                .filter(|&j| j != i && (truth[j].0 - truth[i].0).hypot(truth[j].1 - truth[i].1) <= range)
                .collect();
            assert_eq!(near, &expected, "agent {i}");
        }
    }
}

#[test]
fn a_controller_is_called_once_per_tick() {
    // ring-paper-real: a 0.05 s period at dt 0.01.
    let s = world("ring-paper-real", 1.0);
    let calls = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    struct Count(std::sync::Arc<std::sync::atomic::AtomicUsize>);
    impl Controller for Count {
        fn commands(&mut self, _: &TeamView<'_>, _: &mut [Controls]) {
            self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
    }
    run(&s, PlantKind::Kinematic, &mut vigil::sim::run::NoObserver, &mut |_| true).unwrap();
    run_with(
        &s,
        PlantKind::Kinematic,
        Some(Box::new(Count(calls.clone()))),
        &mut vigil::sim::run::NoObserver,
        &mut |_| true,
    )
    .unwrap();
    let steps = (1.0 / s.dt).round() as usize;
    assert_eq!(calls.load(std::sync::atomic::Ordering::Relaxed), steps / s.control_period_steps as usize);
}

mod common;
