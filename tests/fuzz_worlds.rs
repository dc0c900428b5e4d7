//! A stable-toolchain fuzzer of the world loader: mutated copies of the
//! shipped worlds (numbers swapped for extreme values, lines dropped,
//! doubled, swapped or cut, bytes inserted) must load or be refused with a
//! located error, never panic or hang, keep memory bounded, and every world
//! `check` accepts must also build a plant (`run` refuses nothing `check`
//! let through).
//!
//! By default it runs for [`DEFAULT_SECONDS`]; `VIGIL_FUZZ_SECONDS=600
//! cargo test --release --test fuzz_worlds` (or `tests/fuzz-worlds.sh 600`) runs
//! longer, `VIGIL_FUZZ_SEED` picks another sequence.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};

mod common;

use common::mutate::{mutate, pick};
use vigil::rng::Rng;
use vigil::world::{self, Overrides};

const DEFAULT_SECONDS: u64 = 8;
/// Resident memory the loader may reach, bytes.
const MEMORY_BOUND: u64 = 1 << 30;
/// The longest one load may take.
const LOAD_BOUND: Duration = Duration::from_secs(5);

fn resident_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

#[test]
fn mutated_worlds_load_or_are_refused_without_panic() {
    let seconds = std::env::var("VIGIL_FUZZ_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(DEFAULT_SECONDS);
    let seed = std::env::var("VIGIL_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds");
    let mut sources: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read_to_string(&p).unwrap()))
        .collect();
    sources.sort();
    let mut rng = Rng::new(seed);
    let deadline = Instant::now() + Duration::from_secs(seconds);
    let (mut tried, mut accepted, mut built) = (0u64, 0u64, 0u64);
    while Instant::now() < deadline {
        let (name, base) = pick(&mut rng, &sources);
        let mut text = base.clone();
        for _ in 0..1 + rng.next_u64() % 3 {
            text = mutate(&mut rng, &text);
        }
        let started = Instant::now();
        let loaded = catch_unwind(AssertUnwindSafe(|| world::parse_bytes(text.as_bytes(), name, Overrides::default())));
        let took = started.elapsed();
        let Ok(result) = loaded else {
            panic!("the loader panicked on a mutation of {name}:\n{text}");
        };
        assert!(took < LOAD_BOUND, "a mutation of {name} took {took:?} to load:\n{text}");
        tried += 1;
        match result {
            Ok(scenario) => {
                accepted += 1;
                // What check accepts, run must not refuse: build the plant
                // (small worlds; the swarm's 1,000 bodies cost too long per try).
                if scenario.slots.len() <= 64 {
                    // Built, and stepped a few times.
                    let build = catch_unwind(AssertUnwindSafe(|| {
                        vigil::sim::run::physics_plant(&scenario).map(|mut plant| {
                            for _ in 0..3 {
                                plant.step();
                            }
                        })
                    }));
                    match build {
                        Ok(Ok(())) => built += 1,
                        Ok(Err(e)) => panic!("check accepted a mutation of {name} that run refuses ({e}):\n{text}"),
                        Err(_) => panic!("building the plant panicked on a mutation of {name}:\n{text}"),
                    }
                    let warned = catch_unwind(AssertUnwindSafe(|| scenario.warnings()));
                    assert!(warned.is_ok(), "warnings panicked on a mutation of {name}:\n{text}");
                }
            }
            Err(e) => {
                let message = e.to_string();
                assert!(message.starts_with(name.as_str()), "an error that does not name the file: {message}");
            }
        }
        if let Some(rss) = resident_bytes() {
            assert!(rss < MEMORY_BOUND, "resident memory {rss} bytes after {tried} worlds");
        }
    }
    println!("fuzzed {tried} mutated worlds in {seconds} s (seed {seed}): {accepted} accepted, {built} plants built");
    assert!(tried > 100, "only {tried} worlds in {seconds} s");
}
