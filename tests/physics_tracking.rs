//! The physics plant against the exact kinematic plant on the paper's Fig. 2
//! scenario: ideal no-slip, no limits, no contact.
//!
//! What bounds the gap: Rapier integrates each of its K substeps of h = dt/K
//! as symplectic Euler (velocity, then position with the new velocity), so
//! under a step's constant force a body ends the step a·dt²/(2K) ahead of
//! the held-control solution (a: the step's acceleration). That is a time
//! shift of dt/(2K), not a drift, but the Fig. 2 transient is violent
//! (scattered agents turn at up to ~190 rad/s under an unlimited law), so
//! it shows: the measured gap is ≈ C·dt/K, first order in dt and in 1/K.
//! With Rapier's default K = 4 the gap at dt = 0.01 is 1.6–2.7 cm for these
//! seeds; K = 16 brings it under 1 cm.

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
/// with ideal no-slip, no limits, a step of `dt` and `substeps` substeps.
fn fig2_plants(seed: u64, dt: f64, substeps: usize) -> (KinematicPlant, PhysicsPlant) {
    let (leaders, agents) = fig2(seed);
    let mut kinematic = KinematicPlant::new(leaders.clone(), Law::default(), Limits::NONE);
    let body = AgentBody { radius: 0.25, mass: 1.0, turn_accel_max: f64::INFINITY, safety_distance: 0.3 };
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

/// Largest position gap (m) between the plants over 30 s at `dt` with `substeps`.
fn largest_gap(seed: u64, dt: f64, substeps: usize) -> f64 {
    let (mut kinematic, mut physics) = fig2_plants(seed, dt, substeps);
    let steps = (30.0 / dt).round() as usize;
    let mut worst = 0.0_f64;
    for _ in 0..steps {
        kinematic.step(dt);
        physics.step();
        assert!(physics.proximity().min_separation() > 0.0, "seed {seed}: agents touched");
        for i in 0..physics.len() {
            assert!(!physics.command(i).saturation.any() && !physics.actuator_saturation(i).any());
            worst = worst.max(kinematic.agent(i).position().metric_distance(&physics.agent(i).position()));
        }
    }
    assert_eq!(physics.contacts_total(), 0);
    worst
}

#[test]
fn physics_tracks_the_kinematic_plant_on_fig2() {
    for seed in SEEDS {
        let (k4, k16) = (largest_gap(seed, 0.01, 4), largest_gap(seed, 0.01, 16));
        println!("seed {seed}, dt = 0.01: largest gap over 30 s {k4:.2e} m (K = 4), {k16:.2e} m (K = 16)");
        assert!(k4 < 0.03, "seed {seed}: {k4} m with 4 substeps");
        assert!(k16 < 0.01, "seed {seed}: {k16} m with 16 substeps");
        // The substep lead a·dt²/(2K): the gap goes as 1/K.
        let ratio = k4 / k16;
        assert!((3.0..5.0).contains(&ratio), "seed {seed}: K 4 → 16 shrank the gap {ratio}×, expected ≈ 4×");
    }
}

#[test]
fn the_gap_is_first_order_in_dt() {
    for seed in SEEDS {
        let gaps: Vec<f64> = [0.01, 0.005, 0.0025].iter().map(|&dt| largest_gap(seed, dt, 4)).collect();
        for (w, dt) in gaps.windows(2).zip([0.01, 0.005]) {
            let order = (w[0] / w[1]).log2();
            println!("seed {seed}: dt {dt} → {}: gap {:.2e} → {:.2e} m, order {order:.2}", dt / 2.0, w[0], w[1]);
            assert!((0.8..1.4).contains(&order), "seed {seed}: order {order}");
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
    let (mut kinematic, mut physics) = fig2_plants(8, 0.01, 4);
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
