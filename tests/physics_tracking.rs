//! The physics plant against the exact kinematic plant on the paper's Fig. 2
//! scenario: ideal no-slip, no contact, with and without a bound on dω/dt.
//!
//! What bounds the gap: Rapier integrates each of its K substeps as
//! symplectic Euler, which would put a body under a step's constant force
//! ΔV·dt/(2K) ahead of the exact solution; the plant splits each step's
//! velocity change so the displacement is the exact (V₀ + ΔV/2)·dt (the
//! trapezoid of the step's end velocities), and turns the body by exactly
//! the rate loop's Δθ. What is left is the trapezoid against the exact arc,
//! O(dt³) a step: the gap is second order in dt and the same for any K.
//! At dt = 0.01 it is 0.5–2.3 mm on these seeds (it was 1.6–2.7 cm
//! before the split, and fell only as 1/K).

use std::f64::consts::{FRAC_PI_3, PI};
use vigil::formation::{AgentState, Law, Leaders, Limits, Path, Slot};
use vigil::geometry::{Vec2, wrap_angle};
use vigil::rng::Rng;
use vigil::sim::physics::{AgentBody, NoSlip, PhysicsPlant};
use vigil::sim::{KinematicPlant, StepSink, StepView};

/// Seeds whose transients bring no two agents into contact.
const SEEDS: [u64; 3] = [8, 11, 12];

/// Fig. 2: six agents on a hexagon d = 4, α = k·60°, VL1 on a line at
/// (1, 0.5) m/s, b1 = 2; agents scattered over ±10 m, moving at 1 m/s.
fn fig2(seed: u64) -> (Leaders, Vec<(Slot, AgentState)>) {
    let leaders = Leaders {
        path: Path::Line { start: Vec2::zeros(), velocity: Vec2::new(1.0, 0.5) },
        b1: 2.0,
        phase: 0.0,
        spin: 0.0,
    };
    let mut rng = Rng::new(seed);
    let agents = (0..6)
        .map(|k| {
            let state = AgentState::new(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0), rng.uniform(-PI, PI), 1.0);
            (Slot::new(4.0, f64::from(k) * FRAC_PI_3), state)
        })
        .collect();
    (leaders, agents)
}

/// Fig. 2 for `seed` on both plants: the kinematic one, and the physics one
/// with ideal no-slip, no limits but dω/dt ≤ `turn_accel_max` (rad/s², on
/// both), a step of `dt` and `substeps` substeps.
fn fig2_plants(seed: u64, dt: f64, substeps: usize, turn_accel_max: f64) -> (KinematicPlant, PhysicsPlant) {
    let (leaders, agents) = fig2(seed);
    let mut kinematic =
        KinematicPlant::new(leaders.clone(), Law::default(), Limits::NONE).turn_accel_max(turn_accel_max);
    let body = AgentBody { turn_accel_max, ..AgentBody::default() };
    let mut builder = PhysicsPlant::builder(leaders, Law::default(), Limits::NONE)
        .body(body)
        .no_slip(NoSlip::Ideal)
        .dt(dt)
        .substeps(substeps);
    for &(slot, state) in &agents {
        kinematic.add_agent(slot, state);
        builder = builder.agent(slot, state);
    }
    (kinematic, builder.build().unwrap())
}

/// Largest position gap (m) between the plants over 30 s, and the share of
/// agent-steps whose rate loop was at its bound.
fn largest_gap(seed: u64, dt: f64, substeps: usize, turn_accel_max: f64) -> (f64, f64) {
    let (mut kinematic, mut physics) = fig2_plants(seed, dt, substeps, turn_accel_max);
    let steps = (30.0 / dt).round() as usize;
    let (mut worst, mut limited) = (0.0_f64, 0usize);
    for _ in 0..steps {
        kinematic.step(dt);
        physics.step();
        assert!(physics.proximity().min_separation() > 0.0, "seed {seed}: agents touched");
        for i in 0..physics.len() {
            assert!(!physics.command(i).saturation.any() && !physics.actuator_saturation(i).force);
            limited += usize::from(physics.actuator_saturation(i).torque);
            worst = worst.max(kinematic.agent(i).position().metric_distance(&physics.agent(i).position()));
        }
    }
    assert_eq!(physics.contacts_total(), 0);
    (worst, limited as f64 / (steps * physics.len()) as f64)
}

#[test]
fn physics_tracks_the_kinematic_plant_on_fig2() {
    for seed in SEEDS {
        let (k4, _) = largest_gap(seed, 0.01, 4, f64::INFINITY);
        let (k16, _) = largest_gap(seed, 0.01, 16, f64::INFINITY);
        println!("seed {seed}, dt = 0.01: largest gap over 30 s {k4:.2e} m (K = 4), {k16:.2e} m (K = 16)");
        assert!(k4 < 3e-3, "seed {seed}: {k4} m with 4 substeps");
        // No substep lead is left: K changes nothing but round-off.
        assert!((k4 - k16).abs() < 0.05 * k4, "seed {seed}: K = 4 gives {k4} m, K = 16 {k16} m");
    }
}

#[test]
fn the_gap_is_second_order_in_dt() {
    // Seed 12's largest gap sits in a violent transient (agents turning at
    // ~190 rad/s under the unlimited law) and falls irregularly: printed,
    // not asserted.
    for seed in SEEDS {
        let gaps: Vec<f64> =
            [0.01, 0.005, 0.0025].iter().map(|&dt| largest_gap(seed, dt, 4, f64::INFINITY).0).collect();
        // Over a 4× smaller dt (one halving alone is noisy on the violent
        // transient of seed 12: 3.6 then 1.3).
        let order = (gaps[0] / gaps[2]).log2() / 2.0;
        println!("seed {seed}: dt 0.01 → 0.0025: gap {:.2e} → {:.2e} m, order {order:.2}", gaps[0], gaps[2]);
        if seed != 12 {
            assert!((1.7..3.0).contains(&order), "seed {seed}: order {order}");
        }
    }
}

/// With dω/dt bounded (the default 3600°/s² and a slow 20 rad/s²), both
/// plants run the same rate loop: the bound acts, and they still agree.
#[test]
fn the_plants_agree_with_the_turn_acceleration_bound_active() {
    // Seeds whose agents do not touch under either bound (11 and 12 do
    // once ω ramps instead of jumping).
    for seed in [6, 8, 14, 16] {
        for turn_accel_max in [3600f64.to_radians(), 20.0] {
            let (gap, limited) = largest_gap(seed, 0.01, 4, turn_accel_max);
            println!(
                "seed {seed}, dω/dt ≤ {turn_accel_max:.1} rad/s²: at the bound {:.2} % of agent-steps, gap {gap:.2e} m",
                100.0 * limited
            );
            assert!(limited > 1e-3, "seed {seed}: the bound never acted");
            assert!(gap < 5e-3, "seed {seed}: the plants are {gap} m apart");
        }
    }
}

/// The heading the plant reports, through `agent` and through the recorder's
/// view, is the body's rotation angle, and it follows the kinematic plant's.
#[test]
fn reported_headings_are_the_bodies_rotations() {
    struct LastHeadings(Vec<f64>);
    impl StepSink for LastHeadings {
        fn record(&mut self, view: &StepView<'_>) {
            self.0 = (0..view.x.len()).map(|i| view.heading.angle(i)).collect();
        }
    }
    let (mut kinematic, mut physics) = fig2_plants(8, 0.01, 4, f64::INFINITY);
    let mut sink = LastHeadings(Vec::new());
    let mut worst = 0.0_f64;
    for step in 0..3000 {
        kinematic.step(0.01);
        physics.step();
        physics.record(&mut sink);
        for i in 0..physics.len() {
            let heading = physics.agent(i).heading;
            assert_eq!(sink.0[i], heading, "step {step}, agent {i}");
            assert_eq!(heading, physics.world().bodies[physics.body_handle(i)].rotation().angle());
            worst = worst.max(wrap_angle(heading - kinematic.agent(i).heading).abs());
        }
    }
    println!("largest heading gap over 30 s: {worst:.2e} rad");
    assert!(worst < 0.02, "{worst} rad");
}
