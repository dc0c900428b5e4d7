//! A law that knows its grip (`[controller] grip = "aware"`, the default
//! with friction): on ice the ring converges and the tyres hold, read back
//! from positions at every step; the paper's law as is (`"unaware"`) skids
//! and never settles on the same world; both plants agree when the law
//! asks only for what the tyres give.

use std::f64::consts::{PI, TAU};
use std::path::Path;

mod common;

use common::poses::Poses;
use common::tyre::contact_free_changes;
use vigil::formation::grip::GRAVITY;
use vigil::sim::Summary;
use vigil::sim::run::{PlantKind, run};
use vigil::world::{GripMode, NoSlip, Scenario};

fn world(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name);
    let mut s = vigil::world::load(&path).unwrap();
    s.record_every = 1;
    s
}

fn record(s: &Scenario, plant: PlantKind) -> (Summary, Poses) {
    let mut poses = Poses::default();
    let summary = run(s, plant, &mut poses, &mut |_| true).unwrap();
    (summary, poses)
}

/// The largest acceleration (m/s²) read from positions, by second
/// differences of whole steps, and the least speed along the heading
/// (m/s, the chord over each step projected on the heading at its middle).
fn from_positions(poses: &Poses, dt: f64) -> (f64, f64) {
    let (mut accel, mut along) = (0.0_f64, f64::INFINITY);
    for w in poses.0.windows(3) {
        let [(_, a), (_, b), (_, c)] = w else { unreachable!() };
        for i in 0..a.len() {
            let (ax, ay) = ((c[i].0 - 2.0 * b[i].0 + a[i].0) / (dt * dt), (c[i].1 - 2.0 * b[i].1 + a[i].1) / (dt * dt));
            accel = accel.max(ax.hypot(ay));
            let mid = b[i].2 + 0.5 * (c[i].2 - b[i].2 + PI).rem_euclid(TAU) - 0.5 * PI;
            along = along.min(((c[i].0 - b[i].0) * mid.cos() + (c[i].1 - b[i].1) * mid.sin()) / dt);
        }
    }
    (accel, along)
}

#[test]
fn the_ice_ring_converges_and_its_tyres_hold() {
    let s = world("ring-ice.toml");
    let NoSlip::Friction { mu } = s.agent.no_slip else { panic!("ring-ice.toml is not a friction world") };
    assert_eq!(s.grip, GripMode::Aware, "aware is the default with friction");
    let (summary, poses) = record(&s, PlantKind::Physics);
    let (accel, along) = from_positions(&poses, s.dt);
    let converged = summary.converged_at_s.expect("the aware ring converges");
    println!(
        "ring-ice, aware: converged at {converged:.2} s, coverage_settled {:.4}, largest acceleration from positions \
         {:.4} μg, least speed along the heading {along:.3} m/s, max_slip {:.2e} m/s, {} contacts",
        summary.coverage_settled.unwrap(),
        accel / (mu * GRAVITY),
        summary.max_slip,
        summary.contacts
    );
    assert_eq!(summary.contacts, 0, "a contact's impulse is not the tyres'");
    assert!(accel <= 1.02 * mu * GRAVITY, "acceleration {accel} m/s² against μg {}", mu * GRAVITY);
    assert!(along > 0.0, "an agent drove backwards ({along} m/s) though its law never asks (speed_min > 0)");
    assert!(summary.max_slip < 0.01, "max_slip {}", summary.max_slip);
    assert_eq!(summary.reversed, 0);

    // The paper's law as is on the same world: it asks for 20 m/s² and
    // 720°/s, the tyres give a twentieth, and the ring never settles.
    let unaware = Scenario { grip: GripMode::Unaware, ..s.clone() };
    let (summary, poses) = record(&unaware, PlantKind::Physics);
    let (_, along) = from_positions(&poses, s.dt);
    println!(
        "ring-ice, unaware: converged {:?}, coverage_settled {:.4}, max_slip {:.2} m/s, least speed along the heading \
         {along:.2} m/s",
        summary.converged_at_s,
        summary.coverage_settled.unwrap(),
        summary.max_slip
    );
    assert!(summary.converged_at_s.is_none_or(|t| t > converged + 20.0));
    assert!(summary.max_slip > 0.3 && along < -0.1);
}

#[test]
fn on_skid_the_aware_law_keeps_its_grip_and_both_plants_agree() {
    let s = world("skid.toml");
    let (physics, _) = record(&s, PlantKind::Physics);
    let (kinematic, _) = record(&s, PlantKind::Kinematic);
    let unaware = Scenario { grip: GripMode::Unaware, ..s.clone() };
    let (skidding, _) = record(&unaware, PlantKind::Physics);
    let cov = |s: &Summary| s.coverage_settled.unwrap();
    println!(
        "skid: aware coverage_settled {:.4} (physics, max_slip {:.2e} m/s) and {:.4} (kinematic); unaware {:.4} \
         (max_slip {:.2} m/s)",
        cov(&physics),
        physics.max_slip,
        cov(&kinematic),
        cov(&skidding),
        skidding.max_slip
    );
    assert!(physics.max_slip < 0.01, "max_slip {}", physics.max_slip);
    assert!((cov(&physics) - cov(&kinematic)).abs() < 0.01);
    assert!(cov(&physics) > 0.95);
    // Without it the shared tyre budget starves the paper's law.
    assert!(skidding.max_slip > 0.5 && cov(&skidding) < cov(&physics) - 0.2);
}

#[test]
fn an_unaware_law_on_ice_is_warned_about_and_a_bad_mode_is_refused() {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/ring-ice.toml")).unwrap();
    let unaware = text.replace("gamma = [2.0, 2.0]", "gamma = [2.0, 2.0]\ngrip = \"unaware\"");
    let s = vigil::world::parse(&unaware, "ice.toml", Default::default()).unwrap();
    let warnings = s.warnings();
    assert!(warnings.iter().any(|w| w.contains("grip = \"unaware\"") && w.contains("μ·g")), "{warnings:?}");
    let aware = vigil::world::parse(&text, "ice.toml", Default::default()).unwrap();
    assert!(!aware.warnings().iter().any(|w| w.contains("grip")));
    let bad = text.replace("gamma = [2.0, 2.0]", "gamma = [2.0, 2.0]\ngrip = \"smart\"");
    let e = vigil::world::parse(&bad, "ice.toml", Default::default()).unwrap_err().to_string();
    assert!(e.contains("ice.toml:") && e.contains("controller.grip") && e.contains("\"aware\" or \"unaware\""), "{e}");
}

/// The unicycle's one patch carries force and yaw moment on one ellipse:
/// read back from each body's velocity and turn-rate changes over every
/// contact-free step of skid.toml, with the paper's law pushing the tyres
/// to their limit and with the law that knows its grip.
#[test]
fn the_unicycles_force_and_yaw_moment_share_one_ellipse() {
    for grip in [GripMode::Unaware, GripMode::Aware] {
        let s = Scenario { grip, ..world("skid.toml") };
        let NoSlip::Friction { mu } = s.agent.no_slip else { panic!("skid.toml is not a friction world") };
        let mut plant = vigil::sim::run::physics_plant(&s).unwrap();
        let (mass, inertia) = plant.mass_properties();
        let (force_max, moment_max) = (mu * mass * GRAVITY, mu * mass * GRAVITY * s.agent.radius);
        let (n, dt) = (plant.len(), plant.dt());
        let (mut worst, mut on_edge) = (0.0_f64, 0usize);
        let steps = contact_free_changes(&mut plant, (s.duration / dt).round() as usize, |_, _, dv, dw| {
            let force = mass * dv.norm() / dt / force_max;
            let moment = inertia * dw / dt / moment_max;
            let used = force.hypot(moment);
            worst = worst.max(used);
            on_edge += usize::from(used > 0.99);
        });
        println!(
            "skid, {grip:?}: force and moment up to {worst:.4} of the ellipse; {:.1} % of agent-steps within 1 % of it \
             ({steps} contact-free steps)",
            100.0 * on_edge as f64 / (steps * n) as f64
        );
        assert!(steps > 10_000);
        assert!(worst <= 1.05, "{grip:?}: the patch carried {worst:.3} of its ellipse");
        if grip == GripMode::Unaware {
            assert!(on_edge > 1000, "the paper's law never reached the grip");
        }
    }
}

/// Why skid.toml keeps less than ideal grip's 1.0 whatever the law: the
/// lateral grip binds. The paper's law on ideal grip, bounded to |u| ≤ μg
/// and a turn rate at which v·ω ≤ μg at V_max (28°/s), keeps much less
/// than with twice that turn rate (v·ω ≤ μg only at V_min).
#[test]
fn on_skid_the_lateral_grip_is_what_binds() {
    let base = world("skid.toml");
    let NoSlip::Friction { mu } = base.agent.no_slip else { panic!("skid.toml is not a friction world") };
    let boxed = |turn_rate_max: f64| {
        let mut s = base.clone();
        s.agent.no_slip = NoSlip::Ideal;
        s.agent.limits.accel_max = mu * GRAVITY;
        s.agent.limits.turn_rate_max = turn_rate_max;
        record(&s, PlantKind::Kinematic).0.coverage_settled.unwrap()
    };
    let g = mu * GRAVITY;
    let (tight, loose) = (boxed(g / base.agent.limits.speed_max), boxed(g / base.agent.limits.speed_min));
    println!(
        "skid on ideal grip, |u| ≤ μg: |ω| ≤ {:.0}°/s keeps {tight:.3}, |ω| ≤ {:.0}°/s keeps {loose:.3}",
        (g / base.agent.limits.speed_max).to_degrees(),
        (g / base.agent.limits.speed_min).to_degrees()
    );
    assert!(tight < 0.85 && loose > 0.99, "{tight} {loose}");
}
