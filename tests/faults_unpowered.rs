//! A failed agent's motors are off (`sim::coast`): from its failure on its
//! turn rate changes only by its tyres' rolling resistance (and contacts),
//! decaying at C_rr·g·ℓ/k² to rest, the same on both plants; it is not
//! stopped by its yaw motor. Read back from headings at every step.

use vigil::sim::run::{Observer, PlantKind, run};
use vigil::sim::{StepView, Summary};

/// The Fig. 2 hexagon on a 20 m circle, agent 0 failing 0.1 s in, while it
/// turns at its 180°/s limit.
const WORLD: &str = r#"
[world]
name = "a failure while turning"
duration = 5.0
dt = 0.01
seed = 2
settle_time = 2.0

[agent]
radius = 0.25
mass = 1.0
speed_min = 0.3
speed_max = 3.0
accel_max = 3.0
turn_rate_max_deg_s = 180.0

[formation]
leader = "path"
b1 = 2.0
phase_deg = 0.0
spin_deg_s = 0.0
slots = [
  { d = 4.0, alpha_deg = 0.0 },
  { d = 4.0, alpha_deg = 60.0 },
  { d = 4.0, alpha_deg = 120.0 },
  { d = 4.0, alpha_deg = 180.0 },
  { d = 4.0, alpha_deg = 240.0 },
  { d = 4.0, alpha_deg = 300.0 },
]

[formation.path]
kind = "circle"
center = [0.0, 0.0]
radius = 20.0
speed = 2.0

[initial]
region = { x = [-15.0, 15.0], y = [-15.0, 15.0] }
speed = 1.0

[[event]]
at = 0.1
kind = "agent_fail"
agent = 0
"#;

/// Agent 0's heading and turn rate and the step's contacts, at every step.
#[derive(Default)]
struct Watch(Vec<(f64, f64, f64, u64)>);

impl Observer for Watch {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), String> {
        self.0.push((view.time, view.heading.angle(0), view.turn_rate[0], view.contacts_started));
        Ok(())
    }
}

fn watch(plant: PlantKind) -> (Summary, Watch) {
    let mut scenario = vigil::world::parse(WORLD, "failure-while-turning.toml", Default::default()).unwrap();
    scenario.record_every = 1;
    let mut watch = Watch::default();
    let summary = run(&scenario, plant, &mut watch, &mut |_| true).unwrap();
    (summary, watch)
}

#[test]
fn a_failed_agent_turning_keeps_turning_until_rolling_resistance_stops_it() {
    // C_rr·g·ℓ/k² for a 0.25 m disc: ℓ = r, k² = r²/2.
    let decel = 0.03 * vigil::sim::physics::GRAVITY * 0.25 / (0.5 * 0.25 * 0.25);
    let mut turns = Vec::new();
    for plant in [PlantKind::Kinematic, PlantKind::Physics] {
        let (_, watch) = watch(plant);
        let rows = &watch.0;
        let at = rows.iter().position(|r| r.0 >= 0.1 - 1e-9).unwrap();
        let rate = rows[at].2;
        assert!(rate.abs() > 3.0, "{}: agent 0 was not turning at its failure ({rate} rad/s)", plant.name());
        // From the step after the failure: Δθ/dt of each step from headings.
        let stop = rate.abs() / decel;
        let mut turned = 0.0;
        for w in rows[at..].windows(2) {
            let ((t0, h0, _, _), (t1, h1, _, contacts)) = (w[0], w[1]);
            assert_eq!(contacts, 0, "{}: a contact at t = {t1}", plant.name());
            let dt = t1 - t0;
            let step = vigil::geometry::wrap_angle(h1 - h0);
            // The model's Δθ over [t0, t1]: ω decaying linearly to 0.
            let model = |t: f64| {
                let s = (t - rows[at].0).min(stop);
                rate.signum() * (rate.abs() * s - 0.5 * decel * s * s)
            };
            let expected = model(t1) - model(t0);
            assert!(
                (step - expected).abs() < 1e-9,
                "{}: t = {t1:.2}: turned {step:e} rad, the model {expected:e}",
                plant.name()
            );
            turned += step;
            if t1 > rows[at].0 + stop + 2.0 * dt {
                break;
            }
        }
        let expected = rate.signum() * rate * rate / (2.0 * decel);
        println!(
            "{} plant: failing at {:.1}°/s, it turned {:.1}° more over {stop:.2} s (model {:.1}°)",
            plant.name(),
            rate.to_degrees(),
            turned.to_degrees(),
            expected.to_degrees()
        );
        assert!((turned - expected).abs() < 1e-6);
        turns.push(turned);
    }
    assert!((turns[0] - turns[1]).abs() < 1e-9, "the plants differ: {turns:?}");
}
