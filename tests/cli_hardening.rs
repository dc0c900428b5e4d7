//! The command line against an adversarial user: bounded reads, and
//! standard output that is closed or full.

use std::io::{Read, Write};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn vigil() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vigil"))
}

fn world(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name).display().to_string()
}

/// `/dev/zero` claims no size and never ends: read at most 16 MiB + 1 byte,
/// then refuse.
#[test]
fn an_endless_device_is_refused_after_the_limit() {
    let start = Instant::now();
    let out = vigil().args(["check", "/dev/zero"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("larger than 16777216 bytes"), "{stderr}");
    assert!(start.elapsed() < Duration::from_secs(20), "took {:?}", start.elapsed());
}

/// A pipe that keeps writing is cut at the limit too.
#[test]
fn an_endless_pipe_is_refused_after_the_limit() {
    let mut child = vigil()
        .args(["check", "/dev/stdin"])
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let chunk = "x = 1\n".repeat(10_000);
        // Up to 64 MiB; stops as soon as vigil closes its end.
        for _ in 0..(64 << 20) / chunk.len() {
            if stdin.write_all(chunk.as_bytes()).is_err() {
                return true;
            }
        }
        false
    });
    let mut stderr = String::new();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    let status = child.wait().unwrap();
    assert!(writer.join().unwrap(), "vigil read the whole 64 MiB");
    assert_eq!(status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("larger than 16777216 bytes"), "{stderr}");
}

/// `vigil check … --json | head -1`: the reader goes away; vigil ends
/// quietly, no panic, with the exit status of its outcome.
#[test]
fn a_closed_pipe_ends_quietly() {
    for args in [vec!["check", "--json"], vec!["run", "--json", "--quiet", "--duration", "1"]] {
        let mut child = vigil()
            .args(&args)
            .arg(world("swarm-1000.toml"))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Read one byte, then close the pipe.
        let mut stdout = child.stdout.take().unwrap();
        let mut byte = [0u8; 1];
        let _ = stdout.read(&mut byte);
        drop(stdout);
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        // A closed pipe hides no outcome: the 1 s swarm run misses its
        // [expect] and says so (exit 1); check succeeds (exit 0).
        let expected = if args[0] == "run" { 1 } else { 0 };
        assert_eq!(out.status.code(), Some(expected), "{args:?}: {stderr}");
    }
}

/// A full disk on standard output is an error with exit 1, never a panic.
#[test]
fn a_full_stdout_is_an_error() {
    if !Path::new("/dev/full").exists() {
        eprintln!("no /dev/full here: skipped");
        return;
    }
    let cases = [
        (vec!["check"], "hexagon.toml"),
        (vec!["check", "--json"], "hexagon.toml"),
        (vec!["run", "--json", "--quiet"], "hexagon.toml"),
        (vec!["run"], "hexagon.toml"),
        (vec!["plan"], "ring-paper.toml"),
        (vec!["plan", "--json"], "ring-paper.toml"),
    ];
    for (args, name) in cases {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let out = vigil().args(&args).arg(world(name)).stdout(full).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains("cannot write to standard output"), "{args:?}: {stderr}");
    }
}

/// A world named with a control character: plot.svg stays valid XML (no
/// character XML 1.0 refuses), and the terminal sees an escape, not a bell.
#[test]
fn control_characters_in_a_name_reach_no_output_raw() {
    let dir = std::env::temp_dir().join(format!("vigil-bell-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(world("hexagon.toml")).unwrap();
    let text = text.replacen("[world]\n", "[world]\nname = \"ring \\u0007 bell \\u001b[31m red\"\n", 1);
    // Without its [expect] block: a 2 s run cannot meet it.
    let text = text
        .lines()
        .filter(|l| !l.starts_with("name = \"Fig"))
        .take_while(|l| *l != "[expect]")
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.join("bell.toml");
    std::fs::write(&path, &text).unwrap();
    let out_dir = dir.join("out");
    let out = vigil().args(["run", "--duration", "2"]).arg(&path).arg("--out").arg(&out_dir).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!stdout.contains('\u{7}') && !stdout.contains('\u{1b}'), "raw control characters on stdout: {stdout:?}");
    assert!(stdout.contains("\\u{7}"), "{stdout}");
    let svg = std::fs::read_to_string(out_dir.join("plot.svg")).unwrap();
    assert!(
        svg.chars().all(|c| !c.is_control() || matches!(c, '\t' | '\n' | '\r')),
        "plot.svg holds a control character"
    );
    let check = vigil().arg("check").arg(&path).output().unwrap();
    assert!(!String::from_utf8_lossy(&check.stdout).contains('\u{7}'));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `vigil plan`'s flags obey the world file's rules, and take negative numbers.
#[test]
fn plan_flags_are_checked_like_world_keys() {
    let base = ["plan", "--fov-deg", "90", "--speed-min", "1", "--speed-max", "2"];
    for (extra, flag) in [
        (vec!["--radius", "0", "--spin-deg-s", "4", "--target-speed", "1.5"], "--radius"),
        (vec!["--radius=-5", "--spin-deg-s", "4", "--target-speed", "1.5"], "--radius"),
        (vec!["--radius", "5", "--spin-deg-s", "4", "--target-speed", "1e300"], "--target-speed"),
    ] {
        let out = vigil().args(base).args(&extra).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(&format!("`{flag}`")), "{extra:?}: {stderr}");
    }
    let out = vigil().args(["plan", "--fov-deg", "1e-300", "--speed-min", "1", "--speed-max", "2"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr.contains("0.01 ≤ fov_deg ≤ 360"), "{stderr}");
    for axis in ["-90", "-45.5"] {
        let out = vigil().args(base).args(["--axis-deg", axis]).output().unwrap();
        assert_eq!(out.status.code(), Some(0), "--axis-deg {axis}: {}", String::from_utf8_lossy(&out.stderr));
    }
    let out =
        vigil().args(base).args(["--radius", "5", "--spin-deg-s", "-4", "--target-speed", "1.5"]).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
}

/// A `--duration` that makes too many steps names the flag, not the file's dt.
#[test]
fn a_duration_override_is_blamed_on_the_flag() {
    let out = vigil().args(["run", "--quiet", "--duration", "1e9"]).arg(world("hexagon.toml")).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("`--duration`") && !stderr.contains("world.dt"), "{stderr}");
}

/// trajectory.csv starts at t = 0, prints times as k·dt without binary
/// noise, and keeps the target's heading within (−180°, 180°].
#[test]
fn trajectory_times_and_headings_are_clean() {
    let dir = std::env::temp_dir().join(format!("vigil-csv-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = vigil()
        .args(["run", "--quiet", "--duration", "30"])
        .arg(world("skid.toml"))
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0][0], "0", "the first row is not t = 0");
    for r in &rows {
        assert!(r[0].len() <= 8, "time printed with noise: {}", r[0]);
        let heading: f64 = r[4].parse().unwrap();
        assert!(heading > -180.0 - 1e-9 && heading <= 180.0 + 1e-9, "{}: heading {heading}", r[1]);
    }
    assert!(rows.iter().any(|r| r[0] == "0.9"), "no row at t = 0.9");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `check` speaks plainly: no Rust debug formatting, and slots a few
/// thousandths of a degree apart print apart.
#[test]
fn check_prints_plain_values() {
    let out = vigil().arg("check").arg(world("skid.toml")).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("no-slip friction μ = 0.1") && stdout.contains("drive unicycle"), "{stdout}");
    assert!(!stdout.contains("Friction {") && !stdout.contains("Unicycle"), "{stdout}");
    let dir = std::env::temp_dir().join(format!("vigil-slots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("close-slots.toml");
    std::fs::write(
        &path,
        "[world]\nduration = 1.0\ndt = 0.01\n[formation]\nleader = \"path\"\n\
         slots = [ { d = 2000.0, alpha_deg = 0.0 }, { d = 2000.0, alpha_deg = 0.0036 }, { d = 2000.0, alpha_deg = 0.0072 } ]\n\
         [formation.path]\nkind = \"line\"\nstart = [0.0, 0.0]\nvelocity = [1.0, 0.5]\n",
    )
    .unwrap();
    let out = vigil().arg("check").arg(&path).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("(2000, 0) (2000, 0.0036) (2000, 0.0072)"), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}
