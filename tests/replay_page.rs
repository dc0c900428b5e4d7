//! `replay.html` without a browser: its embedded document decoded here (the
//! page's rule, written again in Rust) equals trajectory.csv within the
//! stated quanta, counts the contacts summary.json counts, is the same for
//! the same run, fetches nothing, and decimates above its cap.
//! tests/browser/replay.test.mjs checks the page itself in Chromium.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use base64::Engine as _;
use serde_json::Value;

fn vigil() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vigil"))
}

fn world(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name)
}

/// Runs `name` into a fresh folder; returns the folder.
fn run(name: &str, tag: &str, extra: &[&str]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vigil-replay-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = vigil().arg("run").arg(world(name)).arg("--out").arg(&dir).arg("--quiet").args(extra).output().unwrap();
    assert!(out.status.code().is_some_and(|c| c <= 1), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    dir
}

/// The page's embedded document.
fn document(dir: &Path) -> Value {
    let page = std::fs::read_to_string(dir.join("replay.html")).unwrap();
    let start = r#"<script type="application/json" id="vigil-data">"#;
    let from = page.find(start).expect("the data script") + start.len();
    let to = from + page[from..].find("</script>").unwrap();
    serde_json::from_str(&page[from..to]).unwrap()
}

/// A base64 stream's zigzag LEB128 varints, as `varints` in app/data.js.
fn varints(stream: &Value) -> Vec<i64> {
    let bytes = base64::engine::general_purpose::STANDARD.decode(stream.as_str().unwrap()).unwrap();
    vigil::report::replay::encode::read_varints(&bytes)
}

/// A delta-coded scalar stream, in units of `quantum`.
fn scalar(doc: &Value, key: &str, quantum: f64) -> Vec<f64> {
    let mut acc = 0i64;
    varints(&doc["streams"][key]).into_iter().map(|d| (acc += d, acc as f64 * quantum).1).collect()
}

/// The decoded agents: per frame, per agent, the named per-agent stream.
struct Agents {
    counts: Vec<usize>,
    streams: BTreeMap<&'static str, Vec<Vec<f64>>>,
    status: Vec<Vec<u8>>,
}

fn agents(doc: &Value) -> Agents {
    let counts: Vec<usize> = scalar(doc, "agent_count", 1.0).into_iter().map(|c| c as usize).collect();
    let mut streams = BTreeMap::new();
    for (key, quantum) in [
        ("x", 1e-3),
        ("y", 1e-3),
        ("heading", 0.1),
        ("speed", 1e-3),
        ("turn_rate", 0.1),
        ("distance_error", 1e-3),
        ("angle_error", 0.1),
    ] {
        let deltas = varints(&doc["streams"][key]);
        let mut last = vec![0i64; counts.iter().copied().max().unwrap_or(0)];
        let mut k = 0;
        let frames = counts
            .iter()
            .map(|&n| {
                (0..n)
                    .map(|i| {
                        last[i] += deltas[k];
                        k += 1;
                        last[i] as f64 * quantum
                    })
                    .collect()
            })
            .collect();
        assert_eq!(k, deltas.len(), "{key}: every value used");
        streams.insert(key, frames);
    }
    let raw = base64::engine::general_purpose::STANDARD.decode(doc["streams"]["status"].as_str().unwrap()).unwrap();
    let mut at = 0;
    let status = counts
        .iter()
        .map(|&n| {
            at += n;
            raw[at - n..at].to_vec()
        })
        .collect();
    Agents { counts, streams, status }
}

/// trajectory.csv's rows by time (as printed), each a map of column to text.
fn csv(dir: &Path) -> Vec<(String, Vec<BTreeMap<String, String>>)> {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_owned).collect();
    let mut out: Vec<(String, Vec<BTreeMap<String, String>>)> = Vec::new();
    for line in lines {
        let row: BTreeMap<String, String> = header.iter().cloned().zip(line.split(',').map(str::to_owned)).collect();
        match out.last_mut() {
            Some((t, rows)) if *t == row["t"] => rows.push(row),
            _ => out.push((row["t"].clone(), vec![row])),
        }
    }
    out
}

fn num(row: &BTreeMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap_or_else(|_| panic!("{key} = {:?}", row[key]))
}

fn angle_gap_deg(a: f64, b: f64) -> f64 {
    ((a - b + 540.0).rem_euclid(360.0) - 180.0).abs()
}

/// Every frame's agents, target and estimate equal the CSV's within half a
/// quantum, and the page shows as many contacts as the summary counts.
fn check_against_csv(name: &str, tag: &str, extra: &[&str]) {
    let dir = run(name, tag, extra);
    let doc = document(&dir);
    let rows = csv(&dir);
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(doc["frame_every"], 1);
    let times = scalar(&doc, "time", 1e-6);
    let a = agents(&doc);
    assert_eq!(times.len(), rows.len(), "{name}: one frame per recorded time");
    let target = doc["streams"]
        .get("target_x")
        .map(|_| (scalar(&doc, "target_x", 1e-3), scalar(&doc, "target_y", 1e-3), scalar(&doc, "target_heading", 0.1)));
    let estimate =
        doc["streams"].get("estimate_x").map(|_| (scalar(&doc, "estimate_x", 1e-3), scalar(&doc, "estimate_y", 1e-3)));
    let tol = |q: f64| 0.5 * q + 1e-9;
    let mut checked = 0;
    for (f, (t, frame)) in rows.iter().enumerate() {
        assert!((times[f] - t.parse::<f64>().unwrap()).abs() <= tol(1e-6), "{name}: frame {f} at {} vs {t}", times[f]);
        let agent_rows: Vec<_> = frame.iter().filter(|r| r["agent"].parse::<usize>().is_ok()).collect();
        assert_eq!(a.counts[f], agent_rows.len());
        for r in agent_rows {
            let i: usize = r["agent"].parse().unwrap();
            let at = |key: &str| a.streams[key][f][i];
            let place = format!("{name} t={t} agent {i}");
            for (key, column, q) in [
                ("x", "x", 1e-3),
                ("y", "y", 1e-3),
                ("speed", "speed", 1e-3),
                ("turn_rate", "turn_rate_deg_s", 0.1),
                ("distance_error", "e_dist", 1e-3),
                ("angle_error", "e_angle_deg", 0.1),
            ] {
                assert!((at(key) - num(r, column)).abs() <= tol(q), "{place}: {key} {} vs {}", at(key), r[column]);
            }
            assert!(angle_gap_deg(at("heading"), num(r, "heading_deg")) <= tol(0.1), "{place}: heading");
            let status = a.status[f][i];
            if !r["sees_target"].is_empty() {
                assert_eq!(status & 1 == 1, r["sees_target"] == "1", "{place}: sees_target");
            }
            if let Some(code) = r.get("filtered") {
                assert_eq!((status >> 1) & 3, code.parse::<u8>().unwrap(), "{place}: filtered");
            }
            checked += 1;
        }
        if let (Some((x, y, h)), Some(r)) = (&target, frame.iter().find(|r| r["agent"] == "target")) {
            assert!(
                (x[f] - num(r, "x")).abs() <= tol(1e-3) && (y[f] - num(r, "y")).abs() <= tol(1e-3),
                "{name} target at {t}"
            );
            assert!(angle_gap_deg(h[f], num(r, "heading_deg")) <= tol(0.1), "{name} target heading at {t}");
        }
        if let (Some((x, y)), Some(r)) = (&estimate, frame.iter().find(|r| r["agent"] == "estimate")) {
            assert!(
                (x[f] - num(r, "x")).abs() <= tol(1e-3) && (y[f] - num(r, "y")).abs() <= tol(1e-3),
                "{name} estimate at {t}"
            );
        }
    }
    assert!(checked > 1000, "{name}: {checked} agent-frames");
    let contacts = doc["contacts"].as_array().unwrap().len() + doc["contacts_unplaced"].as_u64().unwrap() as usize;
    assert_eq!(contacts as u64, summary["contacts"].as_u64().unwrap(), "{name}: contacts");
    let (page, trajectory) = (
        std::fs::metadata(dir.join("replay.html")).unwrap().len(),
        std::fs::metadata(dir.join("trajectory.csv")).unwrap().len(),
    );
    println!(
        "{name} {extra:?}: {checked} agent-frames equal; {contacts} contacts; replay.html {page} B, trajectory.csv {trajectory} B"
    );
    assert!(page * 4 < trajectory, "{name}: the page ({page} B) is not well under the CSV ({trajectory} B)");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_page_holds_the_trajectory_within_its_quanta_on_both_plants() {
    check_against_csv("ring-paper-tracked.toml", "tracked", &[]);
    check_against_csv("obstacles.toml", "obstacles", &["--plant", "kinematic"]);
    check_against_csv("obstacles-safe.toml", "safe", &[]);
    check_against_csv("ring-fault-respace.toml", "fault", &["--duration", "120"]);
}

#[test]
fn failed_agents_are_marked_from_their_failure_on() {
    let dir = run("ring-fault-respace.toml", "failed", &["--duration", "120", "--plant", "kinematic"]);
    let doc = document(&dir);
    let fail = doc["events"].as_array().unwrap().iter().find(|e| e["kind"] == "agent_fail").unwrap().clone();
    let (at, who) = (fail["t"].as_f64().unwrap(), fail["agent"].as_u64().unwrap() as usize);
    let times = scalar(&doc, "time", 1e-6);
    let a = agents(&doc);
    for (f, t) in times.iter().enumerate() {
        let failed = a.status[f][who] & 8 != 0;
        assert_eq!(failed, *t >= at - 1e-9, "agent {who} at {t} (fails at {at})");
        assert!(a.status[f].iter().enumerate().all(|(i, s)| i == who || s & 8 == 0));
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_same_run_gives_the_same_page_and_it_fetches_nothing() {
    let (a, b) = (run("hexagon.toml", "same-a", &[]), run("hexagon.toml", "same-b", &[]));
    let (pa, pb) = (std::fs::read(a.join("replay.html")).unwrap(), std::fs::read(b.join("replay.html")).unwrap());
    assert!(pa == pb, "two runs of one world gave different pages");
    let page = String::from_utf8(pa).unwrap();
    assert!(page.contains("default-src 'none'"), "the page's CSP forbids every fetch");
    for banned in ["http:", "https:", "<link", " src=", "url(", "@import", "fetch(", "XMLHttpRequest"] {
        assert!(!page.contains(banned), "the page holds {banned:?}");
    }
    let other = run("hexagon.toml", "same-c", &["--seed", "9"]);
    assert!(std::fs::read(other.join("replay.html")).unwrap() != page.as_bytes(), "a different seed, the same page");
    for d in [a, b, other] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// Above the cap of agent-frames every k-th recorded frame is kept, k the
/// smallest that fits, and the last.
#[test]
fn large_runs_are_decimated_to_the_cap() {
    use vigil::report::replay::ReplayRecorder;
    use vigil::report::replay::recorder::MAX_AGENT_FRAMES;
    use vigil::sim::{Observer, PlantKind, StepView};
    let mut scenario = vigil::world::load(&world("swarm-1000.toml")).unwrap();
    // 1,000 agents × 1,101 views (t = 0 and 1,100 steps) is 1.1 M agent-frames: k = 2.
    scenario.record_every = 1;
    scenario.duration = 22.0;
    scenario.expect.clear();
    struct Both(ReplayRecorder, Vec<f64>);
    impl Observer for Both {
        fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
            self.1.push(v.time);
            self.0.observe(v)
        }
        fn every_step(&mut self, v: &StepView<'_>) {
            self.0.every_step(v);
        }
    }
    let mut both = Both(ReplayRecorder::new(&scenario), Vec::new());
    vigil::sim::run::run(&scenario, PlantKind::Kinematic, &mut both, &mut |_| true).unwrap();
    let views = both.1;
    let data = both.0.finish();
    assert_eq!(views.len(), 1101);
    assert_eq!(data.frame_every, 2);
    assert!(data.frames * 1000 <= MAX_AGENT_FRAMES + 1000);
    let page = vigil::report::replay::render(&data, "kinematic", "law", &serde_json::Map::new());
    let dir = std::env::temp_dir().join(format!("vigil-replay-cap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("replay.html"), page).unwrap();
    let doc = document(&dir);
    let times = scalar(&doc, "time", 1e-6);
    let kept: Vec<f64> = views.iter().copied().step_by(2).collect();
    assert_eq!(times.len(), kept.len());
    for (a, b) in times.iter().zip(&kept) {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
    assert_eq!(*times.last().unwrap(), (views.last().unwrap() * 1e6).round() / 1e6, "the last view is kept");
    std::fs::remove_dir_all(dir).unwrap();
}
