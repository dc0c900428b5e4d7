//! Two agents driven head-on into each other, their drives pushing on
//! after they meet (accel_max 3 and 10 m/s², 4–12 m/s, lateral offsets of
//! 0–0.4 m, ideal grip and μ = 0.8): they never pass through each other at
//! any dt up to 0.2 s, and the deepest overlap, read back from positions
//! at every step, stays within 2 cm at dt ≤ 0.1 s and 5 cm at dt 0.2 s.

use std::f64::consts::PI;
use vigil::formation::{AgentState, Controls, Law, Leaders, Limits, Path, Slot};
use vigil::geometry::Vec2;
use vigil::sim::physics::{AgentBody, NoSlip, PhysicsPlant};

fn leaders() -> Leaders {
    Leaders { path: Path::Line { start: Vec2::zeros(), velocity: Vec2::new(1.0, 0.0) }, b1: 2.0, phase: 0.0, spin: 0.0 }
}

/// The deepest overlap (m) of a pair meeting head-on at `speed` (m/s)
/// each, `offset` (m) apart across their paths, both driving on at
/// `accel_max` for 3 s; and whether they passed through each other.
fn head_on(speed: f64, offset: f64, accel_max: f64, dt: f64, no_slip: NoSlip) -> (f64, bool) {
    let radius = 0.25;
    let limits = Limits { turn_rate_max: PI, accel_max, speed_min: 0.0, speed_max: speed };
    // Meeting after about 1 s, at a phase within the step that varies with dt.
    let gap = speed + 0.37 * dt;
    let mut plant = PhysicsPlant::builder(leaders(), Law::default(), limits)
        .body(AgentBody { radius, ..AgentBody::default() })
        .no_slip(no_slip)
        .dt(dt)
        .agent(Slot::new(4.0, 0.0), AgentState::new(-gap, -offset / 2.0, 0.0, speed))
        .agent(Slot::new(4.0, PI), AgentState::new(gap, offset / 2.0, PI, speed))
        .build()
        .unwrap();
    let (mut deepest, mut through) = (0.0_f64, false);
    let steps = (3.0 / dt).round() as usize;
    let mut before = plant.agent(1).position() - plant.agent(0).position();
    for _ in 0..steps {
        plant.step_with_controls(&[Controls { turn_rate: 0.0, accel: accel_max }; 2]);
        let (a, b) = (plant.agent(0).position(), plant.agent(1).position());
        let now = b - a;
        deepest = deepest.max(2.0 * radius - now.norm());
        // Through: the two pass each other along x within a step while too
        // close across it to slide past (they would overlap by 5 cm or
        // more when level).
        let close = |d: Vec2| d.y.abs() < 2.0 * radius - 0.05;
        through |= before.x.signum() != now.x.signum() && close(before) && close(now);
        before = now;
    }
    (deepest, through)
}

#[test]
fn driven_head_on_pairs_never_pass_through_and_barely_overlap() {
    let mut report = Vec::new();
    for dt in [0.01, 0.05, 0.1, 0.2] {
        let bound = if dt <= 0.1 { 0.02 } else { 0.05 };
        let mut worst = (0.0_f64, String::new());
        let mut passed = false;
        for no_slip in [NoSlip::Ideal, NoSlip::Friction { mu: 0.8 }] {
            for accel_max in [3.0, 10.0] {
                for speed in [4.0, 8.0, 12.0] {
                    for offset in [0.0, 0.1, 0.2, 0.4] {
                        let (deepest, through) = head_on(speed, offset, accel_max, dt, no_slip);
                        let case =
                            format!("dt {dt}, {no_slip:?}, accel_max {accel_max}, {speed} m/s, offset {offset} m");
                        if through {
                            println!("{case}: passed through");
                        }
                        passed |= through;
                        if deepest > worst.0 {
                            worst = (deepest, case);
                        }
                    }
                }
            }
        }
        println!("dt {dt}: deepest overlap {:.4} m ({})", worst.0, worst.1);
        report.push((dt, bound, worst));
        assert!(!passed, "dt {dt}: a pair passed through");
    }
    for (dt, bound, (deepest, case)) in report {
        assert!(deepest <= bound, "dt {dt}: {deepest:.4} m > {bound} m ({case})");
    }
}
