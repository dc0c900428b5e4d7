//! The clearance metrics cannot miss what happens: `max_penetration`
//! equals the deepest overlap read back from positions (within 5 mm, the
//! solver's contacts inside a step included), `min_clearance_obstacles`
//! and `min_clearance_target` are the closest surfaces from positions, and
//! `min_separation` is never positive in a run where two agents touched.

use std::f64::consts::PI;
use vigil::formation::{AgentState, Controls, Law, Leaders, Limits, Path, Slot};
use vigil::geometry::Vec2;
use vigil::sim::physics::{AgentBody, NoSlip, PhysicsPlant};
use vigil::sim::run::{Observer, PlantKind, run};
use vigil::sim::{MetricsRecorder, StepView, Summary};

fn leaders() -> Leaders {
    Leaders { path: Path::Line { start: Vec2::zeros(), velocity: Vec2::new(1.0, 0.0) }, b1: 2.0, phase: 0.0, spin: 0.0 }
}

/// Agent 0's surface gap to something, by `gap`, at every recorded step.
struct Gaps(fn(&StepView<'_>) -> f64, Vec<f64>);

impl Observer for Gaps {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), String> {
        self.1.push((self.0)(view));
        Ok(())
    }
}

/// `text`'s run on `plant` and the closest agent 0 came by `gap`, from
/// positions (the first row is t = 0, which the metrics do not see).
fn closest(text: &str, plant: PlantKind, gap: fn(&StepView<'_>) -> f64) -> (Summary, f64) {
    let scenario = vigil::world::parse(text, "world.toml", Default::default()).unwrap();
    let mut gaps = Gaps(gap, Vec::new());
    let summary = run(&scenario, plant, &mut gaps, &mut |_| true).unwrap();
    (summary, gaps.1[1..].iter().copied().fold(f64::INFINITY, f64::min))
}

/// Two agents driven head-on at dt 0.2 s, both grip modes: the metrics
/// against the overlap from positions at every step.
#[test]
fn two_agents_at_a_long_step_penetration_and_separation() {
    for no_slip in [NoSlip::Ideal, NoSlip::Friction { mu: 0.8 }] {
        let (radius, dt, speed) = (0.25, 0.2, 8.0);
        let limits = Limits { turn_rate_max: PI, accel_max: 10.0, speed_min: 0.0, speed_max: speed };
        let mut plant = PhysicsPlant::builder(leaders(), Law::default(), limits)
            .body(AgentBody { radius, ..AgentBody::default() })
            .no_slip(no_slip)
            .dt(dt)
            .agent(Slot::new(4.0, 0.0), AgentState::new(-8.0, -0.1, 0.0, speed))
            .agent(Slot::new(4.0, PI), AgentState::new(8.0, 0.1, PI, speed))
            .build()
            .unwrap();
        let mut recorder = MetricsRecorder::new(dt, 0.0);
        let mut deepest = 0.0_f64;
        for _ in 0..20 {
            plant.step_with_controls(&[Controls { turn_rate: 0.0, accel: 10.0 }; 2]);
            plant.record(&mut recorder);
            let gap = (plant.agent(0).position() - plant.agent(1).position()).norm() - 2.0 * radius;
            deepest = deepest.max(-gap);
        }
        let s = recorder.summary();
        println!(
            "{no_slip:?}: max_penetration {:.4} m, from positions {deepest:.4} m, min_separation {:?}, {} contact(s)",
            s.max_penetration, s.min_separation, s.contacts
        );
        assert!(s.contacts >= 1);
        assert!(s.min_separation.unwrap() <= 0.0, "touched, yet min_separation {:?}", s.min_separation);
        assert!((s.max_penetration - deepest).abs() <= 0.005, "{} against {deepest}", s.max_penetration);
        assert_eq!(s.min_clearance_obstacles, None);
        assert_eq!(s.min_clearance_target, None);
    }
}

/// The target (radius 0.3 m) drives past an agent at rest on both plants:
/// on the kinematic plant it passes through (bodies do not collide there),
/// on the physics plant the agent is moved out of its way; either way
/// `min_clearance_target` and `max_penetration` are what the positions show.
#[test]
fn the_target_against_an_agent() {
    let text = r#"
[world]
name = "target through an agent"
duration = 4.0
dt = 0.01
seed = 1
settle_time = 0.0
record_every = 1

[agent]
radius = 0.25
speed_min = 0.01
speed_max = 2.0
accel_max = 1e-6
turn_rate_max_deg_s = 1e-6

[target]
x = 0.0
y = -3.0
heading_deg = 90.0
speed = 2.0
radius = 0.3

[formation]
leader = "target"
b1 = 1.0
slots = [{ d = 5.0, alpha_deg = 0.0 }]

[initial]
poses = [{ x = 0.1, y = 0.0, heading_deg = 0.0, speed = 0.01 }]
"#;
    for plant in [PlantKind::Kinematic, PlantKind::Physics] {
        let (s, closest) = closest(text, plant, |view| {
            (view.target.unwrap().position - Vec2::new(view.x[0], view.y[0])).norm() - 0.25 - 0.3
        });
        println!(
            "{}: min_clearance_target {:?}, from positions {closest:.4} m; max_penetration {:.4} m",
            plant.name(),
            s.min_clearance_target,
            s.max_penetration
        );
        assert!((s.min_clearance_target.unwrap() - closest).abs() < 1e-9);
        assert!((s.max_penetration - (-closest).max(0.0)).abs() <= 0.005);
        if plant == PlantKind::Kinematic {
            assert!(closest < -0.4, "the target did not pass through the agent: {closest}");
        }
    }
}

/// An agent driven into a wall: `min_clearance_obstacles` is the closest
/// surfaces from positions, on both plants (the kinematic agent drives
/// through it).
#[test]
fn an_agent_against_a_wall() {
    let text = r#"
[world]
name = "into a wall"
duration = 6.0
dt = 0.01
seed = 1
settle_time = 0.0
record_every = 1

[agent]
radius = 0.25
speed_min = 0.0
speed_max = 2.0
accel_max = 3.0
turn_rate_max_deg_s = 180.0

[formation]
leader = "path"
b1 = 2.0
slots = [{ d = 2.0, alpha_deg = 0.0 }]

[formation.path]
kind = "line"
start = [0.0, 0.0]
velocity = [1.0, 0.0]

[initial]
poses = [{ x = 0.0, y = 0.0, heading_deg = 0.0, speed = 1.0 }]

[[obstacle]]
shape = "box"
center = [5.0, 0.0]
size = [0.2, 10.0]
"#;
    for plant in [PlantKind::Kinematic, PlantKind::Physics] {
        let (s, closest) = closest(text, plant, |view| {
            // The wall's face is at x = 4.9; its signed distance from the centre.
            let (qx, qy) = ((view.x[0] - 5.0).abs() - 0.1, view.y[0].abs() - 5.0);
            qx.max(0.0).hypot(qy.max(0.0)) + qx.max(qy).min(0.0) - 0.25
        });
        println!(
            "{}: min_clearance_obstacles {:?}, from positions {closest:.4} m; max_penetration {:.4} m",
            plant.name(),
            s.min_clearance_obstacles,
            s.max_penetration
        );
        assert!((s.min_clearance_obstacles.unwrap() - closest).abs() < 1e-9);
        assert!((s.max_penetration - (-closest).max(0.0)).abs() <= 0.005);
        assert_eq!(s.min_clearance_target, None);
    }
}
