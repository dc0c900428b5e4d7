//! Instructions per step, for `valgrind --tool=callgrind`: builds one
//! N = 1,000 plant like the criterion benches' (past its transient), then
//! steps it in `measure_*` only, so that
//!
//! ```text
//! valgrind --tool=callgrind --toggle-collect='*measure_*' BENCH MODE
//! ```
//!
//! (BENCH: the executable `cargo bench --no-run` prints for
//! `benches/instructions.rs`, in cargo's build folder)
//!
//! counts the steps alone, the same to the instruction from run to run.
//! MODE: `step` (the default physics plant, 50 steps), `safe` (with the
//! safety filter), `friction` (μ = 0.8), `differential` (μ = 0.8 and a
//! 0.3 m track), `kinematic` (the kinematic plant, 500 steps). Without a
//! MODE (as `cargo bench` runs it) it says so and does nothing.

mod common;

use common::leaders;
use std::f64::consts::{PI, TAU};
use vigil::formation::{AgentState, Law, Limits, Slot};
use vigil::geometry::Vec2;
use vigil::rng::Rng;
use vigil::sim::KinematicPlant;
use vigil::sim::physics::{AgentBody, DriveKind, NoSlip, PhysicsPlant};
use vigil::surveillance::Sensor;
use vigil::world::validate::SAFETY_DEFAULTS;

const N: usize = 1_000;

/// N slots on rings 1.5 m apart and agents near them (`benches/physics.rs`'s).
fn layout(n: usize) -> Vec<(Slot, AgentState)> {
    let start = leaders().at(0.0);
    let mut rng = Rng::new(1);
    let mut out = Vec::with_capacity(n);
    let mut ring = 0;
    while out.len() < n {
        let d = 5.0 + 1.5 * f64::from(ring);
        let count = ((TAU * d / 1.5) as usize).min(n - out.len());
        for k in 0..count {
            let slot = Slot::new(d, TAU * k as f64 / count as f64);
            let p = start.first.position
                + slot.offset(start.frame_angle())
                + Vec2::new(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
            out.push((slot, AgentState::new(p.x, p.y, PI / 2.0, 1.5)));
        }
        ring += 1;
    }
    out
}

fn physics(safe: bool, no_slip: NoSlip, drive: DriveKind) -> PhysicsPlant {
    let limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.5, speed_max: 3.0 };
    let mut b = PhysicsPlant::builder(leaders(), Law::default(), limits)
        .body(AgentBody { radius: 0.25, mass: 1.0, drive, ..AgentBody::default() })
        .no_slip(no_slip)
        .ccd(true)
        .sensor(Sensor::new(90f64.to_radians(), 2.0, 8.0, std::f64::consts::FRAC_PI_2).unwrap())
        .target(leaders().path, 0.0)
        .dt(0.01);
    for (slot, state) in layout(N) {
        b = b.agent(slot, state);
    }
    if safe {
        b = b.safety(SAFETY_DEFAULTS);
    }
    let mut plant = b.build().unwrap();
    for _ in 0..200 {
        plant.step();
    }
    plant
}

/// `benches/controller.rs`'s ring of N agents.
fn kinematic() -> KinematicPlant {
    let start = leaders().at(0.0);
    let mut rng = Rng::new(1);
    let limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.5, speed_max: 3.0 };
    let mut plant = KinematicPlant::new(leaders(), Law::default(), limits);
    for i in 0..N {
        let slot = Slot::new(5.0 + (i / 64) as f64, 2.0 * PI * (i % 64) as f64 / 64.0);
        let p = start.first.position
            + slot.offset(start.frame_angle())
            + Vec2::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
        plant.add_agent(slot, AgentState::new(p.x, p.y, PI / 2.0, 1.5));
    }
    for _ in 0..500 {
        plant.step(0.01);
    }
    plant
}

#[inline(never)]
fn measure_physics(plant: &mut PhysicsPlant, steps: usize) {
    for _ in 0..steps {
        plant.step();
    }
}

#[inline(never)]
fn measure_kinematic(plant: &mut KinematicPlant, steps: usize) {
    for _ in 0..steps {
        plant.step(0.01);
    }
}

fn main() {
    let mode = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let friction = NoSlip::Friction { mu: 0.8 };
    let differential = DriveKind::Differential { track: 0.3 };
    let end = match mode.as_deref() {
        Some("step") => Some(physics(false, NoSlip::Ideal, DriveKind::Unicycle)),
        Some("safe") => Some(physics(true, NoSlip::Ideal, DriveKind::Unicycle)),
        Some("friction") => Some(physics(false, friction, DriveKind::Unicycle)),
        Some("differential") => Some(physics(false, friction, differential)),
        Some("kinematic") => {
            let mut plant = kinematic();
            measure_kinematic(&mut plant, 500);
            println!("agent 0 after: {:?}", plant.agent(0));
            None
        }
        _ => {
            println!(
                "instructions: give a MODE (step, safe, friction, differential, kinematic) and run under callgrind"
            );
            None
        }
    };
    if let Some(mut plant) = end {
        measure_physics(&mut plant, 50);
        println!("agent 0 after: {:?}", plant.agent(0));
    }
}
