//! The formation law and the kinematic plant: one law evaluation, and the
//! plant's throughput in agent-steps per second for N = 10 … 10,000.

mod common;

use common::leaders;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::f64::consts::PI;
use std::hint::black_box;
use vigil::formation::{AgentState, Law, Limits, Slot};
use vigil::geometry::Vec2;
use vigil::rng::Rng;
use vigil::sim::KinematicPlant;

fn law_evaluation(c: &mut Criterion) {
    let leaders = leaders().at(3.0);
    let law = Law::default();
    let slot = Slot::new(5.0, 1.0);
    let agent = AgentState::new(30.0, 20.0, 0.4, 1.3);
    c.bench_function("law/command", |b| {
        b.iter(|| law.command(black_box(&slot), black_box(&agent), black_box(&leaders)))
    });
}

/// A ring of N agents near their slots, settled enough to stay regular.
fn plant(n: usize) -> KinematicPlant {
    let leaders = leaders();
    let start = leaders.at(0.0);
    let mut rng = Rng::new(1);
    let mut plant = KinematicPlant::new(
        leaders,
        Law::default(),
        Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.5, speed_max: 3.0 },
    );
    for i in 0..n {
        let slot = Slot::new(5.0 + (i / 64) as f64, 2.0 * PI * (i % 64) as f64 / 64.0);
        let p = start.first.position
            + slot.offset(start.frame_angle())
            + Vec2::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
        plant.add_agent(slot, AgentState::new(p.x, p.y, PI / 2.0, 1.5));
    }
    // Past the initial transient.
    for _ in 0..500 {
        plant.step(0.01);
    }
    plant
}

fn kinematic_plant(c: &mut Criterion) {
    let mut group = c.benchmark_group("kinematic_plant");
    for n in [10, 100, 1_000, 10_000] {
        let mut plant = plant(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| b.iter(|| plant.step(black_box(0.01))));
    }
    group.finish();
}

criterion_group!(benches, law_evaluation, kinematic_plant);
criterion_main!(benches);
