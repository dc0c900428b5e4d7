//! The safety filter in crowds (issue 25): a ring of 12 agents, each
//! starting at the slot opposite its own, swaps to the far side through
//! the others and converges on both plants, the margin kept, no contact.

use std::fmt::Write;

mod common;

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

/// The antipodal swap of `agents` on a circle of 4 m (issue 25's
/// benchmark), seeded jitter of 5 cm and 3°, at `dt` (s), with `extra` TOML.
fn jittered_swap(agents: usize, seed: u64, dt: f64, extra: &str) -> String {
    format!(
        "[world]\nduration = 60.0\ndt = {dt}\nseed = {seed}\n\
         [agent]\nradius = 0.25\nspeed_max = 1.0\naccel_max = 2.0\nturn_rate_max_deg_s = 180.0\n{extra}\
         [scenario]\nkind = \"antipodal\"\nagents = {agents}\nradius = 4.0\n\
         [initial]\njitter = {{ position = 0.05, heading_deg = 3.0 }}\n"
    )
}

const FILTER: &str = "[safety]\nfilter = \"cbf\"\nmargin = 0.2\n";

/// Jittered crowds of 8 and 16, seeds 1–4, both plants, dt 0.01 and 0.1:
/// every agent arrives, no contact, and the closest surfaces stay within
/// 5 % of the margin. (Before the team was filtered together, an agent
/// squeezed between neighbours braked while its partner still counted on
/// its share: 0.047–0.124 m at N = 16.)
#[test]
fn jittered_crowds_keep_the_margin() {
    let mut closest = f64::INFINITY;
    for agents in [8, 16] {
        for seed in 1..=4 {
            for dt in [0.01, 0.1] {
                let text = format!("{}{FILTER}", jittered_swap(agents, seed, dt, ""));
                let s = vigil::world::parse(&text, "crowd.toml", Default::default()).unwrap();
                for plant in [PlantKind::Physics, PlantKind::Kinematic] {
                    let summary = run(&s, plant, &mut NoObserver, &mut |_| true).unwrap();
                    let separation = summary.min_separation.unwrap();
                    println!(
                        "N = {agents}, seed {seed}, dt {dt}, {}: {} arrived, mean {:.1} s, closest {separation:.4} m, \
                         {} contacts, {} infeasible, {} deadlocks",
                        plant.name(),
                        summary.arrived.unwrap(),
                        summary.arrival_time_mean.unwrap_or(f64::NAN),
                        summary.contacts,
                        summary.filter_infeasible.unwrap(),
                        summary.filter_deadlocks.unwrap()
                    );
                    assert_eq!(summary.success, Some(true), "N = {agents}, seed {seed}, dt {dt}, {}", plant.name());
                    assert_eq!(summary.contacts, 0);
                    assert!(separation >= 0.95 * 0.2, "N = {agents}, seed {seed}, dt {dt}: {separation}");
                    closest = closest.min(separation);
                }
            }
        }
    }
    println!("closest of all: {closest:.4} m");
}

/// Issue 25's item 4: 16 agents crowded on μ = 0.3 with a 90°/s² turn
/// loop, the law at 20 Hz and 0.1 s late. The filter keeps the margin, and
/// never lets them closer than they come without it.
#[test]
fn on_poor_grip_with_a_late_law_the_filter_keeps_the_margin_and_is_never_worse() {
    let hard =
        "turn_accel_max_deg_s2 = 90.0\nno_slip = { friction = 0.3 }\n[controller]\nperiod = 0.05\nlatency = 0.1\n";
    for seed in 1..=2 {
        let base = jittered_swap(16, seed, 0.01, hard);
        for plant in [PlantKind::Physics, PlantKind::Kinematic] {
            let closest = |text: &str| {
                let s = vigil::world::parse(text, "crowd.toml", Default::default()).unwrap();
                let summary = run(&s, plant, &mut NoObserver, &mut |_| true).unwrap();
                (summary.min_separation.unwrap(), summary.contacts, summary.arrived.unwrap())
            };
            let with = closest(&format!("{base}{FILTER}"));
            let without = closest(&base);
            println!(
                "seed {seed}, {}: with the filter {with:?}, without {without:?} (closest m, contacts, arrived)",
                plant.name()
            );
            assert!(with.0 >= 0.95 * 0.2 && with.1 == 0, "{with:?}");
            assert!(with.0 >= without.0, "{with:?} against {without:?}");
        }
    }
}

/// Where feasibility is lost, the command line says so on stderr: how
/// many agent-steps, and the first one's time, agent and place, which the
/// trajectory confirms (its `filtered` column reads 2 there).
#[test]
fn a_lost_feasibility_is_located_on_stderr() {
    let dir = common::cli::scratch("crowds", "infeasible");
    let world = dir.join("crowd.toml");
    std::fs::write(
        &world,
        format!("{}{FILTER}", jittered_swap(16, 1, 0.1, "").replace("dt = 0.1\n", "dt = 0.1\nrecord_every = 1\n")),
    )
    .unwrap();
    let out = dir.join("out");
    let run = common::cli::vigil(&["run", world.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    let line = stderr.lines().find(|l| l.contains("no command meeting every barrier")).expect(&stderr);
    println!("{line}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let count = summary["filter_infeasible"].as_u64().unwrap();
    assert!(count > 0 && line.contains(&format!("on {count} agent-steps")), "{line}");
    // "the first in the step to t = T s, agent A at (X, Y) m"
    let tail = line.split("the first in the step to t = ").nth(1).unwrap();
    let time: f64 = tail.split(' ').next().unwrap().parse().unwrap();
    let agent: usize = tail.split("agent ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let first = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|f| f.last() == Some(&"2"))
        .expect("an infeasible row");
    assert!((first[0].parse::<f64>().unwrap() - time).abs() < 0.006, "{first:?} against t = {time}");
    assert_eq!(first[1].parse::<usize>().unwrap(), agent);
    // Quiet runs say nothing.
    let quiet = common::cli::vigil(&["run", world.to_str().unwrap(), "--quiet"]);
    assert!(!String::from_utf8_lossy(&quiet.stderr).contains("barrier"));
}
