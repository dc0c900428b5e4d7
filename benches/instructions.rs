//! Instructions per step, for `valgrind --tool=callgrind`: builds one
//! N = 1,000 plant of the criterion benches' (`common`, past its transient), then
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
//! 0.3 m track), `kinematic` (the kinematic plant, 500 steps),
//! `kinematic_run` (swarm-1000 on the kinematic plant with its metrics'
//! per-agent pass and the recorder, 500 steps after 100). Without a
//! MODE (as `cargo bench` runs it) it says so and does nothing.

mod common;

use common::{kinematic_ring, past_transient, physics_builder};
use vigil::sim::KinematicPlant;
use vigil::sim::physics::{DriveKind, NoSlip, PhysicsPlant};
use vigil::world::validate::SAFETY_DEFAULTS;

const N: usize = 1_000;

fn physics(safe: bool, no_slip: NoSlip, drive: DriveKind) -> PhysicsPlant {
    let mut builder = physics_builder(N, no_slip, true, drive);
    if safe {
        builder = builder.safety(SAFETY_DEFAULTS);
    }
    past_transient(builder.build().unwrap())
}

#[inline(never)]
fn measure_physics(plant: &mut PhysicsPlant, steps: usize) {
    for _ in 0..steps {
        plant.step();
    }
}

#[inline(never)]
fn measure_kinematic_run(
    plant: &mut KinematicPlant,
    probe: &mut vigil::sim::KinematicProbe,
    recorder: &mut vigil::sim::MetricsRecorder,
    dt: f64,
    steps: usize,
) {
    for _ in 0..steps {
        plant.step(dt);
        probe.record(plant, recorder);
    }
}

#[inline(never)]
fn measure_kinematic(plant: &mut KinematicPlant, steps: usize) {
    for _ in 0..steps {
        plant.step(0.01);
    }
}

fn main() {
    // One thread: callgrind counts the thread that enters `measure_*`, so
    // the plants' shared passes must run on it (the count is the same work).
    rayon::ThreadPoolBuilder::new().num_threads(1).build_global().expect("the one pool");
    let mode = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let friction = NoSlip::Friction { mu: 0.8 };
    let differential = DriveKind::Differential { track: 0.3 };
    let end = match mode.as_deref() {
        Some("step") => Some(physics(false, NoSlip::Ideal, DriveKind::Unicycle)),
        Some("safe") => Some(physics(true, NoSlip::Ideal, DriveKind::Unicycle)),
        Some("friction") => Some(physics(false, friction, DriveKind::Unicycle)),
        Some("differential") => Some(physics(false, friction, differential)),
        Some("kinematic_run") => {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/swarm-1000.toml");
            let scenario = vigil::world::load(&path).expect("the shipped world");
            let (mut plant, mut probe) = vigil::sim::run::kinematic_plant(&scenario);
            let mut recorder = vigil::sim::run::recorder(&scenario);
            for _ in 0..100 {
                plant.step(scenario.dt);
                probe.record(&plant, &mut recorder);
            }
            measure_kinematic_run(&mut plant, &mut probe, &mut recorder, scenario.dt, 500);
            println!("agent 0 after: {:?}", plant.agent(0));
            None
        }
        Some("kinematic") => {
            let mut plant = kinematic_ring(N);
            measure_kinematic(&mut plant, 500);
            println!("agent 0 after: {:?}", plant.agent(0));
            None
        }
        _ => {
            println!(
                "instructions: give a MODE (step, safe, friction, differential, kinematic, kinematic_run) and run under callgrind"
            );
            None
        }
    };
    if let Some(mut plant) = end {
        measure_physics(&mut plant, 50);
        println!("agent 0 after: {:?}", plant.agent(0));
    }
}
