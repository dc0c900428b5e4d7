//! The controller's period and latency (`[controller] period`, `latency`)
//! on both plants: held commands, delayed commands, and the defaults being
//! the every-step loop bit for bit.

use std::path::Path;

use vigil::sim::run::{Observer, run};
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
