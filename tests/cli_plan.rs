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
