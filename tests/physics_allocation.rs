//! The control loop allocates nothing per step: a counting allocator
//! watches steps of the physics and kinematic plants (with the metrics
//! recorder) once they are past their first steps, and a kinematic team
//! large enough that its passes are shared among two threads, counted on
//! every thread of the pool.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

use std::f64::consts::PI;
use vigil::formation::{AgentState, Law, Leaders, Limits, Path, Slot, UnicycleTrack};
use vigil::geometry::Vec2;
use vigil::sim::physics::{AgentBody, PhysicsPlant};
use vigil::sim::{MetricsRecorder, StepSink};
use vigil::surveillance::Sensor;

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    /// Only the test's own thread is counted (the harness has others).
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if COUNTED.with(std::cell::Cell::get) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// One counting test at a time: the count is the process's.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A sink that keeps nothing, to count the plants' own allocations.
struct Discard;

impl StepSink for Discard {
    fn record(&mut self, _: &vigil::sim::StepView<'_>) {}
}

/// The sensing of `ring-paper-tracked.toml`.
fn tracking() -> vigil::tracking::TrackingSpec {
    vigil::tracking::TrackingSpec {
        detection: vigil::tracking::DetectionModel { range_sigma: 0.1, bearing_sigma: 0.02, drop: 0.05 },
        latency_steps: 5,
        ..vigil::world::validate::TRACKING_DEFAULTS
    }
}

fn ring() -> (Leaders, Vec<(Slot, AgentState)>) {
    let track = UnicycleTrack::new(Vec2::zeros(), 0.0, 1.4, 0.03, &[]);
    let leaders = Leaders { path: Path::Unicycle(track), b1: 1.0, phase: 0.0, spin: -0.08 };
    let start = leaders.at(0.0);
    let agents = (0..12)
        .map(|k| {
            let slot = Slot::new(6.0, f64::from(k) * PI / 6.0);
            let p = start.first.position + slot.offset(start.frame_angle());
            (slot, AgentState::new(p.x, p.y, PI / 2.0 + slot.alpha, 1.4))
        })
        .collect();
    (leaders, agents)
}

/// Allocations by a bare Rapier world of the same bodies over `steps` steps after `warm_up`.
fn bare_rapier_allocations(agents: &[(Slot, AgentState)], warm_up: usize, steps: usize) -> u64 {
    use rapier2d_f64::prelude::*;
    let mut world = PhysicsWorld { gravity: Vector::ZERO, ..PhysicsWorld::default() };
    let mut handles = Vec::new();
    for (_, s) in agents {
        // The plant's engine set-up: CCD (bullet and soft), contact events.
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::new(s.x, s.y))
            .linvel(Vector::new(s.speed * s.heading.cos(), s.speed * s.heading.sin()))
            .can_sleep(false)
            .ccd_enabled(true)
            .soft_ccd_prediction(0.06);
        let collider = ColliderBuilder::ball(0.25)
            .mass(1.0)
            .active_events(ActiveEvents::COLLISION_EVENTS | ActiveEvents::CONTACT_FORCE_EVENTS)
            .contact_force_event_threshold(0.0);
        handles.push(world.insert(body, collider).0);
    }
    // The target: a kinematic ball moved every step, as in the plant.
    let target = world
        .insert(RigidBodyBuilder::kinematic_position_based().soft_ccd_prediction(0.06), ColliderBuilder::ball(0.3))
        .0;
    // Any controller touches its bodies every step; Rapier records each
    // mutably borrowed body for its change tracking.
    let step = |world: &mut PhysicsWorld, k: usize| {
        let x = 0.014 * k as f64;
        world.bodies[target].set_next_kinematic_position(Pose::new(Vector::new(x, 0.0), 0.0));
        for &h in &handles {
            let body = &mut world.bodies[h];
            body.reset_forces(false);
            body.add_force(Vector::new(0.1, 0.0), false);
            body.set_soft_ccd_prediction(0.06);
        }
        world.step_with_events(&(), &());
    };
    for k in 0..warm_up {
        step(&mut world, k);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in warm_up..warm_up + steps {
        step(&mut world, k);
    }
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn steady_steps_allocate_nothing() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    COUNTED.with(|c| c.set(true));
    let (leaders, agents) = ring();
    let limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.5, speed_max: 3.0 };
    let mut builder = PhysicsPlant::builder(leaders.clone(), Law::default(), limits)
        .body(AgentBody::default())
        .sensor(Sensor::new(90f64.to_radians(), 2.0, 8.0, PI / 2.0).unwrap())
        .target(leaders.path.clone(), 0.3);
    for (slot, state) in &agents {
        builder = builder.agent(*slot, *state);
    }
    let mut plant = builder.build().unwrap();
    let mut recorder = MetricsRecorder::new(plant.dt(), 0.0);
    // Warm up: the engine sizes its buffers in the first steps.
    for _ in 0..200 {
        plant.step();
        plant.record(&mut recorder);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..500 {
        plant.step();
        plant.record(&mut Discard);
    }
    let physics = ALLOCATIONS.load(Ordering::Relaxed) - before;
    // Rapier allocates a few times per step of a controlled world (its solver
    // and its change tracking of mutated bodies); Vigil's loop must add nothing.
    let engine = bare_rapier_allocations(&agents, 200, 500);
    // The same with a 20 Hz controller, 100 ms late, noisy self-knowledge
    // and the target known only by detections 50 ms late: the commands and
    // detections in flight live in rings allocated once.
    let mut builder = PhysicsPlant::builder(leaders.clone(), Law::default(), limits)
        .body(AgentBody::default())
        .sensor(Sensor::new(90f64.to_radians(), 2.0, 8.0, PI / 2.0).unwrap())
        .target(leaders.path.clone(), 0.3)
        .timing(vigil::sim::timing::ControlTiming { period_steps: 5, latency_steps: 10 })
        .noise(vigil::sim::noise::SelfNoise { position: 0.02, heading: 0.02, speed: 0.02 }, 3)
        .tracking(tracking(), 3);
    for (slot, state) in &agents {
        builder = builder.agent(*slot, *state);
    }
    let mut timed = builder.build().unwrap();
    for _ in 0..200 {
        timed.step();
        timed.record(&mut recorder);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..500 {
        timed.step();
        timed.record(&mut Discard);
    }
    let timed = ALLOCATIONS.load(Ordering::Relaxed) - before;
    println!("physics plant at 20 Hz, 100 ms late, noisy, tracking: {timed} allocations in 500 steps");
    assert_eq!(timed, engine, "the timed, noisy, tracking loop allocates beyond the engine's own");
    println!("physics plant: {physics} allocations in 500 steps of 12 agents; bare Rapier: {engine}");
    assert_eq!(physics, engine, "Vigil's loop allocates beyond the engine's own");

    // The kinematic plant with its probe, through a scenario-free set-up.
    let mut kin = vigil::sim::KinematicPlant::new(leaders.clone(), Law::default(), limits);
    for (slot, state) in &agents {
        kin.add_agent(*slot, *state);
    }
    let sensor = Sensor::new(90f64.to_radians(), 2.0, 8.0, PI / 2.0).unwrap();
    kin.track(&tracking(), leaders.path.clone(), Some(&sensor), 3, 0.01);
    let mut probe = vigil::sim::KinematicProbe::new(0.25, 0.3);
    for _ in 0..50 {
        kin.step(0.01);
        probe.record(&kin, &mut recorder);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..500 {
        kin.step(0.01);
        probe.record(&kin, &mut recorder);
    }
    let kinematic = ALLOCATIONS.load(Ordering::Relaxed) - before;
    println!("kinematic plant + recorder: {kinematic} allocations in 500 steps");
    assert_eq!(kinematic, 0, "the kinematic step allocates");
}

/// A team large enough that each step's passes are shared among the
/// threads of a pool: no thread allocates per step either.
#[test]
fn shared_steps_allocate_nothing_on_any_thread() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .start_handler(|_| COUNTED.with(|c| c.set(true)))
        .build()
        .unwrap();
    let n = 4 * vigil::sim::parallel::PARALLEL_MIN_AGENTS;
    let track = UnicycleTrack::new(Vec2::zeros(), 0.0, 1.0, 0.0, &[]);
    let leaders = Leaders { path: Path::Unicycle(track), b1: 1.0, phase: 0.0, spin: 0.0 };
    let limits = Limits { turn_rate_max: PI, accel_max: 3.0, speed_min: 0.3, speed_max: 3.0 };
    let start = leaders.at(0.0);
    let mut kin = vigil::sim::KinematicPlant::new(leaders.clone(), Law::default(), limits);
    for k in 0..n {
        // Rings of 100 slots, 0.6 m apart, each agent a little off its slot.
        let slot = Slot::new(10.0 + 0.6 * (k / 100) as f64, (k % 100) as f64 * PI / 50.0);
        let p = start.first.position + slot.offset(start.frame_angle()) + Vec2::new(0.02, -0.01);
        kin.add_agent(slot, AgentState::new(p.x, p.y, slot.alpha + PI / 2.0, 1.0));
    }
    let sensor = Sensor::new(90f64.to_radians(), 2.0, 8.0, PI / 2.0).unwrap();
    let mut probe = vigil::sim::KinematicProbe::new(0.2, 0.05).sensor(sensor).target(leaders.path.clone());
    let mut recorder = MetricsRecorder::new(0.02, 0.0);
    let (allocations, near_pairs) = pool.install(|| {
        assert!(vigil::sim::parallel::shared(n));
        // Warm up while the team forms: a pair of agents that comes near
        // for the first time is recorded (the one allocation a step may make).
        for _ in 0..300 {
            kin.step(0.02);
            probe.record(&kin, &mut recorder);
        }
        let near_pairs = recorder.summary().near_pairs;
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..200 {
            kin.step(0.02);
            probe.record(&kin, &mut recorder);
        }
        (ALLOCATIONS.load(Ordering::Relaxed) - before, (near_pairs, recorder.summary().near_pairs))
    });
    // The pool's threads count no more (they may outlive this test a while).
    pool.broadcast(|_| COUNTED.with(|c| c.set(false)));
    COUNTED.with(|c| c.set(false));
    println!("kinematic plant, {n} agents on 2 threads: {allocations} allocations in 200 steps");
    assert_eq!(near_pairs.0, near_pairs.1, "no new near pair while counting");
    assert_eq!(allocations, 0, "a shared step allocates");
}
