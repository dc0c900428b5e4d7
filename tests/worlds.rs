//! Regression tests on the shipped worlds: each meets its `[expect]` on the
//! physics plant; the paper's ring keeps the target, the naive one does not;
//! and a run is deterministic to the byte.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn world(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name)
}

fn out_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vigil-worlds-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs a world with `--out`, returns (exit code, summary.json, the folder).
fn run(name: &str, tag: &str, extra: &[&str]) -> (Option<i32>, Value, PathBuf) {
    let dir = out_dir(tag);
    let out = Command::new(env!("CARGO_BIN_EXE_vigil"))
        .arg("run")
        .arg(world(name))
        .arg("--out")
        .arg(&dir)
        .arg("--quiet")
        .args(extra)
        .output()
        .expect("vigil runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let summary = std::fs::read_to_string(dir.join("summary.json"))
        .unwrap_or_else(|e| panic!("{name}: no summary ({e}): {stderr}"));
    (out.status.code(), serde_json::from_str(&summary).expect("summary is JSON"), dir)
}

fn metric(summary: &Value, key: &str) -> f64 {
    summary[key].as_f64().unwrap_or_else(|| panic!("{key} is {:?}", summary[key]))
}

#[test]
fn every_shipped_world_meets_its_expectations_on_the_physics_plant() {
    let mut names: Vec<String> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 7, "{names:?}");
    for name in &names {
        // 100,000 agents are for the kinematic plant (20 s of them on Rapier
        // would take minutes): it runs there, for 12 s (2 s settled).
        let large: &[&str] =
            if name == "swarm-100k.toml" { &["--plant", "kinematic", "--duration", "12"] } else { &[] };
        let (code, summary, dir) = run(name, name, large);
        let expectations = summary["expectations"].as_array().unwrap();
        assert!(!expectations.is_empty(), "{name} has no [expect]");
        for e in expectations {
            assert_eq!(e["met"], Value::Bool(true), "{name}: {e}");
        }
        assert_eq!(code, Some(0), "{name}: exit code");
        assert_eq!(summary["plant"], if large.is_empty() { "physics" } else { "kinematic" });
        assert!(dir.join("plot.svg").exists() && dir.join("trajectory.csv").exists());
        // The replay's size rule: well under the trajectory it plays.
        let size = |f: &str| std::fs::metadata(dir.join(f)).unwrap().len();
        assert!(size("replay.html") * 4 < size("trajectory.csv"), "{name}: replay.html {} B", size("replay.html"));
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn the_papers_ring_keeps_the_target_and_the_naive_ring_loses_it() {
    let (_, paper, d1) = run("ring-paper.toml", "paper", &[]);
    let (_, naive, d2) = run("ring-naive.toml", "naive", &[]);
    let kept = metric(&paper, "coverage_settled");
    let lost = metric(&naive, "coverage_settled");
    println!("coverage_settled: N_I* ring {kept:.4}, naive ring {lost:.4}");
    assert!(kept >= 0.999, "N_I* ring: {kept}");
    // The naive ring sees the target on a κ-arc of γ − 2·asin(|φ̇d|/V_t · sin(γ/2)) ≈ 67.1°
    // per agent, out of 90°: about 0.745 of the time. Measured 0.741; bound with margin.
    assert!(lost < 0.80 && lost > 0.65, "naive ring: {lost}");
    assert!(metric(&naive, "longest_gap_s") > 1.0);
    for d in [d1, d2] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// summary.json without the timing keys.
fn without_timings(mut v: Value) -> Value {
    if let Some(map) = v.as_object_mut() {
        map.remove("wall_s");
        map.remove("agent_steps_per_s");
    }
    v
}

#[test]
fn two_runs_of_a_world_give_identical_outputs() {
    for (name, extra) in [
        ("ring-paper.toml", vec![]),
        ("obstacles.toml", vec![]),
        ("hexagon.toml", vec!["--plant", "kinematic"]),
        ("ring-naive-tracked.toml", vec![]),
    ] {
        let (_, a, da) = run(name, "det-a", &extra);
        let (_, b, db) = run(name, "det-b", &extra);
        let csv = |d: &Path| std::fs::read_to_string(d.join("trajectory.csv")).unwrap();
        let (csv_a, csv_b) = (csv(&da), csv(&db));
        assert_eq!(without_timings(a.clone()), without_timings(b), "{name}: summary.json differs");
        assert!(csv_a == csv_b, "{name}: trajectory.csv differs");
        assert!(csv_a.lines().count() > 1000);
        // Byte-identical too, once the timing lines are dropped.
        let bytes = |d: &Path| -> String {
            std::fs::read_to_string(d.join("summary.json"))
                .unwrap()
                .lines()
                .filter(|l| !l.contains("\"wall_s\"") && !l.contains("\"agent_steps_per_s\""))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_eq!(bytes(&da), bytes(&db), "{name}: summary.json bytes differ");
        // A different seed changes the run.
        let (_, c, dc) = run(name, "det-c", &[extra.clone(), vec!["--seed", "77"]].concat());
        assert_ne!(without_timings(a), without_timings(c), "{name}: --seed changed nothing");
        for d in [da, db, dc] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }
}

#[test]
fn an_unmet_expectation_exits_1_and_still_writes_whole_outputs() {
    // ring-naive with a bound it cannot meet, through a copy of the world.
    let dir = out_dir("unmet");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(world("ring-naive.toml"))
        .unwrap()
        .replace("coverage_settled_max = 0.95", "coverage_settled_min = 0.99");
    let path = dir.join("w.toml");
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_vigil"))
        .args(["run", path.to_str().unwrap(), "--out", dir.join("o").to_str().unwrap(), "--duration", "40"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("coverage_settled") && stderr.contains("NOT met"), "{stderr}");
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("o/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["expectations"][0]["met"], Value::Bool(false));
    assert_eq!(summary["steps"], 4000);
    let leftovers: Vec<_> = std::fs::read_dir(dir.join("o"))
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn json_summary_on_stdout_has_the_design_keys() {
    let out = Command::new(env!("CARGO_BIN_EXE_vigil"))
        .args(["run", world("hexagon.toml").to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    // Every key an [expect] block may bound is a summary key, and DESIGN.md's others are there too.
    let others = ["wall_s", "agent_steps_per_s", "version", "scenario"];
    for key in vigil::world::scenario::EXPECTABLE_KEYS.iter().chain(&others) {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // No target: coverage metrics are null, not zero.
    assert!(v["coverage"].is_null() && v["coverage_settled"].is_null() && v["longest_gap_s"].is_null());
}
