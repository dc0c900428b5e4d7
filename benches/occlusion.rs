//! Line of sight's cost: a whole step with every metric, N = 1,000 agents
//! ringing a target 60 m away, 50 obstacles between them and it, every
//! footprint holding the target (the worst case: every agent casts), with
//! `occlusion` on and off, on both plants (one thread).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use vigil::rng::Rng;
use vigil::world::{Overrides, Scenario, parse};

/// The world, its sensors blocked by the obstacles when `occlusion`.
fn world(occlusion: bool) -> Scenario {
    let mut w = format!(
        "[world]\nduration = 10.0\ndt = 0.01\n\n[agent]\nradius = 0.1\nspeed_min = 0.1\n\
         sensor = {{ fov_deg = 360.0, range_max = 70.0, occlusion = {occlusion} }}\n\n\
         [target]\nx = 0.0\ny = 0.0\nspeed = 0.01\n\n\
         [formation]\nleader = \"target\"\nradius = 60.0\nspin_deg_s = 0.5\nagents = 1000\n\n[initial]\nat_slots = true\n"
    );
    let mut rng = Rng::new(50);
    for k in 0..50 {
        let (r, a) = (rng.uniform(10.0, 45.0), rng.uniform(0.0, std::f64::consts::TAU));
        let (x, y) = (r * a.cos(), r * a.sin());
        if k % 2 == 0 {
            w.push_str(&format!("\n[[obstacle]]\nshape = \"circle\"\ncenter = [{x}, {y}]\nradius = 1.0\n"));
        } else {
            let angle = rng.uniform(0.0, 180.0);
            w.push_str(&format!(
                "\n[[obstacle]]\nshape = \"box\"\ncenter = [{x}, {y}]\nsize = [3.0, 0.4]\nangle_deg = {angle}\n"
            ));
        }
    }
    parse(&w, "occluded-ring.toml", Overrides::default()).expect("the bench world")
}

fn occlusion(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a pool");
    let mut group = c.benchmark_group("occlusion");
    group.throughput(Throughput::Elements(1000));
    for on in [false, true] {
        let s = world(on);
        let label = if on { "on" } else { "off" };
        let (mut plant, mut probe) = vigil::sim::run::kinematic_plant(&s);
        let mut recorder = vigil::sim::run::recorder(&s);
        group.bench_with_input(BenchmarkId::new("kinematic", label), &on, |b, _| {
            pool.install(|| {
                b.iter(|| {
                    plant.step(black_box(s.dt));
                    probe.record(&plant, &mut recorder);
                })
            })
        });
        let mut physics = vigil::sim::run::physics_plant(&s).expect("the bench world");
        let mut recorder = vigil::sim::run::recorder(&s);
        group.bench_with_input(BenchmarkId::new("physics", label), &on, |b, _| {
            pool.install(|| {
                b.iter(|| {
                    physics.step();
                    physics.record(&mut recorder);
                })
            })
        });
    }
    group.finish();
}

criterion_group!(benches, occlusion);
criterion_main!(benches);
