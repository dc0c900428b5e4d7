//! The exact kinematic plant: the paper's model (eq. 1) integrated by RK4
//! for any number of agents under the formation law.
//!
//! Each step evaluates every agent's law once (the pipeline's pass), holds
//! (ω, u) over the step, and advances all agents in a second pass over a
//! flat array of their states z. With controls held, θ and v are linear in time, so RK4's two
//! middle stages coincide and the position update is Simpson's rule on
//! v(t)·(cos θ(t), sin θ(t)):
//!
//! ```text
//! x⁺ = x + h/6 · [v cos θ + 4 (v + uh/2) cos(θ + ωh/2) + (v + uh) cos(θ + ωh)]
//! ```
//!
//! The three headings' sines and cosines come from one `sin_cos` of θ and
//! one of ωh/2 by the angle-addition formulas.
//!
//! With a drive train ([`KinematicPlant::drive_train`]: a bound on dω/dt, a
//! differential drive's wheels) the turn rate is a state and follows the
//! command through the same [`DriveTrain`] and rate loop as the physics
//! plant's; θ(t) is then the loop's exact heading, sampled at the step's
//! start, middle and end (two `sin_cos` where the ramp makes the two
//! half-steps differ). Without one, ω is the command held over the step:
//! eq. (1) exactly.
//!
//! The plant is plumbing for the [pipeline](crate::sim::pipeline): its
//! `step(dt)` runs the pipeline's control stages (law → period and latency
//! → safety → limits) for the step's commands, then this plant's actuators
//! (`integrator.rs`: the drive train and the RK4 above, for every agent in
//! one pass), then the observing stages at the new time (events → sensing
//! → the leaders).

mod integrator;

use super::drive::{ActuatorSaturation, DriveTrain};
use super::law_plan::Planned;
use super::noise::{NoiseStreams, SelfNoise};
use super::own_controller::OwnController;
use super::pipeline::{Clock, Pipeline, Stages};
use super::ring::LiveRing;
use super::safety::SafetyLayer;
use super::sensing::{EstimateView, TargetSensing};
use super::timing::{CommandDelay, ControlTiming};
use crate::comms::RadioSpec;
use crate::control::Controller;
use crate::formation::{AgentState, Command, Controls, Grip, Law, LeaderState, Leaders, Limits, Path, Slot};
use crate::geometry::Vec2;
use crate::navigation::GoalLaw;
use crate::safety::Settings;
use crate::sim::evader::Evader;
use crate::sim::sight::Sight;
use crate::surveillance::{FootprintTest, Sensor};
use crate::tracking::TrackingSpec;
use crate::world::{Event, FailurePolicy, Obstacle};
use integrator::{Agents, Snapshot, States, integrate};

/// Every agent's state after a step, by agent index, as the metrics read
/// it (passes over the team share it between threads).
pub(crate) struct AgentsNow<'a> {
    pub state: &'a [AgentState],
    /// (sin θ, cos θ)
    pub trig: &'a [(f64, f64)],
    /// ω, rad/s
    pub turn_rate: &'a [f64],
    /// The commands applied over the step, u as the drive delivered it.
    pub commands: &'a [Command],
    pub actuator: &'a [ActuatorSaturation],
    slots: &'a [Slot],
    ring: &'a LiveRing,
    time: f64,
    /// The law's plan for the next step (None: stage 4 is not the
    /// formation law): each agent's formation error now.
    pub planned: Option<&'a [Planned]>,
    /// What blocks the sensors' lines of sight (None: nothing).
    pub sight: Option<&'a Sight>,
}

impl AgentsNow<'_> {
    /// Agent `i`'s slot now (moving while the ring respaces).
    #[must_use]
    pub fn slot(&self, i: usize) -> Slot {
        self.ring.slot_or_built(i, self.time, self.slots[i])
    }

    /// Whether agent `i` is alive and its sensor works (every agent's
    /// until something has happened).
    #[must_use]
    pub fn sees(&self, i: usize) -> bool {
        self.ring.is_still() || self.ring.sensor_works(i)
    }

    /// Whether agent `i`'s line of sight to `target` is blocked.
    #[must_use]
    pub fn blocked(&self, i: usize, target: Vec2) -> bool {
        self.sight.is_some_and(|s| {
            s.blocked(self.state[i].position(), target, i, self.state.len(), |j| self.state[j].position())
        })
    }

    /// Whether agent `i` is alive (every agent until something has happened).
    #[must_use]
    pub fn lives(&self, i: usize) -> bool {
        self.ring.lives(i)
    }
}

/// N agents under the law, integrated exactly (RK4 of eq. 1).
#[derive(Debug)]
pub struct KinematicPlant {
    pipeline: Pipeline,
    agents: Agents,
    train: DriveTrain,
    steps: u64,
    time: f64,
    time_carry: f64,
    last_dt: f64,
    /// The step the events are applied in, s.
    event_dt: f64,
    /// The agents that see the target, by index and pose (reused each step).
    seen: Vec<(usize, Vec2, (f64, f64))>,
    /// With `[safety]`: everyone's state at the step's start (the step
    /// updates the agents in place), which the filter reads, and the
    /// target's path.
    safety_state: Snapshot,
    target_path: Option<Path>,
    /// The radio for per-agent estimates, until [`track`](Self::track) takes it.
    radio: Option<(RadioSpec, Vec<Obstacle>)>,
    /// What blocks the sensors' lines of sight (None: nothing).
    sight: Option<Sight>,
}

impl KinematicPlant {
    /// An empty plant at t = 0 with the given leaders, law and limits.
    #[must_use]
    pub fn new(leaders: Leaders, law: Law, limits: Limits) -> Self {
        Self {
            pipeline: Pipeline {
                leader_now: leaders.at(0.0),
                leaders,
                law,
                limits,
                grip: None,
                goal_law: None,
                own: None,
                estimate_now: None,
                agent_leaders: Vec::new(),
                delay: CommandDelay::new(ControlTiming::default(), 0),
                noise: NoiseStreams::new(SelfNoise::NONE, 0, 0),
                sensing: None,
                ring: LiveRing::fixed(&[]),
                safety: None,
                acting: Vec::new(),
                to_go: Vec::new(),
                plan: Default::default(),
                evader: None,
            },
            agents: Agents::default(),
            train: DriveTrain::IDEAL,
            steps: 0,
            time: 0.0,
            time_carry: 0.0,
            last_dt: 0.0,
            event_dt: 0.01,
            seen: Vec::new(),
            safety_state: Snapshot::default(),
            target_path: None,
            radio: None,
            sight: None,
        }
    }

    /// Filters every command through the safety filter (`[safety]`), for
    /// agents of `radius` (m) among `obstacles` and, with a `target_radius`
    /// (m), the target on the path given to [`target`](Self::target).
    pub fn safety(&mut self, settings: Settings, radius: f64, obstacles: Vec<Obstacle>, target_radius: Option<f64>) {
        self.pipeline.safety =
            Some(SafetyLayer::new(settings, radius, self.train.turn_accel_max, obstacles, target_radius));
    }

    /// What the safety filter did to each agent's command in the last step
    /// (0 left alone, 1 changed, 2 no feasible command), with `[safety]`.
    #[must_use]
    pub fn safety_verdicts(&self) -> Option<&[u8]> {
        self.pipeline.safety_verdicts()
    }

    /// Deadlocks the safety filter detected in the last step.
    #[must_use]
    pub fn safety_deadlocks(&self) -> u64 {
        self.pipeline.safety_deadlocks()
    }

    /// Bounds dω/dt at `accel_max` (rad/s², the same bound as the physics
    /// plant's rate loop); default +∞, ω held as commanded (eq. 1).
    #[must_use]
    pub fn turn_accel_max(mut self, accel_max: f64) -> Self {
        self.train.turn_accel_max = accel_max;
        self
    }

    /// The controller's period and latency in steps (default: every step,
    /// no latency). Set it before adding agents.
    #[must_use]
    pub fn timing(mut self, timing: ControlTiming) -> Self {
        self.pipeline.delay = CommandDelay::new(timing, self.len());
        self
    }

    /// Noise on what each law reads of its agent, from the world's `seed`
    /// (default: none). Set it before adding agents.
    #[must_use]
    pub fn noise(mut self, noise: SelfNoise, seed: u64) -> Self {
        self.pipeline.noise = NoiseStreams::new(noise, seed, self.len());
        self
    }

    /// The law saturates its commands onto `grip` (default: none, the
    /// paper's law as is). The plant itself still rolls exactly.
    #[must_use]
    pub fn grip(mut self, grip: Option<Grip>) -> Self {
        self.pipeline.grip = grip;
        self
    }

    /// Each agent drives to its slot point, its goal, by `law` (a
    /// navigation task; default: the formation law).
    #[must_use]
    pub fn goal_law(mut self, law: Option<GoalLaw>) -> Self {
        self.pipeline.goal_law = law;
        self
    }

    /// An evading target's decisions, steering the target's live path
    /// (taken at the next observation: call before adding agents).
    #[must_use]
    pub fn evader(mut self, evader: Evader) -> Self {
        self.pipeline.evader = Some(evader);
        self
    }

    /// A controller of your own in place of either law (default: none),
    /// its agents seeing their neighbours within `sensing_range` (m).
    #[must_use]
    pub fn controller(mut self, controller: Box<dyn Controller>, sensing_range: f64) -> Self {
        self.pipeline.own = Some(OwnController::new(controller, sensing_range));
        self
    }

    /// The target moves on `path` (what the safety filter, a controller of
    /// your own and the team's view know of it without `[tracking]`).
    #[must_use]
    pub fn target(mut self, path: Path) -> Self {
        self.target_path = Some(path);
        self
    }

    /// What blocks the sensors' lines of sight, for detections and the
    /// probe's footprints (default: nothing).
    #[must_use]
    pub fn sight(mut self, sight: Option<Sight>) -> Self {
        self.sight = sight;
        self
    }

    /// The agents' drive train (default [`DriveTrain::IDEAL`]: eq. 1).
    #[must_use]
    pub fn drive_train(mut self, train: DriveTrain) -> Self {
        self.train = train;
        self
    }

    /// The radio that carries each agent's estimate to the others, among
    /// `obstacles` (`[communication]`, for `[tracking] fusion = "ci"`). Set
    /// it before [`track`](Self::track).
    #[must_use]
    pub fn communication(mut self, spec: RadioSpec, obstacles: Vec<Obstacle>) -> Self {
        self.radio = Some((spec, obstacles));
        self
    }

    /// The team knows the target on `target` only by detecting it with
    /// `sensor` (`[tracking]`), from the world's `seed`, in steps of `dt`
    /// (s: every later [`step`](Self::step) must be this long); VL1 rides
    /// on the estimate. Set it after adding the agents: it takes the first
    /// detections, at the time now.
    pub fn track(&mut self, spec: &TrackingSpec, target: Path, sensor: Option<&Sensor>, seed: u64, dt: f64) {
        let mut sensing = TargetSensing::new(spec, target, sensor.map(FootprintTest::new), dt, seed);
        if let Some((radio, obstacles)) = self.radio.take() {
            sensing.radio(radio, obstacles);
        }
        sensing.reserve_for(self.len());
        self.seen.reserve(self.len());
        self.pipeline.sensing = Some(sensing);
        self.observe();
    }

    /// Scripted faults and joins (`[[event]]`, in time order) and what the
    /// ring does when the agents that can see change; `respace_rate`
    /// bounds a respacing slot's α̇ (rad/s). Set it after adding the agents
    /// (and before `track`).
    pub fn events(&mut self, events: Vec<Event>, on_failure: FailurePolicy, respace_rate: f64, dt: f64) {
        self.pipeline.ring = LiveRing::new(&self.agents.slots, events, on_failure, respace_rate);
        self.event_dt = dt;
        // An event due at the first step acts in it, as on the physics plant.
        self.observe();
    }

    /// The pipeline's observing stages at the time now: the events due,
    /// then the detections of the state now (when tracking) and the
    /// leaders for the law.
    fn observe(&mut self) {
        let clock = Clock { step: self.steps, time: self.time, dt: self.event_dt };
        let (pipeline, mut plant) = self.lend();
        pipeline.observe(&mut plant, clock);
    }

    /// The pipeline, and the plant's side of it.
    fn lend(&mut self) -> (&mut Pipeline, States<'_>) {
        let plant = States {
            agents: &mut self.agents,
            seen: &mut self.seen,
            safety_state: &self.safety_state,
            target_path: self.target_path.as_ref(),
            sight: self.sight.as_ref(),
        };
        (&mut self.pipeline, plant)
    }

    /// Agent `i`'s slot now (moving while the ring respaces).
    #[must_use]
    pub fn slot_now(&self, i: usize) -> Slot {
        self.pipeline.ring.slot_or_built(i, self.time, self.agents.slots[i])
    }

    /// Whether agent `i` is alive and its sensor works.
    #[must_use]
    pub fn can_see(&self, i: usize) -> bool {
        self.pipeline.ring.sensor_works(i)
    }

    /// The live ring: who is alive and can see, each slot over time.
    #[must_use]
    pub fn ring(&self) -> &LiveRing {
        &self.pipeline.ring
    }

    /// The team's estimate of the target now, with tracking.
    #[must_use]
    pub fn estimate(&self) -> Option<EstimateView> {
        self.pipeline.estimate()
    }

    /// Each agent's own estimate, with per-agent fusion.
    #[must_use]
    pub fn agent_estimates(&self) -> Option<crate::sim::metrics::AgentEstimates<'_>> {
        self.pipeline.agent_estimates()
    }

    /// Detections, the tracker and its estimate, with tracking.
    #[must_use]
    pub fn sensing(&self) -> Option<&TargetSensing> {
        self.pipeline.sensing.as_ref()
    }

    /// Adds an agent holding `slot`, starting at `state`; returns its index.
    pub fn add_agent(&mut self, slot: Slot, state: AgentState) -> usize {
        self.agents.push(slot, state);
        self.pipeline.delay.add_agent();
        self.pipeline.noise.add_agent();
        self.pipeline.ring.push_fixed(slot);
        self.len() - 1
    }

    /// Number of agents.
    #[must_use]
    pub fn len(&self) -> usize {
        self.agents.slots.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.agents.slots.is_empty()
    }

    /// Simulated time, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Agent `i`'s state now.
    #[must_use]
    pub fn agent(&self, i: usize) -> AgentState {
        self.agents.state[i]
    }

    /// Agent `i`'s heading as (sin θ, cos θ), as the plant carries it.
    #[must_use]
    pub fn heading_trig(&self, i: usize) -> (f64, f64) {
        self.agents.trig[i]
    }

    /// The slots, by agent index.
    #[must_use]
    pub fn slots(&self) -> &[Slot] {
        &self.agents.slots
    }

    /// Agent `i`'s turn rate ω at the end of the last step, rad/s.
    #[must_use]
    pub fn turn_rate(&self, i: usize) -> f64 {
        self.agents.turn_rate[i]
    }

    /// The last step's dt, s (0 before the first).
    #[must_use]
    pub fn last_dt(&self) -> f64 {
        self.last_dt
    }

    /// Which drive-train bounds each agent's last step hit.
    #[must_use]
    pub fn actuator_saturation(&self, i: usize) -> ActuatorSaturation {
        self.agents.actuator[i]
    }

    /// The commands applied over the last step (zero before the first), u
    /// as the drive train delivered it.
    #[must_use]
    pub fn commands(&self) -> &[Command] {
        &self.agents.commands
    }

    /// The target's true state now (None without a target).
    #[must_use]
    pub fn target_state(&self) -> Option<crate::formation::PointState> {
        self.target_path.as_ref().map(|p| p.at(self.time))
    }

    /// The team's view now, as a controller of your own reads it at a tick
    /// but from the truth (see [`crate::control::TeamView`]), agents seeing
    /// their neighbours within `sensing_range` (m), for steps of `dt` (s:
    /// the plant's step is its caller's).
    pub fn team_view<R>(&self, sensing_range: f64, dt: f64, f: impl FnOnce(&crate::control::TeamView<'_>) -> R) -> R {
        let clock = Clock { step: self.steps, time: self.time, dt };
        let truth = self.target_path.as_ref().map(|p| p.at(self.time));
        self.pipeline.team_view(&self.agents, truth, clock, sensing_range, f)
    }

    /// Every agent's state after the last step, as the metrics read it.
    #[must_use]
    pub(crate) fn now(&self) -> AgentsNow<'_> {
        let a = &self.agents;
        AgentsNow {
            state: &a.state,
            trig: &a.trig,
            turn_rate: &a.turn_rate,
            commands: &a.commands,
            actuator: &a.actuator,
            slots: &a.slots,
            ring: &self.pipeline.ring,
            time: self.time,
            planned: self.pipeline.planned(self.steps, self.len()),
            sight: self.sight.as_ref(),
        }
    }

    /// The leaders' state now, as the next step's law reads them.
    #[must_use]
    pub fn leader_state(&self) -> LeaderState {
        self.pipeline.leader_now
    }

    /// The leaders' motion.
    #[must_use]
    pub fn leaders(&self) -> &Leaders {
        &self.pipeline.leaders
    }

    /// Advances every agent by `dt` (s): the pipeline's law, timing, safety
    /// and limits, then the drive train and RK4 (see the module docs).
    pub fn step(&mut self, dt: f64) {
        self.advance(dt, None);
    }

    /// Advances one step with given controls instead of the law, agent by
    /// agent (still through the limits, the safety filter and the drive).
    ///
    /// # Panics
    /// If `controls` has fewer entries than there are agents.
    pub fn step_with_controls(&mut self, dt: f64, controls: &[Controls]) {
        assert!(controls.len() >= self.len(), "one control per agent");
        self.advance(dt, Some(controls));
    }

    /// The paper's law (eq. 5) for every agent now, before the limits
    /// (a failed agent's coasting command).
    #[must_use]
    pub fn law_commands(&self) -> Vec<Controls> {
        self.pipeline.law_commands(&self.agents, self.time, self.event_dt)
    }

    /// The pipeline's control stages for a step of `dt`, this plant's
    /// actuators on every agent in one pass, the commit, then the
    /// observing stages at the new time.
    fn advance(&mut self, dt: f64, open_loop: Option<&[Controls]>) {
        debug_assert!(
            self.pipeline.sensing.as_ref().is_none_or(|s| (s.tracker().config().dt - dt).abs() <= 1e-12 * dt),
            "a tracking plant steps by the dt given to `track`"
        );
        if self.pipeline.safety.is_some() {
            self.safety_state.take(&self.agents);
        }
        let clock = Clock { step: self.steps, time: self.time, dt };
        let (pipeline, mut plant) = self.lend();
        pipeline.control(&mut plant, clock, Stages::FromLaw, open_loop);
        integrate(&mut self.agents, self.train, dt);
        // Compensated (Kahan) sum: t stays within an ulp of Σ dt.
        let y = dt - self.time_carry;
        let t = self.time + y;
        self.time_carry = (t - self.time) - y;
        self.time = t;
        self.last_dt = dt;
        self.pipeline.commit();
        self.steps += 1;
        self.observe();
    }
}
