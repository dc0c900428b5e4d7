//! The safety filter in crowds (issue 25): a ring of 12 agents, each
//! starting at the slot opposite its own, swaps to the far side through
//! the others and converges on both plants, the margin kept, no contact.

use std::fmt::Write;

use vigil::sim::run::{NoObserver, PlantKind, run};

/// The ring of `agents` at `radius` (m) around leaders moving at 0.3 m/s,
/// each agent starting at the slot opposite its own, moving with the ring.
fn swap(agents: usize, radius: f64) -> String {
    let mut poses = String::new();
    let mut slots = String::new();
    for k in 0..agents {
        let a = std::f64::consts::TAU * k as f64 / agents as f64;
        let opposite = a + std::f64::consts::PI;
        let _ = write!(
            poses,
            "{{ x = {:.6}, y = {:.6}, heading_deg = 0.0, speed = 0.3 }}, ",
            radius * opposite.cos(),
            radius * opposite.sin()
        );
        let _ = write!(slots, "{{ d = {radius}, alpha_deg = {:.6} }}, ", a.to_degrees());
    }
    format!(
        "[world]\nduration = 100.0\ndt = 0.01\nseed = 1\n\
         [agent]\nradius = 0.25\nspeed_min = 0.0\nspeed_max = 1.0\naccel_max = 2.0\nturn_rate_max_deg_s = 180.0\n\
         [formation]\nleader = \"path\"\npath = {{ kind = \"line\", start = [0.0, 0.0], velocity = [0.3, 0.0] }}\n\
         slots = [{slots}]\n[initial]\nposes = [{poses}]\n[safety]\nfilter = \"cbf\"\nmargin = 0.2\n"
    )
}

#[test]
fn a_ring_of_12_swapping_to_the_far_side_converges() {
    let s = vigil::world::parse(&swap(12, 3.0), "swap.toml", Default::default()).unwrap();
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let summary = run(&s, plant, &mut NoObserver, &mut |_| true).unwrap();
        println!(
            "ring of 12 swapping, {}: converged at {:?} s, closest {:.4} m, {} contacts, {} deadlocks, {} infeasible",
            plant.name(),
            summary.converged_at_s,
            summary.min_separation.unwrap(),
            summary.contacts,
            summary.filter_deadlocks.unwrap(),
            summary.filter_infeasible.unwrap()
        );
        assert!(summary.converged_at_s.is_some_and(|t| t < 40.0), "{}: {:?}", plant.name(), summary.converged_at_s);
        assert_eq!(summary.contacts, 0);
        assert!(summary.min_separation.unwrap() >= 0.95 * 0.2);
    }
}
