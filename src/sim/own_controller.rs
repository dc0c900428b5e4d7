//! A controller of the user's own at stage 4 of the pipeline: at each of
//! the controller's ticks it gathers the team's view — what each live
//! agent reads of itself (its noise drawn from its own stream, as the
//! law's reading would be), the turn rates, who is alive, each slot, the
//! leaders and the target as the team knows it — calls the controller
//! once, and holds its commands for each agent's turn in the pipeline.

use std::fmt;
use std::sync::Mutex;

use super::agent_view::AgentView;
use super::noise::NoiseStreams;
use super::ring::LiveRing;
use crate::control::{Controller, TeamView};
use crate::formation::{Controls, HeadingVectorState, LeaderState, PointState, Slot};

/// What a view holds per agent, gathered into buffers kept from call to
/// call.
#[derive(Debug, Default)]
pub(crate) struct ViewBuffers {
    readings: Vec<HeadingVectorState>,
    turn_rates: Vec<f64>,
    alive: Vec<bool>,
    slots: Vec<Slot>,
}

impl ViewBuffers {
    /// Gathers `agents` now: what each live agent reads of itself (its
    /// noise drawn from `noise`, when given and not none; the truth
    /// otherwise), turn rates, who is alive, each slot.
    pub(crate) fn gather<A: AgentView>(
        &mut self,
        agents: &A,
        mut noise: Option<&mut NoiseStreams>,
        at: &TickContext<'_>,
    ) {
        let n = agents.agent_count();
        self.readings.clear();
        self.turn_rates.clear();
        self.alive.clear();
        self.slots.clear();
        for i in 0..n {
            let alive = at.ring.lives(i);
            let noisy = noise.as_deref_mut().filter(|noise| alive && !noise.is_none());
            self.readings.push(match noisy {
                Some(noise) => agents.believed_state(i, &noise.draw(i)),
                None => agents.law_state(i),
            });
            self.turn_rates.push(agents.turn_rate(i));
            self.alive.push(alive);
            self.slots.push(at.ring.slot_or_built(i, at.time, agents.fixed_slot(i)));
        }
    }

    /// The view of what was gathered last, at `at`, agents seeing their
    /// neighbours within `sensing_range` (m).
    pub(crate) fn view<'a>(&'a self, at: &TickContext<'a>, sensing_range: f64) -> TeamView<'a> {
        TeamView {
            time: at.time,
            hold: at.hold,
            agents: &self.readings,
            turn_rates: &self.turn_rates,
            alive: &self.alive,
            slots: &self.slots,
            leaders: at.leaders,
            target: at.target,
            sensing_range,
        }
    }
}

/// The user's controller with the view's buffers (reused every tick).
pub(crate) struct OwnController {
    /// In a mutex only so that the plant stays `Sync` (a binding may share
    /// it between threads); the pipeline reaches it with `get_mut`, never
    /// locking.
    controller: Mutex<Box<dyn Controller>>,
    /// m: how far an agent sees its neighbours.
    sensing_range: f64,
    buffers: ViewBuffers,
    out: Vec<Controls>,
}

impl fmt::Debug for OwnController {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("OwnController").field("sensing_range", &self.sensing_range).finish_non_exhaustive()
    }
}

/// What the pipeline knows at a tick, for the view.
pub(crate) struct TickContext<'a> {
    pub ring: &'a LiveRing,
    pub leaders: &'a LeaderState,
    pub target: Option<PointState>,
    /// s
    pub time: f64,
    /// s
    pub hold: f64,
}

impl OwnController {
    pub(crate) fn new(controller: Box<dyn Controller>, sensing_range: f64) -> Self {
        Self { controller: Mutex::new(controller), sensing_range, buffers: ViewBuffers::default(), out: Vec::new() }
    }

    /// At a tick: the team's view of `agents` now, and the controller's
    /// commands for it.
    pub(crate) fn call<A: AgentView>(&mut self, agents: &A, noise: &mut NoiseStreams, at: &TickContext<'_>) {
        self.buffers.gather(agents, Some(noise), at);
        let n = agents.agent_count();
        self.out.clear();
        self.out.resize(n, Controls::default());
        let view = self.buffers.view(at, self.sensing_range);
        let controller = self.controller.get_mut().unwrap_or_else(std::sync::PoisonError::into_inner);
        controller.commands(&view, &mut self.out);
    }

    /// Agent `i`'s command from the last tick, and the speed it read (m/s).
    pub(crate) fn command(&self, i: usize) -> (Controls, f64) {
        (self.out[i], self.buffers.readings[i].speed)
    }
}
