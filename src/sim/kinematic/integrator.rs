//! The kinematic plant's side of the [pipeline](crate::sim::pipeline): its
//! agents as flat arrays, what the law and the safety filter read of them,
//! and its actuators: the pipeline hands each agent's command over, and
//! [`integrate`] then advances every agent over the step in one pass (the
//! drive train, then RK4 with the two middle stages equal: Simpson's rule
//! on the exact θ(t), v(t)). No agent's law reads another's state, and the
//! safety filter reads the [`Snapshot`] of the step's start, so moving the
//! agents after all commands are made changes nothing; the pass runs over
//! slices with no bounds checks.

use crate::formation::agent::HeadingVectorState;
use crate::formation::{AgentState, Command, Path, PointState, Slot};
use crate::geometry::{Vec2, wrap_angle};
use crate::sim::drive::{ActuatorSaturation, DriveTrain};
use crate::sim::noise::Errors;
use crate::sim::parallel;
use crate::sim::pipeline::{AgentView, Plant};
use crate::sim::ring::LiveRing;
use crate::sim::safety::Surroundings;
use crate::sim::sensing::TargetSensing;
use crate::sim::sight::Sight;
use crate::sim::timing::IDLE;
use crate::small_angle;
use rayon::prelude::*;

/// Every agent's state, by agent index.
#[derive(Debug, Clone, Default)]
pub(super) struct Agents {
    pub slots: Vec<Slot>,
    /// z = (x, y, θ, v), eq. (1).
    pub state: Vec<AgentState>,
    /// (sin θ, cos θ) of each heading, carried with θ: rotated by each
    /// step's turn (the small-angle series), so no step takes a `sin_cos`
    /// of θ itself.
    pub trig: Vec<(f64, f64)>,
    /// ω, rad/s, at the end of the last step.
    pub turn_rate: Vec<f64>,
    /// The commands applied over the last step, u as the drive delivered
    /// it (between the pipeline's control and [`integrate`]: the commands
    /// about to act).
    pub commands: Vec<Command>,
    pub actuator: Vec<ActuatorSaturation>,
}

impl Agents {
    /// Adds an agent holding `slot`, starting at `state`, idle.
    pub fn push(&mut self, slot: Slot, state: AgentState) {
        self.slots.push(slot);
        self.state.push(state);
        self.trig.push(state.heading.sin_cos());
        self.turn_rate.push(0.0);
        self.actuator.push(ActuatorSaturation::default());
        self.commands.push(IDLE);
    }
}

impl AgentView for Agents {
    fn agent_count(&self) -> usize {
        self.slots.len()
    }

    fn fixed_slot(&self, i: usize) -> Slot {
        self.slots[i]
    }

    #[inline]
    fn law_state(&self, i: usize) -> HeadingVectorState {
        let z = &self.state[i];
        HeadingVectorState { position: Vec2::new(z.x, z.y), speed: z.speed, sin_cos: self.trig[i] }
    }

    fn believed_state(&self, i: usize, e: &Errors) -> HeadingVectorState {
        let z = &self.state[i];
        (&AgentState::new(z.x + e.x, z.y + e.y, z.heading + e.heading, z.speed + e.speed)).into()
    }

    #[inline]
    fn speed(&self, i: usize) -> f64 {
        self.state[i].speed
    }

    #[inline]
    fn turn_rate(&self, i: usize) -> f64 {
        self.turn_rate[i]
    }
}

/// Everyone's state at the step's start, as the safety filter reads it.
#[derive(Debug, Clone, Default)]
pub(super) struct Snapshot {
    x: Vec<f64>,
    y: Vec<f64>,
    velocity: Vec<Vec2>,
    speed: Vec<f64>,
    /// (sin θ, cos θ)
    trig: Vec<(f64, f64)>,
    turn_rate: Vec<f64>,
}

impl Snapshot {
    /// Copies `agents`' state now (no allocation once it has grown).
    pub fn take(&mut self, agents: &Agents) {
        let z = &agents.state;
        self.x.clear();
        self.x.extend(z.iter().map(|z| z.x));
        self.y.clear();
        self.y.extend(z.iter().map(|z| z.y));
        self.speed.clear();
        self.speed.extend(z.iter().map(|z| z.speed));
        self.trig.clear();
        self.trig.extend_from_slice(&agents.trig);
        self.turn_rate.clear();
        self.turn_rate.extend_from_slice(&agents.turn_rate);
        self.velocity.clear();
        self.velocity.extend(self.trig.iter().zip(&self.speed).map(|(&(sin, cos), &v)| Vec2::new(v * cos, v * sin)));
    }
}

/// The plant's side of the pipeline over one step of `dt`.
pub(super) struct States<'a> {
    pub agents: &'a mut Agents,
    /// The agents that see the target, by index and pose (reused each step).
    pub seen: &'a mut Vec<(usize, Vec2, (f64, f64))>,
    pub safety_state: &'a Snapshot,
    pub target_path: Option<&'a Path>,
    pub sight: Option<&'a Sight>,
}

impl Plant for States<'_> {
    type Agents = Agents;
    const KEEPS_ERRORS: bool = false;

    #[inline]
    fn agents(&self) -> &Agents {
        self.agents
    }

    fn set_slot(&mut self, i: usize, slot: Slot) {
        self.agents.slots[i] = slot;
    }

    fn join(&mut self, pose: AgentState) {
        self.agents.push(Slot::new(0.0, 0.0), pose);
    }

    fn detect(&mut self, sensing: &mut TargetSensing, ring: &LiveRing, step: u64, time: f64) -> Option<PointState> {
        let target = sensing.target_position(time);
        let seen = &mut *self.seen;
        seen.clear();
        let state = &self.agents.state;
        let clear = |i: usize, p: Vec2| {
            self.sight.is_none_or(|s| !s.blocked(p, target, i, state.len(), |j| state[j].position()))
        };
        for (i, (z, &trig)) in state.iter().zip(&self.agents.trig).enumerate() {
            let p = z.position();
            if ring.sensor_works(i) && sensing.sees(p, trig, target) && clear(i, p) {
                seen.push((i, p, trig));
            }
        }
        sensing.sense(step, target, seen.iter().copied())
    }

    fn target(&self, time: f64) -> Option<PointState> {
        self.target_path.map(|p| p.at(time))
    }

    fn surroundings<'s>(&'s self, alive: Option<&'s [bool]>, target: Option<PointState>) -> Surroundings<'s> {
        let s = self.safety_state;
        Surroundings {
            x: &s.x,
            y: &s.y,
            velocity: &s.velocity,
            speed: &s.speed,
            heading: &s.trig,
            turn_rate: &s.turn_rate,
            alive,
            target,
        }
    }

    /// Hands agent `i`'s command to [`integrate`].
    #[inline]
    fn actuate(&mut self, i: usize, command: &Command) {
        self.agents.commands[i] = *command;
    }

    /// Hands every agent's command to [`integrate`] in one pass.
    fn actuate_all(&mut self, command: &(impl Fn(usize, f64) -> Command + Sync)) -> bool {
        let Agents { state, commands, .. } = &mut *self.agents;
        parallel::fill(commands, |i| command(i, state[i].speed));
        true
    }
}

/// Stage 7 for every agent at once: the drive train on the command handed
/// over, then RK4 of eq. (1) over the step of `dt` (s); shared among the
/// pool's threads for a large team (each agent's step reads only its own
/// state: the same bits on any number of threads).
pub(super) fn integrate(agents: &mut Agents, train: DriveTrain, dt: f64) {
    let Agents { state, trig, turn_rate, commands, actuator, .. } = agents;
    let n = state.len();
    if parallel::shared(n) {
        let each = state.par_iter_mut().zip(trig).zip(turn_rate).zip(commands).zip(actuator);
        each.with_min_len(parallel::task_len(n)).for_each(|((((z, trig), rate), command), saturation)| {
            advance(z, trig, rate, command, saturation, train, dt);
        });
    } else {
        let each = state.iter_mut().zip(trig).zip(turn_rate).zip(commands).zip(actuator);
        for ((((z, trig), rate), command), saturation) in each {
            advance(z, trig, rate, command, saturation, train, dt);
        }
    }
}

/// One agent's stage 7 over the step of `dt` (s): the drive train on its
/// `command`, then RK4 of eq. (1) with the two middle stages equal.
#[inline(always)]
fn advance(
    z: &mut AgentState,
    trig: &mut (f64, f64),
    rate: &mut f64,
    command: &mut Command,
    saturation: &mut ActuatorSaturation,
    train: DriveTrain,
    dt: f64,
) {
    let half = 0.5 * dt;
    let (heading, speed) = (z.heading, z.speed);
    let drive = train.step(command, speed, *rate, dt);
    *command = Command { accel: drive.accel, ..*command };
    *saturation = drive.saturation;
    let u = drive.accel;
    // Δθ over the first half-step and the whole step.
    let turn = drive.turn;
    let first = turn.half_angle;
    *rate = turn.rate;
    // Headings at the start, middle and end of the step: the start's
    // carried, the turns' by the series.
    let (s0, c0) = *trig;
    let (sh, ch) = small_angle::sin_cos(first);
    let (s1, c1) = (s0 * ch + c0 * sh, c0 * ch - s0 * sh);
    let second = turn.angle - first;
    let (sh, ch) = if second == first { (sh, ch) } else { small_angle::sin_cos(second) };
    let (s2, c2) = (s1 * ch + c1 * sh, c1 * ch - s1 * sh);
    // Back onto the unit circle (one Newton step on 1/‖h‖): round-off
    // does not build up over the steps.
    let back = 1.5 - 0.5 * (s2 * s2 + c2 * c2);
    *trig = (s2 * back, c2 * back);
    let (v0, v1, v2) = (speed, speed + u * half, speed + u * dt);
    // RK4 with k2 = k3 (Simpson's rule on the exact θ(t), v(t)).
    z.x += dt / 6.0 * (v0 * c0 + 4.0 * v1 * c1 + v2 * c2);
    z.y += dt / 6.0 * (v0 * s0 + 4.0 * v1 * s1 + v2 * s2);
    z.heading = wrap_angle(heading + turn.angle);
    z.speed = v2;
}
