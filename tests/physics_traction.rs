//! Grip, turning and contacts on the physics plant, against the bounds a
//! real wheeled robot has: the friction circle, the yaw grip, a bounded
//! dω/dt at every dt, ideal grip that no push defeats, and no tunnelling.

use std::f64::consts::{FRAC_PI_3, PI};
use std::path::Path as FsPath;
use vigil::formation::{AgentState, Controls, Law, Leaders, Limits, Path, Slot, UnicycleTrack};
use vigil::geometry::Vec2;
use vigil::rng::Rng;
use vigil::sim::physics::{AgentBody, DriveKind, GRAVITY, NoSlip, PhysicsPlant, PhysicsPlantBuilder};
use vigil::sim::{KinematicPlant, MetricsRecorder};

fn line_leaders() -> Leaders {
    Leaders { path: Path::Line { start: Vec2::zeros(), velocity: Vec2::new(1.0, 0.5) }, b1: 2.0, phase: 0.0, spin: 0.0 }
}

fn open_loop(limits: Limits, no_slip: NoSlip, dt: f64) -> PhysicsPlantBuilder {
    PhysicsPlant::builder(line_leaders(), Law::default(), limits).no_slip(no_slip).dt(dt)
}

/// Every step of the shipped skid world (μ = 0.1, a ring through ±35°/s
/// turns), contact-free: the tyre's acceleration from the velocities before
/// and after the step is within μ·g, and no agent outruns its drive.
#[test]
fn the_friction_circle_holds_at_every_step_of_a_skid() {
    let path = FsPath::new(env!("CARGO_MANIFEST_DIR")).join("worlds/skid.toml");
    let scenario = vigil::world::load(&path).unwrap();
    let NoSlip::Friction { mu } = scenario.agent.no_slip else { panic!("skid.toml is not a friction world") };
    let speed_max = scenario.agent.limits.speed_max;
    let mut plant = vigil::sim::run::physics_plant(&scenario).unwrap();
    let n = plant.len();
    let bound: Vec<f64> = (0..n).map(|i| plant.velocity(i).norm().max(speed_max)).collect();
    let grip = mu * GRAVITY;
    let (mut worst_accel, mut worst_speed, mut limited) = (0.0_f64, 0.0_f64, 0u64);
    let steps = (scenario.duration / scenario.dt).round() as usize;
    for _ in 0..steps {
        let before: Vec<Vec2> = (0..n).map(|i| plant.velocity(i)).collect();
        plant.step();
        assert_eq!(plant.contacts_started(), 0, "t = {}: a contact", plant.time());
        for i in 0..n {
            let accel = (plant.velocity(i) - before[i]).norm() / plant.dt();
            assert!(accel <= grip * (1.0 + 1e-9), "t = {}, agent {i}: {accel} m/s² > μg = {grip}", plant.time());
            let speed = plant.velocity(i).norm();
            assert!(speed <= bound[i] * (1.0 + 1e-12), "t = {}, agent {i}: {speed} m/s over the ground", plant.time());
            assert!(plant.ground_speed(i) <= bound[i] * (1.0 + 1e-12));
            worst_accel = worst_accel.max(accel / grip);
            worst_speed = worst_speed.max(speed);
            limited += u64::from(plant.traction_limited(i));
        }
    }
    let share = limited as f64 / (steps * n) as f64;
    println!(
        "skid: largest tyre acceleration {worst_accel:.12} μg, ground speed {worst_speed:.4} m/s (V_max {speed_max}), {:.2} % of agent-steps on the circle",
        100.0 * share
    );
    assert!(share > 0.01, "the skid world never reached its grip");
}

/// Asked for 20 m/s² from rest on μ = 0.1, the wheel spins: the body
/// gains speed at μ·g, and every step counts as traction-limited.
#[test]
fn drive_beyond_grip_spins_the_wheel() {
    let limits = Limits { turn_rate_max: PI, accel_max: 20.0, speed_min: 0.0, speed_max: 10.0 };
    let mut plant = open_loop(limits, NoSlip::Friction { mu: 0.1 }, 0.01)
        .agent(Slot::new(4.0, 0.0), AgentState::new(0.0, 0.0, 0.3, 0.0))
        .build()
        .unwrap();
    let mut recorder = MetricsRecorder::new(plant.dt(), 0.0);
    for k in 1..=200 {
        plant.step_with_controls(&[Controls { turn_rate: 0.0, accel: 20.0 }]);
        plant.record(&mut recorder);
        let expected = f64::from(k) * 0.1 * GRAVITY * 0.01;
        assert!((plant.agent(0).speed - expected).abs() < 1e-12, "step {k}: {} m/s", plant.agent(0).speed);
        assert!(plant.slip(0).abs() < 1e-12);
        assert!(plant.traction_limited(0));
    }
    let summary = recorder.summary();
    println!("20 m/s² asked on μ = 0.1: {:.4} m/s after 2 s (μg·t = 1.962)", plant.agent(0).speed);
    assert_eq!(summary.traction_limited, Some(1.0));
    // With ideal grip the same agent has no circle to be on: null.
    let mut ideal = open_loop(limits, NoSlip::Ideal, 0.01)
        .agent(Slot::new(4.0, 0.0), AgentState::new(0.0, 0.0, 0.3, 0.0))
        .build()
        .unwrap();
    let mut recorder = MetricsRecorder::new(ideal.dt(), 0.0);
    ideal.step_with_controls(&[Controls { turn_rate: 0.0, accel: 20.0 }]);
    ideal.record(&mut recorder);
    assert!((ideal.agent(0).speed - 0.2).abs() < 1e-12);
    assert_eq!(recorder.summary().traction_limited, None);
}

/// The tyres turn the body no faster than μ·m·g·r/I allows, whatever the
/// motor could do.
#[test]
fn yaw_beyond_grip_is_not_applied() {
    let limits = Limits { turn_rate_max: 10.0, accel_max: 3.0, speed_min: 0.0, speed_max: 2.0 };
    let mut plant = open_loop(limits, NoSlip::Friction { mu: 0.1 }, 0.01)
        .agent(Slot::new(4.0, 0.0), AgentState::new(0.0, 0.0, 0.0, 0.0))
        .build()
        .unwrap();
    let (mass, inertia) = plant.mass_properties();
    let yaw_grip = 0.1 * mass * GRAVITY * plant.agent_body().radius / inertia;
    assert!(yaw_grip < plant.agent_body().turn_accel_max);
    let (mut last, mut heading) = (0.0, plant.agent(0).heading);
    for k in 1..=20 {
        plant.step_with_controls(&[Controls { turn_rate: 5.0, accel: 0.0 }]);
        let rate = plant.turn_rate(0);
        assert!((rate - last - yaw_grip * 0.01).abs() < 1e-9, "step {k}: Δω = {}", rate - last);
        assert!(plant.traction_limited(0) && !plant.actuator_saturation(0).torque);
        // The body itself turned along the ramp: Δθ = (ω₀ + ω₁)·dt/2.
        let body = plant.world().bodies[plant.body_handle(0)].rotation().angle();
        assert!(
            (body - heading - 0.5 * (last + rate) * 0.01).abs() < 1e-12,
            "step {k}: the body turned {}",
            body - heading
        );
        (last, heading) = (rate, body);
    }
    println!("yaw grip μ·m·g·r/I = {:.1}°/s² (motor {:.0}°/s²)", yaw_grip.to_degrees(), 3600.0);
}

/// The target drives at an agent at rest from its side: an ideal agent is
/// not moved sideways, it rolls out of the target's way along its heading
/// and is never overlapped by more than a centimetre; one with μ = 0.8
/// slides; in both, the slip is what the positions show.
#[test]
fn ideal_grip_holds_against_the_target() {
    let pushed = |no_slip: NoSlip| {
        let track = UnicycleTrack::new(Vec2::new(0.0, -3.0), PI / 2.0, 2.0, 0.0, &[]);
        let mut plant = open_loop(Limits::NONE, no_slip, 0.01)
            .target(Path::Unicycle(track), 0.3)
            .agent(Slot::new(4.0, 0.0), AgentState::new(0.1, 0.0, 0.0, 0.0))
            .build()
            .unwrap();
        let (mut lateral, mut deepest) = (0.0_f64, f64::INFINITY);
        let mut last = plant.agent(0);
        for _ in 0..400 {
            plant.step_with_controls(&[Controls::default()]);
            let now = plant.agent(0);
            // Displacement across the mid-step heading beyond rolling's
            // (v₀h₀ + v₁h₁)·dt/2, from positions and speeds.
            let (h0, h1) =
                (Vec2::new(last.heading.cos(), last.heading.sin()), Vec2::new(now.heading.cos(), now.heading.sin()));
            let mid = (h0 + h1).normalize();
            let rolling = 0.5 * plant.dt() * (last.speed * h0 + now.speed * h1);
            let across = (now.position() - last.position() - rolling).dot(&Vec2::new(-mid.y, mid.x));
            assert!((across / plant.dt() - plant.slip(0)).abs() < 1e-9, "slip is not the motion's");
            lateral += across.abs();
            let target = plant.target_state().unwrap().position;
            deepest = deepest.min((target - now.position()).norm() - 0.3 - plant.agent_body().radius);
            last = now;
        }
        (lateral, deepest, plant.contacts_total())
    };
    let (ideal, ideal_overlap, contacts) = pushed(NoSlip::Ideal);
    let (friction, friction_overlap, _) = pushed(NoSlip::Friction { mu: 0.8 });
    println!(
        "pushed by the target: ideal moved {ideal:.1e} m sideways (overlap {ideal_overlap:.2} m), μ = 0.8 {friction:.2} m (overlap {friction_overlap:.2} m)"
    );
    assert!(contacts >= 1);
    assert!(ideal < 1e-3, "the ideal agent slid {ideal} m");
    assert!(ideal_overlap > -0.01, "the target overlapped the ideal agent by {} m", -ideal_overlap);
    assert!(friction > 0.5, "the μ = 0.8 agent slid only {friction} m");
}

/// Two agents head-on at 4–12 m/s each, dt = 0.1 and 0.05, ten start
/// phases within a step: none passes through the other, and the meeting is
/// one contact.
#[test]
fn head_on_pairs_never_tunnel() {
    let mut worst_overlap = 0.0_f64;
    for dt in [0.1, 0.05] {
        for speed in [4.0, 6.0, 8.0, 10.0, 12.0] {
            for phase in 0..10 {
                for no_slip in [NoSlip::Ideal, NoSlip::Friction { mu: 0.8 }] {
                    let gap = 3.0 + f64::from(phase) / 10.0 * speed * dt;
                    let mut plant = open_loop(Limits::NONE, no_slip, dt)
                        .agent(Slot::new(4.0, 0.0), AgentState::new(-gap, 0.0, 0.0, speed))
                        .agent(Slot::new(4.0, PI), AgentState::new(gap, 0.0, PI, speed))
                        .build()
                        .unwrap();
                    let mut recorder = MetricsRecorder::new(dt, 0.0);
                    for _ in 0..((3.0 / dt) as usize) {
                        plant.step_with_controls(&[Controls::default(); 2]);
                        plant.record(&mut recorder);
                        let case = format!("dt {dt}, {speed} m/s, phase {phase}, {no_slip:?}");
                        assert!(plant.agent(0).x < plant.agent(1).x, "{case}: passed through");
                    }
                    let s = recorder.summary();
                    let case = format!("dt {dt}, {speed} m/s, phase {phase}, {no_slip:?}");
                    assert_eq!(s.contacts, 1, "{case}: {} contacts", s.contacts);
                    worst_overlap = worst_overlap.max(-s.min_separation.unwrap());
                }
            }
        }
    }
    println!("head-on at up to 24 m/s closing: deepest overlap {worst_overlap:.3} m of a 0.5 m diameter");
    assert!(worst_overlap < 0.25, "overlap {worst_overlap} m");
}

/// Fig. 2 under realistic limits at dt = 0.01, 0.05 and 0.1: on both plants
/// ω changes by at most α·dt a step, and at dt = 0.1 the bound changes the run.
#[test]
fn the_turn_acceleration_bound_holds_at_every_dt() {
    let limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.5, speed_max: 2.0 };
    let run = |dt: f64, turn_accel_max: f64| {
        let mut rng = Rng::new(3);
        let mut kinematic = KinematicPlant::new(line_leaders(), Law::default(), limits).turn_accel_max(turn_accel_max);
        let mut builder =
            open_loop(limits, NoSlip::Ideal, dt).body(AgentBody { turn_accel_max, ..AgentBody::default() }).dt(dt);
        for k in 0..6 {
            let state = AgentState::new(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0), rng.uniform(-PI, PI), 1.0);
            let slot = Slot::new(4.0, f64::from(k) * FRAC_PI_3);
            kinematic.add_agent(slot, state);
            builder = builder.agent(slot, state);
        }
        let mut physics = builder.build().unwrap();
        let (mut worst, mut at_bound) = (0.0_f64, 0usize);
        let mut last: Vec<(f64, f64)> = vec![(0.0, 0.0); 6];
        let mut track = Vec::new();
        for _ in 0..((30.0 / dt) as usize) {
            kinematic.step(dt);
            physics.step();
            track.push(physics.agent(0).position());
            for (i, last) in last.iter_mut().enumerate() {
                let (k, p) = (kinematic.turn_rate(i), physics.turn_rate(i));
                let reach = turn_accel_max * dt + 1e-9;
                assert!((k - last.0).abs() <= reach, "dt {dt}: kinematic Δω {}", k - last.0);
                if physics.contacts_started() == 0 {
                    assert!((p - last.1).abs() <= reach, "dt {dt}: physics Δω {}", p - last.1);
                }
                worst = worst.max((p - last.1).abs() / (turn_accel_max * dt));
                at_bound += usize::from(physics.actuator_saturation(i).torque);
                *last = (k, p);
            }
        }
        (worst, at_bound, physics.agent(0), kinematic.agent(0), track)
    };
    let alpha = 3600f64.to_radians();
    for dt in [0.01, 0.05, 0.1] {
        let (worst, at_bound, physics, kinematic, _) = run(dt, alpha);
        println!(
            "dt {dt}: largest Δω {worst:.6} of α·dt, {at_bound} agent-steps at the bound; agent 0 apart by {:.2e} m",
            physics.position().metric_distance(&kinematic.position())
        );
        // At dt = 0.1, α·dt = 2·ω_max: ω can swing end to end in one step,
        // and the bound acts within it (the ramp), not across it.
        if dt < 0.1 {
            assert!(at_bound > 0, "dt {dt}: the bound never acted");
        }
    }
    // At dt = 0.1 the bound matters: 3600°/s² against effectively none.
    let (_, _, _, _, bounded) = run(0.1, alpha);
    let (_, _, _, _, free) = run(0.1, 1e9);
    let apart = bounded.iter().zip(&free).map(|(a, b)| a.metric_distance(b)).fold(0.0, f64::max);
    println!("dt 0.1: α = 3600°/s² vs 1e9: agent 0's paths up to {apart:.3} m apart");
    assert!(apart > 1e-2);
}

/// A glancing hit with grippy bumpers spins an agent past its turn-rate
/// limit; the rate loop brings ω back at the motor's α, and no faster.
#[test]
fn spin_from_a_contact_is_brought_back_by_the_actuator() {
    let limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.0, speed_max: 20.0 };
    let body = AgentBody { contact_friction: 1.0, turn_accel_max: 20.0, ..AgentBody::default() };
    let mut plant = open_loop(limits, NoSlip::Ideal, 0.01)
        .body(body)
        .agent(Slot::new(4.0, 0.0), AgentState::new(0.0, 0.0, 0.0, 0.0))
        .agent(Slot::new(4.0, PI), AgentState::new(0.4, -3.0, PI / 2.0, 8.0))
        .build()
        .unwrap();
    let controls = [Controls::default(); 2];
    let mut history = Vec::new();
    for _ in 0..300 {
        plant.step_with_controls(&controls);
        history.push((plant.proximity().min_separation(), plant.turn_rate(0)));
    }
    let peak = history.iter().map(|h| h.1.abs()).fold(0.0, f64::max);
    // Once the two are apart (beyond the engine's contact margins), |ω|
    // falls by exactly α·dt a step until it reaches the command, 0.
    let free = history.iter().rposition(|h| h.0 < 0.05).expect("they met") + 1;
    for k in free + 1..history.len() {
        let (before, now) = (history[k - 1].1.abs(), history[k].1.abs());
        let expected = (before - 20.0 * 0.01).max(0.0);
        assert!((now - expected).abs() < 1e-9, "step {k}: |ω| {now} after {before}");
    }
    let last = history[history.len() - 1].1;
    println!("spun to {:.0}°/s by the hit (limit 180°/s), back to 0 at 20 rad/s²", peak.to_degrees());
    assert!(peak > PI, "the hit did not spin the agent past its limit: {peak} rad/s");
    assert!(last.abs() < 1e-12);
}

/// The Fig. 2 hexagon on a differential drive (track 0.8 m): on both plants,
/// after every contact-free step, the outer wheel's speed |v| + |ω|·w/2 is
/// within V_max, and the hard turns of the transient cost forward speed.
#[test]
fn a_differential_drive_never_exceeds_speed_max_on_its_outer_wheel() {
    let path = FsPath::new(env!("CARGO_MANIFEST_DIR")).join("worlds/hexagon.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("no_slip = \"ideal\"", "no_slip = \"ideal\"\ndrive = { differential = { track = 0.8 } }");
    let scenario = vigil::world::parse(&text, "hexagon-differential.toml", Default::default()).unwrap();
    assert_eq!(scenario.agent.drive, DriveKind::Differential { track: 0.8 });
    let speed_max = scenario.agent.limits.speed_max;
    let mut physics = vigil::sim::run::physics_plant(&scenario).unwrap();
    let (mut kinematic, _) = vigil::sim::run::kinematic_plant(&scenario);
    let (mut worst, mut wheel_limited) = (0.0_f64, 0usize);
    for _ in 0..((scenario.duration / scenario.dt).round() as usize) {
        physics.step();
        kinematic.step(scenario.dt);
        for i in 0..physics.len() {
            let k = kinematic.agent(i);
            let outer = k.speed.abs() + kinematic.turn_rate(i).abs() * 0.4;
            assert!(outer <= speed_max * (1.0 + 1e-9), "kinematic agent {i}: outer wheel {outer} m/s");
            if physics.contacts_started() == 0 {
                let outer = physics.agent(i).speed.abs() + physics.turn_rate(i).abs() * 0.4;
                assert!(
                    outer <= speed_max * (1.0 + 1e-9),
                    "t = {}, agent {i}: outer wheel {outer} m/s",
                    physics.time()
                );
                worst = worst.max(outer);
            }
            wheel_limited += usize::from(physics.actuator_saturation(i).wheel_speed);
        }
    }
    println!(
        "differential hexagon: outer wheel up to {worst:.6} m/s (V_max {speed_max}), {wheel_limited} agent-steps at the wheel bound"
    );
    assert!(wheel_limited > 0, "the wheel bound never acted");
}

/// An agent driven into a wall at 50° from its normal: with ideal grip it
/// never moves across its heading, and it stays where it meets the wall (it
/// can only roll, and rolling is into the wall; what is left is the contact
/// solver's push-back against the drive, under a millimetre a second); with
/// μ = 0.8 the wall's push across its heading stays within the grip, so it
/// barely creeps.
#[test]
fn an_agent_pressed_into_a_wall_does_not_slide_along_it() {
    let slide = |no_slip: NoSlip| {
        let limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.0, speed_max: 1.0 };
        let heading = 50f64.to_radians();
        let mut plant = open_loop(limits, no_slip, 0.01)
            .obstacle(vigil::world::Obstacle::Box {
                center: Vec2::new(2.0, 0.0),
                half_extents: Vec2::new(0.5, 5.0),
                angle: 0.0,
            })
            .agent(Slot::new(4.0, 0.0), AgentState::new(0.8, 0.0, heading, 0.5))
            .build()
            .unwrap();
        for _ in 0..100 {
            plant.step_with_controls(&[Controls { turn_rate: 0.0, accel: 1.0 }]);
        }
        let start = plant.agent(0).position();
        let mut across = 0.0;
        for _ in 0..300 {
            plant.step_with_controls(&[Controls { turn_rate: 0.0, accel: 1.0 }]);
            assert!(plant.agent(0).x < 1.5 - 0.25 + 0.01, "into the wall: x = {}", plant.agent(0).x);
            across += plant.slip(0).abs() * plant.dt();
        }
        let end = plant.agent(0).position();
        ((end.y - start.y) / 3.0, across, plant.contacts_total())
    };
    let (ideal, across, contacts) = slide(NoSlip::Ideal);
    let (friction, _, _) = slide(NoSlip::Friction { mu: 0.8 });
    println!(
        "pressed into a wall at 50°: along it at {ideal:.1e} m/s (ideal, {across:.1e} m across its heading), {friction:.1e} m/s (μ = 0.8)"
    );
    assert_eq!(contacts, 1);
    assert!(across < 1e-9, "ideal: moved {across} m across its heading");
    assert!(ideal.abs() < 1e-3, "ideal: {ideal} m/s along the wall");
    assert!(friction.abs() < 1e-2, "μ = 0.8: {friction} m/s along the wall");
}

/// Two ideal agents on paths converging at ±5°, ±10° and ±20°: their
/// contact is resolved by the engine (a push across the heading, seen in
/// max_slip), and they never overlap more than a few millimetres.
#[test]
fn ideal_agents_meeting_at_a_glancing_angle_do_not_pass_through() {
    for half_angle in [5.0f64, 10.0, 20.0] {
        for no_slip in [NoSlip::Ideal, NoSlip::Friction { mu: 0.8 }] {
            let a = half_angle.to_radians();
            let mut plant = open_loop(Limits::NONE, no_slip, 0.01)
                .agent(Slot::new(4.0, 0.0), AgentState::new(-3.0 * a.cos(), -3.0 * a.sin(), a, 1.0))
                .agent(Slot::new(4.0, PI), AgentState::new(-3.0 * a.cos(), 3.0 * a.sin(), -a, 1.0))
                .build()
                .unwrap();
            let mut recorder = MetricsRecorder::new(0.01, 0.0);
            for _ in 0..600 {
                plant.step_with_controls(&[Controls { turn_rate: 0.0, accel: 0.5 }; 2]);
                plant.record(&mut recorder);
                assert!(plant.agent(0).y <= plant.agent(1).y + 1e-9, "±{half_angle}°, {no_slip:?}: crossed");
            }
            let s = recorder.summary();
            let overlap = -s.min_separation.unwrap();
            println!(
                "±{half_angle}°, {no_slip:?}: deepest overlap {overlap:.4} m, max slip {:.3} m/s, {} contact(s)",
                s.max_slip, s.contacts
            );
            assert!(overlap < 0.01, "±{half_angle}°, {no_slip:?}: overlap {overlap} m");
            assert!(s.contacts >= 1);
        }
    }
}

/// An agent driven into a wall from 0° to 80° off its normal, in both
/// modes: one meeting, one contact, however long it presses.
#[test]
fn pressing_into_a_wall_is_one_contact() {
    for incidence in [0.0f64, 10.0, 20.0, 30.0, 45.0, 60.0, 75.0, 80.0] {
        for no_slip in [NoSlip::Ideal, NoSlip::Friction { mu: 0.8 }] {
            let heading = (90.0 - incidence).to_radians();
            let limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.0, speed_max: 1.0 };
            let wall = vigil::world::Obstacle::Box {
                center: Vec2::new(0.0, 2.0),
                half_extents: Vec2::new(20.0, 0.5),
                angle: 0.0,
            };
            let mut plant = open_loop(limits, no_slip, 0.01)
                .obstacle(wall)
                .agent(Slot::new(4.0, 0.0), AgentState::new(0.0, 0.0, heading, 0.5))
                .build()
                .unwrap();
            for _ in 0..1500 {
                plant.step_with_controls(&[Controls { turn_rate: 0.0, accel: 1.0 }]);
            }
            assert_eq!(plant.contacts_total(), 1, "{incidence}° off the normal, {no_slip:?}");
        }
    }
}

/// With no speed bound to size the CCD margin from, agents that start at
/// rest and accelerate hard at each other still meet: the margin follows
/// each body's speed.
#[test]
fn agents_accelerating_without_a_speed_bound_do_not_tunnel() {
    for accel in [20.0, 40.0, 80.0] {
        for phase in 0..10 {
            let gap = 3.0 + 0.1 * f64::from(phase);
            let mut plant = open_loop(Limits::NONE, NoSlip::Ideal, 0.05)
                .agent(Slot::new(4.0, 0.0), AgentState::new(-gap, 0.0, 0.0, 0.0))
                .agent(Slot::new(4.0, PI), AgentState::new(gap, 0.0, PI, 0.0))
                .build()
                .unwrap();
            for _ in 0..40 {
                plant.step_with_controls(&[Controls { turn_rate: 0.0, accel }; 2]);
                assert!(plant.agent(0).x < plant.agent(1).x, "{accel} m/s², phase {phase}: passed through");
            }
            assert!(plant.contacts_total() >= 1, "{accel} m/s², phase {phase}: no contact");
        }
    }
}

/// With a single Rapier substep (no velocity split), an agent rolling
/// within its grip reads no slip: rolling is measured with the integrator's
/// own weights. (Its turn ramps at 20 rad/s², a third of the yaw moment
/// μ = 0.8 gives, so the force left on the tyre's ellipse carries the turn.)
#[test]
fn one_substep_rolls_without_slip() {
    for no_slip in [NoSlip::Ideal, NoSlip::Friction { mu: 0.8 }] {
        let mut plant = open_loop(Limits::NONE, no_slip, 0.01)
            .body(AgentBody { turn_accel_max: 20.0, ..AgentBody::default() })
            .substeps(1)
            .agent(Slot::new(4.0, 0.0), AgentState::new(0.0, 0.0, 0.0, 2.5))
            .build()
            .unwrap();
        let mut worst = 0.0_f64;
        for _ in 0..300 {
            plant.step_with_controls(&[Controls { turn_rate: 1.0, accel: 0.1 }]);
            worst = worst.max(plant.slip(0).abs());
        }
        println!("one substep, {no_slip:?}: max slip {worst:.1e} m/s");
        assert!(worst < 1e-9, "{no_slip:?}: slip {worst} m/s");
    }
}
