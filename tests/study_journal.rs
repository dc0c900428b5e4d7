//! What held in issue 26's adversarial pass, kept holding: a torn last
//! journal line is taken back on `--resume` (the files then equal a clean
//! sweep's), a damaged middle line is refused with its line number, a
//! second sweep into a folder in use is refused at once, and `merge`
//! refuses shards of two different studies.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

mod common;

use common::cli::vigil;
use std::time::{Duration, Instant};

fn scratch(tag: &str) -> PathBuf {
    common::cli::scratch("journal", tag)
}

/// A 6-run study of the naive ring over `duration` s on the kinematic plant.
fn study(dir: &Path, name: &str, duration: f64, spins: &str) -> PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/ring-naive.toml");
    let text = format!(
        "base = \"{}\"\nplant = \"kinematic\"\nseeds = 2\n\
         [[axis]]\nkey = \"world.duration\"\nvalues = [{duration:?}]\n\
         [[axis]]\nkey = \"world.settle_time\"\nvalues = [4.0]\n\
         [[axis]]\nkey = \"formation.spin_deg_s\"\nvalues = [{spins}]\n",
        base.display()
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(study: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["sweep", study.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--jobs", "1"];
    args.extend_from_slice(extra);
    vigil(&args)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

const FILES: [&str; 4] = ["runs.csv", "aggregate.csv", "study.json", "plot.svg"];

fn files(dir: &Path) -> Vec<Vec<u8>> {
    FILES.iter().map(|f| std::fs::read(dir.join(f)).unwrap()).collect()
}

#[test]
fn a_torn_last_line_is_taken_back_and_a_damaged_one_refused() {
    let dir = scratch("torn");
    let s = study(&dir, "study.toml", 12.0, "-4.5, -3.0, 3.0");
    let clean = dir.join("clean");
    assert!(sweep(&s, &clean, &[]).status.success());
    // The journal of a sweep killed while writing its last line.
    let torn = dir.join("torn");
    assert!(sweep(&s, &torn, &[]).status.success());
    let journal = std::fs::read_to_string(torn.join("journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    assert_eq!(lines.len(), 7, "a header and six runs");
    let cut = format!("{}\n{}", lines[..6].join("\n"), &lines[6][..lines[6].len() / 2]);
    std::fs::write(torn.join("journal.jsonl"), &cut).unwrap();
    for f in FILES {
        std::fs::remove_file(torn.join(f)).unwrap();
    }
    let resumed = sweep(&s, &torn, &["--resume"]);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert_eq!(files(&torn), files(&clean), "the resumed sweep's files differ from a clean one's");
    // A line in the middle damaged: refused, naming its line.
    let damaged = format!("{}\n{{\"index\": oops\n{}\n", lines[..3].join("\n"), lines[4..].join("\n"));
    std::fs::write(torn.join("journal.jsonl"), damaged).unwrap();
    let out = sweep(&s, &torn, &["--resume"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("damaged at line 4"), "{}", stderr(&out));
}

#[test]
fn a_second_sweep_into_a_folder_in_use_is_refused_at_once() {
    let dir = scratch("busy");
    // Long enough to be running when the second starts.
    let s = study(&dir, "study.toml", 20000.0, "-4.5, -3.0, 3.0");
    let out = dir.join("out");
    let mut first = Command::new(env!("CARGO_BIN_EXE_vigil"))
        .args(["sweep", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--jobs", "1"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait for its lock.
    let started = Instant::now();
    while !out.join("journal.jsonl").exists() && started.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let t = Instant::now();
    let second = sweep(&s, &out, &["--resume"]);
    let took = t.elapsed();
    let _ = first.kill();
    let _ = first.wait();
    assert!(!second.status.success(), "the second sweep ran");
    assert!(stderr(&second).contains("in use") || stderr(&second).contains("lock"), "{}", stderr(&second));
    assert!(took < Duration::from_secs(5), "refused only after {took:?}");
}

#[test]
fn merge_refuses_shards_of_two_studies() {
    let dir = scratch("two-studies");
    let a = study(&dir, "a.toml", 12.0, "-4.5, -3.0, 3.0");
    let b = study(&dir, "b.toml", 12.0, "-4.5, -3.5, 3.0");
    let (out_a, out_b) = (dir.join("a"), dir.join("b"));
    assert!(sweep(&a, &out_a, &["--shard", "0/2"]).status.success());
    assert!(sweep(&b, &out_b, &["--shard", "1/2"]).status.success());
    let (s0, s1) = (out_a.join("shard-0"), out_b.join("shard-1"));
    let out = vigil(&[
        "sweep",
        "merge",
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        dir.join("m").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("a shard of another study"), "{}", stderr(&out));
    assert!(!dir.join("m/runs.csv").exists());
}
