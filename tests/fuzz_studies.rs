//! A stable-toolchain fuzzer of studies (issue 26, item 5): mutated study
//! files (`tests/common/mutate.rs`'s mutations of a study that has every
//! table) given to `vigil check` and `vigil sweep`, and damaged shard
//! folders (journals cut, doubled, garbled, swapped, removed) given to
//! `vigil sweep merge`, never panic or hang: each exits 0, 1 or 2 within
//! [`RUN_BOUND`], and never says "panicked".
//!
//! By default it runs for [`DEFAULT_SECONDS`]; `VIGIL_FUZZ_SECONDS=600
//! cargo test --release --test fuzz_studies` (or `tests/fuzz-studies.sh
//! 600`) runs longer, `VIGIL_FUZZ_SEED` picks another sequence.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::mutate::{mutate, pick};
use vigil::rng::Rng;

const DEFAULT_SECONDS: u64 = 8;
/// The longest one command may take.
const RUN_BOUND: Duration = Duration::from_secs(30);

/// Runs vigil with `args`; its exit code and stderr, or a panic of the
/// test if it crashes, panics or outlives [`RUN_BOUND`].
fn vigil(args: &[&str], input: &str) -> i32 {
    let mut child = Command::new(env!("CARGO_BIN_EXE_vigil"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("vigil starts");
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > RUN_BOUND {
            let _ = child.kill();
            panic!("vigil {args:?} took over {RUN_BOUND:?} on:\n{input}");
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    let code = status.code().unwrap_or_else(|| panic!("vigil {args:?} was killed by a signal on:\n{input}"));
    assert!(!stderr.contains("panicked"), "vigil {args:?} panicked on:\n{input}\n{stderr}");
    assert!(matches!(code, 0..=2), "vigil {args:?} exited {code} on:\n{input}\n{stderr}");
    code
}

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vigil-fuzz-studies-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A study of every table over a short hexagon on the kinematic plant.
fn seed_study(dir: &Path) -> String {
    let hexagon = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/hexagon.toml")).unwrap();
    let base = hexagon.replace("duration = 40.0", "duration = 0.5").replace("settle_time = 20.0", "settle_time = 0.2");
    std::fs::write(dir.join("base.toml"), base).unwrap();
    "base = \"base.toml\"\nplant = \"kinematic\"\nseeds = 2\n\n\
     [[axis]]\nkey = \"agent.speed_max\"\nvalues = [2.0, 3.0]\n\
     [[axis]]\nkey = \"controller.speed_floor\"\nvalues = [0.25, 0.5]\n\
     [[axis]]\nkey = \"world.dt\"\nrange = { from = 0.01, to = 0.02, steps = 2 }\n\n\
     [sample]\ncount = 2\nseed = 3\nuniform = { \"agent.accel_max\" = [2.0, 4.0] }\n\n\
     [[figure]]\nx = \"agent.speed_max\"\ny = \"converged_at_s\"\ngroup = \"world.dt\"\n"
        .to_owned()
}

/// One damage to a shard folder's journal (or the folder).
fn damage(rng: &mut Rng, shard: &Path, other: &Path) -> String {
    let journal = shard.join("journal.jsonl");
    let bytes = std::fs::read(&journal).unwrap_or_default();
    match rng.next_u64() % 6 {
        0 => {
            let cut = (rng.next_u64() % (bytes.len() as u64 + 1)) as usize;
            std::fs::write(&journal, &bytes[..cut]).unwrap();
            format!("cut at byte {cut}")
        }
        1 => {
            let mut b = bytes.clone();
            if !b.is_empty() {
                let at = (rng.next_u64() % b.len() as u64) as usize;
                b[at] = *pick(rng, &[b'{', b'}', b'"', b'\n', 0, 0xff, b'9', b',']);
            }
            std::fs::write(&journal, &b).unwrap();
            "a byte replaced".into()
        }
        2 => {
            let text = String::from_utf8_lossy(&bytes).into_owned();
            let mut lines: Vec<&str> = text.lines().collect();
            if !lines.is_empty() {
                let at = (rng.next_u64() % lines.len() as u64) as usize;
                let line = lines[at];
                lines.insert(at, line);
            }
            std::fs::write(&journal, lines.join("\n") + "\n").unwrap();
            "a line doubled".into()
        }
        3 => {
            let text = String::from_utf8_lossy(&bytes).into_owned();
            let mut lines: Vec<&str> = text.lines().collect();
            if !lines.is_empty() {
                lines.remove((rng.next_u64() % lines.len() as u64) as usize);
            }
            std::fs::write(&journal, lines.join("\n") + "\n").unwrap();
            "a line removed".into()
        }
        4 => {
            let _ = std::fs::copy(other.join("journal.jsonl"), &journal);
            "the other shard's journal".into()
        }
        _ => {
            let _ = std::fs::remove_file(&journal);
            "no journal".into()
        }
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        if entry.file_type().unwrap().is_file() {
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
}

#[test]
fn mutated_studies_and_damaged_shards_never_panic() {
    let seconds = std::env::var("VIGIL_FUZZ_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(DEFAULT_SECONDS);
    let seed = std::env::var("VIGIL_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let dir = scratch();
    let study = seed_study(&dir);
    let path = dir.join("study.toml");
    std::fs::write(&path, &study).unwrap();
    let p = path.to_str().unwrap();
    // The seed study itself is good, and sharded cleanly.
    assert_eq!(vigil(&["check", p], &study), 0);
    let shards = dir.join("shards");
    for k in ["0/2", "1/2"] {
        assert_eq!(vigil(&["sweep", p, "--out", shards.to_str().unwrap(), "--shard", k, "--quiet"], &study), 0);
    }
    let mut rng = Rng::new(seed);
    let deadline = Instant::now() + Duration::from_secs(seconds);
    let (mut studies, mut merges, mut codes) = (0u64, 0u64, [0u64; 3]);
    while Instant::now() < deadline {
        let n = studies + merges;
        if !rng.next_u64().is_multiple_of(3) {
            // A mutated study file, checked and swept.
            let mut text = study.clone();
            for _ in 0..1 + rng.next_u64() % 3 {
                text = mutate(&mut rng, &text);
            }
            let file = dir.join(format!("s{n}.toml"));
            std::fs::write(&file, &text).unwrap();
            let f = file.to_str().unwrap();
            codes[vigil(&["check", f], &text) as usize] += 1;
            let out = dir.join(format!("o{n}"));
            codes[vigil(&["sweep", f, "--out", out.to_str().unwrap(), "--quiet", "--jobs", "2"], &text) as usize] += 1;
            let _ = std::fs::remove_dir_all(&out);
            studies += 1;
        } else {
            // Damaged shards, merged.
            let here = dir.join(format!("m{n}"));
            let (a, b) = (here.join("shard-0"), here.join("shard-1"));
            copy_dir(&shards.join("shard-0"), &a);
            copy_dir(&shards.join("shard-1"), &b);
            let (victim, other) = if rng.next_u64().is_multiple_of(2) { (&a, &b) } else { (&b, &a) };
            let what = damage(&mut rng, victim, other);
            let what = if rng.next_u64().is_multiple_of(4) {
                format!("{what}, then {}", damage(&mut rng, other, victim))
            } else {
                what
            };
            let mut args = vec!["sweep", "merge", a.to_str().unwrap(), b.to_str().unwrap()];
            if rng.next_u64().is_multiple_of(5) {
                args.push(a.to_str().unwrap());
            }
            let out = here.join("out");
            args.extend(["--out", out.to_str().unwrap(), "--quiet"]);
            codes[vigil(&args, &what) as usize] += 1;
            let _ = std::fs::remove_dir_all(&here);
            merges += 1;
        }
    }
    println!(
        "fuzzed {studies} mutated studies (check and sweep) and {merges} damaged merges in {seconds} s (seed {seed}): \
         exit 0 ×{}, 1 ×{}, 2 ×{}",
        codes[0], codes[1], codes[2]
    );
    assert!(studies > 20 && merges > 10, "only {studies} studies and {merges} merges in {seconds} s");
    let _ = std::fs::remove_dir_all(&dir);
}
