//! The exact kinematic plant: the paper's model (eq. 1) integrated by RK4
//! for any number of agents under the formation law.
//!
//! Each step evaluates every agent's law once, holds (ω, u) over the step,
//! and advances all agents in one pass over flat arrays (structure of
//! arrays). With controls held, θ and v are linear in time, so RK4's two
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

use super::drive::{ActuatorSaturation, DriveTrain};
use super::noise::{NoiseStreams, SelfNoise};
use super::ring::{LiveRing, coast};
use super::safety::{SafetyLayer, Surroundings};
use super::sensing::{EstimateView, TargetSensing};
use super::timing::{CommandDelay, ControlTiming};
use crate::formation::{AgentState, Command, Law, LawCase, LeaderState, Leaders, Limits, Saturation, Slot};
use crate::formation::{Path, PointState};
use crate::geometry::{Vec2, wrap_angle};
use crate::safety::Settings;
use crate::surveillance::{FootprintTest, Sensor};
use crate::tracking::TrackingSpec;
use crate::world::{Event, EventKind, FailurePolicy, Obstacle};

/// N agents under the law, integrated exactly (RK4 of eq. 1).
#[derive(Debug, Clone)]
pub struct KinematicPlant {
    leaders: Leaders,
    law: Law,
    limits: Limits,
    slots: Vec<Slot>,
    x: Vec<f64>,
    y: Vec<f64>,
    heading: Vec<f64>,
    speed: Vec<f64>,
    /// ω, rad/s, at the end of the last step.
    turn_rate: Vec<f64>,
    commands: Vec<Command>,
    actuator: Vec<ActuatorSaturation>,
    train: DriveTrain,
    delay: CommandDelay,
    noise: NoiseStreams,
    /// Detections and the shared estimate, with `[tracking]`.
    sensing: Option<TargetSensing>,
    /// The leaders the next step's law reads: analytic, or around the estimate.
    leader_now: LeaderState,
    steps: u64,
    time: f64,
    time_carry: f64,
    last_dt: f64,
    /// The step the events are applied in, s.
    event_dt: f64,
    /// The agents that see the target, by pose (reused each step).
    seen: Vec<(Vec2, (f64, f64))>,
    /// Who is alive and can see, and each slot over time, under `[[event]]`s.
    ring: LiveRing,
    /// The safety filter, with `[safety]`.
    safety: Option<Box<Safety>>,
}

/// The safety filter and what it reads: everyone's state at the step's
/// start (the step updates the agents in place), and the target.
#[derive(Debug, Clone)]
struct Safety {
    layer: SafetyLayer,
    state: Snapshot,
    target: Option<Path>,
}

/// Everyone's state at the step's start.
#[derive(Debug, Clone, Default)]
struct Snapshot {
    x: Vec<f64>,
    y: Vec<f64>,
    velocity: Vec<Vec2>,
    speed: Vec<f64>,
    /// (sin θ, cos θ)
    trig: Vec<(f64, f64)>,
    turn_rate: Vec<f64>,
}

impl Snapshot {
    /// The filter's view of the step's start: `alive` agents, the target now.
    fn surroundings<'a>(&'a self, alive: Option<&'a [bool]>, target: Option<PointState>) -> Surroundings<'a> {
        Surroundings {
            x: &self.x,
            y: &self.y,
            velocity: &self.velocity,
            speed: &self.speed,
            heading: &self.trig,
            turn_rate: &self.turn_rate,
            alive,
            target,
        }
    }
}

impl KinematicPlant {
    /// An empty plant at t = 0 with the given leaders, law and limits.
    #[must_use]
    pub fn new(leaders: Leaders, law: Law, limits: Limits) -> Self {
        Self {
            leaders: leaders.clone(),
            law,
            limits,
            slots: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            heading: Vec::new(),
            speed: Vec::new(),
            turn_rate: Vec::new(),
            commands: Vec::new(),
            actuator: Vec::new(),
            train: DriveTrain::IDEAL,
            delay: CommandDelay::new(ControlTiming::default(), 0),
            noise: NoiseStreams::new(SelfNoise::NONE, 0, 0),
            sensing: None,
            leader_now: leaders.at(0.0),
            steps: 0,
            time: 0.0,
            time_carry: 0.0,
            last_dt: 0.0,
            event_dt: 0.01,
            seen: Vec::new(),
            ring: LiveRing::fixed(&[]),
            safety: None,
        }
    }

    /// Filters every command through the safety filter (`[safety]`), for
    /// agents of `radius` (m) among `obstacles` and the `target` (its path
    /// and radius, m).
    pub fn safety(&mut self, settings: Settings, radius: f64, obstacles: Vec<Obstacle>, target: Option<(Path, f64)>) {
        let (target, target_radius) = target.map_or((None, None), |(p, r)| (Some(p), Some(r)));
        self.safety = Some(Box::new(Safety {
            layer: SafetyLayer::new(settings, radius, self.train.turn_accel_max, obstacles, target_radius),
            state: Snapshot::default(),
            target,
        }));
    }

    /// What the safety filter did to each agent's command in the last step
    /// (0 left alone, 1 changed, 2 no feasible command), with `[safety]`.
    #[must_use]
    pub fn safety_verdicts(&self) -> Option<&[u8]> {
        self.safety.as_ref().map(|s| s.layer.verdicts())
    }

    /// Deadlocks the safety filter detected in the last step.
    #[must_use]
    pub fn safety_deadlocks(&self) -> u64 {
        self.safety.as_ref().map_or(0, |s| s.layer.deadlocks_started())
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
        self.delay = CommandDelay::new(timing, self.slots.len());
        self
    }

    /// Noise on what each law reads of its agent, from the world's `seed`
    /// (default: none). Set it before adding agents.
    #[must_use]
    pub fn noise(mut self, noise: SelfNoise, seed: u64) -> Self {
        self.noise = NoiseStreams::new(noise, seed, self.slots.len());
        self
    }

    /// The agents' drive train (default [`DriveTrain::IDEAL`]: eq. 1).
    #[must_use]
    pub fn drive_train(mut self, train: DriveTrain) -> Self {
        self.train = train;
        self
    }

    /// The team knows the target on `target` only by detecting it with
    /// `sensor` (`[tracking]`), from the world's `seed`, in steps of `dt`
    /// (s: every later [`step`](Self::step) must be this long); VL1 rides
    /// on the estimate. Set it after adding the agents: it takes the first
    /// detections, at the time now.
    pub fn track(&mut self, spec: &TrackingSpec, target: Path, sensor: Option<&Sensor>, seed: u64, dt: f64) {
        let mut sensing = TargetSensing::new(spec, target, sensor.map(FootprintTest::new), dt, seed);
        sensing.reserve_for(self.len());
        self.seen.reserve(self.len());
        self.sensing = Some(sensing);
        self.sense();
    }

    /// Scripted faults and joins (`[[event]]`, in time order) and what the
    /// ring does when the agents that can see change; `respace_rate`
    /// bounds a respacing slot's α̇ (rad/s). Set it after adding the agents
    /// (and before `track`).
    pub fn events(&mut self, events: Vec<Event>, on_failure: FailurePolicy, respace_rate: f64, dt: f64) {
        self.ring = LiveRing::new(&self.slots, events, on_failure, respace_rate);
        self.event_dt = dt;
        // An event due at the first step acts in it, as on the physics plant.
        self.sense();
    }

    /// The `[[event]]`s due now.
    fn apply_events(&mut self) {
        while let Some(event) = self.ring.due(self.time, self.event_dt) {
            let joiner = match event.kind {
                EventKind::AgentJoin { pose } => {
                    self.add_agent_to_plant(Slot::new(0.0, 0.0), pose);
                    Some(Vec2::new(pose.x, pose.y))
                }
                _ => None,
            };
            let leaders = self.leader_now;
            self.ring.apply(&event, self.time, &leaders, joiner);
            if joiner.is_some() {
                let i = self.slots.len() - 1;
                self.slots[i] = self.ring.slot(i, self.time);
            }
        }
        self.ring.settle(self.time);
    }

    /// Agent `i`'s slot now (moving while the ring respaces).
    #[must_use]
    pub fn slot_now(&self, i: usize) -> Slot {
        if self.ring.is_still() { self.slots[i] } else { self.ring.slot(i, self.time) }
    }

    /// Whether agent `i` is alive and its sensor works.
    #[must_use]
    pub fn can_see(&self, i: usize) -> bool {
        i >= self.ring.len() || self.ring.can_see(i)
    }

    /// The live ring: who is alive and can see, each slot over time.
    #[must_use]
    pub fn ring(&self) -> &LiveRing {
        &self.ring
    }

    /// The leaders for the law at the time now: takes the detections of
    /// the state now when tracking.
    fn sense(&mut self) {
        self.apply_events();
        self.leader_now = match &mut self.sensing {
            Some(sensing) => {
                let target = sensing.target_position(self.time);
                let seen = &mut self.seen;
                seen.clear();
                for i in 0..self.x.len() {
                    let (p, trig) = (Vec2::new(self.x[i], self.y[i]), self.heading[i].sin_cos());
                    if (i >= self.ring.len() || self.ring.can_see(i)) && sensing.sees(p, trig, target) {
                        seen.push((p, trig));
                    }
                }
                self.leaders.around(sensing.sense(self.steps, target, seen.iter().copied()), self.time)
            }
            None => self.leaders.at(self.time),
        };
    }

    /// The team's estimate of the target now, with tracking.
    #[must_use]
    pub fn estimate(&self) -> Option<EstimateView> {
        self.sensing.as_ref().map(TargetSensing::view)
    }

    /// Detections, the tracker and its estimate, with tracking.
    #[must_use]
    pub fn sensing(&self) -> Option<&TargetSensing> {
        self.sensing.as_ref()
    }

    /// Adds an agent holding `slot`, starting at `state`; returns its index.
    pub fn add_agent(&mut self, slot: Slot, state: AgentState) -> usize {
        let i = self.add_agent_to_plant(slot, state);
        self.ring.push_fixed(slot);
        i
    }

    fn add_agent_to_plant(&mut self, slot: Slot, state: AgentState) -> usize {
        self.slots.push(slot);
        self.x.push(state.x);
        self.y.push(state.y);
        self.heading.push(state.heading);
        self.speed.push(state.speed);
        self.turn_rate.push(0.0);
        self.actuator.push(ActuatorSaturation::default());
        self.delay.add_agent();
        self.noise.add_agent();
        self.commands.push(Command {
            turn_rate: 0.0,
            accel: 0.0,
            case: LawCase::Regular,
            saturation: Saturation::NONE,
        });
        self.slots.len() - 1
    }

    /// Number of agents.
    #[must_use]
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Simulated time, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Agent `i`'s state now.
    #[must_use]
    pub fn agent(&self, i: usize) -> AgentState {
        AgentState::new(self.x[i], self.y[i], self.heading[i], self.speed[i])
    }

    /// The slots, by agent index.
    #[must_use]
    pub fn slots(&self) -> &[Slot] {
        &self.slots
    }

    /// Agent `i`'s turn rate ω at the end of the last step, rad/s.
    #[must_use]
    pub fn turn_rate(&self, i: usize) -> f64 {
        self.turn_rate[i]
    }

    /// The last step's dt, s (0 before the first).
    #[must_use]
    pub fn last_dt(&self) -> f64 {
        self.last_dt
    }

    /// Which drive-train bounds each agent's last step hit.
    #[must_use]
    pub fn actuator_saturation(&self, i: usize) -> ActuatorSaturation {
        self.actuator[i]
    }

    /// The commands applied over the last step (zero before the first), u
    /// as the drive train delivered it.
    #[must_use]
    pub fn commands(&self) -> &[Command] {
        &self.commands
    }

    /// The leaders' state now, as the next step's law reads them.
    #[must_use]
    pub fn leader_state(&self) -> LeaderState {
        self.leader_now
    }

    /// The leaders' motion.
    #[must_use]
    pub fn leaders(&self) -> &Leaders {
        &self.leaders
    }

    /// Advances every agent by `dt` (s): law, saturation, RK4, in one pass.
    pub fn step(&mut self, dt: f64) {
        self.advance(dt, None);
    }

    /// Advances one step with given controls instead of the law, agent by
    /// agent (still through the limits, the safety filter and the drive).
    ///
    /// # Panics
    /// If `controls` has fewer entries than there are agents.
    pub fn step_with_controls(&mut self, dt: f64, controls: &[crate::formation::Controls]) {
        assert!(controls.len() >= self.len(), "one control per agent");
        self.advance(dt, Some(controls));
    }

    /// The paper's law (eq. 5) for every agent now, before the limits
    /// (a failed agent's coasting command).
    #[must_use]
    pub fn law_commands(&self) -> Vec<crate::formation::Controls> {
        let still = self.ring.is_still();
        (0..self.len())
            .map(|i| {
                let state = AgentState::new(self.x[i], self.y[i], self.heading[i], self.speed[i]);
                let c = if still || self.ring.alive(i) {
                    let slot = if still { self.slots[i] } else { self.ring.slot(i, self.time) };
                    self.law.command(&slot, &state, &self.leader_now)
                } else {
                    coast(state.speed, self.event_dt)
                };
                crate::formation::Controls { turn_rate: c.turn_rate, accel: c.accel }
            })
            .collect()
    }

    fn advance(&mut self, dt: f64, open_loop: Option<&[crate::formation::Controls]>) {
        debug_assert!(
            self.sensing.as_ref().is_none_or(|s| (s.tracker().config().dt - dt).abs() <= 1e-12 * dt),
            "a tracking plant steps by the dt given to `track`"
        );
        let leaders = self.leader_now;
        let n = self.slots.len();
        let (x, y, heading, speed) = (&mut self.x[..n], &mut self.y[..n], &mut self.heading[..n], &mut self.speed[..n]);
        let (slots, commands, rates) = (&self.slots[..n], &mut self.commands[..n], &mut self.turn_rate[..n]);
        let actuator = &mut self.actuator[..n];
        let half = 0.5 * dt;
        let train = self.train;
        let (step, timing) = (self.steps, self.delay.timing());
        let tick = timing.is_tick(step);
        let hold = timing.period_steps as f64 * dt;
        let late_or_noisy = timing.latency_steps > 0 || !self.noise.is_none();
        let (delay, noise) = (&mut self.delay, &mut self.noise);
        delay.release(step);
        let (ring, time) = (&self.ring, self.time);
        let still = ring.is_still();
        if let Some(safety) = self.safety.as_deref_mut() {
            safety.state.x.clear();
            safety.state.x.extend_from_slice(x);
            safety.state.y.clear();
            safety.state.y.extend_from_slice(y);
            safety.state.speed.clear();
            safety.state.speed.extend_from_slice(speed);
            safety.state.trig.clear();
            safety.state.trig.extend(heading.iter().map(|th| th.sin_cos()));
            safety.state.turn_rate.clear();
            safety.state.turn_rate.extend_from_slice(rates);
            let state = &mut safety.state;
            state.velocity.clear();
            state
                .velocity
                .extend(state.trig.iter().zip(speed.iter()).map(|(&(sin, cos), &v)| Vec2::new(v * cos, v * sin)));
        }
        let target_now = self.safety.as_ref().and_then(|s| s.target.as_ref()).map(|p| p.at(time));
        if let Some(safety) = self.safety.as_deref_mut() {
            let world = safety.state.surroundings((!still).then_some(ring.alive_mask()), target_now);
            safety.layer.prepare(&world, &self.limits, dt);
        }
        for i in 0..n {
            let state = AgentState::new(x[i], y[i], heading[i], speed[i]);
            let alive = still || ring.alive(i);
            let moving_slot = if still { slots[i] } else { ring.slot(i, time) };
            if tick && alive {
                let believed = if noise.is_none() {
                    state
                } else {
                    let e = noise.draw(i);
                    AgentState::new(state.x + e.x, state.y + e.y, state.heading + e.heading, state.speed + e.speed)
                };
                let wanted = self.law.command(&moving_slot, &believed, &leaders);
                delay.offer(step, i, self.limits.saturate(wanted, believed.speed, hold));
            }
            // A late or noisy command is brought back into the speed window
            // as it acts, on the true speed.
            let mut command = if !alive {
                coast(state.speed, dt)
            } else if let Some(c) = open_loop {
                let wanted = Command {
                    turn_rate: c[i].turn_rate,
                    accel: c[i].accel,
                    case: LawCase::Regular,
                    saturation: Saturation::NONE,
                };
                self.limits.saturate(wanted, state.speed, dt)
            } else if late_or_noisy {
                self.limits.saturate(*delay.acting(i), state.speed, dt)
            } else {
                *delay.acting(i)
            };
            if let Some(safety) = self.safety.as_deref_mut() {
                if alive {
                    let world = safety.state.surroundings((!still).then_some(ring.alive_mask()), target_now);
                    let filtered = safety.layer.filter(time, i, command, &world);
                    command = self.limits.saturate(filtered, state.speed, dt);
                } else {
                    safety.layer.skip(i);
                }
            }
            let drive = train.step(&command, state.speed, rates[i], dt);
            commands[i] = Command { accel: drive.accel, ..command };
            actuator[i] = drive.saturation;
            let u = drive.accel;
            // Δθ over the first half-step and the whole step.
            let turn = drive.turn;
            let first = turn.half_angle;
            rates[i] = turn.rate;
            // Headings at the start, middle and end of the step.
            let (s0, c0) = state.heading.sin_cos();
            let (sh, ch) = first.sin_cos();
            let (s1, c1) = (s0 * ch + c0 * sh, c0 * ch - s0 * sh);
            let second = turn.angle - first;
            let (sh, ch) = if second == first { (sh, ch) } else { second.sin_cos() };
            let (s2, c2) = (s1 * ch + c1 * sh, c1 * ch - s1 * sh);
            let (v0, v1, v2) = (state.speed, state.speed + u * half, state.speed + u * dt);
            // RK4 with k2 = k3 (Simpson's rule on the exact θ(t), v(t)).
            x[i] += dt / 6.0 * (v0 * c0 + 4.0 * v1 * c1 + v2 * c2);
            y[i] += dt / 6.0 * (v0 * s0 + 4.0 * v1 * s1 + v2 * s2);
            heading[i] = wrap_angle(state.heading + turn.angle);
            speed[i] = v2;
        }
        // Compensated (Kahan) sum: t stays within an ulp of Σ dt.
        let y = dt - self.time_carry;
        let t = self.time + y;
        self.time_carry = (t - self.time) - y;
        self.time = t;
        self.last_dt = dt;
        if tick {
            self.delay.close_tick();
        }
        if let Some(safety) = self.safety.as_deref_mut() {
            safety.layer.commit();
        }
        self.steps += 1;
        self.sense();
    }
}
