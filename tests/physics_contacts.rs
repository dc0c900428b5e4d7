//! Contacts, proximity, metrics and determinism of the physics plant.

use std::f64::consts::{FRAC_PI_3, PI};
use vigil::formation::{AgentState, Controls, Law, Leaders, Limits, Path, Slot, UnicycleTrack};
use vigil::geometry::Vec2;
use vigil::rng::Rng;
use vigil::sim::physics::{AgentBody, NoSlip, Obstacle, PhysicsPlant};
use vigil::sim::{KinematicPlant, KinematicProbe, MetricsRecorder};
use vigil::surveillance::Sensor;

fn line_leaders() -> Leaders {
    Leaders { path: Path::Line { start: Vec2::zeros(), velocity: Vec2::new(1.0, 0.5) }, b1: 2.0, phase: 0.0, spin: 0.0 }
}

#[test]
fn head_on_agents_register_a_contact() {
    let mut plant = PhysicsPlant::builder(line_leaders(), Law::default(), Limits::NONE)
        .agent(Slot::new(4.0, 0.0), AgentState::new(-3.0, 0.0, 0.0, 2.0))
        .agent(Slot::new(4.0, PI), AgentState::new(3.0, 0.0, PI, 2.0))
        .build()
        .unwrap();
    let mut recorder = MetricsRecorder::new(plant.dt(), 0.0);
    let controls = [Controls::default(); 2];
    for _ in 0..300 {
        plant.step_with_controls(&controls);
        plant.record(&mut recorder);
    }
    let summary = recorder.summary();
    println!(
        "contacts {}, min separation {:?} m, near pairs {}",
        summary.contacts, summary.min_separation, summary.near_pairs
    );
    assert!(summary.contacts >= 1);
    assert!(summary.min_separation.unwrap() <= 0.0);
    assert_eq!(summary.near_pairs, 1);
    assert_eq!(summary.coverage, None);
}

#[test]
fn an_agent_driven_into_a_wall_stops_at_it() {
    let mut plant = PhysicsPlant::builder(line_leaders(), Law::default(), Limits::NONE)
        .no_slip(NoSlip::Friction { mu: 0.8 })
        .obstacle(Obstacle::Box { center: Vec2::new(3.0, 0.0), half_extents: Vec2::new(0.5, 3.0), angle: 0.3 })
        .obstacle(Obstacle::Circle { center: Vec2::new(-20.0, 0.0), radius: 1.0 })
        .agent(Slot::new(4.0, 0.0), AgentState::new(0.0, 0.0, 0.0, 2.0))
        .build()
        .unwrap();
    for _ in 0..200 {
        plant.step_with_controls(&[Controls { turn_rate: 0.0, accel: 1.0 }]);
    }
    // The wall's face nearest the agent is at x ≈ 2.5 (turned by 0.3 rad).
    assert!(plant.agent(0).x < 2.6, "went through the wall to x = {}", plant.agent(0).x);
    assert!(plant.contacts_total() >= 1);
}

/// Ten agents ringing a turning target under realistic limits, recorded.
fn ring_run() -> (Vec<u64>, vigil::sim::Summary) {
    let track = UnicycleTrack::new(
        Vec2::zeros(),
        0.0,
        1.2,
        0.05,
        &[vigil::formation::Maneuver { at: 8.0, speed: 1.0, turn_rate: -0.08 }],
    );
    let leaders = Leaders { path: Path::Unicycle(track.clone()), b1: 1.0, phase: 0.0, spin: 0.07 };
    let limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.3, speed_max: 3.0 };
    let mut builder = PhysicsPlant::builder(leaders, Law::default(), limits)
        .body(AgentBody { turn_accel_max: 20.0, ..AgentBody::default() })
        .no_slip(NoSlip::Friction { mu: 0.8 })
        .sensor(Sensor::new(90f64.to_radians(), 2.0, 8.0, std::f64::consts::FRAC_PI_2).unwrap())
        .target(Path::Unicycle(track), 0.3);
    let mut rng = Rng::new(4);
    for k in 0..10 {
        let state = AgentState::new(rng.uniform(-12.0, 12.0), rng.uniform(-12.0, 12.0), rng.uniform(-PI, PI), 1.0);
        builder = builder.agent(Slot::new(5.0, f64::from(k) * PI / 5.0), state);
    }
    let mut plant = builder.build().unwrap();
    let mut recorder = MetricsRecorder::new(plant.dt(), 15.0).with_trajectory(50);
    let mut bits = Vec::new();
    for _ in 0..2000 {
        plant.step();
        plant.record(&mut recorder);
        for i in 0..plant.len() {
            let z = plant.agent(i);
            bits.extend([z.x.to_bits(), z.y.to_bits(), z.heading.to_bits(), z.speed.to_bits()]);
        }
    }
    assert_eq!(recorder.trajectory().unwrap().len(), 40 * 11);
    (bits, recorder.summary())
}

#[test]
fn same_inputs_give_bit_identical_runs() {
    let (a, summary) = ring_run();
    let (b, again) = ring_run();
    assert!(a == b, "two runs of the same scene differ");
    let hash = a.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &x| (h ^ x).wrapping_mul(0x100_0000_01b3));
    println!("state hash {hash:016x}\n{}", serde_json::to_string_pretty(&summary).unwrap());
    assert_eq!(summary.coverage, again.coverage);
    assert!(summary.coverage.is_some() && summary.saturation > 0.0);
}

#[test]
fn the_kinematic_plant_feeds_the_same_recorder() {
    let mut rng = Rng::new(8);
    let mut plant = KinematicPlant::new(line_leaders(), Law::default(), Limits::NONE);
    for k in 0..6 {
        let state = AgentState::new(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0), rng.uniform(-PI, PI), 1.0);
        plant.add_agent(Slot::new(4.0, f64::from(k) * FRAC_PI_3), state);
    }
    let mut probe = KinematicProbe::new(0.25, 0.3);
    let mut recorder = MetricsRecorder::new(0.01, 20.0);
    for _ in 0..3000 {
        plant.step(0.01);
        probe.record(&plant, &mut recorder);
    }
    let s = recorder.summary();
    println!("{}", serde_json::to_string(&s).unwrap());
    let converged = s.converged_at_s.expect("the hexagon converges");
    assert!(converged < 20.0);
    assert!(s.distance_error_max.unwrap() < 0.04 && s.angle_error_max_deg.unwrap() < 0.5);
    assert_eq!((s.coverage, s.longest_gap_s, s.contacts, s.max_slip, s.reversed), (None, None, 0, 0.0, 0));
    // Hexagon d = 4: neighbours 4 m apart, surfaces 3.5 m, at the end.
    assert!(s.min_separation.unwrap() < 3.5 + 1e-3);
    assert_eq!(s.steps, 3000);
}

/// The kinematic plant resolves no contact, but counts overlaps as
/// contacts with the physics plant's definition (a pair that starts
/// touching): agents started at one point, and the hexagon of
/// obstacles.toml driving through its circle and wall.
#[test]
fn the_kinematic_plant_counts_overlaps_as_contacts() {
    // Three agents on one point: three pairs touching from the first step.
    let mut plant = KinematicPlant::new(line_leaders(), Law::default(), Limits::NONE);
    for k in 0..3 {
        plant.add_agent(Slot::new(4.0, f64::from(k) * 2.0), AgentState::new(0.0, 0.0, 0.0, 1.0));
    }
    let mut probe = KinematicProbe::new(0.25, 0.3);
    let mut recorder = MetricsRecorder::new(0.01, 0.0);
    plant.step(0.01);
    probe.record(&plant, &mut recorder);
    let s = recorder.summary();
    assert_eq!(s.contacts, 3);
    assert!(s.min_separation.unwrap() < -0.4);
    // obstacles.toml: the hexagon runs through a circle and a wall; on the
    // kinematic plant the agents pass through, each crossing one contact.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/obstacles.toml");
    let scenario = vigil::world::load(&path).unwrap();
    let summary = vigil::sim::run::run(
        &scenario,
        vigil::sim::PlantKind::Kinematic,
        &mut vigil::sim::run::NoObserver,
        &mut |_| true,
    )
    .unwrap();
    println!("obstacles.toml, kinematic: {} contacts, min separation {:?}", summary.contacts, summary.min_separation);
    assert!(summary.contacts >= 2, "{} contacts", summary.contacts);
}
