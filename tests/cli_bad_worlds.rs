//! Bad input never panics: every malformed world in `tests/bad-worlds/`
//! makes `vigil check` and `vigil run` exit 2 with a message that names the
//! key or the position.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn vigil(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vigil")).args(args).output().expect("vigil runs")
}

fn bad_worlds() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad-worlds");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    files
}

/// The message names a position, `file:line:col:`.
fn names_position(stderr: &str, file: &str) -> bool {
    stderr.split(file).nth(1).is_some_and(|rest| {
        let mut parts = rest.trim_start_matches(':').split(':');
        parts.next().is_some_and(|l| l.parse::<usize>().is_ok_and(|l| l > 0))
            && parts.next().is_some_and(|c| c.parse::<usize>().is_ok_and(|c| c > 0))
    })
}

/// Errors about a value name its key (in backticks); syntax errors may not.
const SYNTAX_ONLY: [&str; 6] = [
    "bad-syntax.toml",
    "binary-junk.toml",
    "invalid-utf8.toml",
    "empty.toml",
    "whitespace-only.toml",
    "duplicate-table.toml",
];

fn assert_rejected(out: &Output, world: &str, what: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{what} {world}: exit {:?}, stderr: {stderr}", out.status.code());
    assert!(!stderr.contains("panicked"), "{what} {world} panicked: {stderr}");
    assert!(stderr.contains(world), "{what} {world}: the message does not name the file: {stderr}");
    assert!(names_position(&stderr, world), "{what} {world}: no line and column in: {stderr}");
    if !SYNTAX_ONLY.iter().any(|f| world.ends_with(f)) {
        assert!(stderr.contains('`'), "{what} {world}: no key in: {stderr}");
    }
    assert!(out.stdout.is_empty(), "{what} {world}: printed to stdout on bad input");
}

#[test]
fn every_bad_world_is_rejected_with_exit_2_and_a_located_message() {
    let worlds = bad_worlds();
    assert!(worlds.len() >= 30, "only {} bad worlds", worlds.len());
    for path in worlds {
        let world = path.to_str().unwrap();
        assert_rejected(&vigil(&["check", world]), world, "check");
        let out_dir = std::env::temp_dir().join(format!("vigil-bad-{}", std::process::id()));
        assert_rejected(&vigil(&["run", world, "--out", out_dir.to_str().unwrap()]), world, "run");
        assert!(!out_dir.join("summary.json").exists(), "{world}: a rejected world wrote outputs");
    }
}

#[test]
fn specific_mistakes_name_their_key() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad-worlds");
    let cases = [
        ("dt-zero.toml", "world.dt"),
        ("dt-negative.toml", "world.dt"),
        ("fov-400.toml", "agent.sensor.fov_deg"),
        ("fov-zero.toml", "agent.sensor.fov_deg"),
        ("speed-min-above-max.toml", "agent.speed_min"),
        ("duration-nan.toml", "world.duration"),
        ("duration-inf.toml", "world.duration"),
        ("unknown-key.toml", "durration"),
        ("slot-d-zero.toml", "formation.slots[0].d"),
        ("infeasible-ring.toml", "eq. (10)"),
        ("expect-unknown-key.toml", "expect.happiness_min"),
        ("missing-formation.toml", "formation"),
        ("duplicate-key.toml", "duration"),
        ("deep-nesting-arrays.toml", "nest"),
        ("naive-ring-too-large.toml", "formation.agents"),
        ("paper-ring-too-large.toml", "more than 10000 agents"),
        ("fusion-unknown.toml", "tracking.fusion"),
        ("fusion-ci-without-radio.toml", "add a [communication] table"),
        ("communication-without-ci.toml", "`communication`"),
        ("communication-drop-one.toml", "communication.drop"),
        ("communication-complete-with-range.toml", "communication.range"),
        ("criterion-without-ci.toml", "tracking.criterion"),
        ("clock-sigma-shared.toml", "tracking.clock_sigma"),
    ];
    for (file, key) in cases {
        let path = dir.join(file);
        let out = vigil(&["check", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{file}: {stderr}");
        assert!(stderr.contains(key), "{file}: expected `{key}` in: {stderr}");
    }
}

#[test]
fn a_50_mb_world_is_refused_quickly_without_a_panic() {
    let dir = std::env::temp_dir().join(format!("vigil-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("huge.toml");
    let mut text = String::from("[world]\nduration = 10.0\ndt = 0.01\n\n[formation]\nleader = \"path\"\nslots = [\n");
    while text.len() < 50 * 1024 * 1024 {
        text.push_str("  { d = 4.0, alpha_deg = 30.0 },\n");
    }
    text.push_str("]\n");
    std::fs::write(&path, &text).unwrap();
    let world = path.to_str().unwrap();
    for args in [vec!["check", world], vec!["run", world]] {
        let started = std::time::Instant::now();
        let out = vigil(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(world) && stderr.contains("the limit for world files"), "{stderr}");
        assert!(!stderr.contains("panicked"));
        assert!(started.elapsed().as_secs() < 10);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        vec!["run"],
        vec!["frobnicate"],
        vec!["plan"],
        vec!["run", "missing-file.toml"],
        vec!["plan", "--fov-deg", "0", "--speed-min", "1", "--speed-max", "2"],
    ] {
        let out = vigil(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
}

#[test]
fn a_world_with_more_agents_than_the_limit_is_refused() {
    let dir = std::env::temp_dir().join(format!("vigil-many-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("many.toml");
    let mut text = String::from("[world]\nduration = 1.0\ndt = 0.01\n\n[formation]\nleader = \"path\"\nslots = [\n");
    for _ in 0..=vigil::world::validate::MAX_AGENTS {
        text.push_str("  { d = 4.0, alpha_deg = 1.0 },\n");
    }
    text.push_str("]\n\n[formation.path]\nkind = \"line\"\nstart = [0.0, 0.0]\nvelocity = [1.0, 0.0]\n");
    std::fs::write(&path, &text).unwrap();
    let world = path.to_str().unwrap();
    let out = vigil(&["check", world]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_rejected(&out, world, "check");
    assert!(stderr.contains("formation.slots") && stderr.contains("at most 100000"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}
