//! Polygon and polyline obstacles (`shape = "polygon"`, `"polyline"`): a
//! square polygon is the box it outlines on both plants, with and without
//! the safety filter; a concave building stops agents at its outline and
//! the filter keeps them clear of it; a polyline is its boxes.

use std::path::Path;

use vigil::geometry::Vec2;
use vigil::sim::run::{NoObserver, kinematic_plant, physics_plant, run};
use vigil::sim::{PlantKind, Summary};
use vigil::world::{self, Obstacle, Overrides, Scenario};

fn shipped(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name)).unwrap()
}

fn parse(text: &str) -> Scenario {
    world::parse(text, "polygons.toml", Overrides::default()).unwrap()
}

/// `text` with its turned box (the short wall of obstacles.toml) written
/// as the polygon of its four corners.
fn box_as_polygon(text: &str) -> String {
    let (centre, half, angle) = (Vec2::new(22.0, -3.0), Vec2::new(0.3, 0.8), 60f64.to_radians());
    let (s, c) = angle.sin_cos();
    let corners: Vec<String> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|&(u, v): &(f64, f64)| {
            let (x, y) = (u * half.x, v * half.y);
            format!("[{}, {}]", centre.x + c * x - s * y, centre.y + s * x + c * y)
        })
        .collect();
    let old = "shape = \"box\"\ncenter = [22.0, -3.0]\nsize = [0.6, 1.6]\nangle_deg = 60.0";
    assert!(text.contains(old), "the shipped wall");
    text.replace(old, &format!("shape = \"polygon\"\npoints = [{}]", corners.join(", ")))
}

/// The largest distance between the two worlds' agents at any step, m, on
/// `plant`, and each world's summary.
fn apart(a: &Scenario, b: &Scenario, plant: PlantKind) -> (f64, Summary, Summary) {
    let steps = (a.duration / a.dt).round() as usize;
    let mut worst = 0.0_f64;
    match plant {
        PlantKind::Physics => {
            let (mut p, mut q) = (physics_plant(a).unwrap(), physics_plant(b).unwrap());
            for _ in 0..steps {
                p.step();
                q.step();
                for i in 0..a.initial.len() {
                    worst = worst.max((p.agent(i).position() - q.agent(i).position()).norm());
                }
            }
        }
        PlantKind::Kinematic => {
            let ((mut p, _), (mut q, _)) = (kinematic_plant(a), kinematic_plant(b));
            for _ in 0..steps {
                p.step(a.dt);
                q.step(b.dt);
                for i in 0..a.initial.len() {
                    worst = worst.max((p.agent(i).position() - q.agent(i).position()).norm());
                }
            }
        }
    }
    let summary = |s: &Scenario| run(s, plant, &mut NoObserver, &mut |_| true).unwrap();
    (worst, summary(a), summary(b))
}

#[test]
fn a_square_polygon_is_the_box_it_outlines() {
    for world in ["obstacles.toml", "obstacles-safe.toml"] {
        let text = shipped(world);
        let (boxed, outlined) = (parse(&text), parse(&box_as_polygon(&text)));
        assert!(matches!(outlined.obstacles[1], Obstacle::Polygon(_)));
        for plant in [PlantKind::Physics, PlantKind::Kinematic] {
            let (worst, a, b) = apart(&boxed, &outlined, plant);
            assert!(worst < 1e-9, "{world} {plant:?}: agents {worst:.3e} m apart");
            assert_eq!(a.contacts, b.contacts, "{world} {plant:?}");
            let (ca, cb) = (a.min_clearance_obstacles.unwrap(), b.min_clearance_obstacles.unwrap());
            assert!((ca - cb).abs() < 1e-9, "{world} {plant:?}: clearance {ca} vs {cb}");
        }
    }
}

/// `text` with its short wall replaced by an L-shaped building (concave),
/// 3 m by 3 m, its arms 1 m thick, its notch open towards the hexagon
/// coming at it (`notch_ahead`) or away from it.
fn with_building(text: &str, notch_ahead: bool) -> String {
    let old = "shape = \"box\"\ncenter = [22.0, -3.0]\nsize = [0.6, 1.6]\nangle_deg = 60.0";
    let l = if notch_ahead {
        "shape = \"polygon\"\npoints = [[21.0, -5.0], [24.0, -5.0], [24.0, -2.0], [23.0, -2.0], [23.0, -4.0], [21.0, -4.0]]"
    } else {
        "shape = \"polygon\"\npoints = [[21.0, -5.0], [24.0, -5.0], [24.0, -4.0], [22.0, -4.0], [22.0, -2.0], [21.0, -2.0]]"
    };
    text.replace(old, l)
}

#[test]
fn a_concave_building_stops_agents_at_its_outline_and_the_filter_keeps_its_margin() {
    let plain = parse(&with_building(&shipped("obstacles.toml"), true));
    let Obstacle::Polygon(building) = &plain.obstacles[1] else { panic!("a polygon") };
    assert_eq!(building.parts().len(), 2, "an L is two convex parts");
    // Driven into it (no avoidance): agents stop at the walls.
    let mut plant = physics_plant(&plain).unwrap();
    let mut deepest = f64::NEG_INFINITY;
    for _ in 0..(plain.duration / plain.dt).round() as usize {
        plant.step();
        for i in 0..plain.initial.len() {
            let gap = building.signed_distance(plant.agent(i).position()) - plain.agent.radius;
            deepest = deepest.max(-gap);
        }
    }
    let summary = run(&plain, PlantKind::Physics, &mut NoObserver, &mut |_| true).unwrap();
    assert!(summary.contacts > 0, "the hexagon runs into the building");
    // Measured: 2.4 mm, where the 3 m box of its outline's extent gives
    // 3.6 mm (agents pressed against the wall by the others).
    assert!(deepest < 5e-3, "an agent {deepest:.2e} m inside the building");
    assert!((summary.max_penetration - deepest.max(0.0)).abs() < 5e-3);
    // With the filter: no contact, the margin kept (0.2 m, less what the
    // braking fallback loses; measured 0.173 m, as for the 3 m box). (A
    // notch open to the hexagon is a dead end the filter does not plan its
    // way out of: agents that can slow to 0.3 m/s only are caught in it.)
    let safe = parse(&with_building(&shipped("obstacles-safe.toml"), false));
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let s = run(&safe, plant, &mut NoObserver, &mut |_| true).unwrap();
        assert_eq!(s.contacts, 0, "{plant:?}");
        let clearance = s.min_clearance_obstacles.unwrap();
        assert!(clearance > 0.15, "{plant:?}: {clearance} m from the building");
    }
}

#[test]
fn a_polyline_is_the_walls_along_it() {
    let text = "[world]\nduration = 1.0\ndt = 0.01\n[agent]\n[formation]\nleader = \"path\"\nslots = [{ d = 1.0, alpha_deg = 0.0 }]\n\
                [formation.path]\nkind = \"line\"\nstart = [0.0, 0.0]\nvelocity = [1.0, 0.0]\n\
                [[obstacle]]\nshape = \"polyline\"\npoints = [[0.0, 5.0], [4.0, 5.0], [4.0, 8.0]]\nthickness = 0.2\n";
    let s = parse(text);
    assert_eq!(s.obstacles.len(), 2);
    let Obstacle::Box { center, half_extents, angle } = s.obstacles[0] else { panic!("a box") };
    assert_eq!((center, half_extents, angle), (Vec2::new(2.0, 5.0), Vec2::new(2.1, 0.1), 0.0));
    let Obstacle::Box { center, half_extents, angle } = s.obstacles[1] else { panic!("a box") };
    assert!((center - Vec2::new(4.0, 6.5)).norm() < 1e-15 && (half_extents - Vec2::new(1.6, 0.1)).norm() < 1e-15);
    assert!((angle - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    // The corner is closed: its outer point is inside a wall.
    assert!(s.obstacles.iter().any(|o| o.signed_gap(Vec2::new(4.09, 4.91)) < 0.0));
}
