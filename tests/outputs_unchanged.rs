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

const GOLDEN: [(&str, &str, u64); 14] = [
    ("hexagon", "physics", 0xd1f1_71cf_d34b_210d),
    ("hexagon", "kinematic", 0x20ce_09c1_046d_e772),
    // Friction worlds: since issue 24 the unicycle's tyre carries force and yaw moment
    // on one ellipse, and the law saturates onto it (`[controller] grip = "aware"`,
    // the default with friction; on both plants, so the kinematic runs change too).
    ("obstacles", "physics", 0x71a7_d25f_a144_3265),
    ("obstacles", "kinematic", 0x63dc_b54a_c763_2a06),
    ("ring-naive", "physics", 0xfe17_6d92_574b_750a),
    ("ring-naive", "kinematic", 0xc207_8449_2ae2_70cf),
    ("ring-paper", "physics", 0xafef_adf8_7d91_8f30),
    ("ring-paper", "kinematic", 0x286d_f896_f187_9cca),
    // Friction: changed by issue 24, as obstacles.
    ("ring-paper-real", "physics", 0xeed0_08b6_3c95_71c9),
    ("ring-paper-real", "kinematic", 0x4816_9d26_c38f_897b),
    // Two agents touch while forming: since issue 24 the drive does not
    // push an agent on into another it touches (0x7cac_83be_782a_e143 before).
    ("ring-slow-target", "physics", 0xacb5_022e_d404_2fc9),
    ("ring-slow-target", "kinematic", 0x65f4_e2e8_f43f_1f78),
    // Friction: changed by issue 24, as obstacles.
    ("skid", "physics", 0x6b01_55be_82d9_dd05),
    ("skid", "kinematic", 0xb0ec_eeb6_ef34_a9af),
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
