//! Studies that say when nothing ran (issue 26, item 2): a value whose type
//! cannot fit its key is refused where it is written; a value that makes
//! its point invalid is named, at its study line, in runs.csv and on
//! stderr; a sweep in which no run was ok exits 1; `vigil check STUDY`
//! checks every point without running it.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;

use common::cli::vigil;

fn scratch(tag: &str) -> PathBuf {
    common::cli::scratch("study-hardening", tag)
}

/// `study.toml` in `dir` on the naive ring (shortened to 12 s), with `axes`.
fn study(dir: &Path, axes: &str) -> PathBuf {
    study_with(dir, "", axes)
}

/// The same, with `top` (top-level keys) before the tables.
fn study_with(dir: &Path, top: &str, axes: &str) -> PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/ring-naive.toml");
    let text = format!(
        "base = \"{}\"\nplant = \"kinematic\"\n{top}\n[[axis]]\nkey = \"world.duration\"\nvalues = [12.0]\n\
         [[axis]]\nkey = \"world.settle_time\"\nvalues = [4.0]\n{axes}",
        base.display()
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Line and column (1-based) of the first occurrence of `needle` in `text`.
fn at(text: &str, needle: &str) -> String {
    at_in(text, needle, 0)
}

/// Line and column (1-based) of `skip` bytes into the first `needle`.
fn at_in(text: &str, needle: &str, skip: usize) -> String {
    let offset = text.find(needle).unwrap() + skip;
    let line = text[..offset].matches('\n').count() + 1;
    let column = offset - text[..offset].rfind('\n').map_or(0, |n| n + 1) + 1;
    format!("{line}:{column}")
}

#[test]
fn a_value_of_the_wrong_type_is_refused_where_it_is_written() {
    let dir = scratch("types");
    for (axes, value, expected) in [
        ("[[axis]]\nkey = \"formation.radius\"\nvalues = [-1, 0, \"x\"]\n", "\"x\"", "expected f64"),
        ("[[axis]]\nkey = \"world.name\"\nvalues = [\"a\", 3]\n", "3]", "expected a string"),
        (
            "[[axis]]\nkey = \"formation.leader\"\nrange = { from = 1, to = 3, steps = 3 }\n",
            "{ from",
            "expected a string",
        ),
    ] {
        let path = study(&dir, axes);
        let text = std::fs::read_to_string(&path).unwrap();
        for args in [
            &["sweep", path.to_str().unwrap(), "--out", dir.join("o").to_str().unwrap()][..],
            &["check", path.to_str().unwrap()],
        ] {
            let out = vigil(args);
            let e = stderr(&out);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {e}");
            assert!(e.contains(&format!("study.toml:{}:", at(&text, value))), "{args:?}, not at {value}: {e}");
            assert!(e.contains("wrong type") && e.contains(expected), "{e}");
        }
        assert!(!dir.join("o/runs.csv").exists(), "nothing ran");
    }
}

#[test]
fn a_sweep_in_which_nothing_ran_exits_1_and_names_each_value() {
    let dir = scratch("none-ok");
    let path = study(&dir, "[[axis]]\nkey = \"formation.radius\"\nvalues = [-1, 0]\n");
    let text = std::fs::read_to_string(&path).unwrap();
    let out_dir = dir.join("out");
    let out = vigil(&["sweep", path.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    let e = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{e}");
    let last = e.lines().last().unwrap_or_default();
    assert!(last.contains("no run was ok (2 invalid, 0 failed)"), "{last}");
    assert!(last.contains(&format!("study.toml:{}:", at_in(&text, "[-1, 0]", 1))), "{last}");
    // runs.csv: each invalid row at its own value's place, with its axis.
    let runs = std::fs::read_to_string(out_dir.join("runs.csv")).unwrap();
    for (row, skip) in runs.lines().skip(1).zip([1, 5]) {
        assert!(row.contains(&format!("study.toml:{}:", at_in(&text, "[-1, 0]", skip))), "{row}");
        assert!(row.contains("axis `formation.radius`") && row.contains(",invalid,"), "{row}");
    }
    // One point ok: exit 0.
    let path = study(&dir, "[[axis]]\nkey = \"formation.radius\"\nvalues = [-1, 5.0]\n");
    let out = vigil(&["sweep", path.to_str().unwrap(), "--out", dir.join("out2").to_str().unwrap(), "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn check_reads_a_study_as_a_study() {
    let dir = scratch("check");
    let path = study_with(
        &dir,
        "seeds = 2\n",
        "[[axis]]\nkey = \"formation.radius\"\nvalues = [-1, 4.0, 5.0]\n\
         [[axis]]\nkey = \"formation.spin_deg_s\"\nrange = { from = -4.5, to = -3.5, steps = 3 }\n",
    )
    .to_str()
    .unwrap()
    .to_owned();
    let out = vigil(&["check", &path]);
    let printed = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(printed.contains("9 points (1 × 1 × 3 × 3) × 2 seeds = 18 runs"), "{printed}");
    assert!(printed.contains("agent-steps"), "{printed}");
    assert!(printed.contains("invalid points: 3 of 9"), "{printed}");
    assert!(printed.contains("point 0: ") && printed.contains("axis `formation.radius` = -1"), "{printed}");
    // As JSON: the same counts.
    let out = vigil(&["check", &path, "--json"]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (doc["points"].as_u64(), doc["runs"].as_u64(), doc["invalid_points"].as_u64()),
        (Some(9), Some(18), Some(3))
    );
    // The naive ring at 4 agents × 12 s × 1200 steps, 6 valid points × 2 seeds.
    assert_eq!(doc["agent_steps"].as_f64(), Some(4.0 * 1200.0 * 12.0));
    // A world is still checked as a world.
    let world = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/ring-naive.toml");
    let out = vigil(&["check", world.to_str().unwrap()]);
    assert!(out.status.success() && String::from_utf8_lossy(&out.stdout).contains("ring: 4 agents"));
    // A study whose every point is invalid: exit 2; a broken study file: exit 2, located.
    let none = study(&dir, "[[axis]]\nkey = \"formation.radius\"\nvalues = [-1, 0]\n");
    let out = vigil(&["check", none.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no point of the study is valid"), "{}", stderr(&out));
    std::fs::write(&none, "base = 3\n[[axis]]\nkey = \"formation.radius\"\n").unwrap();
    let out = vigil(&["check", none.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("study.toml:1:"), "{}", stderr(&out));
}
