//! Footprint membership: parry shapes and the plant's per-step test against
//! a direct point-in-annular-sector computation, at random poses and on
//! the edges.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use vigil::formation::{AgentState, Law, Leaders, Limits, Path, Slot, UnicycleTrack};
use vigil::geometry::{Vec2, unit, wrap_angle};
use vigil::rng::Rng;
use vigil::sim::physics::{EDGE_TOLERANCE, ParrySector, PhysicsPlant, sensor_pose};
use vigil::surveillance::Sensor;

/// The sector by its definition: range and bearing from the axis, with atan2.
fn direct(spec: &Sensor, agent: Vec2, heading: f64, point: Vec2) -> bool {
    let d = point - agent;
    let r = d.norm();
    if r < spec.range_min - EDGE_TOLERANCE || r > spec.range_max + EDGE_TOLERANCE {
        return false;
    }
    let bearing = wrap_angle(d.y.atan2(d.x) - heading - spec.axis_rad).abs();
    spec.fov_rad >= TAU || r == 0.0 || bearing <= 0.5 * spec.fov_rad + EDGE_TOLERANCE / r
}

fn specs() -> [Sensor; 5] {
    [
        Sensor::new(90f64.to_radians(), 2.0, 8.0, std::f64::consts::FRAC_PI_2).unwrap(),
        Sensor::new(200f64.to_radians(), 1.0, 5.0, 30f64.to_radians()).unwrap(),
        Sensor::new(TAU, 0.5, 3.0, std::f64::consts::FRAC_PI_2).unwrap(),
        Sensor::new(60f64.to_radians(), 0.0, 10.0, -FRAC_PI_2 / 2.0).unwrap(),
        Sensor::new(PI, 0.0, 4.0, std::f64::consts::FRAC_PI_2).unwrap(),
    ]
}

/// Points on the sector's boundary (in the sensor frame: range, bearing),
/// and the same points pushed 1 µm outwards.
fn edge_points(spec: &Sensor, rng: &mut Rng) -> Vec<((f64, f64), (f64, f64))> {
    let half = 0.5 * spec.fov_rad;
    let push = 1e-6;
    let mut points = Vec::new();
    for _ in 0..1000 {
        let a = rng.uniform(-half, half);
        points.push(((spec.range_max, a), (spec.range_max + push, a)));
        if spec.range_min > 0.0 {
            points.push(((spec.range_min, a), (spec.range_min - push, a)));
        }
        if spec.fov_rad < TAU {
            let r = rng.uniform(spec.range_min.max(0.1), spec.range_max);
            let side = if rng.unit() < 0.5 { -1.0 } else { 1.0 };
            // Across the radial edge: a bearing push of push/r.
            points.push(((r, side * half), (r, side * (half + push / r))));
        }
    }
    if spec.fov_rad < TAU {
        // Corners, pushed out radially.
        for (r, out) in [(spec.range_min, -push), (spec.range_max, push)] {
            for side in [-1.0, 1.0] {
                if r > 0.0 {
                    points.push(((r, side * half), (r + out, side * half)));
                }
            }
        }
    }
    points
}

#[test]
fn parry_and_analytic_footprints_agree_with_the_direct_test() {
    let mut rng = Rng::new(5);
    let mut checked = 0;
    for spec in specs() {
        let parry = ParrySector::new(&spec);
        let mut check = |agent: Vec2, heading: f64, point: Vec2, expect: Option<bool>| {
            let want = direct(&spec, agent, heading, point);
            if let Some(e) = expect {
                assert_eq!(want, e, "{spec:?}: direct test at {point:?}");
            }
            let pose = sensor_pose(&spec, agent, heading);
            let through_parry = parry.contains(&pose, rapier2d_f64::math::Vector::new(point.x, point.y));
            assert_eq!(through_parry, want, "{spec:?}: parry at agent {agent:?} θ {heading} point {point:?}");
            assert_eq!(spec.contains(agent, heading, point), want, "{spec:?}: analytic at {point:?}");
            checked += 1;
        };
        let mut inside = 0;
        for _ in 0..12_000 {
            let agent = Vec2::new(rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0));
            let heading = rng.uniform(-PI, PI);
            let point = agent + rng.uniform(0.0, 1.2 * spec.range_max) * unit(rng.uniform(-PI, PI));
            inside += usize::from(direct(&spec, agent, heading, point));
            check(agent, heading, point, None);
        }
        assert!(inside > 500, "{spec:?}: only {inside} random points inside");
        for ((r, a), (r_out, a_out)) in edge_points(&spec, &mut rng) {
            let agent = Vec2::new(rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0));
            let heading = rng.uniform(-PI, PI);
            let axis = heading + spec.axis_rad;
            check(agent, heading, agent + r * unit(axis + a), Some(true));
            check(agent, heading, agent + r_out * unit(axis + a_out), Some(false));
        }
    }
    println!("{checked} poses checked");
    assert!(checked >= 60_000);
}

#[test]
fn the_plant_reports_what_the_direct_test_sees() {
    let spec = Sensor::new(90f64.to_radians(), 2.0, 8.0, std::f64::consts::FRAC_PI_2).unwrap();
    let track = UnicycleTrack::new(Vec2::zeros(), 0.0, 1.5, 0.05, &[]);
    let leaders = Leaders { path: Path::Unicycle(track.clone()), b1: 1.0, phase: 0.0, spin: 0.1 };
    let mut rng = Rng::new(9);
    let mut builder =
        PhysicsPlant::builder(leaders, Law::default(), Limits::NONE).sensor(spec).target(Path::Unicycle(track), 0.3);
    for k in 0..20 {
        let state = AgentState::new(rng.uniform(-15.0, 15.0), rng.uniform(-15.0, 15.0), rng.uniform(-PI, PI), 1.5);
        builder = builder.agent(Slot::new(5.0, f64::from(k) * TAU / 20.0), state);
    }
    let mut plant = builder.build().unwrap();
    let (mut seen, mut checked) = (0, 0);
    for _ in 0..600 {
        plant.step();
        let target = plant.target_state().unwrap().position;
        for i in 0..plant.len() {
            let z = plant.agent(i);
            assert_eq!(plant.sees_target(i), direct(&spec, z.position(), z.heading, target));
            seen += usize::from(plant.sees_target(i));
            checked += 1;
        }
    }
    println!("{checked} agent-steps, target seen in {seen}");
    assert!(checked >= 10_000 && seen > 100);
}
