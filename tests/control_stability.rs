//! Where the paper's gains (λ = 1, γ = 2) stop converging under a
//! controller period (zero-order hold) and a latency, on the Fig. 2
//! hexagon and the Fig. 5(b) ring, both plants. The limits are the ones
//! the README and `formation::law` state.

use std::path::Path;

use vigil::sim::run::{NoObserver, run};
use vigil::sim::{PlantKind, Summary};
use vigil::world::{self, Overrides};

/// `world` (shipped) with `[controller]` keys, run for 80 s on `plant`.
fn with(world_name: &str, controller: &str, plant: PlantKind) -> Summary {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(world_name);
    let text = std::fs::read_to_string(path).unwrap();
    let text: String = text.lines().take_while(|l| *l != "[expect]").map(|l| format!("{l}\n")).collect();
    let text = text.replacen("[controller]\n", &format!("[controller]\n{controller}\n"), 1);
    let s = world::parse(&text, world_name, Overrides { duration: Some(80.0), ..Overrides::default() }).unwrap();
    run(&s, plant, &mut NoObserver, &mut |_| true).unwrap()
}

const PLANTS: [PlantKind; 2] = [PlantKind::Kinematic, PlantKind::Physics];

#[test]
fn the_hexagon_converges_up_to_a_half_second_period_and_300_ms_latency() {
    for plant in PLANTS {
        let ok = with("hexagon.toml", "period = 0.5", plant);
        assert!(ok.converged_at_s.is_some_and(|t| t < 20.0), "{plant:?}: period 0.5 s: {:?}", ok.converged_at_s);
        let bad = with("hexagon.toml", "period = 0.7", plant);
        assert!(bad.converged_at_s.is_none(), "{plant:?}: period 0.7 s converged");
        let ok = with("hexagon.toml", "latency = 0.3", plant);
        assert!(ok.converged_at_s.is_some_and(|t| t < 20.0), "{plant:?}: latency 0.3 s: {:?}", ok.converged_at_s);
        let bad = with("hexagon.toml", "latency = 0.4", plant);
        assert!(bad.converged_at_s.is_none(), "{plant:?}: latency 0.4 s converged");
    }
}

#[test]
fn the_ring_keeps_the_target_up_to_a_400_ms_period_and_200_ms_latency() {
    for plant in PLANTS {
        let ok = with("ring-paper.toml", "period = 0.4", plant);
        assert!(ok.converged_at_s.is_some(), "{plant:?}: period 0.4 s did not converge");
        assert_eq!(ok.coverage_settled, Some(1.0), "{plant:?}: period 0.4 s");
        let bad = with("ring-paper.toml", "period = 0.5", plant);
        assert!(bad.coverage_settled.unwrap() < 0.9, "{plant:?}: period 0.5 s kept {:?}", bad.coverage_settled);
        let ok = with("ring-paper.toml", "latency = 0.2", plant);
        assert!(ok.converged_at_s.is_some(), "{plant:?}: latency 0.2 s did not converge");
        assert_eq!(ok.coverage_settled, Some(1.0), "{plant:?}: latency 0.2 s");
        // 0.3 s still converges, late, and no longer keeps the target throughout.
        let late = with("ring-paper.toml", "latency = 0.3", plant);
        assert!(late.coverage_settled.unwrap() < 0.95, "{plant:?}: latency 0.3 s: {:?}", late.coverage_settled);
        let bad = with("ring-paper.toml", "latency = 0.4", plant);
        assert!(bad.converged_at_s.is_none() && bad.coverage_settled.unwrap() < 0.6, "{plant:?}: latency 0.4 s");
    }
}
