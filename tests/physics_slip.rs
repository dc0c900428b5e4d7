//! The lateral no-slip constraint: ideal grip, Coulomb grip, and contacts.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, PI};
use vigil::formation::{AgentState, Controls, Law, Leaders, Limits, Path, Slot};
use vigil::geometry::Vec2;
use vigil::rng::Rng;
use vigil::sim::physics::{AgentBody, GRAVITY, NoSlip, PhysicsPlant, PhysicsPlantBuilder};

fn leaders() -> Leaders {
    Leaders { path: Path::Line { start: Vec2::zeros(), velocity: Vec2::new(1.0, 0.5) }, b1: 2.0, phase: 0.0, spin: 0.0 }
}

fn builder(no_slip: NoSlip) -> PhysicsPlantBuilder {
    PhysicsPlant::builder(leaders(), Law::default(), Limits::NONE)
        .body(AgentBody { radius: 0.25, mass: 2.0, ..AgentBody::default() })
        .no_slip(no_slip)
        .dt(0.01)
}

/// One agent at 2 m/s commanded to turn at 3 rad/s for 2 s; largest |slip|.
fn hard_turn(no_slip: NoSlip) -> f64 {
    let mut plant = builder(no_slip).agent(Slot::new(4.0, 0.0), AgentState::new(0.0, 0.0, 0.0, 2.0)).build().unwrap();
    let controls = [Controls { turn_rate: 3.0, accel: 0.0 }];
    let mut worst = 0.0_f64;
    for _ in 0..200 {
        plant.step_with_controls(&controls);
        worst = worst.max(plant.slip(0).abs());
    }
    worst
}

#[test]
fn friction_skids_on_a_turn_that_ideal_grip_holds() {
    // v·ω = 6 m/s² against μg = 0.98 m/s²: the tyre cannot hold the turn.
    let friction = hard_turn(NoSlip::Friction { mu: 0.1 });
    let ideal = hard_turn(NoSlip::Ideal);
    println!("2 m/s at 3 rad/s: max slip {friction:.3} m/s with μ = 0.1, {ideal:.1e} m/s ideal");
    assert!(friction > 0.1, "friction slip {friction}");
    assert!(ideal < 1e-9, "ideal slip {ideal}");
    // Within its grip the friction model rolls like the ideal one.
    let gentle = {
        let mut plant = builder(NoSlip::Friction { mu: 0.8 })
            .agent(Slot::new(4.0, 0.0), AgentState::new(0.0, 0.0, 0.0, 1.0))
            .build()
            .unwrap();
        let mut worst = 0.0_f64;
        for _ in 0..500 {
            plant.step_with_controls(&[Controls { turn_rate: 0.5, accel: 0.2 }]);
            worst = worst.max(plant.slip(0).abs());
            assert!(!plant.traction_limited(0));
        }
        worst
    };
    println!("1 m/s at 0.5 rad/s with μ = 0.8: max slip {gentle:.1e} m/s");
    // Rolling exactly: the step's displacement is (v₀h₀ + v₁h₁)·dt/2, the
    // rolling term itself, so what is left is round-off.
    assert!(gentle < 1e-9);
}

#[test]
fn ideal_grip_keeps_lateral_speed_at_round_off_in_closed_loop() {
    let mut rng = Rng::new(8);
    let mut b = builder(NoSlip::Ideal);
    for k in 0..6 {
        let state = AgentState::new(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0), rng.uniform(-PI, PI), 1.0);
        b = b.agent(Slot::new(4.0, f64::from(k) * FRAC_PI_3), state);
    }
    let mut plant = b.build().unwrap();
    let mut worst = 0.0_f64;
    for _ in 0..3000 {
        plant.step();
        for i in 0..plant.len() {
            worst = worst.max(plant.slip(i).abs());
        }
    }
    println!("Fig. 2, 30 s, ideal: max lateral speed {worst:.1e} m/s");
    assert!(worst < 1e-9);
}

/// Agent 0 rolls along x at 1 m/s; agent 1 hits its side at 3 m/s.
/// Returns (contacts, largest slip of agent 0, its slip at the end,
/// largest step of agent 0 over dt).
fn side_hit(no_slip: NoSlip) -> (u64, f64, f64, f64) {
    let mut plant = builder(no_slip)
        .agent(Slot::new(4.0, 0.0), AgentState::new(0.0, 0.0, 0.0, 1.0))
        .agent(Slot::new(4.0, 1.0), AgentState::new(0.6, -2.0, FRAC_PI_2, 3.0))
        .build()
        .unwrap();
    let controls = [Controls::default(); 2];
    let (mut worst_slip, mut worst_speed) = (0.0_f64, 0.0_f64);
    let mut last = plant.agent(0).position();
    for _ in 0..400 {
        plant.step_with_controls(&controls);
        let p = plant.agent(0).position();
        worst_speed = worst_speed.max((p - last).norm() / plant.dt());
        last = p;
        worst_slip = worst_slip.max(plant.slip(0).abs());
    }
    (plant.contacts_total(), worst_slip, plant.slip(0).abs(), worst_speed)
}

#[test]
fn a_side_hit_pushes_without_teleporting_and_grip_restores_rolling() {
    for (name, mode) in [("ideal", NoSlip::Ideal), ("μ = 0.8", NoSlip::Friction { mu: 0.8 })] {
        let (contacts, slip, final_slip, speed) = side_hit(mode);
        println!(
            "{name}: {contacts} contact(s), max slip {slip:.3} m/s, final slip {final_slip:.1e} m/s, fastest step {speed:.2} m/s"
        );
        assert!(contacts >= 1, "{name}: the hit was not registered");
        // Moved by velocities no faster than the bodies' (no jump).
        assert!(speed < 3.5, "{name}: moved {speed} m/s in one step");
        assert!(final_slip < 1e-9, "{name}: still sliding at {final_slip} m/s");
    }
    // With finite grip the hit makes it slide sideways, bounded by the
    // impulse it received, and the slide decays at most at μg.
    let (_, slip, _, _) = side_hit(NoSlip::Friction { mu: 0.8 });
    assert!(slip > 0.1 && slip < 3.0, "friction slip {slip}");
    let _ = GRAVITY;
}
