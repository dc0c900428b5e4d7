//! The formation law and the kinematic plant: one law evaluation, the
//! plant's throughput in agent-steps per second for N = 10 … 10,000, and
//! its whole step as a run takes it (`kinematic_run`: the step, the
//! probe's measurements — errors, footprints, proximity, contacts — and
//! every metric) on worlds/swarm-1000.toml.

mod common;

use common::{kinematic_ring, leaders};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use vigil::formation::{AgentState, Law, Slot};

fn law_evaluation(c: &mut Criterion) {
    let leaders = leaders().at(3.0);
    let law = Law::default();
    let slot = Slot::new(5.0, 1.0);
    let agent = AgentState::new(30.0, 20.0, 0.4, 1.3);
    c.bench_function("law/command", |b| {
        b.iter(|| law.command(black_box(&slot), black_box(&agent), black_box(&leaders)))
    });
}

fn kinematic_plant(c: &mut Criterion) {
    let mut group = c.benchmark_group("kinematic_plant");
    for n in [10, 100, 1_000, 10_000] {
        let mut plant = kinematic_ring(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| b.iter(|| plant.step(black_box(0.01))));
    }
    group.finish();
}

fn kinematic_run(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/swarm-1000.toml");
    let scenario = vigil::world::load(&path).expect("the shipped world");
    let (mut plant, mut probe) = vigil::sim::run::kinematic_plant(&scenario);
    let mut recorder = vigil::sim::run::recorder(&scenario);
    let n = scenario.initial.len();
    let mut group = c.benchmark_group("kinematic_run");
    group.throughput(Throughput::Elements(n as u64));
    group.bench_with_input(BenchmarkId::new("step_with_metrics", n), &n, |b, _| {
        b.iter(|| {
            plant.step(black_box(scenario.dt));
            probe.record(&plant, &mut recorder);
        })
    });
    group.finish();
}

criterion_group!(benches, law_evaluation, kinematic_plant, kinematic_run);
criterion_main!(benches);
