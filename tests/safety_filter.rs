//! The safety filter (`[safety] filter = "cbf"`) in closed loop: no
//! contacts and the margin kept through obstacles, random starts and a
//! head-on meeting, with the formation still reached; and nothing changed
//! where nothing is in the way.

use std::path::Path;

use vigil::geometry::Vec2;
use vigil::rng::Rng;
use vigil::sim::run::{NoObserver, physics_plant, run};
use vigil::sim::{PlantKind, Summary};
use vigil::world::{self, Overrides, Scenario};

fn world_text(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name)).unwrap()
}

fn scenario(text: &str) -> Scenario {
    world::parse(text, "test.toml", Overrides::default()).unwrap()
}

fn summary(s: &Scenario, plant: PlantKind) -> Summary {
    run(s, plant, &mut NoObserver, &mut |_| true).unwrap()
}

const SAFETY: &str = "[safety]\nfilter = \"cbf\"\nmargin = 0.2\ngain = 2.0\nhorizon = 5.0\n";

/// `hexagon.toml` from a random start: agents scattered in a 20 m square
/// (centres at least 2r + margin apart: a start inside the margin is not
/// the filter's to keep), headed anywhere, moving at 1 m/s, with or
/// without the filter.
fn random_hexagon(seed: u64, filtered: bool) -> Scenario {
    let mut rng = Rng::new(seed);
    let mut starts: Vec<Vec2> = Vec::new();
    let mut poses = String::from("poses = [\n");
    while starts.len() < 6 {
        let p = Vec2::new(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0));
        if starts.iter().all(|q| (p - q).norm() >= 2.0 * 0.25 + 0.2) {
            let heading = rng.uniform(-180.0, 180.0);
            poses += &format!("  {{ x = {}, y = {}, heading_deg = {heading}, speed = 1.0 }},\n", p.x, p.y);
            starts.push(p);
        }
    }
    poses += "]\n";
    let text = world_text("hexagon.toml")
        .replace("duration = 40.0", "duration = 60.0")
        .replace("region = { x = [-15.0, 15.0], y = [-15.0, 15.0] }\nspeed = 1.0\n", &poses);
    let text = text.split("[expect]").next().unwrap().to_owned();
    scenario(&if filtered { text + SAFETY } else { text })
}

#[test]
fn fifty_random_hexagons_never_touch_and_still_form() {
    let mut worst = (f64::INFINITY, 0.0f64);
    for seed in 1..=50 {
        let bare = summary(&random_hexagon(seed, false), PlantKind::Physics);
        let safe = summary(&random_hexagon(seed, true), PlantKind::Physics);
        let Some(t1) = safe.converged_at_s else { panic!("seed {seed}: the filtered hexagon never formed") };
        // A bare run that never forms (its agents tangled in contact) bounds nothing.
        let t0 = bare.converged_at_s.unwrap_or(f64::INFINITY);
        let sep = safe.min_separation.unwrap();
        eprintln!(
            "seed {seed}: contacts {} → {}, min sep {:.3} → {sep:.3}, converged {t0:.2} → {t1:.2}, active {:.4}, \
             infeasible {}",
            bare.contacts,
            safe.contacts,
            bare.min_separation.unwrap(),
            safe.filter_active.unwrap(),
            safe.filter_infeasible.unwrap()
        );
        worst = (worst.0.min(sep), if t0.is_finite() { worst.1.max(t1 / t0) } else { worst.1 });
        assert_eq!(safe.contacts, 0, "seed {seed}");
        assert!(sep >= 0.2 - 1e-3, "seed {seed}: min separation {sep}");
        assert!(t1 <= 1.5 * t0, "seed {seed}: converged at {t1} s filtered against {t0} s");
    }
    eprintln!("worst: min separation {:.4} m, convergence time ratio {:.3}", worst.0, worst.1);
}

/// The smallest surface distance from any agent to any obstacle over the
/// run of `s` on the physics plant, m.
fn obstacle_clearance(s: &Scenario) -> f64 {
    let mut plant = physics_plant(s).unwrap();
    let steps = (s.duration / s.dt).round() as usize;
    let mut least = f64::INFINITY;
    for _ in 0..steps {
        plant.step();
        for i in 0..plant.len() {
            let z = plant.agent(i);
            for o in &s.obstacles {
                least = least.min(o.gap(Vec2::new(z.x, z.y)) - s.agent.radius);
            }
        }
    }
    least
}

#[test]
fn obstacles_safe_keeps_the_margin_from_agents_and_obstacles_and_re_forms() {
    let s = scenario(&world_text("obstacles-safe.toml"));
    let margin = s.safety.unwrap().margin;
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let m = summary(&s, plant);
        assert_eq!(m.contacts, 0, "{plant:?}");
        assert!(m.min_separation.unwrap() >= margin - 1e-3, "{plant:?}: {:?}", m.min_separation);
        assert!(m.converged_at_s.is_some(), "{plant:?}: the formation never re-formed");
        assert_eq!(m.filter_infeasible, Some(0), "{plant:?}");
    }
    let clearance = obstacle_clearance(&s);
    eprintln!("closest approach to an obstacle: {clearance:.4} m");
    assert!(clearance >= margin - 1e-3, "an agent came within {clearance} m of an obstacle");
    // Without the filter the same world hits both obstacles.
    let bare = scenario(&world_text("obstacles.toml"));
    assert!(summary(&bare, PlantKind::Physics).contacts >= 2);
    assert!(obstacle_clearance(&bare) < 1e-3);
}

#[test]
fn crossing_wedges_pass_each_other_without_contact() {
    let s = scenario(&world_text("crossing.toml"));
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let m = summary(&s, plant);
        assert_eq!(m.contacts, 0, "{plant:?}");
        assert!(m.min_separation.unwrap() >= 0.2 - 1e-3, "{plant:?}: {:?}", m.min_separation);
        assert!(m.converged_at_s.is_some_and(|t| t < 30.0), "{plant:?}: {:?}", m.converged_at_s);
    }
    let bare = scenario(&world_text("crossing.toml").replace("filter = \"cbf\"", "filter = \"none\""));
    let m = summary(&bare, PlantKind::Physics);
    assert!(m.contacts > 0 && m.filter_active.is_none(), "the bare crossing should collide: {m:?}");
}

/// On `ring-paper` nothing is in the way once the ring has settled: the
/// filter never acts then, and coverage is what it was without it.
#[test]
fn on_the_settled_ring_the_filter_is_idle() {
    let text = world_text("ring-paper.toml");
    let text = text.split("[expect]").next().unwrap().to_owned();
    let bare = summary(&scenario(&text), PlantKind::Physics);
    let safe = summary(&scenario(&(text + SAFETY)), PlantKind::Physics);
    assert_eq!(safe.filter_active_settled, Some(0.0));
    assert_eq!(safe.coverage_settled, bare.coverage_settled);
    assert_eq!(safe.contacts, 0);
}

/// Two agents on one line, driven at each other: slot 0 lies beyond agent 1
/// and slot 1 behind agent 0 on the same ray from VL1.
fn head_on(speed_min: f64) -> Scenario {
    scenario(&format!(
        r#"
[world]
duration = 40.0
dt = 0.01
settle_time = 20.0
[agent]
radius = 0.25
speed_min = {speed_min}
speed_max = 3.0
accel_max = 3.0
turn_rate_max_deg_s = 180.0
[formation]
leader = "path"
b1 = 2.0
slots = [{{ d = 9.0, alpha_deg = 0.0 }}, {{ d = 3.0, alpha_deg = 0.0 }}]
[formation.path]
kind = "line"
start = [0.0, 0.0]
velocity = [0.5, 0.0]
[initial]
poses = [
  {{ x = 2.0, y = 0.0, heading_deg = 0.0, speed = 1.0 }},
  {{ x = 10.0, y = 0.0, heading_deg = 180.0, speed = 1.0 }},
]
{SAFETY}"#
    ))
}

/// Head-on. With V_min > 0 neither can stop: both brake to V_min, no
/// command meets the barrier, the fallback turns each away and they slide
/// past. With V_min = 0 they can stop face to face at the margin: a
/// deadlock, detected after a second, counted, and broken by a detour to
/// the right. Either way: no contact, the margin kept, both at their slots.
#[test]
fn head_on_agents_pass_and_a_deadlock_is_detected_and_broken() {
    for (speed_min, deadlocks) in [(0.3, 0), (0.0, 1)] {
        let s = head_on(speed_min);
        for plant in [PlantKind::Physics, PlantKind::Kinematic] {
            let m = summary(&s, plant);
            let what = format!("V_min {speed_min} on {plant:?}");
            assert_eq!(m.contacts, 0, "{what}");
            assert!(m.min_separation.unwrap() >= 0.2 - 1e-3, "{what}: {:?}", m.min_separation);
            assert!(m.converged_at_s.is_some_and(|t| t < 15.0), "{what}: converged at {:?}", m.converged_at_s);
            assert_eq!(m.filter_deadlocks, Some(deadlocks), "{what}");
        }
    }
    // Without the filter they collide and never form.
    let bare = without_filter(&head_on(0.3));
    let m = summary(&bare, PlantKind::Physics);
    assert!(m.contacts > 0 && m.converged_at_s.is_none(), "{m:?}");
}

/// `s` without its safety filter.
fn without_filter(s: &Scenario) -> Scenario {
    Scenario { safety: None, ..s.clone() }
}

/// `filter = "none"` is today's behaviour exactly: the same trajectory, bit
/// for bit, as no `[safety]` table.
#[test]
fn filter_none_changes_nothing() {
    use vigil::sim::StepView;
    use vigil::sim::run::Observer;
    #[derive(Default)]
    struct Positions(Vec<u64>);
    impl Observer for Positions {
        fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
            self.0.extend(v.x.iter().chain(v.y).map(|p| p.to_bits()));
            Ok(())
        }
    }
    let text = world_text("obstacles.toml");
    let none = text.clone() + "\n[safety]\nfilter = \"none\"\nmargin = 0.5\n";
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let (mut a, mut b) = (Positions::default(), Positions::default());
        run(&scenario(&text), plant, &mut a, &mut |_| true).unwrap();
        run(&scenario(&none), plant, &mut b, &mut |_| true).unwrap();
        assert!(a.0 == b.0 && !a.0.is_empty(), "{plant:?}");
    }
}

/// Two agents in line at 2 m/s; the leader fails at 5 s and coasts to a
/// stop. The follower keeps the margin, its barrier knowing the failed
/// robot's braking, whatever the gain.
#[test]
fn a_failed_leader_that_brakes_is_kept_clear_of() {
    for gain in [2.0, 1.0, 0.5] {
        let s = scenario(&format!(
            r#"
[world]
duration = 30.0
dt = 0.01
[agent]
radius = 0.25
speed_min = 0.0
speed_max = 3.0
accel_max = 3.0
turn_rate_max_deg_s = 180.0
[formation]
leader = "path"
slots = [{{ d = 4.0, alpha_deg = 0.0 }}, {{ d = 2.0, alpha_deg = 0.0 }}]
[formation.path]
kind = "line"
start = [0.0, 0.0]
velocity = [2.0, 0.0]
[initial]
poses = [{{ x = 4.0, y = 0.0, speed = 2.0 }}, {{ x = 2.0, y = 0.0, speed = 2.0 }}]
[[event]]
at = 5.0
kind = "agent_fail"
agent = 0
[safety]
filter = "cbf"
gain = {gain}
"#
        ));
        for plant in [PlantKind::Physics, PlantKind::Kinematic] {
            let m = summary(&s, plant);
            assert_eq!(m.contacts, 0, "gain {gain} on {plant:?}");
            assert!(m.min_separation.unwrap() >= 0.2 - 1e-3, "gain {gain} on {plant:?}: {:?}", m.min_separation);
        }
    }
}

/// With the turn rate's change bounded (90°/s², a slow rate loop), the
/// filter turns only as far as the loop can reach in a step: the random
/// hexagons still never touch.
#[test]
fn a_slow_turn_rate_loop_is_within_the_filters_limits() {
    for seed in 1..=20 {
        let mut s = random_hexagon(seed, true);
        s.agent.turn_accel_max = 90f64.to_radians();
        for plant in [PlantKind::Physics, PlantKind::Kinematic] {
            let m = summary(&s, plant);
            assert_eq!(m.contacts, 0, "seed {seed} on {plant:?}");
            assert!(m.min_separation.unwrap() >= 0.2 - 1e-3, "seed {seed} on {plant:?}: {:?}", m.min_separation);
        }
    }
}
