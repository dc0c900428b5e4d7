//! `[target] behaviour = "track"`: the target follows a logged path. Its
//! rows in trajectory.csv are the log's fixes at the log's own times; the
//! N_I* ring keeps it; bad logs are refused at their line and column.

mod common;

use common::cli::{scratch, vigil};
use std::path::Path;

fn shipped(path: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

#[test]
fn the_target_passes_through_every_fix_of_its_log_at_its_time() {
    let dir = scratch("recorded", "rows");
    let world = shipped("worlds/recorded-track.toml").replace("seed = 1\n", "seed = 1\nrecord_every = 1\n");
    std::fs::create_dir_all(dir.join("tracks")).unwrap();
    std::fs::write(dir.join("tracks/walk.csv"), shipped("worlds/tracks/walk.csv")).unwrap();
    std::fs::write(dir.join("world.toml"), world).unwrap();
    for plant in ["physics", "kinematic"] {
        let out_dir = dir.join(plant);
        let out = vigil(&[
            "run",
            dir.join("world.toml").to_str().unwrap(),
            "--plant",
            plant,
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        let trajectory = std::fs::read_to_string(out_dir.join("trajectory.csv")).unwrap();
        let rows: Vec<(f64, f64, f64)> = trajectory
            .lines()
            .filter(|l| l.split(',').nth(1) == Some("target"))
            .map(|l| {
                let v: Vec<f64> = l.split(',').take(4).map(|c| c.parse().unwrap_or(f64::NAN)).collect();
                (v[0], v[2], v[3])
            })
            .collect();
        let mut matched = 0;
        for fix in shipped("worlds/tracks/walk.csv").lines().filter(|l| l.starts_with(|c: char| c.is_ascii_digit())) {
            let v: Vec<f64> = fix.split(',').map(|c| c.parse().unwrap()).collect();
            if v[0] > 120.0 {
                break;
            }
            let row = rows.iter().find(|r| (r.0 - v[0]).abs() < 1e-6).expect("a row at the fix's time");
            assert!(
                (row.1 - v[1]).abs() < 1e-9 && (row.2 - v[2]).abs() < 1e-9,
                "{plant} at {} s: {row:?} vs {v:?}",
                v[0]
            );
            matched += 1;
        }
        assert_eq!(matched, 241, "every fix of the 120 s run");
        let summary = std::fs::read_to_string(out_dir.join("summary.json")).unwrap();
        assert!(summary.contains("\"coverage_settled\": 1.0"), "{plant}: the N_I* ring keeps it");
    }
}

#[test]
fn bad_logs_are_refused_at_their_line_and_column() {
    let dir = scratch("recorded", "bad");
    let world = shipped("worlds/recorded-track.toml").replace("tracks/walk.csv", "log.csv");
    std::fs::write(dir.join("world.toml"), &world).unwrap();
    let cases: [(&str, &str); 5] = [
        ("t,x,y\n0,0,0\n0.5,NaN,0\n", "log.csv:3:5:"),
        ("t,x,y\n0,0,0\n0.5,0.7,0\n0.4,1.4,0\n", "log.csv:4:1:"),
        ("t,x\n0,0\n0.5,0.7\n", "missing column `y`"),
        ("t,x,y\n0,0,0\n0.5,0.7\n", "log.csv:3:1:"),
        ("t,x,y,heading\n0,0,0,0\n0.5,0.7,0,0\n", "heading_deg"),
    ];
    for (log, says) in cases {
        std::fs::write(dir.join("log.csv"), log).unwrap();
        let out = vigil(&["check", dir.join("world.toml").to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{log:?}: {stderr}");
        assert!(stderr.contains(says) && stderr.contains("target.track"), "{log:?}: {stderr}");
    }
    // 100 MB (sparse): refused unread, at the world's `track` key.
    let big = std::fs::File::create(dir.join("log.csv")).unwrap();
    big.set_len(100 * 1024 * 1024).unwrap();
    let out = vigil(&["check", dir.join("world.toml").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("world.toml:") && stderr.contains("larger than"), "{stderr}");
    // A missing log, and a scripted key beside a recorded track.
    std::fs::remove_file(dir.join("log.csv")).unwrap();
    let out = vigil(&["check", dir.join("world.toml").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read"));
    std::fs::write(
        dir.join("world.toml"),
        world.replace("behaviour = \"track\"", "behaviour = \"track\"\nspeed = 1.0"),
    )
    .unwrap();
    let out = vigil(&["check", dir.join("world.toml").to_str().unwrap()]);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("`target.speed`"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
