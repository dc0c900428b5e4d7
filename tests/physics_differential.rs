//! A differential drive shares its wheels' force between driving and
//! turning, and is charged only the torque a step uses: the Fig. 2 hexagon
//! on tracks of 0.3 and 0.6 m converges on both plants within 1.25× the
//! unicycle's time, and no wheel ever rolls faster than V_max (read back
//! from positions and headings at every step, as trajectory.csv has them).

use std::path::Path;

mod common;

use common::poses::Poses;
use common::tyre::contact_free_changes;
use vigil::sim::Summary;
use vigil::sim::run::{PlantKind, run};

/// The hexagon on `plant`, on a differential drive of `track` (m) or the
/// paper's unicycle, recorded at every step.
fn hexagon(track: Option<f64>, plant: PlantKind) -> (Summary, Poses, f64) {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/hexagon.toml")).unwrap();
    let text = match track {
        Some(w) => text.replace(
            "no_slip = \"ideal\"",
            &format!("no_slip = \"ideal\"\ndrive = {{ differential = {{ track = {w} }} }}"),
        ),
        None => text,
    };
    let mut scenario = vigil::world::parse(&text, "hexagon.toml", Default::default()).unwrap();
    scenario.record_every = 1;
    let mut poses = Poses::default();
    let summary = run(&scenario, plant, &mut poses, &mut |_| true).unwrap();
    (summary, poses, scenario.agent.limits.speed_max)
}

#[test]
fn differential_hexagons_converge_within_a_quarter_more_than_the_unicycles_time() {
    for plant in [PlantKind::Kinematic, PlantKind::Physics] {
        let unicycle = hexagon(None, plant).0.converged_at_s.expect("the unicycle hexagon converges");
        for track in [0.3, 0.6] {
            let (summary, poses, speed_max) = hexagon(Some(track), plant);
            let converged = summary.converged_at_s.unwrap_or(f64::INFINITY);
            println!(
                "{} plant, track {track} m: converged at {converged:.2} s ({:.3}× the unicycle's {unicycle:.2} s)",
                plant.name(),
                converged / unicycle
            );
            assert!(converged <= 1.25 * unicycle, "track {track}: converged at {converged} s, unicycle {unicycle} s");
            // Wheel speeds from the motion: the chord's speed and the turn
            // over each step (a chord is never longer than the arc, so this
            // bounds nothing the plant did not do).
            let (mut worst, mut at) = (0.0_f64, (0.0, 0));
            for w in poses.0.windows(2) {
                let ((t0, before), (t1, after)) = (&w[0], &w[1]);
                let dt = t1 - t0;
                for (i, (a, b)) in before.iter().zip(after).enumerate() {
                    let speed = (b.0 - a.0).hypot(b.1 - a.1) / dt;
                    let turn = vigil::geometry::wrap_angle(b.2 - a.2).abs() / dt;
                    if speed + turn * track / 2.0 > worst {
                        (worst, at) = (speed + turn * track / 2.0, (*t1, i));
                    }
                }
            }
            println!("  outer wheel up to {worst:.4} m/s (V_max {speed_max}) at t = {:.2} s, agent {}", at.0, at.1);
            assert!(worst <= speed_max * (1.0 + 1e-6), "track {track}: a wheel at {worst} m/s");
        }
    }
}

/// On μ = 0.1 a differential drive's wheels each carry at most their
/// share of the grip, μ·m·g/2: read back, in every contact-free step of
/// the hexagon on a 0.3 m track, from the body's velocity change (the net
/// tyre impulse D) and its turn-rate change (the yaw impulse I·Δω, which
/// the wheels give as opposed longitudinal forces ±I·Δω/w): each wheel's
/// (D·h/2 ± I·Δω/w, D·n/2) over dt.
#[test]
fn each_wheel_keeps_within_its_share_of_the_grip() {
    let (mu, track) = (0.1, 0.3);
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/hexagon.toml")).unwrap();
    let text = text.replace(
        "no_slip = \"ideal\"",
        &format!("no_slip = {{ friction = {mu} }}\ndrive = {{ differential = {{ track = {track} }} }}"),
    );
    let scenario = vigil::world::parse(&text, "hexagon.toml", Default::default()).unwrap();
    let mut plant = vigil::sim::run::physics_plant(&scenario).unwrap();
    let (mass, inertia) = plant.mass_properties();
    let share = 0.5 * mu * mass * vigil::sim::physics::GRAVITY;
    let dt = plant.dt();
    let mut worst = 0.0_f64;
    let steps = contact_free_changes(&mut plant, (scenario.duration / dt).round() as usize, |plant, i, dv, dw| {
        let d = mass * dv;
        let heading = plant.agent(i).heading;
        let (h, l) = (
            vigil::geometry::Vec2::new(heading.cos(), heading.sin()),
            vigil::geometry::Vec2::new(-heading.sin(), heading.cos()),
        );
        let yaw = inertia * dw / track;
        for side in [1.0, -1.0] {
            let wheel = (0.5 * d.dot(&h) + side * yaw).hypot(0.5 * d.dot(&l)) / dt;
            worst = worst.max(wheel / share);
        }
    });
    println!(
        "μ = {mu}, track {track} m: each wheel's force up to {worst:.4}× its share μ·m·g/2 ({steps} contact-free steps)"
    );
    assert!(steps > 1000);
    assert!(worst <= 1.05, "a wheel carried {worst:.3}× its share of the grip");
}
