//! `--out DIR` as one set of outputs: never mixed, never half written, never
//! written through a planted link, and whole again after a killed run.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn vigil() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vigil"))
}

fn world(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name).display().to_string()
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vigil-out-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The names in `dir`, sorted (the lock file aside).
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n != ".vigil.lock")
        .collect();
    names.sort();
    names
}

const SET: [&str; 4] = ["plot.svg", "replay.html", "summary.json", "trajectory.csv"];

/// The four outputs, read.
fn outputs(dir: &Path) -> Vec<Vec<u8>> {
    SET.iter().map(|n| std::fs::read(dir.join(n)).unwrap()).collect()
}

/// A long run of the 1,000-agent swarm into `dir` (about 5 s).
fn long_run(dir: &Path) -> Child {
    vigil()
        .args(["run", "--quiet", "--duration", "200"])
        .arg(world("swarm-1000.toml"))
        .arg("--out")
        .arg(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// A 2 s run of the paper's ring (without its `[expect]`, which 2 s cannot
/// meet) into `dir`; the seed tells two runs' sets apart.
fn short_run(dir: &Path, seed: &str) -> std::process::Output {
    let text = std::fs::read_to_string(world("ring-paper.toml")).unwrap();
    let text: String = text.lines().take_while(|l| *l != "[expect]").map(|l| format!("{l}\n")).collect();
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let file = std::env::temp_dir().join(format!("vigil-out-ring-{}-{n}.toml", std::process::id()));
    std::fs::write(&file, text).unwrap();
    vigil()
        .args(["run", "--quiet", "--duration", "2", "--seed", seed])
        .arg(&file)
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap()
}

/// Symlinks planted at the destinations are replaced, never written through.
#[test]
fn planted_symlinks_are_replaced_not_followed() {
    let dir = scratch("symlink");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, b"precious").unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    for name in SET {
        std::os::unix::fs::symlink(&victim, out.join(name)).unwrap();
    }
    let run = short_run(&out, "1");
    assert!(run.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious", "a planted link was written through");
    for name in SET {
        let meta = std::fs::symlink_metadata(out.join(name)).unwrap();
        assert!(meta.is_file(), "{name} is still a link");
    }
    assert_eq!(listing(&out), SET, "temporary files left behind");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A second run into a folder another run is writing refuses at once
/// (exit 2); the first run's set is complete and its own.
#[test]
fn a_second_run_into_a_busy_folder_refuses() {
    let dir = scratch("busy");
    let first = long_run(&dir);
    // Wait until the first run holds the lock (its temporary file exists).
    let started = Instant::now();
    while !listing(&dir).iter().any(|n| n.ends_with(".vigil-tmp")) {
        assert!(started.elapsed() < Duration::from_secs(20), "the first run never started writing");
        std::thread::sleep(Duration::from_millis(10));
    }
    let second = short_run(&dir, "2");
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("another vigil run is writing there"), "{stderr}");
    let out = first.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(listing(&dir), SET);
    let summary = String::from_utf8(std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    assert!(summary.contains("\"agents\": 1000"), "the summary is not the first run's");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An output that cannot be replaced (a folder named plot.svg) stops the
/// run before anything is replaced: exit 2, the previous set intact.
#[test]
fn a_blocked_destination_leaves_the_previous_set() {
    let dir = scratch("blocked");
    assert!(short_run(&dir, "1").status.success());
    let before = std::fs::read(dir.join("trajectory.csv")).unwrap();
    std::fs::remove_file(dir.join("plot.svg")).unwrap();
    std::fs::create_dir_all(dir.join("plot.svg").join("inside")).unwrap();
    let run = short_run(&dir, "2");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("plot.svg is in the way"), "{stderr}");
    assert_eq!(std::fs::read(dir.join("trajectory.csv")).unwrap(), before, "trajectory.csv was replaced");
    // `--out` naming a file says so.
    let file = dir.join("summary.json");
    let run = short_run(&file, "1");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("it is a file, not a folder"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// SIGINT and SIGTERM at random moments of a run: the run ends by the
/// signal (status 130 or 143 to a shell), no temporary file, the previous
/// set intact. SIGKILL leaves a temporary
/// file, which the next run removes.
#[test]
fn killed_runs_leave_the_previous_set_whole() {
    let dir = scratch("kill");
    assert!(short_run(&dir, "1").status.success());
    let previous = outputs(&dir);
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    use std::os::unix::process::ExitStatusExt;
    for (signal, number) in [("INT", 2), ("TERM", 15), ("KILL", 9), ("INT", 2), ("TERM", 15)] {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        let child = long_run(&dir);
        std::thread::sleep(Duration::from_millis(200 + rng % 1500));
        let killed = Command::new("kill").arg(format!("-{signal}")).arg(child.id().to_string()).status().unwrap();
        assert!(killed.success());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{stderr}");
        // Ended by the signal itself (as a shell sees: 128 + n), so that a
        // calling loop stops too.
        let ended = out.status.signal() == Some(number) || out.status.code() == Some(128 + number);
        assert!(ended, "SIG{signal}: {:?}, {stderr}", out.status);
        if number != 9 {
            assert!(stderr.contains("no outputs were written"), "SIG{signal}: {stderr}");
            assert_eq!(listing(&dir), SET, "SIG{signal}: temporary files left");
        }
        assert_eq!(outputs(&dir), previous, "SIG{signal}: the previous set changed");
    }
    // After the SIGKILL, the next run cleans up.
    assert!(short_run(&dir, "3").status.success());
    assert_eq!(listing(&dir), SET, "a killed run's temporary file survived the next run");
    assert_ne!(outputs(&dir), previous);
    let _ = std::fs::remove_dir_all(&dir);
}
