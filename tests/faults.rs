//! Faults (`[[event]]`): a held ring's gap against the ring geometry, a
//! respaced ring's layout, the moving-α law, the fault margin against brute
//! force, and a failed agent as a body.

use std::path::Path;

use vigil::formation::{AgentState, Gains, Law, Leaders, Limits, Path as LeaderPath, Slot, formation_error};
use vigil::geometry::{Vec2, wrap_angle};
use vigil::sim::run::{Observer, physics_plant, run};
use vigil::sim::{KinematicPlant, PlantKind, StepView};
use vigil::world::{self, Event, EventKind, FailurePolicy, Overrides, Scenario};

fn world_text(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name)).unwrap()
}

fn scenario(text: &str) -> Scenario {
    world::parse(text, "test.toml", Overrides::default()).unwrap()
}

/// Per step: (t, anyone sees the target).
#[derive(Default)]
struct Coverage(Vec<(f64, bool)>);

impl Observer for Coverage {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        self.0.push((v.time, v.sees_target.is_some_and(|s| s.iter().any(|&x| x))));
        Ok(())
    }
}

fn coverage_between(c: &Coverage, from: f64, to: f64) -> f64 {
    let window: Vec<bool> = c.0.iter().filter(|(t, _)| *t > from && *t <= to).map(|&(_, s)| s).collect();
    window.iter().filter(|&&s| s).count() as f64 / window.len() as f64
}

#[test]
fn a_held_ring_loses_the_share_of_each_revolution_the_geometry_predicts() {
    let text = world_text("ring-fault-hold.toml").replace("[world]\n", "[world]\nrecord_every = 1\n");
    let s = scenario(&text);
    let request = s.plan_request().unwrap();
    let alphas: Vec<f64> = s.slots.iter().map(|slot| slot.alpha).collect();
    let margin = request.fault_margin(&alphas, s.leaders.spin).unwrap();
    let gap = margin.hold_gap.expect("one failure in a ring of 7 leaves a gap");
    let revolution = gap.revolution_s.unwrap();
    assert!((revolution - 80.0).abs() < 1e-9);
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let mut seen = Coverage::default();
        run(&s, plant, &mut seen, &mut |_| true).unwrap();
        // Two whole revolutions once the ring has settled after the failure at 60 s.
        let measured = coverage_between(&seen, 80.0, 80.0 + 2.0 * revolution);
        let predicted = 1.0 - gap.share;
        assert!(
            (measured - predicted).abs() < 0.01,
            "{plant:?}: coverage {measured:.4} after the failure, the geometry predicts {predicted:.4}"
        );
        // Before it, whole.
        assert_eq!(coverage_between(&seen, 35.0, 60.0), 1.0, "{plant:?}");
    }
}

#[test]
fn a_respaced_ring_is_even_over_its_survivors_and_heals() {
    let s = scenario(&world_text("ring-fault-respace.toml"));
    let (mut plant, _) = vigil::sim::run::kinematic_plant(&s);
    let before: Vec<f64> = (0..7).map(|i| plant.slot_now(i).alpha).collect();
    let steps = vigil::sim::run::step_count(&s);
    let mut max_rate: f64 = 0.0;
    for _ in 0..steps {
        plant.step(s.dt);
        for i in 0..7 {
            max_rate = max_rate.max(plant.slot_now(i).alpha_rate.abs());
        }
    }
    let live: Vec<usize> = (0..7).filter(|&i| plant.ring().alive(i)).collect();
    assert_eq!(live.len(), 6);
    let after: Vec<f64> = live.iter().map(|&i| plant.slot_now(i).alpha).collect();
    let spacing = std::f64::consts::TAU / 6.0;
    // Evenly spaced, in the old cyclic order, each moved at most half a spacing.
    for (k, &i) in live.iter().enumerate() {
        let moved = wrap_angle(after[k] - before[i]);
        assert!(moved.abs() <= 0.5 * spacing + 1e-9, "agent {i} moved {moved} rad");
        let next = after[(k + 1) % 6];
        let gap = wrap_angle(next - after[k]).rem_euclid(std::f64::consts::TAU);
        assert!((gap - spacing).abs() < 1e-9, "gap after agent {i}: {gap}");
    }
    // α̇ never above the default respace rate (3°/s).
    assert!(max_rate <= 3f64.to_radians() * (1.0 + 1e-6), "α̇ reached {}°/s", max_rate.to_degrees());
    assert!(max_rate > 2.9f64.to_radians());
    let summary = run(&s, PlantKind::Kinematic, &mut vigil::sim::run::NoObserver, &mut |_| true).unwrap();
    assert_eq!(summary.coverage_settled, Some(1.0));
    let events = summary.events.unwrap();
    assert_eq!(events.len(), 1);
    assert_eq!((events[0].kind, events[0].agent), ("agent_fail", Some(2)));
    assert_eq!(events[0].recovered_after_s, Some(0.0));
}

fn circling_leaders() -> Leaders {
    Leaders {
        path: LeaderPath::Circle { center: Vec2::zeros(), radius: 30.0, speed: 1.5, phase: 0.0 },
        b1: 1.0,
        phase: 0.0,
        spin: 0.02,
    }
}

/// The law in continuous time (evaluated at every RK4 stage, so no
/// zero-order hold) while a slot's angle ramps by 0.6 rad: started on its
/// slot, the agent's errors obey ë + (λ+γ)ė + λγe = 0 from zero, so they
/// stay at zero, to round-off; and from an offset they follow that ODE.
#[test]
fn while_a_slot_angle_ramps_the_errors_keep_their_dynamics() {
    use vigil::formation::respace::AngleRamp;
    let leaders = circling_leaders();
    let gains = Gains { lambda_distance: 1.0, lambda_angle: 0.8, gamma_distance: 2.0, gamma_angle: 1.5 };
    let law = Law::new(gains);
    let ramp = AngleRamp::to(1.0, (0.4, 0.0, 0.0), -0.6, 6f64.to_radians());
    let slot_at = |t: f64| {
        let (a, r, c) = ramp.at(t);
        Slot::moving(5.0, a, r, c)
    };
    let field = |z: [f64; 4], t: f64| {
        let agent = AgentState::new(z[0], z[1], z[2], z[3]);
        let c = law.command(&slot_at(t), &agent, &leaders.at(t));
        [z[3] * z[2].cos(), z[3] * z[2].sin(), c.turn_rate, c.accel]
    };
    for offset in [0.0, 0.3] {
        let start = leaders.at(0.0);
        let p = slot_at(0.0).point(&start);
        let heading = p.velocity.y.atan2(p.velocity.x) + 0.2 * offset;
        let mut z = [p.position.x + offset, p.position.y - offset, heading, p.velocity.norm() + offset];
        let e0 = formation_error(&slot_at(0.0), &AgentState::new(z[0], z[1], z[2], z[3]), &start).unwrap();
        let h = 0.0025;
        let (mut worst_l, mut worst_th): (f64, f64) = (0.0, 0.0);
        for k in 0..6000 {
            let t = f64::from(k) * h;
            let add =
                |a: [f64; 4], b: [f64; 4], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2], a[3] + s * b[3]];
            let k1 = field(z, t);
            let k2 = field(add(z, k1, h / 2.0), t + h / 2.0);
            let k3 = field(add(z, k2, h / 2.0), t + h / 2.0);
            let k4 = field(add(z, k3, h), t + h);
            for i in 0..4 {
                z[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            let t = t + h;
            let e = formation_error(&slot_at(t), &AgentState::new(z[0], z[1], z[2], z[3]), &leaders.at(t)).unwrap();
            let (l, th) = (gains.lambda_distance, gains.gamma_distance);
            let want_l = error_ode(l, th, e0.distance_sq, e0.distance_sq_rate, t);
            let want_th = error_ode(gains.lambda_angle, gains.gamma_angle, e0.angle, e0.angle_rate, t);
            worst_l = worst_l.max((e.distance_sq - want_l).abs());
            worst_th = worst_th.max((e.angle - want_th).abs());
        }
        println!("offset {offset}: off the error ODE by |e_l| {worst_l:.2e} m², |e_θ| {worst_th:.2e} rad");
        let scale = e0.distance_sq.abs().max(1.0);
        assert!(worst_l < 1e-9 * scale && worst_th < 1e-9 * scale.max(e0.angle.abs()), "{worst_l:e}, {worst_th:e}");
    }
}

/// Solution of ë + (λ+γ)ė + λγe = 0 from (e₀, ė₀).
fn error_ode(lambda: f64, gamma: f64, e0: f64, de0: f64, t: f64) -> f64 {
    let c1 = (gamma * e0 + de0) / (gamma - lambda);
    c1 * (-lambda * t).exp() + (e0 - c1) * (-gamma * t).exp()
}

/// On the kinematic plant (controls held over each step) the same ramp
/// costs an error of first order in dt: 1e-4 m² at dt = 1 ms, halved with
/// the step; the α̇ and α̈ terms leave no error that does not shrink.
#[test]
fn on_the_plant_a_respacing_costs_an_error_of_order_dt() {
    let worst = |dt: f64| {
        let leaders = circling_leaders();
        let gains = Gains { lambda_distance: 1.0, lambda_angle: 1.0, gamma_distance: 2.0, gamma_angle: 2.0 };
        let mut plant = KinematicPlant::new(leaders.clone(), Law::new(gains), Limits::NONE);
        let start = leaders.at(0.0);
        for k in 0..3 {
            let slot = Slot::new(5.0, f64::from(k) * std::f64::consts::TAU / 3.0);
            let p = slot.point(&start);
            let heading = p.velocity.y.atan2(p.velocity.x);
            plant.add_agent(slot, AgentState::new(p.position.x, p.position.y, heading, p.velocity.norm()));
        }
        let fail = Event { at: 1.0, kind: EventKind::AgentFail { agent: 2 } };
        plant.events(vec![fail], FailurePolicy::Respace, 6f64.to_radians(), dt);
        let (mut worst_l, mut moved): (f64, f64) = (0.0, 0.0);
        for _ in 0..(20.0 / dt).round() as usize {
            plant.step(dt);
            let leaders_now = plant.leader_state();
            for i in 0..2 {
                let e = formation_error(&plant.slot_now(i), &plant.agent(i), &leaders_now).unwrap();
                worst_l = worst_l.max(e.distance_sq.abs());
            }
            moved = moved.max(wrap_angle(plant.slot_now(0).alpha).abs());
        }
        assert!(moved > 0.5, "the slot moved only {moved} rad");
        worst_l
    };
    let (coarse, fine) = (worst(0.002), worst(0.001));
    println!("largest |e_l| while respacing: {coarse:.2e} m² at dt = 2 ms, {fine:.2e} at 1 ms");
    assert!(fine < 2e-4 && (coarse / fine - 2.0).abs() < 0.1, "not first order in dt: {coarse:e}, {fine:e}");
}

#[test]
fn the_fault_margin_matches_brute_force() {
    // A ring of 8 at the Fig. 5 operating point (straight target): plan's
    // margin, against simulating each count from 8 down on the kinematic plant.
    let base = world_text("ring-fault-respace.toml");
    let base: String = base.split("[[event]]").next().unwrap().to_owned();
    let with = |n: usize| {
        scenario(
            &base.replace("agents = 7 ", &format!("agents = {n} ")).replace("duration = 260.0", "duration = 200.0"),
        )
    };
    let eight = with(8);
    let alphas: Vec<f64> = eight.slots.iter().map(|slot| slot.alpha).collect();
    let margin = eight.plan_request().unwrap().fault_margin(&alphas, eight.leaders.spin).unwrap();
    let mut smallest = None;
    for n in (1..=8).rev() {
        let s = with(n);
        let summary = run(&s, PlantKind::Kinematic, &mut vigil::sim::run::NoObserver, &mut |_| true).unwrap();
        if summary.coverage_settled == Some(1.0) {
            smallest = Some(n);
        } else {
            break;
        }
    }
    let brute = 8 - smallest.unwrap();
    assert_eq!(margin.margin, Some(brute), "plan says {:?}, simulation {brute}", margin.margin);
    assert_eq!(brute, 2);
}

#[test]
fn a_failed_agent_stays_a_body_that_others_run_into() {
    let s = scenario(&world_text("ring-fault-hold.toml"));
    let mut plant = physics_plant(&s).unwrap();
    let steps = vigil::sim::run::step_count(&s);
    let failed = 2;
    let mut contacts = 0;
    let mut rest: Option<Vec2> = None;
    let mut pushes = 0;
    for k in 1..=steps {
        plant.step();
        contacts += plant.contacts_started();
        let t = k as f64 * s.dt;
        let z = plant.agent(failed);
        let p = Vec2::new(z.x, z.y);
        if t > 60.0 - 1e-9 {
            // Blind from the failure on; coasting from the step after it.
            assert!(!plant.sees_target(failed), "the failed agent sees at t = {t}");
        }
        if (t - 60.01).abs() < 1e-9 {
            let brake = 0.03 * vigil::sim::physics::GRAVITY;
            assert!(
                (plant.accel(failed) + brake).abs() < 1e-9,
                "at t = {t} the failed agent drives at {}",
                plant.accel(failed)
            );
        }
        if t > 60.0 + 10.0 {
            // Stopped within 10 s of the failure (rolling resistance 0.03 g).
            let here = rest.get_or_insert(p);
            if (p - *here).norm() > 1e-9 {
                // It moved: someone is touching it.
                let touching = (0..plant.len()).filter(|&j| j != failed).any(|j| {
                    let o = plant.agent(j);
                    (Vec2::new(o.x, o.y) - p).norm() < 2.0 * s.agent.radius + 0.05
                });
                assert!(touching, "the failed agent moved at t = {t} with nobody touching it");
                pushes += 1;
                *here = p;
            }
            assert!(z.speed.abs() < 0.05 || pushes > 0, "still rolling at {} m/s at t = {t}", z.speed);
        }
        assert!(plant.turn_rate(failed).is_finite());
    }
    assert!(contacts >= 1, "nobody ran into the failed agent");
    assert!(!plant.ring().alive(failed) && plant.ring().alive(0));
    let summary = run(&s, PlantKind::Physics, &mut vigil::sim::run::NoObserver, &mut |_| true).unwrap();
    assert_eq!(summary.contacts, contacts);
    // It sees nothing and counts in no error from the failure on.
    assert!(summary.distance_error_max.unwrap() < 0.5);
}

#[test]
fn a_newcomer_enters_the_ring_and_a_blind_sensor_is_respaced_around() {
    // Six agents (the exact count): agent 1 fails at 60 s (the ring of five
    // leaves gaps), a newcomer joins at 200 s near the target (six again),
    // agent 3's sensor goes dark at 380 s and comes back at 420 s.
    let base = world_text("ring-fault-respace.toml");
    let base: String = base.split("[[event]]").next().unwrap().to_owned();
    let text = base.replace("agents = 7 ", "agents = 6 ").replace("duration = 260.0", "duration = 560.0")
        + "\n[[event]]\nat = 60.0\nkind = \"agent_fail\"\nagent = 1\n\
           \n[[event]]\nat = 200.0\nkind = \"agent_join\"\npose = { x = 276.0, y = 8.0, heading_deg = 0.0, speed = 1.4 }\n\
           \n[[event]]\nat = 380.0\nkind = \"sensor_fail\"\nagent = 3\n\
           \n[[event]]\nat = 420.0\nkind = \"sensor_restore\"\nagent = 3\n";
    let s = scenario(&text);
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let summary = run(&s, plant, &mut vigil::sim::run::NoObserver, &mut |_| true).unwrap();
        let events = summary.events.unwrap();
        assert_eq!(
            events.iter().map(|e| e.kind).collect::<Vec<_>>(),
            ["agent_fail", "agent_join", "sensor_fail", "sensor_restore"]
        );
        // Five leave gaps; the newcomer heals the ring; a blind sensor opens gaps again, its return heals them.
        assert!(events[0].recovered_after_s.is_none_or(|r| r > 120.0), "{plant:?}: {:?}", events[0]);
        assert!(
            events[0].coverage_before == Some(1.0) && events[0].coverage_after < Some(1.0),
            "{plant:?}: {:?}",
            events[0]
        );
        let healed = events[1].recovered_after_s.expect("the join heals the ring");
        assert!(healed < 60.0, "{plant:?}: healed after {healed} s");
        assert!(events[2].coverage_after.unwrap() < 1.0, "{plant:?}: {:?}", events[2]);
        assert!(events[3].recovered_after_s.is_some(), "{plant:?}: {:?}", events[3]);
        assert_eq!(summary.agents, 7);
    }
    // The newcomer's slot, at the end: evenly among the six live ones.
    let (mut plant, _) = vigil::sim::run::kinematic_plant(&s);
    for _ in 0..vigil::sim::run::step_count(&s) {
        plant.step(s.dt);
    }
    assert_eq!(plant.len(), 7);
    let mut alphas: Vec<f64> =
        (0..7).filter(|&i| plant.ring().alive(i)).map(|i| wrap_angle(plant.slot_now(i).alpha)).collect();
    alphas.sort_by(f64::total_cmp);
    for k in 0..6 {
        let gap = (alphas[(k + 1) % 6] - alphas[k]).rem_euclid(std::f64::consts::TAU);
        assert!((gap - std::f64::consts::TAU / 6.0).abs() < 1e-9, "gap {gap}");
    }
    let joined = plant.agent(6);
    let leaders = plant.leader_state();
    let e = formation_error(&plant.slot_now(6), &joined, &leaders).unwrap();
    assert!(e.distance.abs() < 0.05 && e.angle.abs() < 0.01, "the newcomer is off its slot: {e:?}");
}

#[test]
fn events_in_one_step_respace_once_and_a_blind_agent_keeps_its_slot() {
    use vigil::formation::LeaderState;
    use vigil::sim::ring::LiveRing;
    let slots: Vec<Slot> = (0..7).map(|k| Slot::new(5.0, f64::from(k) * std::f64::consts::TAU / 7.0)).collect();
    let events = vec![
        Event { at: 10.0, kind: EventKind::SensorFail { agent: 2 } },
        Event { at: 10.0, kind: EventKind::SensorFail { agent: 3 } },
    ];
    let mut ring = LiveRing::new(&slots, events, FailurePolicy::Respace, 3f64.to_radians());
    let leaders: LeaderState = circling_leaders().at(10.0);
    while let Some(e) = ring.due(10.0, 0.01) {
        ring.apply(&e, 10.0, &leaders, None);
    }
    ring.settle(10.0);
    let late = 1000.0;
    for blind in [2, 3] {
        assert_eq!(ring.slot(blind, late).alpha, slots[blind].alpha, "blind agent {blind} moved");
    }
    let mut seeing: Vec<f64> = [0, 1, 4, 5, 6].iter().map(|&i| wrap_angle(ring.slot(i, late).alpha)).collect();
    seeing.sort_by(f64::total_cmp);
    for k in 0..5 {
        let gap = (seeing[(k + 1) % 5] - seeing[k]).rem_euclid(std::f64::consts::TAU);
        assert!((gap - std::f64::consts::TAU / 5.0).abs() < 1e-9, "gap {gap}");
    }
}

/// With every agent failed there is no formation: `converged_at_s` is null
/// (before, it read the time of the failures: no live agent was out of
/// tolerance, vacuously).
#[test]
fn a_team_that_has_all_failed_has_not_formed() {
    let mut text = world_text("hexagon.toml");
    text = text.split("[expect]").next().unwrap().to_owned();
    for agent in 0..6 {
        text.push_str(&format!("\n[[event]]\nat = 0.5\nkind = \"agent_fail\"\nagent = {agent}\n"));
    }
    let s = scenario(&text);
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let summary = run(&s, plant, &mut vigil::sim::run::NoObserver, &mut |_| true).unwrap();
        assert_eq!(summary.converged_at_s, None, "{plant:?}");
    }
}

/// A join while the ring is still respacing after a failure (slots moving
/// and accelerating the way they must go on): every slot stays finite and
/// the run completes on both plants, with the controller's clock, more
/// events and the safety filter too. (A quintic within the rate bound did
/// not exist from such a state; the search for one ran to 1e154 s, and the
/// slots went NaN.)
#[test]
fn a_join_while_the_ring_respaces_keeps_every_slot_finite() {
    let base = world_text("ring-fault-respace.toml")
        .replace("duration = 260.0", "duration = 20.0")
        .replace("settle_time = 35.0", "settle_time = 5.0");
    let base: String = base.lines().take_while(|l| !l.starts_with("[[event]]")).map(|l| format!("{l}\n")).collect();
    let events = "\n[[event]]\nat = 3.0\nkind = \"agent_fail\"\nagent = 1\n\n[[event]]\nat = 6.0\nkind = \"agent_join\"\n\
                  pose = { x = 6.0, y = 3.0, heading_deg = 30.0, speed = 1.3 }\n";
    let busy = "\n[[event]]\nat = 9.0\nkind = \"sensor_fail\"\nagent = 3\n\n[[event]]\nat = 12.0\nkind = \"sensor_restore\"\n\
                agent = 3\n\n[[event]]\nat = 13.0\nkind = \"agent_fail\"\nagent = 7\n\n[[event]]\nat = 14.0\n\
                kind = \"agent_join\"\npose = { x = -6.0, y = 1.0, heading_deg = -30.0, speed = 1.1 }\n\n\
                [safety]\nfilter = \"cbf\"\nmargin = 0.2\ngain = 2.0\nhorizon = 5.0\n";
    let timed = base.replacen("[controller]\n", "[controller]\nperiod = 0.03\nlatency = 0.05\n", 1);
    for text in [format!("{base}{events}"), format!("{timed}{events}{busy}")] {
        let s = scenario(&text);
        for plant in [PlantKind::Kinematic, PlantKind::Physics] {
            let summary = run(&s, plant, &mut vigil::sim::run::NoObserver, &mut |_| true)
                .unwrap_or_else(|e| panic!("{plant:?}: {e}"));
            assert!(summary.distance_error_max.is_some_and(f64::is_finite), "{plant:?}: {summary:?}");
        }
    }
}
