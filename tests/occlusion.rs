//! Line of sight (`[agent] sensor = { occlusion, occluded_by_agents }`):
//! both plants against a segment–shape test written here, at 10,000
//! random poses among random boxes, circles, concave polygons and robots; a target walled in
//! from every agent is never covered, and with `occlusion = false` the run
//! is the one without walls; the courtyard's figures.

use std::path::Path;

use vigil::geometry::Vec2;
use vigil::rng::Rng;
use vigil::sim::run::{NoObserver, kinematic_plant, physics_plant, run};
use vigil::sim::{PlantKind, StepSink, StepView, Summary};
use vigil::world::{self, Obstacle, Overrides, Scenario};

/// Whether the segment from `a` to `b` meets the open disc (`centre`,
/// `radius`), or starts inside it: the roots of |a + t(b − a) − c|² = R².
fn segment_crosses_circle(a: Vec2, b: Vec2, centre: Vec2, radius: f64) -> bool {
    let (d, f) = (b - a, a - centre);
    let (qa, qb, qc) = (d.dot(&d), 2.0 * f.dot(&d), f.dot(&f) - radius * radius);
    if qc < 0.0 {
        return true;
    }
    let disc = qb * qb - 4.0 * qa * qc;
    if qa == 0.0 || disc <= 0.0 {
        return false;
    }
    let (t0, t1) = ((-qb - disc.sqrt()) / (2.0 * qa), (-qb + disc.sqrt()) / (2.0 * qa));
    t0 <= 1.0 && t1 >= 0.0
}

/// Whether the segments p1–p2 and q1–q2 cross (orientation tests).
fn segments_cross(p1: Vec2, p2: Vec2, q1: Vec2, q2: Vec2) -> bool {
    let orient = |a: Vec2, b: Vec2, c: Vec2| (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    let (d1, d2) = (orient(q1, q2, p1), orient(q1, q2, p2));
    let (d3, d4) = (orient(p1, p2, q1), orient(p1, p2, q2));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Whether the segment meets the turned box: an end inside it, or a
/// crossing of one of its four edges.
fn segment_crosses_box(a: Vec2, b: Vec2, centre: Vec2, half: Vec2, angle: f64) -> bool {
    let (s, c) = angle.sin_cos();
    let corner = |u: f64, v: f64| centre + Vec2::new(u * half.x * c - v * half.y * s, u * half.x * s + v * half.y * c);
    let corners = [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
    let inside = |p: Vec2| {
        let d = p - centre;
        (d.x * c + d.y * s).abs() < half.x && (-d.x * s + d.y * c).abs() < half.y
    };
    inside(a) || inside(b) || (0..4).any(|k| segments_cross(a, b, corners[k], corners[(k + 1) % 4]))
}

/// Whether the segment meets the simple polygon `outline`: an end inside
/// it (even–odd rule), or a crossing of one of its edges.
fn segment_crosses_polygon(a: Vec2, b: Vec2, outline: &[Vec2]) -> bool {
    let n = outline.len();
    let inside = |p: Vec2| {
        let mut odd = false;
        for k in 0..n {
            let (u, v) = (outline[k], outline[(k + 1) % n]);
            if (u.y > p.y) != (v.y > p.y) && p.x < u.x + (p.y - u.y) / (v.y - u.y) * (v.x - u.x) {
                odd = !odd;
            }
        }
        odd
    };
    inside(a) || inside(b) || (0..n).any(|k| segments_cross(a, b, outline[k], outline[(k + 1) % n]))
}

/// One step's sightings as a plant reports them.
#[derive(Default)]
struct Sightings {
    seen: Vec<bool>,
    blocked: Vec<bool>,
}

impl StepSink for Sightings {
    fn record(&mut self, view: &StepView<'_>) {
        self.seen = view.sees_target.expect("a target and sensors").to_vec();
        // None: nothing can block a line in this world.
        self.blocked = view.blocked.map_or(vec![false; self.seen.len()], <[bool]>::to_vec);
    }
}

/// A world of `agents` robots at random poses round a target at the
/// origin, among six random boxes, circles and star-shaped (concave)
/// polygons, with a sensor that holds
/// the target from anywhere within 40 m; robots occlude when `by_agents`.
fn random_world(rng: &mut Rng, agents: usize, by_agents: bool) -> String {
    let mut w = format!(
        "[world]\nduration = 1.0\ndt = 0.01\n\n[agent]\nradius = 0.25\n\
         sensor = {{ fov_deg = 360.0, range_max = 40.0, occlusion = true, occluded_by_agents = {by_agents} }}\n\n\
         [target]\nx = 0.0\ny = 0.0\nspeed = 1.0\n\n[formation]\nleader = \"target\"\nradius = 5.0\nagents = {agents}\n\n\
         [initial]\nposes = ["
    );
    for _ in 0..agents {
        let (x, y, h) = (rng.uniform(-15.0, 15.0), rng.uniform(-15.0, 15.0), rng.uniform(-180.0, 180.0));
        w.push_str(&format!("{{ x = {x}, y = {y}, heading_deg = {h} }}, "));
    }
    w.push_str("]\n");
    for k in 0..6 {
        let (x, y) = (rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0));
        if k % 3 == 0 {
            let (sx, sy, a) = (rng.uniform(0.2, 4.0), rng.uniform(0.2, 4.0), rng.uniform(-180.0, 180.0));
            w.push_str(&format!(
                "\n[[obstacle]]\nshape = \"box\"\ncenter = [{x}, {y}]\nsize = [{sx}, {sy}]\nangle_deg = {a}\n"
            ));
        } else if k % 3 == 1 {
            let r = rng.uniform(0.2, 2.0);
            w.push_str(&format!("\n[[obstacle]]\nshape = \"circle\"\ncenter = [{x}, {y}]\nradius = {r}\n"));
        } else {
            // Corners at increasing angles, random radii: simple, mostly concave.
            let corners: Vec<String> = (0..7)
                .map(|c| {
                    let (a, r) = (f64::from(c) * std::f64::consts::TAU / 7.0, rng.uniform(0.4, 2.5));
                    format!("[{}, {}]", x + r * a.cos(), y + r * a.sin())
                })
                .collect();
            w.push_str(&format!("\n[[obstacle]]\nshape = \"polygon\"\npoints = [{}]\n", corners.join(", ")));
        }
    }
    w
}

/// What this file's own test says of agent `i`'s line to the target.
fn expected_blocked(s: &Scenario, i: usize, by_agents: bool) -> bool {
    let target = s.target.as_ref().unwrap().position;
    let p = s.initial[i].position();
    let walls = s.obstacles.iter().any(|o| match *o {
        Obstacle::Circle { center, radius } => segment_crosses_circle(p, target, center, radius),
        Obstacle::Box { center, half_extents, angle } => segment_crosses_box(p, target, center, half_extents, angle),
        Obstacle::Polygon(ref polygon) => segment_crosses_polygon(p, target, polygon.outline()),
    });
    let robots = by_agents
        && (0..s.initial.len())
            .any(|j| j != i && segment_crosses_circle(p, target, s.initial[j].position(), s.agent.radius));
    walls || robots
}

#[test]
fn both_plants_block_exactly_the_lines_an_independent_test_blocks_at_10_000_poses() {
    let mut rng = Rng::new(20_261_222);
    let (mut checked, mut blocked_lines, mut mismatches) = (0usize, 0usize, Vec::new());
    for world_index in 0..100 {
        let by_agents = world_index % 2 == 1;
        let text = random_world(&mut rng, 100, by_agents);
        let s = world::parse(&text, "random.toml", Overrides::default()).unwrap();
        let mut physics = Sightings::default();
        physics_plant(&s).unwrap().record(&mut physics);
        let mut kinematic = Sightings::default();
        let (plant, mut probe) = kinematic_plant(&s);
        probe.record(&plant, &mut kinematic);
        for i in 0..s.initial.len() {
            let in_range = s.initial[i].position().norm() <= 40.0;
            assert!(in_range, "every footprint holds the target");
            let want = expected_blocked(&s, i, by_agents);
            blocked_lines += usize::from(want);
            for (plant, got) in [("physics", &physics), ("kinematic", &kinematic)] {
                if got.blocked[i] != want || got.seen[i] == want {
                    mismatches.push(format!("world {world_index} agent {i} ({plant}): want blocked {want}"));
                }
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 10_000);
    assert!(mismatches.is_empty(), "{} mismatches: {:?}", mismatches.len(), &mismatches[..mismatches.len().min(5)]);
    // Both outcomes are well represented (measured: 5,309 blocked).
    assert!((2_000..8_000).contains(&blocked_lines), "{blocked_lines} blocked");
}

/// A target inside a square pen of walls 3 m from it, the ring of six at
/// 5 m outside them, looking in; `sensor_extra` is appended to the sensor
/// and `tables` to the world.
fn pen(sensor_extra: &str, walls: bool, tables: &str) -> Scenario {
    let mut w = format!(
        "[world]\nduration = 60.0\ndt = 0.02\nseed = 3\nsettle_time = 20.0\n\n[agent]\nspeed_min = 0.1\n\
         sensor = {{ fov_deg = 90.0, range_min = 2.0, range_max = 8.0, axis_deg = -90.0{sensor_extra} }}\n\n\
         [target]\nx = 0.0\ny = 0.0\nspeed = 0.001\n\n\
         [formation]\nleader = \"target\"\nspin_deg_s = -4.5\nradius = 5.0\nagents = 6\n\n[initial]\nat_slots = true\n"
    );
    if walls {
        for (centre, size) in [
            ("[3.0, 0.0]", "[0.2, 6.2]"),
            ("[-3.0, 0.0]", "[0.2, 6.2]"),
            ("[0.0, 3.0]", "[6.2, 0.2]"),
            ("[0.0, -3.0]", "[6.2, 0.2]"),
        ] {
            w.push_str(&format!("\n[[obstacle]]\nshape = \"box\"\ncenter = {centre}\nsize = {size}\n"));
        }
    }
    w.push_str(tables);
    world::parse(&w, "pen.toml", Overrides::default()).unwrap()
}

fn summary(s: &Scenario, plant: PlantKind) -> Summary {
    run(s, plant, &mut NoObserver, &mut |_| true).unwrap()
}

#[test]
fn a_target_walled_in_from_every_agent_is_never_covered() {
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let walled = summary(&pen("", true, ""), plant);
        assert_eq!(walled.coverage, Some(0.0), "{plant:?}");
        // Every settled step had footprints on the target, all behind walls.
        assert!((walled.occluded_s.unwrap() - 40.02).abs() < 1e-9, "{plant:?}: {:?}", walled.occluded_s);
        assert_eq!(walled.los_blocked, Some(1.0));
        // Seeing through the walls: the run without them, metric for metric.
        let through = summary(&pen(", occlusion = false", true, ""), plant);
        let open = summary(&pen("", false, ""), plant);
        assert_eq!(through.coverage, Some(1.0), "{plant:?}");
        assert_eq!((through.occluded_s, through.los_blocked), (None, None));
        assert_eq!(through.coverage_settled, open.coverage_settled);
        assert_eq!(through.distance_error_rms, open.distance_error_rms, "{plant:?}");
        assert_eq!(through.angle_error_rms_deg, open.angle_error_rms_deg, "{plant:?}");
    }
}

#[test]
fn a_robot_in_the_line_of_sight_blocks_it_only_when_robots_occlude() {
    for by_agents in [false, true] {
        let text = format!(
            "[world]\nduration = 1.0\ndt = 0.01\n\n[agent]\n\
             sensor = {{ fov_deg = 360.0, range_max = 40.0, occluded_by_agents = {by_agents} }}\n\n\
             [target]\nx = 0.0\ny = 0.0\nspeed = 1.0\n\n[formation]\nleader = \"target\"\nradius = 5.0\nagents = 3\n\n\
             [initial]\nposes = [{{ x = -10.0, y = 0.1 }}, {{ x = -5.0, y = 0.0 }}, {{ x = 0.0, y = 5.0 }}]\n"
        );
        let s = world::parse(&text, "row.toml", Overrides::default()).unwrap();
        let mut physics = Sightings::default();
        physics_plant(&s).unwrap().record(&mut physics);
        let mut kinematic = Sightings::default();
        let (plant, mut probe) = kinematic_plant(&s);
        probe.record(&plant, &mut kinematic);
        for got in [&physics, &kinematic] {
            // Agent 0 looks past agent 1's body; agent 1 and agent 2 look clear.
            assert_eq!(got.blocked, [by_agents, false, false]);
            assert_eq!(got.seen, [!by_agents, true, true]);
        }
    }
}

#[test]
fn detections_obey_the_same_line_of_sight() {
    let tracking = "\n[tracking]\nrange_sigma = 0.1\nbearing_sigma_deg = 1.0\n";
    for extra in ["", ", occlusion = false"] {
        let s = pen(extra, true, tracking);
        let mut physics = physics_plant(&s).unwrap();
        let (mut kinematic, _) = kinematic_plant(&s);
        for _ in 0..500 {
            physics.step();
            kinematic.step(s.dt);
        }
        let fused = |sensing: Option<&vigil::sim::sensing::TargetSensing>| sensing.unwrap().tracker().fused_count();
        let (p, k) = (fused(physics.sensing()), fused(kinematic.sensing()));
        if extra.is_empty() {
            assert_eq!((p, k), (0, 0), "no detection through the walls");
        } else {
            // Six sensors on the target for 500 steps.
            assert!(p > 2_000 && k > 2_000, "{p} and {k} detections");
        }
    }
}

fn courtyard(occlusion: bool) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/courtyard.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let text = if occlusion { text } else { text.replace("occlusion = true", "occlusion = false") };
    world::parse(&text, "courtyard.toml", Overrides::default()).unwrap()
}

#[test]
fn the_courtyard_loses_what_the_pillars_hide_and_both_plants_agree() {
    let hidden = courtyard(true);
    let (physics, kinematic) = (summary(&hidden, PlantKind::Physics), summary(&hidden, PlantKind::Kinematic));
    for s in [&physics, &kinematic] {
        // README, "Line of sight": 0.942 and 4.89 s.
        assert!((s.coverage_settled.unwrap() - 0.942).abs() < 0.005, "{:?}", s.coverage_settled);
        assert!((s.occluded_s.unwrap() - 4.89).abs() < 0.05, "{:?}", s.occluded_s);
        assert_eq!(s.contacts, 0);
    }
    assert_eq!(physics.coverage_settled, kinematic.coverage_settled);
    let seeing = courtyard(false);
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let s = summary(&seeing, plant);
        assert_eq!(s.coverage_settled, Some(1.0), "{plant:?}");
        assert_eq!(s.occluded_s, None);
    }
}
