//! A controller of your own through Vigil's pipeline: a proportional
//! slot-follower drives a world's agents in place of the paper's law,
//! with the world's limits, timing, noise, safety filter and actuators,
//! and the run's files written as `vigil run --out` writes them.
//!
//! ```text
//! cargo run --release --example own_controller -- worlds/hexagon.toml OUT [--kinematic]
//! ```
//!
//! `python/tests/test_controller.py` drives the same world with the same
//! controller written in Python and compares trajectory.csv byte for byte.

use std::path::PathBuf;
use std::process::ExitCode;

use vigil::control::{Controller, TeamView};
use vigil::formation::Controls;
use vigil::sim::PlantKind;

/// Each agent steers at its slot point one second ahead and matches its
/// speed, closing the gap along its heading:
///
/// ```text
/// aim = (p* − p) + τ·v*        β = ∠aim − θ (wrapped)
/// ω = k_β·β                    u = k_v·(‖v*‖ + k_p·(p* − p)·h − v)
/// ```
struct Proportional;

const LOOKAHEAD_S: f64 = 1.0;
const TURN_GAIN: f64 = 2.0;
const SPEED_GAIN: f64 = 1.5;
const GAP_GAIN: f64 = 0.5;

impl Controller for Proportional {
    fn commands(&mut self, view: &TeamView<'_>, out: &mut [Controls]) {
        for (i, out) in out.iter_mut().enumerate() {
            let agent = &view.agents[i];
            let slot = view.slots[i].point(view.leaders);
            let (ex, ey) = (slot.position.x - agent.position.x, slot.position.y - agent.position.y);
            let (ax, ay) = (ex + LOOKAHEAD_S * slot.velocity.x, ey + LOOKAHEAD_S * slot.velocity.y);
            let heading = agent.heading();
            let turn = ay.atan2(ax) - heading;
            let bearing = turn.sin().atan2(turn.cos());
            let slot_speed = (slot.velocity.x * slot.velocity.x + slot.velocity.y * slot.velocity.y).sqrt();
            let along = ex * heading.cos() + ey * heading.sin();
            *out = Controls {
                turn_rate: TURN_GAIN * bearing,
                accel: SPEED_GAIN * (slot_speed + GAP_GAIN * along - agent.speed),
            };
        }
    }

    fn name(&self) -> &str {
        "proportional"
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kinematic = args.iter().any(|a| a == "--kinematic");
    let paths: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let [world, out] = paths[..] else {
        eprintln!("usage: own_controller WORLD OUT [--kinematic]");
        return ExitCode::from(2);
    };
    let scenario = match vigil::world::load(&PathBuf::from(world)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("own_controller: {e}");
            return ExitCode::from(2);
        }
    };
    let plant = if kinematic { PlantKind::Kinematic } else { PlantKind::Physics };
    match vigil::report::run_files::run_into(&PathBuf::from(out), &scenario, plant, Some(Box::new(Proportional))) {
        Ok((summary, _)) => {
            println!(
                "{}: {} agents by a proportional controller on the {} plant: settled distance error rms {:?} m, \
                 {} contacts",
                scenario.name,
                scenario.initial.len(),
                plant.name(),
                summary.distance_error_rms,
                summary.contacts
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("own_controller: {e}");
            ExitCode::FAILURE
        }
    }
}
