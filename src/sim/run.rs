//! Running a scenario: build the chosen plant from it, step it for the
//! scenario's duration, feed every step to the metrics recorder and every
//! `record_every`-th step to an [`Observer`] (the outputs), and return the
//! summary.
//!
//! The observer sees the state at t = 0 first (the metrics do not). The
//! loop per step is `plant.step()` then one [`StepView`] handed to the
//! recorder and, when due, the observer. Nothing in the loop allocates.

use std::fmt;

use super::KinematicPlant;
use super::coast::coast_turn_decel;
use super::drive::DriveTrain;
use super::metrics::{KinematicProbe, MetricsRecorder, StepSink, StepView, Summary};
use super::noise::SelfNoise;
use super::physics::{AgentBody, BuildError, PhysicsPlant};
use super::sight::Sight;
use super::timing::ControlTiming;
use crate::control::Controller;
use crate::formation::grip::Tyres;
use crate::formation::{Grip, Leaders, Path};
use crate::navigation::GoalLaw;
use crate::sim::evader::Evader;
use crate::world::TargetSpec;
use crate::world::{DriveKind, GripMode, NoSlip, Scenario};

/// Which plant integrates the agents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantKind {
    /// Rapier rigid bodies with actuators and no-slip (the default).
    Physics,
    /// The exact RK4 integration of eq. (1).
    Kinematic,
}

impl PlantKind {
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Physics => "physics",
            PlantKind::Kinematic => "kinematic",
        }
    }
}

/// Something that watches a run: called with every `record_every`-th step and
/// with the last one (and, if it asks, with every step). An error stops the
/// run.
pub trait Observer {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), String>;

    /// Called with every step (the recorded ones too, before `observe`),
    /// for what must not be missed between recorded steps. Does nothing
    /// unless overridden.
    fn every_step(&mut self, _view: &StepView<'_>) {}
}

/// An observer that watches nothing.
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe(&mut self, _: &StepView<'_>) -> Result<(), String> {
        Ok(())
    }
}

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq)]
pub enum RunError {
    /// The plant could not be built from the scenario.
    Build(BuildError),
    /// The observer failed (e.g. an output could not be written).
    Observer(String),
    /// A state became NaN or infinite at time t (s).
    Diverged { time: f64 },
    /// The progress callback asked to stop, at time t (s).
    Stopped { time: f64 },
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Build(e) => write!(f, "cannot build the plant: {e}"),
            RunError::Observer(e) => write!(f, "{e}"),
            RunError::Diverged { time } => write!(f, "the simulation diverged (non-finite state) at t = {time:.3} s"),
            RunError::Stopped { time } => write!(f, "stopped at t = {time:.3} s"),
        }
    }
}

impl std::error::Error for RunError {}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), String> {
        (**self).observe(view)
    }

    fn every_step(&mut self, view: &StepView<'_>) {
        (**self).every_step(view);
    }
}

/// What a run records of its steps: every step to the metrics, and every
/// `record_every`-th step and the scenario's last to the observer (with
/// every step to its `every_step`). A plant records into it
/// (`PhysicsPlant::record`, `KinematicProbe::record`).
pub struct Recording<O> {
    recorder: MetricsRecorder,
    observer: O,
    every: u64,
    step: u64,
    last: u64,
    /// Whether the observer has seen the state after the latest step.
    observed: bool,
    error: Option<String>,
    finite: bool,
}

impl<O: Observer> Recording<O> {
    /// A recording of `scenario`'s run into `observer`.
    pub fn new(scenario: &Scenario, observer: O) -> Self {
        Self {
            recorder: recorder(scenario),
            observer,
            every: scenario.record_every.max(1) as u64,
            step: 0,
            last: step_count(scenario),
            observed: true,
            error: None,
            finite: true,
        }
    }

    /// The observer's first error, taken (the run stops on it).
    pub fn take_error(&mut self) -> Option<String> {
        self.error.take()
    }

    /// Whether every state recorded so far was finite.
    #[must_use]
    pub fn finite(&self) -> bool {
        self.finite
    }

    /// Whether the observer has seen the state after the latest step.
    #[must_use]
    pub fn observed(&self) -> bool {
        self.observed
    }

    /// The summary of the steps recorded so far.
    #[must_use]
    pub fn summary(&self) -> Summary {
        self.recorder.summary()
    }

    #[must_use]
    pub fn observer(&self) -> &O {
        &self.observer
    }

    /// The observer, the recording over.
    pub fn into_observer(self) -> O {
        self.observer
    }

    /// A sink that hands one view to the observer only (the metrics never
    /// see it): the state at t = 0, or a last state not yet observed.
    pub fn observer_only(&mut self) -> impl StepSink + '_ {
        ObserveOnly { observer: &mut self.observer, error: &mut self.error, observed: &mut self.observed }
    }
}

impl<O: Observer> StepSink for Recording<O> {
    fn record(&mut self, view: &StepView<'_>) {
        self.step += 1;
        self.recorder.record(view);
        self.finite &=
            view.x.iter().chain(view.y).chain(view.speed).all(|v| v.is_finite()) && !view.min_separation.is_nan();
        if self.error.is_none() {
            self.observer.every_step(view);
        }
        self.observed = self.step.is_multiple_of(self.every) || self.step == self.last;
        if self.error.is_none() && self.observed {
            self.error = self.observer.observe(view).err();
        }
    }
}

/// A run's recording into its observer.
type Sink<'a> = Recording<&'a mut dyn Observer>;

/// Hands one view to the observer only.
struct ObserveOnly<'a, O> {
    observer: &'a mut O,
    error: &'a mut Option<String>,
    observed: &'a mut bool,
}

impl<O: Observer> StepSink for ObserveOnly<'_, O> {
    fn record(&mut self, view: &StepView<'_>) {
        if self.error.is_none() {
            *self.error = self.observer.observe(view).err();
        }
        *self.observed = true;
    }
}

/// The scenario's controller period and latency.
fn timing(s: &Scenario) -> ControlTiming {
    ControlTiming { period_steps: s.control_period_steps, latency_steps: s.control_latency_steps }
}

/// The scenario's noise on what each law reads of its agent.
fn noise(s: &Scenario) -> SelfNoise {
    let [position, heading, speed] = s.agent.noise;
    SelfNoise { position, heading, speed }
}

/// What the law knows of its tyres' grip: with friction and
/// `[controller] grip = "aware"`, μ·g and the yaw moment's bound over the
/// inertia of the disc-shaped body (I/m = r²/2, as both plants model it).
#[must_use]
pub fn grip(s: &Scenario) -> Option<Grip> {
    let a = &s.agent;
    match (s.grip, a.no_slip) {
        (GripMode::Aware, NoSlip::Friction { mu }) => Some(Grip::from_friction(
            mu,
            DriveTrain::yaw_lever(a.drive, a.radius),
            0.5 * a.radius * a.radius,
            match a.drive {
                DriveKind::Unicycle => Tyres::Patch,
                DriveKind::Differential { .. } => Tyres::Wheels,
            },
        )),
        _ => None,
    }
}

/// The metrics recorder for a scenario: its settling, ring, events and
/// navigation task.
#[must_use]
pub fn recorder(s: &Scenario) -> MetricsRecorder {
    let recorder = MetricsRecorder::new(s.dt, s.settle_time)
        .ring_radius(ring_radius(s))
        .events(s.events.iter().map(|e| (e.at, e.kind.name(), e.kind.agent())).collect(), revolution(s));
    match &s.navigation {
        Some(n) => recorder.navigation(
            s.initial.iter().map(|z| crate::geometry::Vec2::new(z.x, z.y)).collect(),
            n.goals.clone(),
            n.tolerance,
        ),
        None => recorder,
    }
}

/// A navigation task's go-to-goal law (None: a formation).
#[must_use]
pub fn goal_law(s: &Scenario) -> Option<GoalLaw> {
    s.navigation.as_ref().map(|n| GoalLaw::new(s.agent.limits.speed_max, s.agent.limits.accel_max, n.tolerance))
}

/// How far a controller of the user's own lets an agent see its
/// neighbours in `s`, m: the sensor's far range (+∞ without a sensor).
#[must_use]
pub fn sensing_range(s: &Scenario) -> f64 {
    s.agent.sensor.map_or(f64::INFINITY, |sensor| sensor.range_max)
}

/// The physics plant for a scenario.
pub fn physics_plant(s: &Scenario) -> Result<PhysicsPlant, BuildError> {
    physics_plant_with(s, None)
}

/// The physics plant for a scenario, driven by `controller` in place of
/// the scenario's law when given.
pub fn physics_plant_with(s: &Scenario, controller: Option<Box<dyn Controller>>) -> Result<PhysicsPlant, BuildError> {
    check_controller(s, controller.is_some())?;
    let a = &s.agent;
    let (target_path, leaders, evader) = run_target(s);
    let mut builder = PhysicsPlant::builder(leaders, s.law, a.limits)
        .body(AgentBody {
            radius: a.radius,
            mass: a.mass,
            turn_accel_max: a.turn_accel_max,
            safety_distance: a.safety_distance,
            contact_friction: a.contact_friction,
            restitution: a.restitution,
            drive: a.drive,
        })
        .no_slip(a.no_slip)
        .grip(grip(s))
        .goal_law(goal_law(s))
        .timing(timing(s))
        .noise(noise(s), s.seed)
        .dt(s.dt);
    if let Some(sensor) = a.sensor {
        builder = builder.sensor(sensor).occlusion(a.occlusion);
    }
    if let (Some(t), Some(path)) = (&s.target, &target_path) {
        builder = builder.target(path.clone(), t.radius);
    }
    if let Some(evader) = evader {
        builder = builder.evader(evader);
    }
    for o in &s.obstacles {
        builder = builder.obstacle(o.clone());
    }
    for (slot, state) in s.slots.iter().zip(&s.initial) {
        builder = builder.agent(*slot, *state);
    }
    if let Some(spec) = s.tracking {
        builder = builder.tracking(spec, s.seed);
    }
    if let Some(radio) = s.communication {
        builder = builder.communication(radio);
    }
    if !s.events.is_empty() {
        builder = builder.events(s.events.clone(), s.on_failure, s.respace_rate);
    }
    if let Some(settings) = s.safety {
        builder = builder.safety(settings);
    }
    if let Some(controller) = controller {
        builder = builder.controller(controller, sensing_range(s));
    }
    builder.build()
}

/// Whether `s` can be driven by a controller of your own (`own`): not with
/// per-agent estimates, since the controller's view carries one.
///
/// # Errors
/// [`BuildError::ControllerWithAgentEstimates`].
pub fn check_controller(s: &Scenario, own: bool) -> Result<(), BuildError> {
    if own && s.tracking.is_some_and(|t| t.fusion.per_agent()) {
        return Err(BuildError::ControllerWithAgentEstimates);
    }
    Ok(())
}

/// The kinematic plant for a scenario, with the probe that measures it.
#[must_use]
pub fn kinematic_plant(s: &Scenario) -> (KinematicPlant, KinematicProbe) {
    kinematic_plant_with(s, None)
}

/// The kinematic plant for a scenario, driven by `controller` in place of
/// the scenario's law when given, with the probe that measures it.
#[must_use]
pub fn kinematic_plant_with(s: &Scenario, controller: Option<Box<dyn Controller>>) -> (KinematicPlant, KinematicProbe) {
    let a = &s.agent;
    let train = DriveTrain {
        kind: a.drive,
        accel_max: a.limits.accel_max,
        turn_accel_max: a.turn_accel_max,
        // No tyres in the kinematic model: it rolls exactly.
        yaw_grip: f64::INFINITY,
        speed_max: a.limits.speed_max,
        // A solid disc, as the physics plant's ball collider.
        gyration_sq: 0.5 * a.radius * a.radius,
        coast_turn_decel: coast_turn_decel(DriveTrain::yaw_lever(a.drive, a.radius), 0.5 * a.radius * a.radius),
    };
    let (target_path, leaders, evader) = run_target(s);
    let mut plant = KinematicPlant::new(leaders, s.law, a.limits)
        .drive_train(train)
        .grip(grip(s))
        .goal_law(goal_law(s))
        .timing(timing(s))
        .noise(noise(s), s.seed)
        .sight(a.sensor.and_then(|_| Sight::new(&s.obstacles, a.occlusion, a.radius)));
    if let Some(radio) = s.communication {
        plant = plant.communication(radio, s.obstacles.clone());
    }
    if let Some(path) = &target_path {
        plant = plant.target(path.clone());
    }
    if let Some(evader) = evader {
        plant = plant.evader(evader);
    }
    if let Some(controller) = controller {
        plant = plant.controller(controller, sensing_range(s));
    }
    for (slot, state) in s.slots.iter().zip(&s.initial) {
        plant.add_agent(*slot, *state);
    }
    if !s.events.is_empty() {
        plant.events(s.events.clone(), s.on_failure, s.respace_rate, s.dt);
    }
    if let Some(settings) = s.safety {
        plant.safety(settings, a.radius, s.obstacles.clone(), s.target.as_ref().map(|t| t.radius));
    }
    if let (Some(spec), Some(t)) = (&s.tracking, &s.target) {
        let path = target_path.clone().unwrap_or_else(|| t.path.clone());
        plant.track(spec, path, s.agent.sensor.as_ref(), s.seed, s.dt);
    }
    let mut probe = KinematicProbe::new(s.agent.radius, s.agent.safety_distance).navigation(s.navigation.is_some());
    if let Some(sensor) = s.agent.sensor {
        probe = probe.sensor(sensor);
    }
    if let (Some(t), Some(path)) = (&s.target, target_path) {
        probe = probe.target(path).target_radius(t.radius);
    }
    (plant, probe.obstacles(&s.obstacles))
}

/// One run's target path, leaders and evader: an evader's path is new
/// for each run ([`TargetSpec::path_for_run`]), steered by the run's
/// [`Evader`], and leaders riding on the target ride on it.
fn run_target(s: &Scenario) -> (Option<Path>, Leaders, Option<Evader>) {
    let path = s.target.as_ref().map(TargetSpec::path_for_run);
    let mut leaders = s.leaders.clone();
    let mut evader = None;
    if let (Some(t), Some(Path::Live(live))) = (&s.target, &path) {
        if s.leaders.path == t.path {
            leaders.path = Path::Live(live.clone());
        }
        evader = t.evasion.map(|rule| Evader::new(rule, live.clone(), s.seed, s.dt));
    }
    (path, leaders, evader)
}

/// The ring's radius (m): its smallest slot distance. An estimate farther
/// than this from the target has it outside the ring.
#[must_use]
pub fn ring_radius(s: &Scenario) -> f64 {
    s.slots.iter().map(|slot| slot.distance).fold(f64::INFINITY, f64::min)
}

/// One revolution of the ring about the target's heading, s: 2π/|φ̇ − θ̇_t|
/// (the rate at which the footprints sweep round the target, at the
/// target's initial turn rate); 30 s when they do not.
#[must_use]
pub fn revolution(s: &Scenario) -> f64 {
    let turn = s.target.as_ref().map_or(0.0, |t| t.turn_rate);
    let rate = (s.leaders.spin - turn).abs();
    if rate == 0.0 { 30.0 } else { std::f64::consts::TAU / rate }
}

/// Steps between two calls of a run's progress callback.
pub const PROGRESS_EVERY: u64 = 64;

/// Number of steps a scenario runs.
#[must_use]
pub fn step_count(s: &Scenario) -> u64 {
    (s.duration / s.dt).round().max(1.0) as u64
}

/// Views an [`Observer`] is given over a complete run: t = 0, every
/// `record_every`-th step, and the last step when it is not one of them
/// (the rule `Fanout` applies).
#[must_use]
pub fn observed_views(s: &Scenario) -> u64 {
    let (steps, every) = (step_count(s), s.record_every.max(1) as u64);
    1 + steps / every + u64::from(!steps.is_multiple_of(every))
}

/// Runs `scenario` on `kind`, reporting progress in [0, 1] to `progress`
/// every [`PROGRESS_EVERY`] steps (and at the end); the run stops with
/// [`RunError::Stopped`] when it returns false.
pub fn run(
    scenario: &Scenario,
    kind: PlantKind,
    observer: &mut dyn Observer,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Summary, RunError> {
    run_with(scenario, kind, None, observer, progress)
}

/// [`run`] with `controller` in place of the scenario's law when given.
pub fn run_with(
    scenario: &Scenario,
    kind: PlantKind,
    controller: Option<Box<dyn Controller>>,
    observer: &mut dyn Observer,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Summary, RunError> {
    let steps = step_count(scenario);
    let mut sink = Recording::new(scenario, observer);
    let tick = PROGRESS_EVERY;
    let mut step_once: Box<dyn FnMut(&mut Sink<'_>)> = match kind {
        PlantKind::Physics => {
            let mut plant = physics_plant_with(scenario, controller).map_err(RunError::Build)?;
            plant.record(&mut sink.observer_only());
            if let Some(e) = sink.take_error() {
                return Err(RunError::Observer(e));
            }
            Box::new(move |sink| {
                plant.step();
                plant.record(sink);
            })
        }
        PlantKind::Kinematic => {
            check_controller(scenario, controller.is_some()).map_err(RunError::Build)?;
            let (mut plant, mut probe) = kinematic_plant_with(scenario, controller);
            // A copy records t = 0, so the probe's own contact bookkeeping
            // starts with the first step, as the physics plant's does.
            probe.clone().record(&plant, &mut sink.observer_only());
            if let Some(e) = sink.take_error() {
                return Err(RunError::Observer(e));
            }
            let dt = scenario.dt;
            Box::new(move |sink| {
                plant.step(dt);
                probe.record(&plant, sink);
            })
        }
    };
    for k in 1..=steps {
        step_once(&mut sink);
        if let Some(e) = sink.take_error() {
            return Err(RunError::Observer(e));
        }
        if !sink.finite() {
            return Err(RunError::Diverged { time: k as f64 * scenario.dt });
        }
        if (k % tick == 0 || k == steps) && !progress(k as f64 / steps as f64) {
            return Err(RunError::Stopped { time: k as f64 * scenario.dt });
        }
    }
    Ok(sink.summary())
}
