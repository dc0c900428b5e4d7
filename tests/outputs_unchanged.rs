//! Worlds that use none of the second release's optional tables
//! (`[tracking]`, `[[event]]`, …) give the outputs they gave before those
//! tables existed: trajectory.csv's bytes for 20 s of each older shipped
//! world on both plants, against their FNV-1a hashes as of commit e4e13bd
//! (checked then against a build of that commit). A change that alters
//! these outputs on purpose updates the hashes and says why in the
//! CHANGELOG.
//!
//! Since trajectory.csv writes tiny and huge magnitudes in exponent form
//! (`report::csv::Num`), its numbers are printed back in the plain form
//! they had at e4e13bd before hashing: the hashes still pin every value,
//! bit for bit, to that commit's.

use std::process::Command;

// Round-off, issue 28 (2026-12-22): the law's angle error is atan2(b × r̃, b·r̃)
// from the slot's direction b (by the series where small) instead of
// wrap(∠r̃ − φ − α), and the kinematic plant carries each heading's (sin, cos),
// rotated by the series, instead of taking sin_cos of θ. Against the hashes
// before, over these 20 s: positions within 7e-14 m on every world but two —
// ring-paper-real (noise and latency) 1.5e-8 m, and skid (μ = 0.1, its grip
// saturation switching) 6.8 cm, its coverage 0.8347 → 0.8340 (physics).
const GOLDEN: [(&str, &str, u64); 14] = [
    ("hexagon", "physics", 0xff1c_61ad_401a_8761),
    ("hexagon", "kinematic", 0xbfab_2772_feb1_8730),
    // Friction worlds: since issue 24 the unicycle's tyre carries force and yaw moment
    // on one ellipse, and the law saturates onto it (`[controller] grip = "aware"`,
    // the default with friction; on both plants, so the kinematic runs change too).
    ("obstacles", "physics", 0xd57a_f531_9c86_1863),
    ("obstacles", "kinematic", 0x736d_ed13_e169_a541),
    ("ring-naive", "physics", 0xbd9e_716d_f092_4d8f),
    ("ring-naive", "kinematic", 0x1ae4_b3ab_c6f5_0f65),
    ("ring-paper", "physics", 0x0386_fe9e_18be_a4e1),
    ("ring-paper", "kinematic", 0xa06e_b077_ced1_ef38),
    // Friction: changed by issue 24, as obstacles.
    ("ring-paper-real", "physics", 0x9398_c849_17f4_0ae0),
    ("ring-paper-real", "kinematic", 0x0ffa_81c1_e821_33bd),
    // Two agents touch while forming: since issue 24 the drive does not
    // push an agent on into another it touches (0x7cac_83be_782a_e143 before).
    ("ring-slow-target", "physics", 0x4a0a_8644_1a6b_4e0f),
    ("ring-slow-target", "kinematic", 0xabd9_9a84_4d63_9bed),
    // Friction: changed by issue 24, as obstacles.
    ("skid", "physics", 0xb1c3_6b95_1b17_8b6e),
    ("skid", "kinematic", 0x6841_f2fc_0c7b_7108),
];

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The CSV with every number after `t` and `agent` printed in Rust's plain
/// shortest form (`{}`), as trajectory.csv was written at e4e13bd.
fn as_before(text: &str) -> String {
    let mut out = String::with_capacity(text.len() * 2);
    for (n, line) in text.lines().enumerate() {
        for (k, cell) in line.split(',').enumerate() {
            if k > 0 {
                out.push(',');
            }
            match cell.parse::<f64>() {
                Ok(v) if n > 0 && k > 1 => out.push_str(&format!("{v}")),
                _ => out.push_str(cell),
            }
        }
        out.push('\n');
    }
    out
}

#[test]
fn worlds_without_the_new_tables_give_the_outputs_they_gave_before() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("vigil-golden-{}", std::process::id()));
    let mut changed = Vec::new();
    for (world, plant, hash) in GOLDEN {
        let path = root.join("worlds").join(format!("{world}.toml"));
        let status = Command::new(env!("CARGO_BIN_EXE_vigil"))
            .args(["run", path.to_str().unwrap(), "--plant", plant, "--duration", "20", "--quiet", "--out"])
            .arg(&out)
            .status()
            .unwrap();
        // Over 20 s some worlds' [expect] cannot hold (exit 1); the outputs are written either way.
        assert!(status.code() == Some(0) || status.code() == Some(1), "{world} on {plant}: {status}");
        let got = fnv1a(as_before(&std::fs::read_to_string(out.join("trajectory.csv")).unwrap()).as_bytes());
        if got != hash {
            changed.push(format!("{world} on {plant}: hash {got:#018x}"));
        }
    }
    let _ = std::fs::remove_dir_all(&out);
    assert!(changed.is_empty(), "trajectory.csv changed:\n{}", changed.join("\n"));
}
