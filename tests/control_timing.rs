//! The controller's period and latency (`[controller] period`, `latency`)
//! on both plants: held commands, delayed commands, and the defaults being
//! the every-step loop bit for bit.

use std::path::Path;

use vigil::sim::run::{NoObserver, Observer, run};
use vigil::sim::{PlantKind, StepView};
use vigil::world::{self, Overrides, Scenario};

/// Agent 0's (t, accel, ω) at every step the observer sees.
#[derive(Default)]
struct Controls(Vec<(f64, f64, f64)>);

impl Observer for Controls {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        self.0.push((v.time, v.accel[0], v.turn_rate[0]));
        Ok(())
    }
}

/// The Fig. 2 hexagon with `extra` keys in `[controller]` and `[agent]`,
/// every step recorded, ω following its command at once.
fn hexagon(controller: &str, duration: f64) -> Scenario {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/hexagon.toml")).unwrap();
    let text: String = text.lines().take_while(|l| *l != "[expect]").map(|l| format!("{l}\n")).collect();
    let text = text
        .replacen("[controller]\n", &format!("[controller]\n{controller}\n"), 1)
        .replacen("[world]\n", "[world]\nrecord_every = 1\n", 1)
        .replacen("[agent]\n", "[agent]\nturn_accel_max_deg_s2 = 1e8\n", 1);
    world::parse(&text, "hexagon-timing.toml", Overrides { duration: Some(duration), ..Overrides::default() }).unwrap()
}

fn controls(s: &Scenario, plant: PlantKind) -> (Vec<(f64, f64, f64)>, vigil::sim::Summary) {
    let mut seen = Controls::default();
    let summary = run(s, plant, &mut seen, &mut |_| true).unwrap();
    (seen.0, summary)
}

#[test]
fn the_defaults_are_the_every_step_loop_bit_for_bit() {
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let (default, a) = controls(&hexagon("", 10.0), plant);
        let (explicit, b) = controls(&hexagon("period = 0.01\nlatency = 0.0", 10.0), plant);
        assert_eq!(default, explicit, "{plant:?}");
        assert_eq!((a.distance_error_max, a.converged_at_s), (b.distance_error_max, b.converged_at_s));
    }
}

/// A 20 Hz controller at dt = 0.01: u and ω are constant over each period
/// of five steps (the command is held).
#[test]
fn a_period_holds_the_command() {
    let s = hexagon("period = 0.05", 30.0);
    assert_eq!(s.control_period_steps, 5);
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let (rows, summary) = controls(&s, plant);
        // rows[0] is t = 0; rows[k] the state after step k, whose command
        // was computed at step 5·⌊(k − 1)/5⌋.
        for k in 1..rows.len() {
            let first = 5 * ((k - 1) / 5) + 1;
            assert_eq!(rows[k].1, rows[first].1, "{plant:?}: u changed within a period at step {k}");
            assert!((rows[k].2 - rows[first].2).abs() < 1e-12, "{plant:?}: ω changed within a period at step {k}");
        }
        let changes = (2..rows.len()).filter(|&k| rows[k].1 != rows[k - 1].1).count();
        assert!(changes > 100, "{plant:?}: the command never changed");
        assert!(summary.converged_at_s.is_some(), "{plant:?}: the 20 Hz hexagon does not converge");
    }
}

/// A 100 ms latency: the first command acts exactly 10 steps after the
/// start (idle before), and the hexagon converges measurably later.
#[test]
fn a_latency_delays_the_command() {
    let late = hexagon("latency = 0.1", 30.0);
    assert_eq!(late.control_latency_steps, 10);
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let (rows, slow) = controls(&late, plant);
        for (k, row) in rows.iter().enumerate().take(11) {
            assert_eq!(row.1, 0.0, "{plant:?}: a command acted at step {k}, before the latency");
        }
        assert_ne!(rows[11].1, 0.0, "{plant:?}: the first command did not act at step 10");
        let (_, fast) = controls(&hexagon("", 30.0), plant);
        let (t_slow, t_fast) = (slow.converged_at_s.unwrap(), fast.converged_at_s.unwrap());
        println!("{plant:?}: converged at {t_fast:.2} s with no latency, {t_slow:.2} s with 100 ms");
        // Measured 0.30 s later on both plants.
        assert!(t_slow > t_fast + 0.1, "{plant:?}: {t_slow} s against {t_fast} s");
    }
}

#[test]
fn bad_timing_is_a_located_error() {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/hexagon.toml")).unwrap();
    for (keys, needle) in [
        ("period = 0.025", "nearest: 3 steps"),
        ("period = 0.001", "period ≥ dt"),
        ("period = -1.0", "controller.period"),
        ("latency = 11.0", "0 ≤ latency ≤ 10 s"),
        ("latency = -0.1", "0 ≤ latency ≤ 10 s"),
        ("latency = nan", "finite"),
    ] {
        let bad = text.replacen("[controller]\n", &format!("[controller]\n{keys}\n"), 1);
        let e = world::parse(&bad, "bad.toml", Overrides::default()).unwrap_err().to_string();
        assert!(e.starts_with("bad.toml:") && e.contains(needle), "{keys}: {e}");
    }
}

/// The hexagon with `[agent] noise` and a seed, for 20 s.
fn noisy(noise: &str, seed: u64) -> Scenario {
    noisy_for(noise, seed, 20.0)
}

/// The hexagon with `[agent] noise` and a seed, for `duration` s (settled
/// from 20 s).
fn noisy_for(noise: &str, seed: u64, duration: f64) -> Scenario {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/hexagon.toml")).unwrap();
    let text: String = text.lines().take_while(|l| *l != "[expect]").map(|l| format!("{l}\n")).collect();
    let text = text.replacen("[agent]\n", &format!("[agent]\n{noise}\n"), 1).replacen(
        "[world]\n",
        "[world]\nrecord_every = 1\n",
        1,
    );
    world::parse(&text, "hexagon-noise.toml", Overrides { duration: Some(duration), seed: Some(seed) }).unwrap()
}

/// The README's figure: with 2 cm, 1° and 2 cm/s of noise on what each law
/// reads of itself, the hexagon's distance error over the settled 20–40 s,
/// seeds 1 and 2, both plants.
#[test]
fn the_noisy_hexagon_settles_to_millimetres() {
    let n = "noise = { position = 0.02, heading_deg = 1.0, speed = 0.02 }";
    let mut all = Vec::new();
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        for seed in [1, 2] {
            let s = run(&noisy_for(n, seed, 40.0), plant, &mut NoObserver, &mut |_| true).unwrap();
            let rms = s.distance_error_rms.unwrap();
            println!("{plant:?}, seed {seed}: settled (20–40 s) distance error rms {:.2} mm", rms * 1e3);
            all.push(rms);
        }
    }
    let (low, high) = all.iter().fold((f64::INFINITY, 0.0_f64), |(l, h), &r| (l.min(r), h.max(r)));
    println!("the noisy hexagon: {:.1}–{:.1} mm rms", low * 1e3, high * 1e3);
    assert!(low > 1e-3 && high < 4e-3, "{low} – {high} m rms");
}

/// σ = 0 is exact knowledge; σ > 0 is the same run for one seed and another
/// for another seed; the metrics measure the truth (the noisy hexagon still
/// converges to within its noise).
#[test]
fn noise_is_seeded_and_zero_is_exact() {
    let n = "noise = { position = 0.02, heading_deg = 1.0, speed = 0.02 }";
    for plant in [PlantKind::Physics, PlantKind::Kinematic] {
        let (exact, _) = controls(&noisy("", 1), plant);
        let (zero, _) = controls(&noisy("noise = { position = 0.0, heading_deg = 0.0, speed = 0.0 }", 1), plant);
        assert_eq!(exact, zero, "{plant:?}: σ = 0 changed the run");
        let (a, sa) = controls(&noisy(n, 1), plant);
        let (b, _) = controls(&noisy(n, 1), plant);
        let (c, _) = controls(&noisy(n, 2), plant);
        assert_eq!(a, b, "{plant:?}: one seed, two runs");
        assert_ne!(a, c, "{plant:?}: another seed, the same noise");
        assert_ne!(a, exact, "{plant:?}: the noise changed nothing");
        // Truth, not belief: errors stay near the noise's size after settling.
        let rms = sa.distance_error_rms.unwrap();
        println!("{plant:?}: with 2 cm / 1° / 2 cm/s noise, settled distance error rms {rms:.4} m");
        assert!(rms > 1e-4 && rms < 0.1, "{plant:?}: rms {rms}");
    }
}

/// Agent 0's noise draws depend on the seed and its index only: its
/// command in the first steps (before any other agent can matter) is the
/// same in a world of 6 agents and in one of 60.
#[test]
fn agent_noise_does_not_depend_on_the_number_of_agents() {
    use vigil::sim::noise::{NoiseStreams, SelfNoise};
    let sigma = SelfNoise { position: 0.02, heading: 0.01, speed: 0.02 };
    let (mut six, mut sixty) = (NoiseStreams::new(sigma, 9, 6), NoiseStreams::new(sigma, 9, 60));
    for _ in 0..1000 {
        assert_eq!(six.draw(0), sixty.draw(0));
        for i in 1..6 {
            let _ = (six.draw(i), sixty.draw(i));
        }
    }
    // Through the plants: the kinematic plant with 6 and with 60 agents,
    // agent 0 alike in both (its law reads only itself and the leaders).
    let run_with = |count: usize| {
        let leaders = vigil::formation::Leaders {
            path: vigil::formation::Path::Line {
                start: vigil::geometry::Vec2::zeros(),
                velocity: vigil::geometry::Vec2::new(1.0, 0.5),
            },
            b1: 2.0,
            phase: 0.0,
            spin: 0.0,
        };
        let mut plant =
            vigil::sim::KinematicPlant::new(leaders, vigil::formation::Law::default(), vigil::formation::Limits::NONE)
                .noise(sigma, 9);
        for k in 0..count {
            let state = vigil::formation::AgentState::new(3.0 + k as f64, -2.0, 0.3, 1.0);
            plant.add_agent(vigil::formation::Slot::new(4.0, k as f64 * 0.1), state);
        }
        (0..200)
            .map(|_| {
                plant.step(0.01);
                plant.agent(0)
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run_with(6), run_with(60));
}
