//! `[target] behaviour = "evade"`: a target that runs from the nearest
//! robot. The same seed gives the same run and another seed another; it
//! never leaves its arena, over seeds, on both plants, however the ring
//! herds it; the N_I* ring of worlds/evader.toml keeps it in view.

use std::path::Path;

use vigil::geometry::Vec2;
use vigil::sim::run::{Observer, run};
use vigil::sim::{PlantKind, StepView, Summary};
use vigil::world::{self, Overrides, Scenario};

/// The target's position at every step.
#[derive(Default)]
struct TargetPath(Vec<Vec2>);

impl Observer for TargetPath {
    fn observe(&mut self, _: &StepView<'_>) -> Result<(), String> {
        Ok(())
    }

    fn every_step(&mut self, view: &StepView<'_>) {
        self.0.push(view.target.expect("a target").position);
    }
}

fn evader(seed: u64, arena: Option<&str>) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/evader.toml");
    let mut text = std::fs::read_to_string(path).unwrap();
    if let Some(arena) = arena {
        text = text.replace("arena = { x = [-60.0, 60.0], y = [-60.0, 60.0] }", arena);
    }
    world::parse(&text, "evader.toml", Overrides { seed: Some(seed), ..Overrides::default() }).unwrap()
}

fn target_path(s: &Scenario, plant: PlantKind) -> (Vec<Vec2>, Summary) {
    let mut path = TargetPath::default();
    let summary = run(s, plant, &mut path, &mut |_| true).unwrap();
    (path.0, summary)
}

#[test]
fn the_same_seed_gives_the_same_evasion_and_another_seed_another() {
    for plant in [PlantKind::Kinematic, PlantKind::Physics] {
        let (a, _) = target_path(&evader(1, None), plant);
        let (b, _) = target_path(&evader(1, None), plant);
        let (c, _) = target_path(&evader(2, None), plant);
        assert_eq!(a, b, "{plant:?}");
        let apart = a.iter().zip(&c).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max);
        assert!(apart > 1.0, "{plant:?}: seeds 1 and 2 only {apart} m apart");
    }
}

#[test]
fn it_never_leaves_its_arena() {
    // A 30 m square: 2R = 5.3 m at 1.4 m/s and 30°/s, so the walls matter.
    let arena = "arena = { x = [-15.0, 15.0], y = [-15.0, 15.0] }";
    let mut nearest_wall = f64::INFINITY;
    for seed in 1..=6 {
        for plant in [PlantKind::Kinematic, PlantKind::Physics] {
            let (path, summary) = target_path(&evader(seed, Some(arena)), plant);
            for p in &path {
                let wall = (15.0 - p.x.abs()).min(15.0 - p.y.abs());
                assert!(wall > 0.0, "seed {seed} {plant:?}: the target at {p:?}");
                nearest_wall = nearest_wall.min(wall);
            }
            // (Herded against the walls at 30°/s the ring can lose it:
            // coverage_settled 0.78 for seed 3 on the kinematic plant.)
            assert!(summary.coverage_settled.is_some());
        }
    }
    // It did reach the walls' margin (within 2R = 5.35 m) and turn back.
    assert!(nearest_wall < 5.35, "nearest wall {nearest_wall} m");
}

#[test]
fn the_paper_ring_keeps_the_evader_in_view() {
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let (path, s) = target_path(&evader(1, None), plant);
        // README, "An evading target": always seen once settled.
        assert_eq!(s.coverage_settled, Some(1.0), "{plant:?}");
        assert_eq!(s.contacts, 0, "{plant:?}");
        // It does run: its heading turns through full circles (measured 20 rad
        // on the kinematic plant).
        let turned: f64 = path
            .windows(3)
            .map(|w| {
                let (a, b) = (w[1] - w[0], w[2] - w[1]);
                vigil::geometry::cross(a, b).atan2(a.dot(&b)).abs()
            })
            .sum();
        assert!(turned > 2.0 * std::f64::consts::TAU, "{plant:?}: turned {turned} rad");
    }
}
