//! The physics plant's throughput beside a bare Rapier step of the same N
//! free bodies, for N = 10 … 10,000 (agent-steps per second; the overhead
//! is the ratio of the two in one run), and beside the same bare world with
//! every body read and written each step (`touched_rapier`): the engine's
//! cost of being driven at all, the floor under any controller.
//!
//! `vigil_step` is the default plant: ideal grip, CCD on. Beside it:
//! `vigil_step_friction` (the friction circle, `no_slip = { friction = 0.8 }`)
//! and `vigil_step_no_ccd` (ideal grip, no continuous collision detection),
//! whose ratios to `vigil_step` are the cost of each; `vigil_step_20hz`
//! runs the law every fifth step (a 20 Hz controller at dt = 0.01);
//! `vigil_step_tracked` knows the target only by detections
//! (`ring-paper-tracked.toml`'s sensing): its ratio to `vigil_step` is the
//! cost of tracking; `vigil_step_safe` filters every command through the
//! safety filter (DESIGN.md's margin 0.2 m, gain 2 /s, horizon 5 m): its
//! ratio to `vigil_step` is the filter's cost.

mod common;

use common::{DT, LIMITS, layout, leaders, past_transient, physics_builder};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rapier2d_f64::prelude::*;
use std::time::Duration;
use vigil::geometry::Vec2;
use vigil::safety::Settings;
use vigil::sim::MetricsRecorder;
use vigil::sim::physics::{AgentBody, DriveKind, NoSlip, PhysicsPlant};
use vigil::sim::safety::{SafetyLayer, Surroundings};
use vigil::sim::timing::ControlTiming;
use vigil::tracking::{DetectionModel, TrackingSpec};
use vigil::world::validate::{SAFETY_DEFAULTS, TRACKING_DEFAULTS};

fn plant(n: usize) -> PhysicsPlant {
    plant_with(n, NoSlip::Ideal, true)
}

fn plant_with(n: usize, no_slip: NoSlip, ccd: bool) -> PhysicsPlant {
    plant_timed(n, no_slip, ccd, ControlTiming::default())
}

fn plant_timed(n: usize, no_slip: NoSlip, ccd: bool, timing: ControlTiming) -> PhysicsPlant {
    plant_full(n, no_slip, ccd, timing, None, None)
}

/// The default plant with the safety filter at DESIGN.md's settings.
fn plant_safe(n: usize) -> PhysicsPlant {
    plant_full(n, NoSlip::Ideal, true, ControlTiming::default(), None, Some(SAFETY_DEFAULTS))
}

/// The sensing of `ring-paper-tracked.toml`: σ 0.1 m and 1°, 50 ms late,
/// 5 % lost, a constant-turn filter.
fn tracking() -> TrackingSpec {
    TrackingSpec {
        detection: DetectionModel { range_sigma: 0.1, bearing_sigma: 1f64.to_radians(), drop: 0.05 },
        latency_steps: 5,
        ..TRACKING_DEFAULTS
    }
}

fn plant_full(
    n: usize,
    no_slip: NoSlip,
    ccd: bool,
    timing: ControlTiming,
    tracking: Option<TrackingSpec>,
    safety: Option<Settings>,
) -> PhysicsPlant {
    let mut builder = physics_builder(n, no_slip, ccd, DriveKind::Unicycle).timing(timing);
    if let Some(spec) = tracking {
        builder = builder.tracking(spec, 1);
    }
    if let Some(settings) = safety {
        builder = builder.safety(settings);
    }
    past_transient(builder.build().unwrap())
}

/// The same bodies in a bare Rapier world: no control, no queries.
fn bare(n: usize) -> PhysicsWorld {
    let mut world = PhysicsWorld { gravity: Vector::ZERO, ..PhysicsWorld::default() };
    world.integration_parameters.dt = DT;
    for (_, s) in layout(n) {
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::new(s.x, s.y))
            .rotation(s.heading)
            .linvel(Vector::new(s.speed * s.heading.cos(), s.speed * s.heading.sin()))
            .can_sleep(false);
        world.insert(body, ColliderBuilder::ball(0.25).mass(1.0).active_events(ActiveEvents::COLLISION_EVENTS));
    }
    for _ in 0..200 {
        world.step();
    }
    world
}

/// What any controller must do to Rapier bodies each step, with no
/// computation: read each body's state, then set its velocity (along the
/// heading, as ideal no-slip does; held at its start speed so the workload
/// stays the same however long the bench runs), its force and its turn
/// rate. This is the floor under Vigil's step: the engine's cost of being
/// driven.
fn touch(world: &mut PhysicsWorld, handles: &[RigidBodyHandle]) {
    for &h in handles {
        let body = &mut world.bodies[h];
        let rot = *body.rotation();
        let (sin, cos) = (rot.sin(), rot.cos());
        let speed = 1.5;
        body.set_linvel(Vector::new(speed * cos, speed * sin), false);
        body.reset_forces(false);
        body.add_force(Vector::new(0.01 * cos, 0.01 * sin), false);
        body.set_angvel(0.05, false);
    }
    world.step();
}

fn physics(c: &mut Criterion) {
    let mut group = c.benchmark_group("physics");
    group.warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2)).sample_size(20);
    for n in [10, 100, 1_000, 10_000] {
        group.throughput(Throughput::Elements(n as u64));
        // Each set-up runs only when its bench is selected, so a filtered
        // run (or a profile of one bench) measures that bench alone.
        let mut world = None;
        group.bench_with_input(BenchmarkId::new("bare_rapier", n), &n, |b, &n| {
            let world = world.get_or_insert_with(|| bare(n));
            b.iter(|| world.step())
        });
        let mut touched = None;
        group.bench_with_input(BenchmarkId::new("touched_rapier", n), &n, |b, &n| {
            let (world, handles) = touched.get_or_insert_with(|| {
                let world = bare(n);
                let handles: Vec<RigidBodyHandle> = world.bodies.iter().map(|(h, _)| h).collect();
                (world, handles)
            });
            b.iter(|| touch(world, handles))
        });
        let mut p = None;
        group.bench_with_input(BenchmarkId::new("vigil_step", n), &n, |b, &n| {
            let p = p.get_or_insert_with(|| plant(n));
            b.iter(|| p.step())
        });
        let mut p = None;
        group.bench_with_input(BenchmarkId::new("vigil_step_friction", n), &n, |b, &n| {
            let p = p.get_or_insert_with(|| plant_with(n, NoSlip::Friction { mu: 0.8 }, true));
            b.iter(|| p.step())
        });
        let mut p = None;
        group.bench_with_input(BenchmarkId::new("vigil_step_no_ccd", n), &n, |b, &n| {
            let p = p.get_or_insert_with(|| plant_with(n, NoSlip::Ideal, false));
            b.iter(|| p.step())
        });
        let mut p = None;
        group.bench_with_input(BenchmarkId::new("vigil_step_20hz", n), &n, |b, &n| {
            let timing = ControlTiming { period_steps: 5, latency_steps: 0 };
            let p = p.get_or_insert_with(|| plant_timed(n, NoSlip::Ideal, true, timing));
            b.iter(|| p.step())
        });
        let mut p = None;
        group.bench_with_input(BenchmarkId::new("vigil_step_tracked", n), &n, |b, &n| {
            let p = p.get_or_insert_with(|| {
                plant_full(n, NoSlip::Ideal, true, ControlTiming::default(), Some(tracking()), None)
            });
            b.iter(|| p.step())
        });
        let mut p = None;
        group.bench_with_input(BenchmarkId::new("vigil_step_safe", n), &n, |b, &n| {
            let p = p.get_or_insert_with(|| plant_safe(n));
            b.iter(|| p.step())
        });
        let mut p = None;
        group.bench_with_input(BenchmarkId::new("vigil_step_and_record", n), &n, |b, &n| {
            let (p, recorder) = p.get_or_insert_with(|| (plant(n), MetricsRecorder::new(DT, 0.0)));
            b.iter(|| {
                p.step();
                p.record(recorder);
            })
        });
    }
    group.finish();
}

/// The safety filter alone, on the state of `vigil_step_safe`'s formation:
/// every agent's neighbours read and its command filtered (`prepare` once,
/// then `filter` for each agent). Throughput in agents: the time per
/// element is the filter's cost per agent.
fn safety_filter(c: &mut Criterion) {
    let mut group = c.benchmark_group("safety");
    group.warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2)).sample_size(20);
    for n in [100, 1_000, 10_000] {
        group.throughput(Throughput::Elements(n as u64));
        let mut state = None;
        group.bench_with_input(BenchmarkId::new("filter_per_agent", n), &n, |b, &n| {
            let (layer, x, y, velocity, speed, heading, turn_rate, commands, limits, time) =
                state.get_or_insert_with(|| {
                    let plant = plant_safe(n);
                    let agents: Vec<_> = (0..n).map(|i| plant.agent(i)).collect();
                    let x: Vec<f64> = agents.iter().map(|z| z.x).collect();
                    let y: Vec<f64> = agents.iter().map(|z| z.y).collect();
                    let velocity: Vec<Vec2> = (0..n).map(|i| plant.velocity(i)).collect();
                    let speed: Vec<f64> = agents.iter().map(|z| z.speed).collect();
                    let heading: Vec<(f64, f64)> = agents.iter().map(|z| z.heading.sin_cos()).collect();
                    let commands: Vec<_> = (0..n).map(|i| plant.command(i)).collect();
                    let turn_rate: Vec<f64> = (0..n).map(|i| plant.turn_rate(i)).collect();
                    let layer = SafetyLayer::new(
                        SAFETY_DEFAULTS,
                        0.25,
                        AgentBody::default().turn_accel_max,
                        Vec::new(),
                        Some(0.0),
                    );
                    let limits = LIMITS;
                    (layer, x, y, velocity, speed, heading, turn_rate, commands, limits, plant.time())
                });
            b.iter(|| {
                let world = Surroundings {
                    x,
                    y,
                    velocity,
                    speed,
                    heading,
                    turn_rate,
                    alive: None,
                    target: Some(leaders().path.at(*time)),
                };
                layer.prepare(&world, limits, DT);
                let mut sum = 0.0;
                for (i, c) in commands.iter().enumerate() {
                    sum += layer.filter(*time, i, *c, &world, f64::INFINITY).accel;
                }
                sum
            })
        });
    }
    group.finish();
}

criterion_group!(benches, physics, safety_filter);
criterion_main!(benches);
