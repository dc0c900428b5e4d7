//! World files resolve to the scenario they describe: units, defaults,
//! ring layouts by rule, seeds and overrides.

use std::f64::consts::PI;
use std::path::Path;

use vigil::world::{self, NoSlip, Overrides};

const MINIMAL: &str = r#"
[world]
duration = 10.0
dt = 0.01

[formation]
leader = "path"
slots = [ { d = 4.0, alpha_deg = 90.0 }, { d = 3.0, alpha_deg = -450.0 } ]

[formation.path]
kind = "circle"
center = [1.0, 2.0]
radius = 10.0
speed = 1.5
"#;

fn shipped(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name)
}

#[test]
fn a_minimal_world_takes_the_documented_defaults() {
    let s = world::parse(MINIMAL, "minimal.toml", Overrides::default()).unwrap();
    // The file stem, not the path as typed.
    assert_eq!(s.name, "minimal");
    assert_eq!(world::parse(MINIMAL, "some/dir/minimal.toml", Overrides::default()).unwrap().name, "minimal");
    assert_eq!((s.seed, s.settle_time, s.record_every), (0, 0.0, 10));
    assert_eq!((s.agent.radius, s.agent.mass, s.agent.safety_distance), (0.25, 1.0, 0.3));
    assert_eq!((s.agent.limits.speed_min, s.agent.limits.speed_max, s.agent.limits.accel_max), (1.0, 2.0, 3.0));
    assert!((s.agent.limits.turn_rate_max - PI).abs() < 1e-15);
    assert_eq!(s.agent.no_slip, NoSlip::Ideal);
    assert!(s.agent.sensor.is_none() && s.target.is_none());
    // Degrees in, radians wrapped to (−π, π] out.
    assert!((s.slots[0].alpha - PI / 2.0).abs() < 1e-15);
    assert!((s.slots[1].alpha + PI / 2.0).abs() < 1e-12);
    assert_eq!(s.initial.len(), 2);
    // Scattered ±20 m around VL1's start (11, 2), at speed_min.
    for p in &s.initial {
        assert!((p.x - 11.0).abs() <= 20.0 && (p.y - 2.0).abs() <= 20.0 && p.speed == 1.0);
    }
}

#[test]
fn the_seed_draws_the_initial_poses_and_overrides_replace_it() {
    let a = world::parse(MINIMAL, "m.toml", Overrides::default()).unwrap();
    let b = world::parse(MINIMAL, "m.toml", Overrides::default()).unwrap();
    let c = world::parse(MINIMAL, "m.toml", Overrides { seed: Some(9), duration: Some(3.0) }).unwrap();
    assert_eq!(a.initial, b.initial);
    assert_ne!(a.initial, c.initial);
    assert_eq!((c.seed, c.duration), (9, 3.0));
    let bad = world::parse(MINIMAL, "m.toml", Overrides { seed: None, duration: Some(0.001) }).unwrap_err();
    assert_eq!(bad.key, "--duration", "{bad}");
    assert!(bad.message.contains("dt"), "{bad}");
}

#[test]
fn ring_rules_lay_out_the_papers_numbers() {
    let paper = world::load(&shipped("ring-paper.toml")).unwrap();
    assert_eq!(paper.slots.len(), 6, "N_I* = ⌈π(2 + 1)/(π/2 · 1)⌉ = 6");
    let ring = paper.ring.as_ref().unwrap();
    assert_eq!((ring.rule.as_str(), ring.case.as_deref()), ("paper", Some("I")));
    assert!((ring.spacing - PI / 3.0).abs() < 1e-12);
    for (k, slot) in paper.slots.iter().enumerate() {
        assert_eq!(slot.distance, 5.0);
        let want = vigil::geometry::wrap_angle(k as f64 * PI / 3.0);
        assert!((slot.alpha - want).abs() < 1e-12, "slot {k}: {}", slot.alpha);
    }
    let naive = world::load(&shipped("ring-naive.toml")).unwrap();
    assert_eq!(naive.slots.len(), 4);
    let slow = world::load(&shipped("ring-slow-target.toml")).unwrap();
    let ring = slow.ring.as_ref().unwrap();
    assert_eq!(ring.case.as_deref(), Some("II"));
    // N_II* on the half circle: spacing π/N.
    assert!((ring.spacing - PI / slow.slots.len() as f64).abs() < 1e-12, "{ring:?}");
}

/// The world files under `worlds/` (beside them, `tracks/` holds logs).
fn shipped_worlds() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds");
    let paths = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path());
    paths.filter(|p| p.extension().is_some_and(|e| e == "toml")).collect()
}

#[test]
fn every_shipped_world_checks() {
    for path in shipped_worlds() {
        let s = world::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.slots.len(), s.initial.len());
        assert!(!s.expect.is_empty(), "{}: no [expect]", path.display());
    }
}

#[test]
fn errors_point_at_the_value() {
    let text = MINIMAL.replace("dt = 0.01", "dt = -1.0");
    let e = world::parse(&text, "w.toml", Overrides::default()).unwrap_err();
    assert_eq!((e.line, e.column, e.key.as_str()), (4, 6, "world.dt"), "{e}");
    assert!(e.message.contains("> 0"), "{e}");
    let text = MINIMAL.replace("speed = 1.5", "speed = 1.5\nspeeed = 2.0");
    let e = world::parse(&text, "w.toml", Overrides::default()).unwrap_err();
    assert_eq!(e.key, "formation.path.speeed", "{e}");
    assert_eq!(e.line, 15, "{e}");
}

#[test]
fn slots_the_speed_window_cannot_hold_are_reported() {
    for path in shipped_worlds() {
        let s = world::load(&path).unwrap();
        assert!(s.unreachable_slots().is_empty(), "{}: {:?}", path.display(), s.unreachable_slots());
    }
    // Leaders at |(4, 0.5)| = 4.03 m/s, agents capped at speed_max = 2 m/s.
    let fast = MINIMAL.replace(
        "kind = \"circle\"\ncenter = [1.0, 2.0]\nradius = 10.0\nspeed = 1.5",
        "kind = \"line\"\nstart = [0.0, 0.0]\nvelocity = [4.0, 0.5]",
    );
    let s = world::parse(&fast, "fast.toml", Overrides::default()).unwrap();
    let warnings = s.unreachable_slots();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings[0].contains("4.031"), "{warnings:?}");
    // A rigid frame (no spin) translates: every slot moves at VL1's 1.5 m/s.
    let s = world::parse(MINIMAL, "m.toml", Overrides::default()).unwrap();
    for (_, lo, hi) in s.slot_speeds() {
        assert!((lo - 1.5).abs() < 1e-9 && (hi - 1.5).abs() < 1e-9);
    }
    // Spinning once in the run about leaders on a line at 1.5 m/s: |v ± φ̇d|.
    let spinning = MINIMAL
        .replace(
            "kind = \"circle\"\ncenter = [1.0, 2.0]\nradius = 10.0\nspeed = 1.5",
            "kind = \"line\"\nstart = [0.0, 0.0]\nvelocity = [1.5, 0.0]",
        )
        .replace("leader = \"path\"", "leader = \"path\"\nspin_deg_s = 36.0");
    let s = world::parse(&spinning, "s.toml", Overrides::default()).unwrap();
    for (i, lo, hi) in s.slot_speeds() {
        let w = 36f64.to_radians() * s.slots[i].distance;
        assert!((lo - (w - 1.5).abs()).abs() < 1e-3 && (hi - (w + 1.5)).abs() < 1e-3, "slot {i}: {lo}..{hi}");
    }
}

/// Legal but absurd worlds are said so (check prints these; run warns on
/// stderr); a run beyond the work bound is refused with the estimate.
#[test]
fn absurd_worlds_are_warned_about_or_refused() {
    let with = |world_extra: &str, formation: &str, extra: &str| {
        format!(
            "[world]\nduration = 10.0\ndt = 0.01\n{world_extra}\n[formation]\nleader = \"path\"\n{formation}\n\
             [formation.path]\nkind = \"line\"\nstart = [0.0, 0.0]\nvelocity = [1.0, 0.5]\n{extra}"
        )
    };
    let two = "slots = [ { d = 4.0, alpha_deg = 30.0 }, { d = 4.0, alpha_deg = 90.0 } ]";
    let warns = |text: &str, needle: &str| {
        let s = world::parse(text, "absurd.toml", Overrides::default()).unwrap();
        let w = s.warnings();
        assert!(w.iter().any(|m| m.contains(needle)), "no warning with {needle:?} in {w:?}");
    };
    warns(&with("", "slots = [ { d = 4.0, alpha_deg = 30.0 }, { d = 4.0, alpha_deg = 30.0 } ]", ""), "coincide");
    warns(
        &with("", "slots = [ { d = 4.0, alpha_deg = 30.0 }, { d = 4.0, alpha_deg = 31.0 } ]", ""),
        "closer than two agent radii",
    );
    warns(
        &with(
            "",
            two,
            "[initial]\nposes = [ { x = 0.0, y = 0.0, heading_deg = 0.0, speed = 1.0 }, { x = 0.1, y = 0.0, heading_deg = 0.0, speed = 1.0 } ]\n",
        ),
        "start overlapping",
    );
    warns(
        &with("", two, "[[obstacle]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 100.0\n"),
        "inside or touching obstacle 0",
    );
    warns(&with("", two, "").replace("dt = 0.01", "dt = 5.0"), "coarse");
    warns(&with("", two, "").replace("dt = 0.01", "dt = 1e-5"), "the run will be long");
    warns(&with("", two, "").replace("duration = 10.0", "duration = 10.005"), "not a whole number of steps");
    // 9,945 agents on a 5 m ring: closer than two radii.
    warns(&with("", "radius = 5.0\nagents = 9945", ""), "closer than two agent radii");
    // The work bound: 10,000 agents × 10⁶ steps.
    let huge = with("", "radius = 2000.0\nagents = 10000", "").replace("duration = 10.0", "duration = 10000.0");
    let e = world::parse(&huge, "absurd.toml", Overrides::default()).unwrap_err().to_string();
    assert!(e.contains("agent-steps") && e.contains("10000 agents × 1000000 steps"), "{e}");
    // Shipped worlds: none of these but the swarm's few overlapping starts.
    for name in
        ["hexagon.toml", "ring-paper.toml", "ring-naive.toml", "ring-slow-target.toml", "skid.toml", "obstacles.toml"]
    {
        let s = world::load(&shipped(name)).unwrap();
        assert!(s.warnings().is_empty(), "{name}: {:?}", s.warnings());
    }
}

/// A `[tracking]` table that can never deliver a detection (its latency as
/// long as the run) or almost never (drop ≥ 0.99) is warned about; the
/// shipped tracked worlds are not.
#[test]
fn a_tracker_that_can_never_see_is_warned_about() {
    let text = std::fs::read_to_string(shipped("ring-paper-tracked.toml")).unwrap();
    let short = Overrides { duration: Some(5.0), ..Overrides::default() };
    let late = world::parse(&text.replace("latency = 0.05", "latency = 9.0"), "late.toml", short).unwrap();
    assert!(late.warnings().iter().any(|w| w.contains("no detection is ever fused")), "{:?}", late.warnings());
    let lossy = world::parse(&text.replace("drop = 0.05", "drop = 0.995"), "lossy.toml", Overrides::default()).unwrap();
    assert!(lossy.warnings().iter().any(|w| w.contains("almost every detection is lost")), "{:?}", lossy.warnings());
    for name in ["ring-paper-tracked.toml", "ring-naive-tracked.toml"] {
        let s = world::load(&shipped(name)).unwrap();
        assert!(s.warnings().is_empty(), "{name}: {:?}", s.warnings());
    }
}

/// A line-led formation of `rings` with `initial`.
fn rings_world(rings: &str, initial: &str) -> String {
    format!(
        "[world]\nduration = 5.0\ndt = 0.02\nseed = 4\n[agent]\nspeed_max = 3.0\n\
         [formation]\nleader = \"path\"\nb1 = 2.0\n{rings}\n\
         [formation.path]\nkind = \"line\"\nstart = [1.0, -2.0]\nvelocity = [1.0, 0.5]\n{initial}"
    )
}

#[test]
fn rings_lay_out_their_slots_and_at_slots_starts_each_agent_on_its_own() {
    let text =
        rings_world("rings = { count = 3, per_ring = 4, radius = 5.0, spacing = 1.5 }", "[initial]\nat_slots = true\n");
    let s = world::parse(&text, "rings.toml", Overrides::default()).unwrap();
    assert_eq!(s.slots.len(), 12);
    for (k, slot) in s.slots.iter().enumerate() {
        let (ring, j) = (k / 4, k % 4);
        assert_eq!(slot.distance, 5.0 + 1.5 * ring as f64);
        let alpha = j as f64 * PI / 2.0 + if ring % 2 == 1 { PI / 4.0 } else { 0.0 };
        assert!((vigil::geometry::wrap_angle(slot.alpha - alpha)).abs() < 1e-12, "slot {k}: {}", slot.alpha);
    }
    // On its slot point at t = 0, moving with it.
    let now = s.leaders.at(0.0);
    for (slot, z) in s.slots.iter().zip(&s.initial) {
        let p = slot.point(&now);
        assert!((p.position - z.position()).norm() < 1e-12);
        assert!((p.velocity - z.velocity()).norm() < 1e-9, "{:?} against {:?}", p.velocity, z.velocity());
    }
    // Jittered: seeded, so the same seed gives the same starts and another seed others.
    let jittered = |seed: u64| {
        let text = rings_world(
            "rings = { count = 3, per_ring = 4, radius = 5.0, spacing = 1.5 }",
            "[initial]\nat_slots = true\njitter = { position = 0.05, heading_deg = 3.0 }\n",
        );
        world::parse(&text, "rings.toml", Overrides { seed: Some(seed), duration: None }).unwrap().initial
    };
    assert_eq!(jittered(1), jittered(1));
    assert_ne!(jittered(1), jittered(2));
    let moved =
        jittered(1).iter().zip(&s.initial).map(|(a, b)| (a.position() - b.position()).norm()).fold(0.0, f64::max);
    assert!(moved > 0.0 && moved < 0.3, "{moved}");
}

#[test]
fn rings_and_at_slots_refuse_what_they_cannot_be_with_located_errors() {
    let ring = "rings = { count = 3, per_ring = 4, radius = 5.0, spacing = 1.5 }";
    let cases = [
        (
            rings_world(&format!("{ring}\nslots = [ {{ d = 4.0, alpha_deg = 0.0 }} ]"), ""),
            "formation.rings",
            "one of them",
        ),
        (
            rings_world("rings = { count = 0, per_ring = 4, radius = 5.0, spacing = 1.5 }", ""),
            "formation.rings.count",
            "whole number",
        ),
        (
            rings_world("rings = { count = 2.5, per_ring = 4, radius = 5.0, spacing = 1.5 }", ""),
            "formation.rings.count",
            "whole number",
        ),
        (
            rings_world("rings = { count = 1000, per_ring = 1000, radius = 5.0, spacing = 1.5 }", ""),
            "formation.rings",
            "at most",
        ),
        (
            rings_world("rings = { count = 3, per_ring = 4, radius = -1.0, spacing = 1.5 }", ""),
            "formation.rings.radius",
            "",
        ),
        (rings_world(ring, "[initial]\nat_slots = true\nspeed = 1.0\n"), "initial.at_slots", "only `jitter`"),
        (rings_world(ring, "[initial]\njitter = { position = 0.05 }\n"), "initial.jitter", "at_slots"),
    ];
    for (text, key, message) in cases {
        let e = world::parse(&text, "rings.toml", Overrides::default()).unwrap_err();
        assert_eq!(e.key, key, "{text}\n{e}");
        assert!(e.line > 0, "{e}: located");
        assert!(e.message.contains(message), "{e}");
    }
}
