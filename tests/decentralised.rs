//! Each agent its own estimate (`[tracking] fusion = "local" | "ci"`,
//! `[communication]`): on a complete lossless radio covariance
//! intersection keeps the ring as the shared filter does; its estimates
//! stay consistent where lone ones are lost; a radio too short to link
//! neighbours is no radio; the radio delivers 1 − drop of what it sends.

use std::path::Path;

use vigil::sim::run::{kinematic_plant, run};
use vigil::sim::{PlantKind, Summary};
use vigil::world::{self, Overrides, Scenario};

/// ring-paper-tracked.toml without its `[expect]`, with `fusion` in its
/// `[tracking]` table and `communication` as its `[communication]` table
/// (none if empty), with `seed` and run for `duration` s.
fn variant(fusion: &str, communication: &str, seed: u64, duration: f64) -> Scenario {
    variant_from(fusion, communication, seed, duration, None)
}

/// The same, its `[initial]` table replaced by `initial` when given.
fn variant_from(fusion: &str, communication: &str, seed: u64, duration: f64, initial: Option<&str>) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/ring-paper-tracked.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let mut kept = String::new();
    let mut skipping = false;
    for line in text.lines() {
        if line.starts_with('[') {
            skipping = line == "[expect]" || (initial.is_some() && line == "[initial]");
        }
        if !skipping {
            kept.push_str(line);
            kept.push('\n');
            if line == "[tracking]" && !fusion.is_empty() {
                kept.push_str(&format!("fusion = \"{fusion}\"\n"));
            }
        }
    }
    if !communication.is_empty() {
        kept.push_str(&format!("\n[communication]\n{communication}\n"));
    }
    if let Some(initial) = initial {
        kept.push_str(&format!("\n[initial]\n{initial}\n"));
    }
    world::parse(&kept, "decentralised.toml", Overrides { seed: Some(seed), duration: Some(duration) }).unwrap()
}

fn summary(s: &Scenario, plant: PlantKind) -> Summary {
    run(s, plant, &mut vigil::sim::run::NoObserver, &mut |_| true).unwrap()
}

const COMPLETE: &str = "topology = \"complete\"";

#[test]
fn ci_on_a_complete_lossless_radio_keeps_the_ring_as_the_shared_filter_does() {
    for plant in [PlantKind::Kinematic, PlantKind::Physics] {
        let shared = summary(&variant("", "", 1, 120.0), plant);
        let ci = summary(&variant("ci", COMPLETE, 1, 120.0), plant);
        let (s, c) = (shared.track_error_rms.unwrap(), ci.track_error_rms.unwrap());
        println!("{plant:?}: track error rms shared {s:.4} m, ci (worst agent) {c:.4} m");
        assert!(ci.coverage_settled.unwrap() >= 0.999, "{:?}", ci.coverage_settled);
        assert!(c <= 1.5 * s, "ci {c} against shared {s}");
        // Everyone hears everyone every step: the estimates agree to well under a millimetre.
        assert!(ci.estimate_disagreement_max.unwrap() < 1e-3, "{:?}", ci.estimate_disagreement_max);
        assert_eq!(ci.messages_sent, ci.messages_delivered);
        assert_eq!(ci.link_fraction, Some(1.0));
        assert_eq!(shared.messages_sent, None);
        assert_eq!(shared.estimate_disagreement_max, None);
    }
}

/// Mean NEES of every agent's estimate against the true target over the
/// settled part of the run (every 10th step), and the worst agent's
/// track error rms.
fn consistency(s: &Scenario) -> (f64, usize, f64) {
    let (mut plant, mut probe) = kinematic_plant(s);
    let mut recorder = vigil::sim::run::recorder(s);
    let truth = s.target.as_ref().unwrap().path.clone();
    let (mut sum, mut count, mut dimension) = (0.0, 0usize, 0);
    let steps = (s.duration / s.dt).round() as usize;
    for k in 1..=steps {
        plant.step(s.dt);
        probe.record(&plant, &mut recorder);
        if plant.time() >= s.settle_time && k % 10 == 0 {
            let t = truth.at(plant.time());
            let team = plant.sensing().unwrap().team().unwrap();
            for i in 0..plant.len() {
                let estimate = team.tracker(i).unwrap().estimate();
                // The constant-turn state's speed is signed: (ψ + π, −s) is the
                // same motion as (ψ, s). The truth is taken on the estimate's branch.
                let (heading, speed) = if estimate.speed() < 0.0 {
                    (t.heading + std::f64::consts::PI, -t.velocity.norm())
                } else {
                    (t.heading, t.velocity.norm())
                };
                let (nees, n) = estimate.nees(t.position, heading, speed, t.turn_rate()).unwrap();
                (sum, count, dimension) = (sum + nees, count + 1, n);
            }
        }
    }
    (sum / count as f64, dimension, recorder.summary().track_error_rms.unwrap())
}

#[test]
fn ci_estimates_stay_consistent_over_a_lossy_radio_where_lone_ones_are_lost() {
    let radio = "topology = \"complete\"\ndrop = 0.3\nlatency = 0.05\nperiod = 0.1";
    let (mut nees_sum, mut worse) = (0.0, 0);
    let seeds = 24;
    // The ring formed from the start (each agent on its slot, jittered), so
    // that the target is in view when the run begins.
    let formed = Some("at_slots = true\njitter = { position = 0.1, heading_deg = 3.0 }");
    for seed in 0..seeds {
        let (nees, dimension, ci_error) = consistency(&variant_from("ci", radio, seed, 50.0, formed));
        let (_, _, local_error) = consistency(&variant_from("local", "", seed, 50.0, formed));
        println!(
            "seed {seed}: ci NEES {nees:.2} (dimension {dimension}), track error ci {ci_error:.3} m, local {local_error:.3} m"
        );
        nees_sum += nees / dimension as f64;
        worse += usize::from(local_error > ci_error);
    }
    let mean = nees_sum / f64::from(seeds as u32);
    println!("ci NEES / dimension over {seeds} seeds: {mean:.3}");
    assert!(mean <= 1.0, "ci estimates overconfident: NEES / dimension {mean}");
    assert_eq!(worse, seeds as usize, "local estimates beat ci in {} seeds", seeds as usize - worse);
}

#[test]
fn a_radio_shorter_than_the_ring_spacing_is_no_radio() {
    // Six slots 5 m from the target: neighbours 5 m apart, beyond a 2 m radio.
    let formed = Some("at_slots = true\njitter = { position = 0.1, heading_deg = 3.0 }");
    for plant in [PlantKind::Kinematic, PlantKind::Physics] {
        let local = summary(&variant_from("local", "", 3, 60.0, formed), plant);
        let deaf = summary(&variant_from("ci", "range = 2.0", 3, 60.0, formed), plant);
        let heard = summary(&variant_from("ci", "range = 6.0", 3, 60.0, formed), plant);
        for (name, r) in [("local", &local), ("ci, 2 m", &deaf), ("ci, 6 m", &heard)] {
            println!(
                "{plant:?} {name}: coverage {:?}, track error rms {:?}, links {:?}, sent {:?}",
                r.coverage_settled, r.track_error_rms, r.link_fraction, r.messages_sent
            );
        }
        // Out of range once formed: a few messages while agents pass each
        // other (the ring drifts apart on its lone estimates), and the
        // worst estimate as lost as alone.
        assert!(deaf.link_fraction.unwrap() < 0.01, "{:?}", deaf.link_fraction);
        let (d, l) = (deaf.track_error_rms.unwrap(), local.track_error_rms.unwrap());
        assert!((d - l).abs() <= 0.1 * l && l > 1.0, "2 m radio {d} against local {l}");
        assert!(deaf.coverage_settled.unwrap() < 0.6 && local.coverage_settled.unwrap() < 0.6);
        // A radio that reaches the neighbours keeps the ring.
        assert!(heard.coverage_settled.unwrap() >= 0.999, "{:?}", heard.coverage_settled);
        assert!(heard.messages_delivered.unwrap() > 0);
        assert!(heard.link_fraction.unwrap() > 0.3, "{:?}", heard.link_fraction);
        assert!(heard.track_error_rms.unwrap() < 0.2 * local.track_error_rms.unwrap());
    }
}

#[test]
fn the_radio_delivers_one_less_the_drop_of_what_it_sends() {
    let drop = 0.2;
    let s = variant("ci", &format!("{COMPLETE}\ndrop = {drop}"), 5, 120.0);
    let ran = summary(&s, PlantKind::Kinematic);
    let (sent, delivered) = (ran.messages_sent.unwrap() as f64, ran.messages_delivered.unwrap() as f64);
    let standard_error = (drop * (1.0 - drop) / sent).sqrt();
    let share = delivered / sent;
    println!("{delivered} of {sent} messages delivered: {share:.5}");
    // 12,000 steps and the start: 12,001 broadcasts of 6 agents to 5 others.
    assert_eq!(sent, 12_001.0 * 30.0);
    assert!((share - (1.0 - drop)).abs() < 3.0 * standard_error, "{share}");
}

#[test]
fn a_controller_of_your_own_is_refused_with_per_agent_estimates() {
    let s = variant("ci", COMPLETE, 1, 1.0);
    let controller: Box<dyn vigil::control::Controller> = Box::new(vigil::control::PaperLaw(s.law));
    let e = vigil::sim::run::run_with(
        &s,
        PlantKind::Kinematic,
        Some(controller),
        &mut vigil::sim::run::NoObserver,
        &mut |_| true,
    )
    .unwrap_err();
    assert!(e.to_string().contains("one estimate of the target"), "{e}");
}

/// The shipped study (`studies/radio-range.toml`): for every loss, coverage
/// rises and the agents' disagreement falls as the radio reaches farther;
/// below the ring's spacing (5 m) the target is lost, past it kept.
#[test]
fn the_radio_range_study_is_monotone_in_range() {
    let dir = std::env::temp_dir().join(format!("vigil-radio-range-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/radio-range.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vigil"))
        .args(["sweep", study.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(dir.join("aggregate.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name}"));
    let (drop, range) = (column("communication.drop"), column("communication.range"));
    let (coverage, apart) = (column("coverage_settled_mean"), column("estimate_disagreement_rms_mean"));
    let mut by_drop: std::collections::BTreeMap<String, Vec<(f64, f64, f64)>> = Default::default();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let value = |k: usize| cells[k].parse::<f64>().unwrap();
        by_drop.entry(cells[drop].to_owned()).or_default().push((value(range), value(coverage), value(apart)));
    }
    assert_eq!(by_drop.len(), 4);
    for (loss, points) in &by_drop {
        for pair in points.windows(2) {
            let ((r0, c0, d0), (r1, c1, d1)) = (pair[0], pair[1]);
            assert!(r1 > r0);
            assert!(c1 >= c0 - 0.01, "drop {loss}: coverage {c0} at {r0} m, {c1} at {r1} m");
            assert!(d1 <= d0 * 1.05, "drop {loss}: disagreement {d0} at {r0} m, {d1} at {r1} m");
        }
        let (short, long) = (points[0], points[points.len() - 1]);
        assert!(short.1 < 0.1 && long.1 > 0.95, "drop {loss}: {short:?} … {long:?}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// `clock_sigma`: each agent reads its leaders' spin phase off its own
/// clock, so its slot angle is off by the spin rate × its offset against
/// the true leaders: the angle error's rms grows by that, in quadrature.
#[test]
fn clock_offsets_turn_each_agents_slot_by_the_spin_over_the_offset() {
    let world = |sigma: f64| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/ring-paper-radio.toml");
        let text = std::fs::read_to_string(path)
            .unwrap()
            .replace("fusion = \"ci\"", &format!("fusion = \"ci\"\nclock_sigma = {sigma}"));
        world::parse(&text, "clock.toml", Overrides::default()).unwrap()
    };
    let exact = summary(&world(0.0), PlantKind::Kinematic);
    let s = world(2.0);
    let offset = summary(&s, PlantKind::Kinematic);
    // The offsets drawn, and the slot turns they make (spin −4.5°/s).
    let (plant, _) = kinematic_plant(&s);
    let team = plant.sensing().unwrap().team().unwrap();
    let turns: Vec<f64> = (0..plant.len()).map(|i| (s.leaders.spin * team.clock_offset(i)).to_degrees()).collect();
    assert!(turns.iter().all(|t| *t != 0.0) && turns.windows(2).all(|w| w[0] != w[1]));
    let expected = (turns.iter().map(|t| t * t).sum::<f64>() / turns.len() as f64).sqrt();
    let (a0, a1) = (exact.angle_error_rms_deg.unwrap(), offset.angle_error_rms_deg.unwrap());
    let predicted = a0.hypot(expected);
    println!(
        "angle error rms: clocks exact {a0:.3}°, σ = 2 s {a1:.3}° (slot turns {expected:.3}° rms: {predicted:.3}° expected)"
    );
    assert!((a1 - predicted).abs() < 0.25 * expected, "{a1} against {predicted}");
    let (again, _) = kinematic_plant(&world(0.0));
    assert_eq!(again.sensing().unwrap().team().unwrap().clock_offset(0), 0.0);
}
