//! `vigil plan` from flags and from a world, as a table and as JSON.

use std::process::Command;

use serde_json::Value;

fn vigil(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_vigil")).args(args).output().expect("vigil runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn plan_from_flags_gives_naive_paper_and_exact() {
    let (code, stdout, stderr) = vigil(&["plan", "--fov-deg", "90", "--speed-min", "1", "--speed-max", "2", "--json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    // ⌈2π/γ⌉ = 4; N_I* = ⌈π(V_max + V_min)/(γ V_min)⌉ = 6; the exact count over region I is 6 too.
    assert_eq!((v["naive"].as_u64(), v["paper"].as_u64(), v["exact"].as_u64()), (Some(4), Some(6), Some(6)));
    assert_eq!(v["case"], "I");
    assert_eq!(v["spacing_deg"].as_f64(), Some(60.0));
    let (code, table, _) = vigil(&["plan", "--fov-deg", "90", "--speed-min", "1", "--speed-max", "2"]);
    assert_eq!(code, Some(0));
    for word in ["naive", "paper", "exact", "case I", "60.00°", "φ̇d"] {
        assert!(table.contains(word), "no `{word}` in:\n{table}");
    }
}

#[test]
fn plan_from_a_world_uses_its_sensor_speeds_and_ring() {
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/ring-slow-target.toml");
    let (code, stdout, stderr) = vigil(&["plan", world, "--json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["case"], "II");
    assert!((v["fov_deg"].as_f64().unwrap() - 30.0).abs() < 1e-9, "{v}");
    assert!((v["spin_d"].as_f64().unwrap() - 1.5).abs() < 1e-4, "{v}");
    let (paper, exact) = (v["paper"].as_u64().unwrap(), v["exact"].as_u64().unwrap());
    assert!(exact <= paper, "the paper's rule is conservative: exact {exact}, paper {paper}");
}

#[test]
fn plan_rejects_bad_flags_and_worlds_without_a_sensor() {
    let (code, _, stderr) = vigil(&["plan", "--fov-deg", "90", "--speed-min", "3", "--speed-max", "2"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("speed_min"), "{stderr}");
    let hexagon = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/hexagon.toml");
    let (code, _, stderr) = vigil(&["plan", hexagon]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("agent.sensor"), "{stderr}");
}

/// With per-agent estimates, the plan says how far each agent's estimate
/// may be off before a gap can open; the shipped radio world keeps its
/// worst agent's estimate inside that budget and the target in view.
#[test]
fn plan_gives_the_estimate_budget_of_a_world_with_per_agent_estimates() {
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/ring-paper-radio.toml");
    let (code, stdout, stderr) = vigil(&["plan", world, "--json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let budget = v["estimate_budget"]["metres"].as_f64().unwrap();
    // The sensor's band is 6 m deep (2–8 m) and the ring 5 m out: the target sits
    // at most 3 m inside any footprint.
    assert!(budget > 0.05 && budget < 3.0, "{budget}");
    let (_, table, _) = vigil(&["plan", world]);
    assert!(table.contains("estimate budget"), "{table}");
    let (code, stdout, stderr) = vigil(&["run", world, "--plant", "kinematic", "--json", "--quiet"]);
    assert_eq!(code, Some(0), "{stderr}");
    let run: Value = serde_json::from_str(&stdout).unwrap();
    let worst = run["track_error_max"].as_f64().unwrap();
    println!("estimate budget {budget:.3} m; worst agent's track error {worst:.3} m");
    assert!(worst < budget && run["coverage_settled"].as_f64().unwrap() >= 0.999);
    // One shared filter: no budget.
    let shared = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/ring-paper-tracked.toml");
    let (_, stdout, _) = vigil(&["plan", shared, "--json"]);
    assert!(serde_json::from_str::<Value>(&stdout).unwrap().get("estimate_budget").is_none());
}
