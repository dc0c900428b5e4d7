//! `vigil sweep`: equal files whatever the threads, shards or kills;
//! invalid points as rows; located study errors; the aggregate against a
//! direct computation; the shipped studies' findings.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use vigil::rng::Rng;

fn vigil(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vigil")).args(args).output().expect("vigil runs")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vigil-sweep-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A small study in `dir`: the naive ring for 12 s (settled from 4 s),
/// 3 agent counts × 3 spins × 3 seeds = 27 runs (`extra` sets the plant;
/// physics by default); one spin is infeasible (a row with its error at
/// every count).
fn small_study(dir: &Path, extra: &str) -> PathBuf {
    let base = root().join("worlds/ring-naive.toml");
    let text = format!(
        "base = \"{}\"\nseeds = 3\n{extra}\n\
         [[axis]]\nkey = \"world.duration\"\nvalues = [12.0]\n\
         [[axis]]\nkey = \"world.settle_time\"\nvalues = [4.0]\n\
         [[axis]]\nkey = \"formation.agents\"\nvalues = [3, 4, \"paper\"]\n\
         [[axis]]\nkey = \"formation.spin_deg_s\"\nvalues = [-4.5, -9.0, 3.0]\n\
         [[figure]]\nx = \"formation.agents\"\ny = \"coverage\"\ngroup = \"formation.spin_deg_s\"\n",
        base.display()
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

const FILES: [&str; 4] = ["runs.csv", "aggregate.csv", "study.json", "plot.svg"];

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    FILES.iter().map(|f| ((*f).to_owned(), std::fs::read(dir.join(f)).unwrap_or_default())).collect()
}

fn sweep(study: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["sweep", study.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    vigil(&args)
}

fn assert_ok(out: &Output, what: &str) {
    assert!(out.status.success(), "{what}: exit {:?}: {}", out.status.code(), String::from_utf8_lossy(&out.stderr));
}

#[test]
fn threads_and_shards_give_the_same_files() {
    let dir = scratch("threads");
    let study = small_study(&dir, "plant = \"kinematic\"");
    let (one, two) = (dir.join("one"), dir.join("two"));
    assert_ok(&sweep(&study, &one, &["--jobs", "1"]), "--jobs 1");
    assert_ok(&sweep(&study, &two, &["--jobs", "2"]), "--jobs 2");
    let reference = files(&one);
    assert!(reference.iter().all(|(_, bytes)| !bytes.is_empty()));
    assert_eq!(files(&two), reference, "--jobs 2 differs from --jobs 1");
    // More jobs than runs start only as many workers as runs; absurd counts are refused.
    let many = dir.join("many");
    assert_ok(&sweep(&study, &many, &["--jobs", "4096"]), "--jobs 4096");
    assert_eq!(files(&many), reference, "--jobs 4096 differs from --jobs 1");
    let refused = sweep(&study, &dir.join("refused"), &["--jobs", "1000000"]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("`--jobs`: expected a whole number from 1 to 4096, got 1000000"), "{stderr}");
    let runs = String::from_utf8(reference[0].1.clone()).unwrap();
    assert_eq!(runs.lines().count(), 1 + 27, "{runs}");
    // Shards 0/3, 1/3, 2/3, merged.
    let sharded = dir.join("sharded");
    for k in 0..3 {
        assert_ok(&sweep(&study, &sharded, &["--shard", &format!("{k}/3"), "--jobs", "1"]), "a shard");
    }
    let merged = dir.join("merged");
    let shards: Vec<String> = (0..3).map(|k| sharded.join(format!("shard-{k}")).display().to_string()).collect();
    let mut args = vec!["sweep", "merge"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap(), "--quiet"]);
    assert_ok(&vigil(&args), "merge");
    assert_eq!(files(&merged), reference, "merged shards differ from the whole sweep");
    // Slurm's array variables choose the shard when --shard is absent.
    let slurm = dir.join("slurm");
    let out = Command::new(env!("CARGO_BIN_EXE_vigil"))
        .args(["sweep", study.to_str().unwrap(), "--out", slurm.to_str().unwrap(), "--quiet"])
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .env("SLURM_ARRAY_TASK_MIN", "0")
        .output()
        .unwrap();
    assert_ok(&out, "a Slurm task");
    let lines = |p: PathBuf| std::fs::read_to_string(p).unwrap().lines().count();
    assert_eq!(lines(slurm.join("shard-2/journal.jsonl")), 1 + 9);
    // A merge missing a shard, or of an incomplete one, is refused.
    let out = vigil(&["sweep", "merge", &shards[0], &shards[1], "--out", dir.join("m2").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("missing shards 2/3"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_killed_sweep_resumes_to_the_same_files() {
    let dir = scratch("kill");
    let study = small_study(&dir, "");
    let reference = dir.join("reference");
    assert_ok(&sweep(&study, &reference, &["--jobs", "2"]), "uninterrupted");
    let expected = files(&reference);
    let mut rng = Rng::new(4);
    let mut partial = 0;
    for attempt in 0..4 {
        let out = dir.join(format!("killed-{attempt}"));
        // Killed at a random moment, again and again, then resumed to the end.
        for round in 0..3 {
            let mut child = Command::new(env!("CARGO_BIN_EXE_vigil"))
                .args(["sweep", study.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--resume"])
                .arg("--jobs")
                .arg(if round % 2 == 0 { "2" } else { "1" })
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap();
            // Killed once a random number of runs (1 … 12) is in the journal,
            // a random moment later; or at once, in the first round of some.
            let want = 1 + 1 + (rng.next_u64() % 12) as usize;
            let journal = out.join("journal.jsonl");
            let started = std::time::Instant::now();
            while !(round == 0 && attempt % 2 == 1)
                && std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < want
                && child.try_wait().ok().flatten().is_none()
                && started.elapsed() < Duration::from_secs(20)
            {
                std::thread::sleep(Duration::from_millis(1));
            }
            std::thread::sleep(Duration::from_micros(rng.uniform(0.0, 3000.0) as u64));
            let _ = child.kill(); // SIGKILL
            let _ = child.wait();
            let lines = std::fs::read_to_string(out.join("journal.jsonl")).map_or(0, |t| t.lines().count());
            partial += usize::from(lines > 1 && lines < 28);
        }
        assert_ok(&sweep(&study, &out, &["--resume"]), "resumed");
        assert_eq!(files(&out), expected, "attempt {attempt}: a killed and resumed sweep differs");
        // Resuming a finished sweep runs nothing and writes the same files.
        assert_ok(&sweep(&study, &out, &["--resume"]), "resumed again");
        assert_eq!(files(&out), expected);
    }
    assert!(partial >= 4, "only {partial} of 12 kills left a sweep part-done: the test does not test resuming");
    // Another study's journal is refused, with the reason.
    std::fs::create_dir_all(dir.join("o")).unwrap();
    let other = small_study(&dir.join("o"), "");
    std::fs::write(&other, std::fs::read_to_string(&other).unwrap().replace("seeds = 3", "seeds = 2")).unwrap();
    let out = sweep(&other, &reference, &["--resume"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("another study"), "{}", String::from_utf8_lossy(&out.stderr));
}

fn csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    // The test tables quote only the error column, the last one.
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_owned).collect();
    let rows = lines
        .map(|l| {
            let (plain, quoted) = match l.find(",\"") {
                Some(at) => (&l[..at], Some(l[at + 2..l.len() - 1].replace("\"\"", "\""))),
                None => (l, None),
            };
            let mut cells: Vec<String> = plain.split(',').map(str::to_owned).collect();
            if let Some(q) = quoted {
                cells.push(q);
            }
            cells
        })
        .collect();
    (header, rows)
}

#[test]
fn invalid_points_are_rows_and_the_aggregate_is_their_statistics() {
    let dir = scratch("rows");
    let study = small_study(&dir, "plant = \"kinematic\"");
    let out = dir.join("out");
    assert_ok(&sweep(&study, &out, &[]), "sweep");
    let (header, rows) = csv(&std::fs::read_to_string(out.join("runs.csv")).unwrap());
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    // φ̇ = −9°/s is infeasible at d = 5 m: a row with its error, every count.
    let invalid: Vec<&Vec<String>> = rows.iter().filter(|r| r[col("status")] == "invalid").collect();
    assert_eq!(invalid.len(), 9);
    assert!(invalid.iter().all(|r| r[col("formation.spin_deg_s")] == "-9" && r[col("error")].contains("infeasible")));
    assert!(invalid.iter().all(|r| r[col("coverage")].is_empty()));
    // Seeds: the base seed + 0, 1, 2 at every point.
    assert_eq!(rows.iter().take(3).map(|r| r[col("seed")].clone()).collect::<Vec<_>>(), ["1", "2", "3"]);
    // The aggregate, against the runs.
    let (agg_header, agg) = csv(&std::fs::read_to_string(out.join("aggregate.csv")).unwrap());
    let acol = |name: &str| agg_header.iter().position(|h| h == name).unwrap();
    let mut by_point: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for r in &rows {
        if r[col("status")] == "ok" {
            let index: usize = r[col("index")].parse().unwrap();
            by_point.entry(index / 3).or_default().push(r[col("coverage")].parse().unwrap());
        }
    }
    for a in &agg {
        let point: usize = a[acol("point")].parse().unwrap();
        let Some(values) = by_point.get(&point) else {
            assert_eq!(a[acol("ok")], "0");
            assert!(a[acol("coverage_mean")].is_empty());
            continue;
        };
        let mut v = values.clone();
        v.sort_by(f64::total_cmp);
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        // Linear interpolation between order statistics.
        let q = |p: f64| {
            let at = (n - 1.0) * p;
            let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
            v[lo] + (v[hi] - v[lo]) * (at - lo as f64)
        };
        let got = |s: &str| a[acol(&format!("coverage_{s}"))].parse::<f64>().unwrap();
        assert_eq!(a[acol("ok")], values.len().to_string());
        for (name, want) in [
            ("mean", mean),
            ("std", std),
            ("min", v[0]),
            ("p05", q(0.05)),
            ("p50", q(0.5)),
            ("p95", q(0.95)),
            ("max", v[v.len() - 1]),
        ] {
            assert!(
                (got(name) - want).abs() <= 1e-12 * want.abs().max(1.0),
                "point {point} {name}: {} vs {want}",
                got(name)
            );
        }
    }
    // --strict stops at the first run that is not ok, exit 1.
    let strict = sweep(&study, &dir.join("strict"), &["--strict", "--jobs", "1"]);
    assert_eq!(strict.status.code(), Some(1), "{}", String::from_utf8_lossy(&strict.stderr));
    assert!(String::from_utf8_lossy(&strict.stderr).contains("is invalid"));
    assert!(!dir.join("strict/runs.csv").exists());
}

#[test]
fn study_files_are_checked_with_located_errors() {
    let dir = scratch("errors");
    let base = root().join("worlds/ring-naive.toml");
    let cases = [
        ("colour = 3\n", "unknown field `colour`"),
        ("[[axis]]\nkey = \"formation.agents\"\nvalues = []\n", "at least one value"),
        ("[[axis]]\nkey = \"formation.agents\"\nvalues = \"four\"\n", "invalid type"),
        ("[[axis]]\nkey = \"formation.colour\"\nvalues = [1]\n", "not a world key"),
        ("[[axis]]\nkey = \"formation.agents\"\nrange = { from = 3, to = 8 }\n", "`steps = N` or `step = S`"),
        ("seeds = 0\n[[axis]]\nkey = \"formation.agents\"\nvalues = [4]\n", "≥ 1"),
        (
            "[[axis]]\nkey = \"formation.agents\"\nvalues = [4]\n[[figure]]\nx = \"formation.agents\"\ny = \"happiness\"\n",
            "not a summary metric",
        ),
    ];
    for (k, (body, message)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad-{k}.toml"));
        std::fs::write(&path, format!("base = \"{}\"\n{body}", base.display())).unwrap();
        let out = vigil(&["sweep", path.to_str().unwrap(), "--out", dir.join("o").to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "case {k}: {stderr}");
        assert!(stderr.contains(message), "case {k}: {stderr}");
        let located = stderr.split(&format!("bad-{k}.toml:")).nth(1).is_some_and(|rest| {
            let mut parts = rest.split(':');
            parts.next().is_some_and(|l| l.parse::<usize>().is_ok_and(|l| l > 0))
                && parts.next().is_some_and(|c| c.parse::<usize>().is_ok_and(|c| c > 0))
        });
        assert!(located, "case {k} is not located (file:line:col): {stderr}");
        assert!(!stderr.contains("panicked"));
    }
}

fn aggregate(study: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let dir = scratch(study);
    let out = dir.join("out");
    assert_ok(&sweep(&root().join("studies").join(study), &out, &[]), study);
    csv(&std::fs::read_to_string(out.join("aggregate.csv")).unwrap())
}

#[test]
fn shipped_studies_find_what_they_claim() {
    // fig5-agents: the naive count (4) loses the target, N_I* = 6 keeps it.
    let (h, rows) = aggregate("fig5-agents.toml");
    let col = |name: &str| h.iter().position(|x| x == name).unwrap();
    let median = |agents: &str| -> f64 {
        let r = rows.iter().find(|r| r[col("formation.agents")] == agents).unwrap();
        r[col("coverage_settled_p50")].parse().unwrap()
    };
    assert!(median("4") < 0.8, "naive ring: {}", median("4"));
    assert!(median("6") >= 0.999, "N_I* ring: {}", median("6"));
    assert!(median("3") < median("4") && median("4") < median("5") && median("5") < median("6"));
    // spin-sign: the naive ring suffices spinning with the target, not against it.
    let (h, rows) = aggregate("spin-sign.toml");
    let col = |name: &str| h.iter().position(|x| x == name).unwrap();
    for r in &rows {
        let spin: f64 = r[col("formation.spin_deg_s")].parse().unwrap();
        let p50: f64 = r[col("coverage_settled_p50")].parse().unwrap();
        if spin >= 0.0 {
            assert!(p50 >= 0.999, "φ̇ = {spin}°/s: median coverage {p50}");
        } else {
            assert!(p50 < 0.95, "φ̇ = {spin}°/s: median coverage {p50}");
        }
    }
}

/// Sweeps ring-naive over 12 s, two seeds, keeping `keep` in `tag`'s
/// folder; returns that folder, the sweep's and, per run (index), the
/// folder of `vigil run` of the same world and seed with `extra`.
fn kept_study(tag: &str, keep: &str, extra: &[&str]) -> (PathBuf, Vec<PathBuf>) {
    let dir = scratch(tag);
    let base = root().join("worlds/ring-naive.toml");
    let study = dir.join("keep.toml");
    std::fs::write(
        &study,
        format!(
            "base = \"{}\"\nplant = \"kinematic\"\nseeds = 2\nkeep = \"{keep}\"\n\
             [[axis]]\nkey = \"world.duration\"\nvalues = [12.0]\n\
             [[axis]]\nkey = \"world.settle_time\"\nvalues = [4.0]\n",
            base.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    assert_ok(&sweep(&study, &out, &[]), "sweep");
    let runs = [(0, "1"), (1, "2")]
        .iter()
        .map(|&(index, seed)| {
            let run_dir = dir.join(format!("run-{index}"));
            let mut args =
                vec!["run", base.to_str().unwrap(), "--plant", "kinematic", "--duration", "12", "--seed", seed];
            args.extend(["--out", run_dir.to_str().unwrap(), "--quiet"]);
            args.extend_from_slice(extra);
            let ran = vigil(&args);
            // ring-naive's [expect] does not hold over 12 s; the outputs are still written.
            assert!(ran.status.code() == Some(0) || ran.status.code() == Some(1));
            run_dir
        })
        .collect();
    (out, runs)
}

#[test]
fn kept_trajectories_are_those_of_vigil_run() {
    let (out, runs) = kept_study("keep", "trajectory", &[]);
    for (index, run_dir) in runs.iter().enumerate() {
        let kept = std::fs::read(out.join(format!("runs/run-{index:06}.csv"))).unwrap();
        assert!(kept == std::fs::read(run_dir.join("trajectory.csv")).unwrap(), "run {index}'s trajectory differs");
    }
}

/// `keep = "mcap"`: one run.mcap per run, its messages those of `vigil
/// run --mcap` of the same world and seed (its metadata holds the point's
/// own world text). (With `--controller`: python/tests/test_mcap.py.)
#[test]
fn kept_recordings_carry_the_runs_messages() {
    let (out, runs) = kept_study("keep-mcap", "mcap", &["--mcap"]);
    let payloads = |bytes: &[u8]| -> Vec<(String, u64, Vec<u8>)> {
        mcap::MessageStream::new(bytes)
            .unwrap()
            .map(Result::unwrap)
            .map(|m| (m.channel.topic.clone(), m.log_time, m.data.into_owned()))
            .collect()
    };
    for (index, run_dir) in runs.iter().enumerate() {
        let kept = std::fs::read(out.join(format!("runs/run-{index:06}.mcap"))).unwrap();
        assert!(payloads(&kept) == payloads(&std::fs::read(run_dir.join("run.mcap")).unwrap()), "run {index}");
        let world: String = mcap::read::LinearReader::new(&kept)
            .unwrap()
            .find_map(|r| match r.unwrap() {
                mcap::records::Record::Metadata(m) => Some(m.metadata["world"].clone()),
                _ => None,
            })
            .unwrap();
        assert!(world.contains("duration = 12.0"), "the point's own world text");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    assert_eq!(json["study"]["keep"], "mcap");
}

#[test]
fn ranges_are_tidy_and_the_seed_is_not_an_axis() {
    let dir = scratch("ranges");
    let base = root().join("worlds/ring-naive.toml");
    let study = dir.join("r.toml");
    std::fs::write(
        &study,
        format!(
            "base = \"{}\"\nplant = \"kinematic\"\n\
             [[axis]]\nkey = \"world.duration\"\nvalues = [1.0]\n\
             [[axis]]\nkey = \"world.settle_time\"\nvalues = [0.5]\n\
             [[axis]]\nkey = \"formation.spin_deg_s\"\nrange = {{ from = -0.3, to = 0.3, step = 0.1 }}\n",
            base.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    assert_ok(&sweep(&study, &out, &[]), "sweep");
    let (h, rows) = csv(&std::fs::read_to_string(out.join("runs.csv")).unwrap());
    let col = h.iter().position(|x| x == "formation.spin_deg_s").unwrap();
    let spins: Vec<&str> = rows.iter().map(|r| r[col].as_str()).collect();
    assert_eq!(spins, ["-0.3", "-0.2", "-0.1", "0", "0.1", "0.2", "0.3"]);
    // Run again without --resume: refused, the journal is kept.
    let again = sweep(&study, &out, &[]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    // The seed is the study's.
    let seeded = dir.join("s.toml");
    std::fs::write(
        &seeded,
        format!("base = \"{}\"\n[[axis]]\nkey = \"world.seed\"\nvalues = [1, 2]\n", base.display()),
    )
    .unwrap();
    let out = vigil(&["sweep", seeded.to_str().unwrap(), "--out", dir.join("o").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("the seed is the study's"));
    // Slurm's variables: a stepped array, and one variable without the other.
    let slurm = |vars: &[(&str, &str)], out: &Path| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_vigil"));
        c.args(["sweep", study.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        for (k, v) in vars {
            c.env(k, v);
        }
        c.output().unwrap()
    };
    let stepped = dir.join("stepped");
    let o = slurm(
        &[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ],
        &stepped,
    );
    assert_ok(&o, "a stepped Slurm task");
    assert!(stepped.join("shard-2/journal.jsonl").exists());
    let o = slurm(&[("SLURM_ARRAY_TASK_ID", "1")], &dir.join("lonely"));
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    // Merge refuses a shard given twice and a whole sweep's journal.
    let shards = dir.join("shards");
    for k in 0..2 {
        assert_ok(&sweep(&study, &shards, &["--shard", &format!("{k}/2")]), "a shard");
    }
    let s0 = shards.join("shard-0").display().to_string();
    let twice = vigil(&["sweep", "merge", &s0, &s0, "--out", dir.join("m").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&twice.stderr).contains("given twice"));
    let whole = vigil(&["sweep", "merge", dir.join("out").to_str().unwrap(), "--out", dir.join("m").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&whole.stderr).contains("not of a shard"));
    let _ = std::fs::remove_dir_all(&dir);
}
