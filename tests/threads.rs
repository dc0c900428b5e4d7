//! One thread or two: `vigil run --threads N` gives the same bytes. A
//! step's per-agent passes (the law's plan, the kinematic plant's RK4)
//! are shared among the threads for teams of
//! `vigil::sim::parallel::PARALLEL_MIN_AGENTS` or more; each agent's
//! entry depends on its own state only, so the split cannot change a bit.

use std::path::{Path, PathBuf};
use std::process::Command;

fn out_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vigil-threads-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// trajectory.csv and summary.json (less its timing lines) of a run.
fn outputs(world: &Path, plant: &str, threads: usize, extra: &[&str]) -> (String, String) {
    let dir = out_dir(&format!("{}-{plant}-{threads}", world.file_stem().unwrap().to_string_lossy()));
    let out = Command::new(env!("CARGO_BIN_EXE_vigil"))
        .arg("run")
        .arg(world)
        .args(["--plant", plant, "--threads", &threads.to_string(), "--quiet", "--out"])
        .arg(&dir)
        .args(extra)
        .output()
        .expect("vigil runs");
    assert!(out.status.success(), "{}: {}", world.display(), String::from_utf8_lossy(&out.stderr));
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
    let summary = read("summary.json")
        .lines()
        .filter(|l| !l.contains("\"wall_s\"") && !l.contains("\"agent_steps_per_s\""))
        .collect::<Vec<_>>()
        .join("\n");
    let trajectory = read("trajectory.csv");
    std::fs::remove_dir_all(dir).unwrap();
    (trajectory, summary)
}

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name)
}

/// 2,000 agents in 20 rings, 2 s recorded every step: above the size at
/// which the passes are shared.
fn two_thousand() -> PathBuf {
    let text = std::fs::read_to_string(shipped("swarm-100k.toml"))
        .unwrap()
        .replace("count = 1000, per_ring = 100", "count = 20, per_ring = 100")
        .replace("duration = 20.0", "duration = 2.0")
        .replace("settle_time = 10.0", "settle_time = 1.0")
        .replace("record_every = 50", "record_every = 1");
    let path = std::env::temp_dir().join(format!("vigil-threads-{}-2000.toml", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn one_and_two_threads_give_identical_outputs_on_both_plants() {
    let large = two_thousand();
    const { assert!(2000 >= vigil::sim::parallel::PARALLEL_MIN_AGENTS) };
    for (world, extra) in [
        (shipped("ring-paper.toml"), &[][..]),
        (shipped("ring-paper-tracked.toml"), &[][..]),
        (shipped("swarm-1000.toml"), &["--duration", "4"][..]),
        (large.clone(), &[][..]),
    ] {
        for plant in ["kinematic", "physics"] {
            let (csv_1, summary_1) = outputs(&world, plant, 1, extra);
            let (csv_2, summary_2) = outputs(&world, plant, 2, extra);
            assert!(csv_1.lines().count() > 100, "{}", world.display());
            assert!(csv_1 == csv_2, "{} on {plant}: trajectory.csv differs", world.display());
            assert_eq!(summary_1, summary_2, "{} on {plant}: summary.json differs", world.display());
        }
    }
    std::fs::remove_file(large).unwrap();
}
