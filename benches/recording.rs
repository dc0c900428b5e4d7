//! What recording costs per recorded step of worlds/swarm-1000.toml
//! (1,000 agents): trajectory.csv's rows against run.mcap's messages (the
//! JSON, zstd chunks), each into a temporary file, for the same step.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use vigil::report::csv::{Columns, TrajectoryCsv};
use vigil::report::mcap::{McapRecorder, McapRun};
use vigil::sim::run::Observer;
use vigil::sim::{StepSink, StepView};

/// Runs `f` on the view of swarm-1000 after one step.
fn with_view(scenario: &vigil::world::Scenario, f: &mut dyn FnMut(&StepView<'_>)) {
    struct Sink<'a>(&'a mut dyn FnMut(&StepView<'_>));
    impl StepSink for Sink<'_> {
        fn record(&mut self, view: &StepView<'_>) {
            (self.0)(view);
        }
    }
    let (mut plant, mut probe) = vigil::sim::run::kinematic_plant(scenario);
    plant.step(scenario.dt);
    probe.record(&plant, &mut Sink(f));
}

fn recording(c: &mut Criterion) {
    let world = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/swarm-1000.toml");
    let scenario = vigil::world::load(&world).expect("the shipped world");
    let dir = tempfile::tempdir().expect("a scratch folder");
    let mut group = c.benchmark_group("recording");
    group.throughput(Throughput::Elements(scenario.initial.len() as u64));
    with_view(&scenario, &mut |view| {
        let mut csv = TrajectoryCsv::create(&dir.path().join("trajectory.csv"), Columns::of(&scenario)).unwrap();
        group.bench_function("trajectory_csv", |b| b.iter(|| csv.observe(view).unwrap()));
        let run = McapRun { world: "", plant: "kinematic" };
        let mut mcap = McapRecorder::create(&dir.path().join("run.mcap"), &scenario, &run).unwrap();
        group.bench_function("run_mcap", |b| b.iter(|| mcap.observe(view).unwrap()));
    });
    group.finish();
}

criterion_group!(benches, recording);
criterion_main!(benches);
