//! The one control pipeline both plants run (DESIGN.md's order). Each
//! plant supplies its plumbing through `Plant`: its agents' state as the
//! law and the safety filter read it, reading its agents back after the
//! motion (with which of them see the target: footprints are the plant's),
//! joiners' bodies, and the actuators that carry a command out (the RK4 of
//! eq. (1), or forces on Rapier bodies). Everything between is here:
//!
//! ```text
//!  state at t ─► observe:  1. events due at t (failures, blind sensors, joins; the ring relays)
//!                          2. the plant reads its agents back (physics: bodies, slip, footprints)
//!                          3. the detections fused → the team's estimate → the leaders at t (eq. 2);
//!                             with per-agent estimates, each agent's own (its detections and what the
//!                             radio brings) → its own leaders; then the law's plan for the whole team
//!             ─► control:  4. the law (eq. 5) on what each agent reads of itself (truth + noise),
//!                             clamped by the limits over the controller's hold (from the plan)
//!                          5. the controller's period and latency (commands held and delayed);
//!                             a late or noisy command clamped again, over the step, as it acts
//!                          6. the safety filter (`[safety]`), and the limits on what it gives;
//!                             the law's command onto the tyres' grip (`[controller] grip`)
//!                          7. the plant's actuators, over the step to t + dt
//!             ─► commit: the commands made act now (the filter's verdicts become the step's)
//!             ─► the plant moves to t + dt; the run loop records the state
//! ```
//!
//! The two plants cut this cycle at different points, with the same result:
//!
//! - the **kinematic** plant's `step(dt)` is *control → motion → observe*:
//!   the step's length is an argument, so its commands are made when it
//!   is known;
//! - the **physics** plant's `step()` is *motion → observe → control*: it
//!   plans the next step's effort as soon as it has read its bodies back,
//!   so one law evaluation gives both the command and the formation error
//!   (eq. 3) the metrics record for the state just reached. Nothing touches
//!   the bodies between the end of one step and the start of the next, so
//!   planning then is the same computation as planning at the next start.
//!
//! Commands from outside the law (`Pipeline::control`'s `open_loop`)
//! replace the law's at stage 5, clamped by the limits over the step, and
//! pass through 6–7 like the law's. Stage 4 still runs at the controller's
//! ticks (the noise streams and the commands in flight advance as in a
//! closed-loop run), unless the plant has already run it for this step
//! (the physics plant, which planned ahead): then `Stages::AfterLaw`
//! starts at stage 5.

pub(crate) use super::agent_view::AgentView;
use super::coast::coast;
use super::law_plan::{LawPlan, Planned};
use super::noise::NoiseStreams;
use super::own_controller::{OwnController, TickContext, ViewBuffers};
use super::ring::LiveRing;
use super::safety::{SafetyLayer, Surroundings};
use super::sensing::{EstimateView, TargetSensing};
use super::timing::CommandDelay;
use crate::control::TeamView;
use crate::formation::{
    AgentState, Command, Controls, Grip, Law, LawCase, LeaderState, Leaders, Limits, PointState, Saturation, Slot,
};
use crate::geometry::Vec2;
use crate::navigation::GoalLaw;
use crate::sim::evader::Evader;
use crate::world::EventKind;

/// What a plant supplies to the pipeline: its agents, its read-back and
/// detections, what the safety filter reads, and its actuators.
pub(crate) trait Plant {
    type Agents: AgentView + Sync;

    /// Whether the plant keeps each agent's formation error (eq. 3) from
    /// the law's evaluation (stage 4), for the metrics.
    const KEEPS_ERRORS: bool;

    fn agents(&self) -> &Self::Agents;

    /// Sets agent `i`'s slot, once it has joined.
    fn set_slot(&mut self, i: usize, slot: Slot);

    /// Adds an agent at `pose`, its slot to be set.
    fn join(&mut self, pose: AgentState);

    /// Stage 2: reads every agent back after the motion (nothing to do for
    /// a plant whose state is its integrator's).
    fn read_back(&mut self, _ring: &LiveRing) {}

    /// Stage 3: the detections of the target taken now, fused; returns the
    /// team's estimate of the target (None: no target to detect, or each
    /// agent keeps its own).
    fn detect(&mut self, sensing: &mut TargetSensing, ring: &LiveRing, step: u64, time: f64) -> Option<PointState>;

    /// The target's state at `time` (s), for the safety filter.
    fn target(&self, time: f64) -> Option<PointState>;

    /// Everyone's state as the safety filter reads it: `alive` agents, the `target`.
    fn surroundings<'a>(&'a self, alive: Option<&'a [bool]>, target: Option<PointState>) -> Surroundings<'a>;

    /// Keeps agent `i`'s formation error (‖r̃‖ − dᵢ, m; e_θ, rad), when
    /// [`KEEPS_ERRORS`](Self::KEEPS_ERRORS).
    fn keep_error(&mut self, _i: usize, _distance: f64, _angle: f64) {}

    /// Stage 7: carries agent `i`'s `command` out over the step (at once,
    /// or, for a plant that moves every agent in one pass, with the others
    /// once the pass is over).
    fn actuate(&mut self, i: usize, command: &Command);

    /// Stage 7 for every agent at once, agent `i`'s command being
    /// `command(i, its speed)`, for a plant whose actuators are one array
    /// of commands (the pass shared among threads); returns whether the
    /// plant did (if not, the pipeline actuates agent by agent).
    fn actuate_all(&mut self, _command: &(impl Fn(usize, f64) -> Command + Sync)) -> bool {
        false
    }
}

/// Where the plant is in the cycle: the step just reached and its time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Clock {
    /// Steps taken.
    pub step: u64,
    /// s
    pub time: f64,
    /// s: the step about to be taken (control); the step the events are
    /// applied in (observe).
    pub dt: f64,
}

/// Which of [`control`](Pipeline::control)'s stages run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stages {
    /// 4–7: the law, then everything after it.
    FromLaw,
    /// 5–7, for commands given from outside after the law already ran
    /// for this step.
    AfterLaw,
}

/// The state the stages carry from step to step: the law and its leaders,
/// the controller's clock, noise, sensing, the ring under events, and the
/// safety filter.
#[derive(Debug)]
pub(crate) struct Pipeline {
    pub leaders: Leaders,
    pub law: Law,
    pub limits: Limits,
    /// The tyres' grip, when the law knows it (`[controller] grip = "aware"`).
    pub grip: Option<Grip>,
    /// A navigation task's law: each agent to its slot point, its goal
    /// (None: the formation law).
    pub goal_law: Option<GoalLaw>,
    /// A controller of the user's own in place of either law (stage 4).
    pub own: Option<OwnController>,
    /// The team's estimate of the target at the last observation, with
    /// `[tracking]`, for the user's controller.
    pub estimate_now: Option<PointState>,
    /// The law's commands between its ticks and the actuators.
    pub delay: CommandDelay,
    /// What each law reads of its agent, besides the truth.
    pub noise: NoiseStreams,
    /// Detections and the team's estimate, with `[tracking]`.
    pub sensing: Option<TargetSensing>,
    /// The leaders the law reads now: on their path, or around the estimate.
    /// With per-agent estimates, the true leaders (for the metrics and the
    /// outputs), each agent steering by its own in `agent_leaders`.
    pub leader_now: LeaderState,
    /// With per-agent estimates (`fusion` "local" or "ci"): each agent's
    /// leaders around its own estimate (empty otherwise).
    pub agent_leaders: Vec<LeaderState>,
    /// Who is alive and can see, and each slot over time, under `[[event]]`s.
    pub ring: LiveRing,
    /// The safety filter, with `[safety]`.
    pub safety: Option<SafetyLayer>,
    /// Per step, each live agent's command as it reaches the filter (None:
    /// failed), and its distance to its slot point or goal (m).
    pub acting: Vec<Option<Command>>,
    pub to_go: Vec<f64>,
    /// The law's commands and errors for the step about to be taken (the
    /// formation law only).
    pub plan: LawPlan,
    /// An evading target's decisions (`[target] behaviour = "evade"`).
    pub evader: Option<Evader>,
}

impl Pipeline {
    /// Stages 1–3 at the state just reached: events, the plant's
    /// read-back, sensing and the leaders.
    pub fn observe<P: Plant>(&mut self, plant: &mut P, clock: Clock) {
        self.apply_events(plant, clock);
        plant.read_back(&self.ring);
        if let Some(evader) = self.evader.as_mut() {
            // The target's turn for the step from here, before anyone reads it.
            let agents = plant.agents();
            evader.decide(clock.time, (0..agents.agent_count()).map(|i| agents.law_state(i).position));
        }
        let estimate = self.sensing.as_mut().and_then(|s| plant.detect(s, &self.ring, clock.step, clock.time));
        if let Some(sensing) = self.sensing.as_mut() {
            // Each agent's own estimate (per-agent fusion), and its leaders around it.
            let (agents, ring) = (plant.agents(), &self.ring);
            let n = agents.agent_count();
            let position = |i: usize| agents.law_state(i).position;
            if let Some(team) = sensing.advance_team(clock.step, n, position, |i| ring.lives(i)) {
                self.agent_leaders.clear();
                let leaders = &self.leaders;
                let own = |i: usize| leaders.around(team.estimate(i), clock.time + team.clock_offset(i));
                self.agent_leaders.extend((0..n).map(own));
            }
        }
        self.estimate_now = estimate;
        self.leader_now = match estimate {
            Some(estimate) => self.leaders.around(estimate, clock.time),
            None => self.leaders.at(clock.time),
        };
        if self.plans() {
            let leaders = (&self.leader_now, &self.agent_leaders[..]);
            self.plan.make(&self.law, &self.ring, leaders, plant.agents(), clock.step, clock.time);
        }
    }

    /// Whether stage 4 is the formation law, whose commands and errors
    /// the pipeline plans for the whole team at once.
    fn plans(&self) -> bool {
        self.own.is_none() && self.goal_law.is_none()
    }

    /// The law's plan for the state after `step` steps, if it has one.
    pub fn planned(&self, step: u64, n: usize) -> Option<&[Planned]> {
        self.plan.for_step(step, n)
    }

    /// Stage 1: the `[[event]]`s due now. A failed agent's actuators stop
    /// (it coasts from the next command), a joiner appears in the plant,
    /// the ring relays.
    fn apply_events<P: Plant>(&mut self, plant: &mut P, Clock { time, dt, .. }: Clock) {
        while let Some(event) = self.ring.due(time, dt) {
            let leaders = self.leader_now;
            let joiner = match event.kind {
                EventKind::AgentJoin { pose } => {
                    plant.join(pose);
                    self.delay.add_agent();
                    self.noise.add_agent();
                    Some(Vec2::new(pose.x, pose.y))
                }
                _ => None,
            };
            self.ring.apply(&event, time, &leaders, joiner);
            if joiner.is_some() {
                let i = plant.agents().agent_count() - 1;
                plant.set_slot(i, self.ring.slot(i, time));
            }
        }
        self.ring.settle(time);
    }

    /// Stages 4–7 for every agent, at the state now, for the step of
    /// `clock.dt`; `open_loop` replaces the law's commands (one per agent).
    pub fn control<P: Plant>(&mut self, plant: &mut P, clock: Clock, stages: Stages, open_loop: Option<&[Controls]>) {
        let Clock { step, time, dt } = clock;
        let n = plant.agents().agent_count();
        let run_law = stages == Stages::FromLaw;
        if run_law && self.plans() && self.plan.for_step(step, n).is_none() {
            let leaders = (&self.leader_now, &self.agent_leaders[..]);
            self.plan.make(&self.law, &self.ring, leaders, plant.agents(), step, time);
        }
        let Self {
            law,
            limits,
            grip,
            goal_law,
            own,
            estimate_now,
            sensing,
            delay,
            noise,
            leader_now: leaders,
            agent_leaders,
            ring,
            safety,
            acting,
            to_go,
            plan,
            ..
        } = self;
        // The formation law's commands and errors, planned (empty otherwise).
        let planned = plan.for_step(step, n).unwrap_or_default();
        let timing = delay.timing();
        let tick = run_law && timing.is_tick(step);
        let hold = timing.period_steps as f64 * dt;
        let late_or_noisy = timing.latency_steps > 0 || !noise.is_none();
        if run_law {
            delay.release(step);
        }
        let still = ring.is_still();
        let alive = (!still).then_some(ring.alive_mask());
        let target = if safety.is_some() { plant.target(time) } else { None };
        if let Some(safety) = safety.as_mut() {
            safety.prepare(&plant.surroundings(alive, target), limits, dt);
        }
        // The paper's setting: the formation law's plan at every step,
        // straight to the actuators (nothing between them to hold, delay,
        // filter or bring onto the grip), for the whole team in one pass.
        // The delay's held commands are left as they were: with a period of
        // one step and no latency, the next tick replaces them unread.
        let straight = tick
            && still
            && open_loop.is_none()
            && safety.is_none()
            && grip.is_none()
            && noise.is_none()
            && timing.period_steps == 1
            && timing.latency_steps == 0
            && planned.len() == n;
        if straight && plant.actuate_all(&|i, speed| limits.saturate(planned[i].wanted, speed, hold)) {
            if P::KEEPS_ERRORS {
                for (i, p) in planned.iter().enumerate() {
                    plant.keep_error(i, p.error.0, p.error.1);
                }
            }
            delay.close_tick();
            return;
        }
        if let (true, Some(own)) = (tick, own.as_mut()) {
            // The target as the team knows it: its estimate (before the
            // first observation, the tracker's prior), or the truth.
            let target = known_target(sensing.as_ref(), *estimate_now, || plant.target(time));
            let at = TickContext { ring, leaders, target, time, hold };
            own.call(plant.agents(), noise, &at);
        }
        if safety.is_some() {
            acting.clear();
            acting.resize(n, None);
            to_go.clear();
            to_go.resize(n, f64::INFINITY);
        }
        for i in 0..n {
            if !still && !ring.alive(i) {
                // Failed: no law, no filter; it rolls to a stop.
                if let Some(safety) = safety.as_mut() {
                    safety.skip(i);
                }
                if P::KEEPS_ERRORS && run_law {
                    plant.keep_error(i, 0.0, 0.0);
                }
                plant.actuate(i, &coast(plant.agents().speed(i), dt));
                continue;
            }
            let speed = plant.agents().speed(i);
            let slot = ring.slot_or_built(i, time, plant.agents().fixed_slot(i));
            // 4. The law: the true state's command only at a tick without
            // noise; otherwise the true state's error (for the metrics)
            // and, at a tick, the command for what the agent believes.
            if run_law {
                let offered = if let Some(own) = own.as_ref() {
                    // The user's controller: its command from this tick's
                    // view; the task's error for the metrics.
                    if P::KEEPS_ERRORS {
                        let goal = goal_law.map(|_| slot.point(leaders).position);
                        keep_task_error(plant, i, &slot, goal, law, leaders);
                    }
                    tick.then(|| {
                        let (controls, read_speed) = own.command(i);
                        limits.saturate(from_controls(controls), read_speed, hold)
                    })
                } else if let Some(goal_law) = goal_law {
                    // A navigation task: the slot point is the goal.
                    let goal = slot.point(leaders).position;
                    if P::KEEPS_ERRORS {
                        keep_task_error(plant, i, &slot, Some(goal), law, leaders);
                    }
                    tick.then(|| {
                        let s = if noise.is_none() {
                            plant.agents().law_state(i)
                        } else {
                            plant.agents().believed_state(i, &noise.draw(i))
                        };
                        limits.saturate(goal_law.command(s.position, s.sin_cos, s.speed, goal), s.speed, hold)
                    })
                } else if tick && noise.is_none() {
                    let Planned { wanted, error } = planned[i];
                    if P::KEEPS_ERRORS {
                        plant.keep_error(i, error.0, error.1);
                    }
                    Some(limits.saturate(wanted, speed, hold))
                } else {
                    if P::KEEPS_ERRORS {
                        let (distance, angle) = planned[i].error;
                        plant.keep_error(i, distance, angle);
                    }
                    tick.then(|| {
                        let believed = plant.agents().believed_state(i, &noise.draw(i));
                        let own = leaders_of(agent_leaders, leaders, i);
                        limits.saturate(law.evaluate(&slot, &believed, own).0, believed.speed, hold)
                    })
                };
                // 5. The controller's period and latency.
                if let Some(command) = offered {
                    delay.offer(step, i, command);
                }
            }
            // A late or noisy command is brought back into the speed window
            // as it acts, on the true speed. (Without either, the command
            // saturated over its hold already keeps it: left as is.)
            let command = match open_loop {
                Some(controls) => limits.saturate(from_controls(controls[i]), speed, dt),
                None if late_or_noisy => limits.saturate(*delay.acting(i), speed, dt),
                None => *delay.acting(i),
            };
            if safety.is_some() {
                // Held for the filter, with how far the agent is from its
                // task (for its deadlock watch).
                acting[i] = Some(command);
                let own = leaders_of(agent_leaders, leaders, i);
                to_go[i] = (slot.point(own).position - plant.agents().law_state(i).position).norm();
            } else {
                actuate(plant, grip.as_ref(), limits, i, command, dt);
            }
        }
        // 6. The safety filter, the whole team's commands at once (an agent
        // with no feasible command hands its share to its partners), then
        // the limits on what it gives.
        if let Some(safety) = safety.as_mut() {
            safety.filter_team(time, acting, to_go, &plant.surroundings(alive, target));
            for (i, command) in acting.iter().enumerate() {
                if let Some(command) = *command {
                    let filtered = limits.saturate(command, plant.agents().speed(i), dt);
                    actuate(plant, grip.as_ref(), limits, i, filtered, dt);
                }
            }
        }
        if tick {
            delay.close_tick();
        }
    }

    /// The commands [`control`](Self::control) made act now: the safety
    /// filter's verdicts on them become the step's, and its deadlock
    /// watches see them.
    pub fn commit(&mut self) {
        if let Some(safety) = &mut self.safety {
            safety.commit();
        }
    }

    /// The team's view now, as a controller of the user's own reads it at
    /// a tick but from the truth (no noise drawn): for observations. The
    /// target's truth is `truth`; the step is `dt` (s).
    pub fn team_view<A: AgentView, R>(
        &self,
        agents: &A,
        truth: Option<PointState>,
        Clock { time, dt, .. }: Clock,
        sensing_range: f64,
        f: impl FnOnce(&TeamView<'_>) -> R,
    ) -> R {
        let target = known_target(self.sensing.as_ref(), self.estimate_now, || truth);
        let hold = self.delay.timing().period_steps as f64 * dt;
        let at = TickContext { ring: &self.ring, leaders: &self.leader_now, target, time, hold };
        let mut buffers = ViewBuffers::default();
        buffers.gather(agents, None, &at);
        f(&buffers.view(&at, sensing_range))
    }

    /// The team's estimate of the target now, with `[tracking]`.
    pub fn estimate(&self) -> Option<EstimateView> {
        self.sensing.as_ref().map(TargetSensing::view)
    }

    /// Each agent's own estimate now, with per-agent fusion.
    pub fn agent_estimates(&self) -> Option<crate::sim::metrics::AgentEstimates<'_>> {
        let sensing = self.sensing.as_ref()?;
        let team = sensing.team()?;
        Some(crate::sim::metrics::AgentEstimates { positions: team.positions(), radio: sensing.radio_counts() })
    }

    /// What the safety filter did to each agent's command in the last
    /// committed step (0 left alone, 1 changed, 2 no feasible command).
    pub fn safety_verdicts(&self) -> Option<&[u8]> {
        self.safety.as_ref().map(SafetyLayer::verdicts)
    }

    /// Deadlocks the safety filter detected in the last committed step.
    pub fn safety_deadlocks(&self) -> u64 {
        self.safety.as_ref().map_or(0, SafetyLayer::deadlocks_started)
    }

    /// The paper's law (eq. 5) for every agent now, before the limits, as
    /// the next [`control`](Self::control) would evaluate it; a failed
    /// agent's coasting command over `dt` (s).
    pub fn law_commands<A: AgentView>(&self, agents: &A, time: f64, dt: f64) -> Vec<Controls> {
        (0..agents.agent_count())
            .map(|i| {
                let c = if self.ring.lives(i) {
                    let slot = self.ring.slot_or_built(i, time, agents.fixed_slot(i));
                    let leaders = leaders_of(&self.agent_leaders, &self.leader_now, i);
                    self.law.evaluate(&slot, &agents.law_state(i), leaders).0
                } else {
                    coast(agents.speed(i), dt)
                };
                Controls { turn_rate: c.turn_rate, accel: c.accel }
            })
            .collect()
    }
}

/// The leaders agent `i` steers by: its own, with per-agent estimates
/// (`own` holds one per agent), else the team's (`common`).
fn leaders_of<'a>(own: &'a [LeaderState], common: &'a LeaderState, i: usize) -> &'a LeaderState {
    own.get(i).unwrap_or(common)
}

/// The target as the team knows it: its estimate with `[tracking]` (the
/// tracker's prior before the first observation), otherwise the truth.
fn known_target(
    sensing: Option<&TargetSensing>,
    estimate: Option<PointState>,
    truth: impl FnOnce() -> Option<PointState>,
) -> Option<PointState> {
    match sensing {
        Some(s) => Some(estimate.unwrap_or_else(|| s.view().point)),
        None => truth(),
    }
}

/// The command onto the tyres' grip (`grip`, as the limits: every command,
/// the law's or one given from outside), then stage 7, the actuators.
fn actuate<P: Plant>(plant: &mut P, grip: Option<&Grip>, limits: &Limits, i: usize, command: Command, dt: f64) {
    let command = match grip {
        Some(grip) => {
            grip.saturate(command, plant.agents().speed(i), plant.agents().turn_rate(i), dt, limits.speed_min)
        }
        None => command,
    };
    plant.actuate(i, &command);
}

/// Keeps agent `i`'s task error where no law evaluation gave it: its
/// distance to its `goal` in a navigation task, its formation error
/// (eq. 3) otherwise.
fn keep_task_error<P: Plant>(
    plant: &mut P,
    i: usize,
    slot: &Slot,
    goal: Option<Vec2>,
    law: &Law,
    leaders: &LeaderState,
) {
    let at = plant.agents().law_state(i);
    match goal {
        Some(goal) => plant.keep_error(i, (goal - at.position).norm(), 0.0),
        None => keep_law_error(plant, i, slot, law.error(slot, &at, leaders)),
    }
}

/// Keeps the law's formation error for agent `i`: exactly on VL1 (no
/// error defined) the slot's whole distance and half a turn.
fn keep_law_error<P: Plant>(plant: &mut P, i: usize, slot: &Slot, error: Option<crate::formation::FormationError>) {
    match error {
        Some(e) => plant.keep_error(i, e.distance, e.angle),
        None => plant.keep_error(i, -slot.distance, std::f64::consts::PI),
    }
}

/// A command given from outside, as the limits take it.
fn from_controls(c: Controls) -> Command {
    Command { turn_rate: c.turn_rate, accel: c.accel, case: LawCase::Regular, saturation: Saturation::NONE }
}
