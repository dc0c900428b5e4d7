//! The law in closed loop on the exact kinematic plant (eq. 1, RK4).

mod common;

use std::f64::consts::{FRAC_PI_3, PI};
use vigil::formation::{AgentState, Gains, Law, Leaders, Limits, Path, Slot, formation_error};
use vigil::geometry::{Vec2, unit};
use vigil::rng::Rng;
use vigil::sim::KinematicPlant;

/// Solution of ë + (λ+γ)ė + λγe = 0 from (e₀, ė₀).
fn error_ode(lambda: f64, gamma: f64, e0: f64, de0: f64, t: f64) -> f64 {
    if (gamma - lambda).abs() < 1e-12 {
        (e0 + (de0 + lambda * e0) * t) * (-lambda * t).exp()
    } else {
        let c1 = (gamma * e0 + de0) / (gamma - lambda);
        c1 * (-lambda * t).exp() + (e0 - c1) * (-gamma * t).exp()
    }
}

fn hexagon_slots(distance: f64) -> Vec<Slot> {
    (0..6).map(|k| Slot::new(distance, f64::from(k) * FRAC_PI_3)).collect()
}

fn moving_leaders() -> Leaders {
    Leaders { path: Path::Line { start: Vec2::zeros(), velocity: Vec2::new(1.0, 0.5) }, b1: 2.0, phase: 0.3, spin: 0.0 }
}

/// Distance error (m) and angle error (rad) of every agent now.
fn errors(plant: &KinematicPlant) -> Vec<(f64, f64)> {
    let leaders = plant.leader_state();
    (0..plant.len())
        .map(|i| {
            let e = formation_error(&plant.slots()[i], &plant.agent(i), &leaders).unwrap();
            (e.distance, e.angle)
        })
        .collect()
}

#[test]
fn unsaturated_errors_follow_the_linear_error_dynamics() {
    let gains = Gains { lambda_distance: 1.0, lambda_angle: 0.8, gamma_distance: 2.0, gamma_angle: 1.5 };
    let leaders = Leaders {
        path: Path::Circle { center: Vec2::zeros(), radius: 30.0, speed: 2.0, phase: 0.0 },
        b1: 1.5,
        phase: 0.0,
        spin: 0.05,
    };
    let mut plant = KinematicPlant::new(leaders.clone(), Law::new(gains), Limits::NONE);
    let slots = [Slot::new(5.0, 1.0), Slot::new(6.0, -2.0), Slot::new(4.0, 2.5)];
    let start = leaders.at(0.0);
    for (k, slot) in slots.iter().enumerate() {
        // Near the slot, moving roughly with it: the transient stays regular.
        let offset = (slot.distance + 0.6) * unit(start.frame_angle() + slot.alpha + 0.15 * (k as f64 - 1.0) + 0.1);
        let p = start.first.position + offset;
        plant.add_agent(*slot, AgentState::new(p.x, p.y, PI / 2.0 + 0.2, 2.3));
    }
    let initial: Vec<_> =
        (0..plant.len()).map(|i| formation_error(&plant.slots()[i], &plant.agent(i), &start).unwrap()).collect();
    let dt = 0.001;
    let mut worst_l: f64 = 0.0;
    let mut worst_th: f64 = 0.0;
    for step in 1..=10_000 {
        plant.step(dt);
        let t = f64::from(step) * dt;
        let leaders_now = plant.leader_state();
        for (i, e0) in initial.iter().enumerate() {
            assert_eq!(plant.commands()[i].case, vigil::formation::LawCase::Regular);
            let e = formation_error(&plant.slots()[i], &plant.agent(i), &leaders_now).unwrap();
            let want_l = error_ode(gains.lambda_distance, gains.gamma_distance, e0.distance_sq, e0.distance_sq_rate, t);
            let want_th = error_ode(gains.lambda_angle, gains.gamma_angle, e0.angle, e0.angle_rate, t);
            worst_l = worst_l.max((e.distance_sq - want_l).abs() / e0.distance_sq.abs());
            worst_th = worst_th.max((e.angle - want_th).abs() / e0.angle.abs());
        }
    }
    println!("largest deviation from the error ODE, relative to e(0): e_l {worst_l:.2e}, e_θ {worst_th:.2e}");
    assert!(worst_l < 1e-3, "e_l left the error ODE by {worst_l} of its initial value");
    assert!(worst_th < 1e-3, "e_θ left the error ODE by {worst_th} of its initial value");
}

/// Runs a hexagon from scattered poses; returns the first time after which
/// every agent stayed within 1 % of dᵢ and 0.5°, and the final speeds.
fn run_hexagon(seed: u64, speed: f64, limits: Limits, duration: f64) -> (Option<f64>, Vec<f64>) {
    let mut rng = Rng::new(seed);
    let distance = 4.0;
    let mut plant = KinematicPlant::new(moving_leaders(), Law::default(), limits);
    for slot in hexagon_slots(distance) {
        let state = AgentState::new(rng.uniform(-20.0, 20.0), rng.uniform(-20.0, 20.0), rng.uniform(-PI, PI), speed);
        plant.add_agent(slot, state);
    }
    let dt = 0.01;
    let steps = (duration / dt).round() as usize;
    let mut settled_since = None;
    for step in 1..=steps {
        plant.step(dt);
        let ok = errors(&plant).iter().all(|&(d, a)| d.abs() < 0.01 * distance && a.abs() < 0.5_f64.to_radians());
        match (ok, settled_since) {
            (true, None) => settled_since = Some(step as f64 * dt),
            (false, Some(_)) => settled_since = None,
            _ => {}
        }
    }
    let speeds = (0..plant.len()).map(|i| plant.agent(i).speed).collect();
    (settled_since, speeds)
}

#[test]
fn fig2_hexagon_forms_from_scattered_moving_agents() {
    for seed in 1..=5 {
        let (settled, speeds) = run_hexagon(seed, 1.0, Limits::NONE, 40.0);
        let settled = settled.unwrap_or_else(|| panic!("seed {seed}: hexagon never settled"));
        println!("seed {seed}: within 1 % and 0.5° from t = {settled:.2} s to the end");
        assert!(settled <= 20.0, "seed {seed}: settled only at {settled} s");
        assert!(speeds.iter().all(|&v| v > 0.0));
    }
}

#[test]
fn agents_starting_at_rest_converge_driving_forwards() {
    let limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: f64::NEG_INFINITY, speed_max: 3.0 };
    let mut latest: f64 = 0.0;
    for seed in 100..160 {
        for (name, limits) in [("unlimited", Limits::NONE), ("limited", limits)] {
            let (settled, speeds) = run_hexagon(seed, 0.0, limits, 60.0);
            let settled = settled.unwrap_or_else(|| panic!("seed {seed} ({name}): never settled from rest"));
            latest = latest.max(settled);
            assert!(speeds.iter().all(|&v| v > 0.5), "seed {seed} ({name}): final speeds {speeds:?}");
        }
    }
    println!("120 runs from rest: all settled, the slowest at t = {latest:.2} s");
}

#[test]
fn a_seventh_agent_leaves_the_others_commands_bit_identical() {
    let hexagon = || {
        let mut rng = Rng::new(3);
        let mut plant = KinematicPlant::new(moving_leaders(), Law::default(), Limits::NONE);
        for slot in hexagon_slots(4.0) {
            let (x, y) = (rng.uniform(-9.0, 9.0), rng.uniform(-9.0, 9.0));
            plant.add_agent(slot, AgentState::new(x, y, rng.uniform(-PI, PI), 1.0));
        }
        plant
    };
    let (mut six, mut seven) = (hexagon(), hexagon());
    seven.add_agent(Slot::new(7.0, 0.5), AgentState::new(-3.0, 2.0, 1.0, 0.5));
    for _ in 0..3000 {
        six.step(0.01);
        seven.step(0.01);
        for i in 0..6 {
            let (a, b) = (six.commands()[i], seven.commands()[i]);
            assert_eq!(a.turn_rate.to_bits(), b.turn_rate.to_bits());
            assert_eq!(a.accel.to_bits(), b.accel.to_bits());
            assert_eq!(six.agent(i), seven.agent(i));
        }
    }
}
