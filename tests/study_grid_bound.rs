//! Refusing a huge grid costs nothing (issue 26, item 2): axes of 10⁶ and
//! 10³ values with 1,000 seeds (10⁹ points, 10¹² runs) are refused from
//! their counts before any point is made, with the true numbers, in under
//! 0.1 s and 50 MB. One test in its own binary: the process's peak
//! resident memory (VmHWM) is this test's.

use std::path::Path;
use std::time::Instant;

/// kB, from /proc/self/status.
fn status_kb(field: &str) -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with(field)).unwrap();
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[test]
fn a_grid_of_a_billion_points_is_refused_at_once() {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/ring-paper.toml");
    let text = format!(
        "base = \"{}\"\nseeds = 1000\n\
         [[axis]]\nkey = \"formation.radius\"\nrange = {{ from = 1.0, to = 10.0, steps = 1000000 }}\n\
         [[axis]]\nkey = \"formation.spin_deg_s\"\nrange = {{ from = -5.0, to = 5.0, steps = 1000 }}\n",
        base.display()
    );
    let folder = Path::new("/");
    // Warm up the allocator and the parser on a small study first.
    let small = text
        .replace("steps = 1000000", "steps = 2")
        .replace("steps = 1000 ", "steps = 2 ")
        .replace("seeds = 1000", "seeds = 1");
    vigil::study::parse(&small, "small.toml", folder).unwrap();
    let before = status_kb("VmHWM:");
    let started = Instant::now();
    let e = vigil::study::parse(&text, "huge.toml", folder).unwrap_err();
    let elapsed = started.elapsed();
    let grown_kb = status_kb("VmHWM:").saturating_sub(before);
    println!("refused in {elapsed:?}, peak resident memory +{grown_kb} kB: {e}");
    assert!(e.message.contains("got 1000000000 points (1000000 × 1000) × 1000 seeds = 1000000000000 runs"), "{e}");
    assert!(e.to_string().starts_with("huge.toml:"), "{e}");
    assert!(elapsed.as_secs_f64() < 0.1, "{elapsed:?}");
    assert!(grown_kb < 50 * 1024, "{grown_kb} kB");
}
