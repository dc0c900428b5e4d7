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

/// A whole kinematic step with every metric (what `vigil run` pays per
/// step, less the outputs): swarm-1000, and 10,000 agents in swarm-100k's
/// layout (100 rings of 100), on a pool of one thread and of two.
fn kinematic_run(c: &mut Criterion) {
    let worlds = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds");
    let ten_thousand = std::fs::read_to_string(worlds.join("swarm-100k.toml"))
        .expect("the shipped world")
        .replace("count = 1000, per_ring = 100", "count = 100, per_ring = 100");
    let scenarios = [
        vigil::world::load(&worlds.join("swarm-1000.toml")).expect("the shipped world"),
        vigil::world::parse(&ten_thousand, "swarm-10k.toml", vigil::world::Overrides::default())
            .expect("10,000 agents"),
    ];
    let mut group = c.benchmark_group("kinematic_run");
    for scenario in &scenarios {
        let n = scenario.initial.len();
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
            let (mut plant, mut probe) = vigil::sim::run::kinematic_plant(scenario);
            let mut recorder = vigil::sim::run::recorder(scenario);
            group.throughput(Throughput::Elements(n as u64));
            let id = BenchmarkId::new(format!("step_with_metrics/threads-{threads}"), n);
            group.bench_with_input(id, &n, |b, _| {
                pool.install(|| {
                    b.iter(|| {
                        plant.step(black_box(scenario.dt));
                        probe.record(&plant, &mut recorder);
                    })
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, law_evaluation, kinematic_plant, kinematic_run);
criterion_main!(benches);
