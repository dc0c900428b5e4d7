//! Shared set-up of the benches: the leaders, the physics plants' layout
//! and builder, the kinematic plant's ring. Each bench uses its part.
#![allow(dead_code)]

use std::f64::consts::{PI, TAU};
use vigil::formation::grip::Tyres;
use vigil::formation::{AgentState, Grip, Law, Leaders, Limits, Path, Slot};
use vigil::geometry::Vec2;
use vigil::rng::Rng;
use vigil::sim::KinematicPlant;
use vigil::sim::physics::{AgentBody, DriveKind, NoSlip, PhysicsPlant, PhysicsPlantBuilder};
use vigil::surveillance::Sensor;

/// s
pub const DT: f64 = 0.01;

/// Leaders on a 40 m circle at 1.5 m/s, the frame spinning at 0.05 rad/s.
pub fn leaders() -> Leaders {
    Leaders {
        path: Path::Circle { center: Vec2::zeros(), radius: 40.0, speed: 1.5, phase: 0.0 },
        b1: 1.0,
        phase: 0.0,
        spin: 0.05,
    }
}

/// The agents' limits in every bench.
pub const LIMITS: Limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.5, speed_max: 3.0 };

/// N slots on rings 1.5 m apart, neighbours ≥ 1.5 m apart on each ring,
/// and agents near them, moving with the formation.
pub fn layout(n: usize) -> Vec<(Slot, AgentState)> {
    let start = leaders().at(0.0);
    let mut rng = Rng::new(1);
    let mut out = Vec::with_capacity(n);
    let mut ring = 0;
    while out.len() < n {
        let d = 5.0 + 1.5 * f64::from(ring);
        let count = ((TAU * d / 1.5) as usize).min(n - out.len());
        for k in 0..count {
            let slot = Slot::new(d, TAU * k as f64 / count as f64);
            let p = start.first.position
                + slot.offset(start.frame_angle())
                + Vec2::new(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
            out.push((slot, AgentState::new(p.x, p.y, PI / 2.0, 1.5)));
        }
        ring += 1;
    }
    out
}

/// The physics benches' plant of N agents on [`layout`], before its
/// timing, tracking or safety: 0.25 m, 1 kg bodies on `drive`, a 90°
/// sensor, a point target on the leaders' path, dt = [`DT`]; with
/// friction, the law knows its grip (a world's default).
pub fn physics_builder(n: usize, no_slip: NoSlip, ccd: bool, drive: DriveKind) -> PhysicsPlantBuilder {
    let grip = match no_slip {
        NoSlip::Ideal => None,
        NoSlip::Friction { mu } => Some(match drive {
            DriveKind::Unicycle => Grip::from_friction(mu, 0.25, 0.5 * 0.25 * 0.25, Tyres::Patch),
            DriveKind::Differential { track } => Grip::from_friction(mu, 0.5 * track, 0.5 * 0.25 * 0.25, Tyres::Wheels),
        }),
    };
    let mut builder = PhysicsPlant::builder(leaders(), Law::default(), LIMITS)
        .grip(grip)
        .body(AgentBody { radius: 0.25, mass: 1.0, drive, ..AgentBody::default() })
        .no_slip(no_slip)
        .ccd(ccd)
        .sensor(Sensor::new(90f64.to_radians(), 2.0, 8.0, std::f64::consts::FRAC_PI_2).unwrap())
        .target(leaders().path, 0.0)
        .dt(DT);
    for (slot, state) in layout(n) {
        builder = builder.agent(slot, state);
    }
    builder
}

/// `plant` past its initial transient (200 steps).
pub fn past_transient(mut plant: PhysicsPlant) -> PhysicsPlant {
    for _ in 0..200 {
        plant.step();
    }
    plant
}

/// A ring of N agents near their slots on the kinematic plant, settled
/// enough to stay regular (500 steps).
pub fn kinematic_ring(n: usize) -> KinematicPlant {
    let leaders = leaders();
    let start = leaders.at(0.0);
    let mut rng = Rng::new(1);
    let mut plant = KinematicPlant::new(leaders, Law::default(), LIMITS);
    for i in 0..n {
        let slot = Slot::new(5.0 + (i / 64) as f64, 2.0 * PI * (i % 64) as f64 / 64.0);
        let p = start.first.position
            + slot.offset(start.frame_angle())
            + Vec2::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
        plant.add_agent(slot, AgentState::new(p.x, p.y, PI / 2.0, 1.5));
    }
    for _ in 0..500 {
        plant.step(DT);
    }
    plant
}
