//! The safety filter between the controller and the actuators: for each
//! agent, the other sides of its barriers (neighbours within the horizon,
//! obstacles' nearest points, the target) handed to
//! [`safety::decide`](crate::safety::decide), and what it did.
//!
//! The filter reads everyone's true state now, as a bumper or a lidar
//! would, not the target's estimate or the law's noisy self-knowledge: it
//! is the robot's own last line of defence, separate from what the
//! formation law believes. It runs at every step, on the command acting
//! then (after the controller's period and latency), before the limits.
//!
//! Another live agent shares each pair's barrier (half each while both
//! can, see [`barrier`](crate::safety::barrier)); a failed agent, coasting
//! and not filtering, is kept away from in full. The target's acceleration
//! is known.
//!
//! The team is filtered together ([`SafetyLayer::filter_team`]): an agent
//! whose filter finds no feasible command (squeezed between neighbours)
//! brakes, and carries of each of its barriers only what braking gives;
//! its partners take over the rest. Those decided before it was found are
//! decided again, in up to [`ROUNDS`] more rounds, so a pair never counts
//! on a share that neither carries (one bit per agent and step, as a
//! robot would broadcast "I cannot give way").
//!
//! # Neighbours
//!
//! A Verlet list: the proximity grid lists, for every agent, the others
//! whose surfaces are within the horizon plus [`SKIN`], nearest first. The
//! list is rebuilt only once some agent has moved more than half the skin
//! beyond the rigid motion that best carries the team from where it was
//! then (two agents cannot have closed by more than the skin, so no pair
//! within the horizon is missing, and each listed distance less the skin
//! is a floor under the distance now). A formation that travels and turns
//! together keeps its list. Each
//! step the filter reads an agent's neighbours nearest first, passes over
//! the far ones with a bound ([`decide`]'s step 2),
//! and stops at the first whose floor is beyond any threshold the bound
//! could give. That threshold needs a bound on the relative speed of any
//! neighbour: the team's velocities are fitted by a rigid motion (a
//! velocity at its centre and a turn rate ω, least squares), and
//! |ṙᵢ − Vⱼ| ≤ (i's deviation from it) + |ω|·ρ + (the largest deviation).
//! In a settled formation, travelling or turning, that stops the scan
//! after a handful.

use crate::formation::{Command, Limits, PointState};
use crate::geometry::Vec2;
use crate::safety::deadlock::{Watch, detour};
use crate::safety::obstacle::{Shape, nearest};
use crate::safety::{Agent, Bounds, Decision, Neighbours, Other, Settings, Verdict, Workspace, capability, decide};
use crate::sim::coast::coast;
use crate::sim::obstacle_shape::safety_shapes;
use crate::sim::physics::proximity::Proximity;
use crate::world::Obstacle;

/// m: the neighbour list reaches this far beyond the horizon.
pub const SKIN: f64 = 1.0;

/// The filter's state in a plant.
#[derive(Debug, Clone)]
pub struct SafetyLayer {
    settings: Settings,
    /// The agents' radius, m.
    radius: f64,
    obstacles: Vec<Shape>,
    /// The target's collider radius, m (None: no target).
    target_radius: Option<f64>,
    /// |dω/dt| bound of the agents' turn-rate loop, rad/s² (+∞: none).
    turn_accel_max: f64,
    /// The step, s, from [`prepare`](Self::prepare).
    dt: f64,
    work: Workspace,
    /// Per agent, what the filter decided for the command about to act
    /// (None: not filtered), and, once [`commit`](Self::commit)ted, what it
    /// did to the command that acted (as [`Verdict::code`]).
    planned: Vec<Option<Planned>>,
    applied: Vec<u8>,
    /// Deadlocks detected at the last commit.
    deadlocks_started: u64,
    /// Each agent's deadlock watch.
    watch: Vec<Watch>,
    /// Per agent, set by [`prepare`](Self::prepare): its limits over the step.
    bounds: Vec<Bounds>,
    /// Per agent: x, y, vx, vy, and the least its capability can be in any
    /// direction (m/s²), side by side for the neighbour scan.
    packed: Vec<[f64; 5]>,
    /// The grid that builds the Verlet list, every agent's position when it
    /// was built, and the list: agent i's neighbours are
    /// `entries[start[i]..start[i + 1]]`, (centre distance then, less the
    /// skin, m; index), nearest first.
    grid: Proximity,
    built_at: Vec<Vec2>,
    start: Vec<u32>,
    entries: Vec<(f64, u32)>,
    /// Per step: the team's motion as a rigid body (its centre, m, the
    /// velocity there, m/s, and its turn rate, rad/s, fitted by least
    /// squares), and the largest deviation from it of anyone's velocity
    /// over the ground (m/s).
    centre: Vec2,
    mean_velocity: Vec2,
    spin: f64,
    deviation_max: f64,
    capability_floor: f64,
    /// This step, per agent: the filter call (counted from
    /// [`prepare`](Self::prepare)) that found it had no feasible command
    /// ([`NOT_MARKED`]: none has), and the call that last decided it.
    marked_at: Vec<u32>,
    decided_at: Vec<u32>,
    calls: u32,
    /// Agents marked this step.
    marks: u32,
}

/// No filter call has found the agent without a feasible command this step.
const NOT_MARKED: u32 = u32::MAX;

/// Rounds of [`SafetyLayer::filter_team`] after the first, at most.
pub const ROUNDS: usize = 3;

/// What the filter decided for one agent's coming command.
#[derive(Debug, Clone, Copy)]
struct Planned {
    time: f64,
    speed: f64,
    /// The law's u within the limits, m/s².
    law_accel: f64,
    /// How far it is from its slot point or goal, m.
    to_go: f64,
    decision: Decision,
    /// The command handed to the filter, for [`SafetyLayer::filter_team`]'s rounds.
    wanted: Command,
}

/// Everyone's state now, by agent index, as the filter reads it.
#[derive(Debug, Clone, Copy)]
pub struct Surroundings<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    /// Velocity over the ground, m/s.
    pub velocity: &'a [Vec2],
    /// v along the heading, m/s, (sin θ, cos θ) and ω, rad/s.
    pub speed: &'a [f64],
    pub heading: &'a [(f64, f64)],
    pub turn_rate: &'a [f64],
    /// Agent j is alive and filters its own command (None: all are).
    pub alive: Option<&'a [bool]>,
    pub target: Option<PointState>,
}

impl SafetyLayer {
    /// The filter for agents of `radius` (m) whose turn-rate loop bounds
    /// |dω/dt| at `turn_accel_max` (rad/s², +∞ for none), among `obstacles`
    /// and a target of `target_radius` (m, None: no target).
    #[must_use]
    pub fn new(
        settings: Settings,
        radius: f64,
        turn_accel_max: f64,
        obstacles: Vec<Obstacle>,
        target_radius: Option<f64>,
    ) -> Self {
        let mut grid = Proximity::new();
        grid.set_horizon(settings.horizon + SKIN);
        Self {
            settings,
            radius,
            obstacles: obstacles.iter().flat_map(safety_shapes).collect(),
            target_radius,
            turn_accel_max,
            dt: 0.0,
            work: Workspace::default(),
            planned: Vec::new(),
            applied: Vec::new(),
            deadlocks_started: 0,
            watch: Vec::new(),
            bounds: Vec::new(),
            packed: Vec::new(),
            grid,
            built_at: Vec::new(),
            start: Vec::new(),
            entries: Vec::new(),
            centre: Vec2::zeros(),
            mean_velocity: Vec2::zeros(),
            spin: 0.0,
            deviation_max: 0.0,
            capability_floor: 0.0,
            marked_at: Vec::new(),
            decided_at: Vec::new(),
            calls: 0,
            marks: 0,
        }
    }

    #[must_use]
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// What the filter did to each agent's command that acted in the last
    /// committed step: 0 left alone, 1 changed, 2 no feasible command (the
    /// braking fallback).
    #[must_use]
    pub fn verdicts(&self) -> &[u8] {
        &self.applied
    }

    /// Deadlocks detected in the last committed step.
    #[must_use]
    pub fn deadlocks_started(&self) -> u64 {
        self.deadlocks_started
    }

    /// The filtered commands are acting now: their verdicts become the
    /// step's, and the deadlock watches see them.
    pub fn commit(&mut self) {
        self.deadlocks_started = 0;
        self.applied.resize(self.planned.len(), 0);
        for (i, planned) in self.planned.iter_mut().enumerate() {
            self.applied[i] = match planned.take() {
                None => Verdict::Unchanged.code(),
                Some(p) => {
                    if self.watch[i].observe(p.time, p.speed, p.law_accel, &p.decision, p.to_go) {
                        self.deadlocks_started += 1;
                    }
                    p.decision.verdict.code()
                }
            };
        }
    }

    fn make_room(&mut self, n: usize) {
        if self.planned.len() < n {
            self.planned.resize(n, None);
            self.watch.resize(n, Watch::default());
        }
    }

    /// Reads everyone's state for the coming step (limits over `dt` s):
    /// call once a step, before filtering.
    pub fn prepare(&mut self, world: &Surroundings<'_>, limits: &Limits, dt: f64) {
        let n = world.x.len();
        self.dt = dt;
        self.bounds.clear();
        let turn_accel_max = self.turn_accel_max;
        self.bounds.extend(
            world
                .speed
                .iter()
                .zip(world.turn_rate)
                .map(|(&v, &w)| Bounds::new(limits, v, dt).with_turn_loop(w, turn_accel_max, dt)),
        );
        let capability_low = |j: usize, b: &Bounds| {
            if world.alive.is_some_and(|a| !a[j]) {
                // Kept away from in full, its braking known: R ≤ −|r̈| − |r̈ⱼ|
                // is then enough, which the shared test gives with cⱼ = −|r̈ⱼ|.
                -coast_decel(world.speed[j], dt).abs()
            } else {
                // At ω = 0 the most e·r̈ is u_hi·(e·h) or u_lo·(e·h): never
                // below min(0, −u_lo, u_hi).
                0f64.min(-b.accel[0]).min(b.accel[1])
            }
        };
        self.packed.clear();
        self.packed.extend(
            self.bounds
                .iter()
                .enumerate()
                .map(|(j, b)| [world.x[j], world.y[j], world.velocity[j].x, world.velocity[j].y, capability_low(j, b)]),
        );
        self.capability_floor = self.packed.iter().map(|p| p[4]).fold(0.0, f64::min);
        self.make_room(n);
        self.marked_at.clear();
        self.marked_at.resize(n, NOT_MARKED);
        self.decided_at.clear();
        self.decided_at.resize(n, 0);
        (self.calls, self.marks) = (0, 0);
        let mean = |v: &mut dyn Iterator<Item = Vec2>| v.fold(Vec2::zeros(), |s, x| s + x) / n.max(1) as f64;
        let position = |i: usize| Vec2::new(world.x[i], world.y[i]);
        // The rigid motion nearest the team's: V(p) = v̄ + ω × (p − p̄).
        self.centre = mean(&mut (0..n).map(position));
        self.mean_velocity = mean(&mut world.velocity.iter().copied());
        let (mut moment, mut spread) = (0.0, 0.0);
        for (i, v) in world.velocity.iter().enumerate() {
            let r = position(i) - self.centre;
            moment += crate::geometry::cross(r, v - self.mean_velocity);
            spread += r.norm_squared();
        }
        self.spin = if spread > 0.0 { moment / spread } else { 0.0 };
        self.deviation_max =
            world.velocity.iter().enumerate().map(|(i, v)| (v - self.rigid(position(i))).norm()).fold(0.0, f64::max);
        let stale = self.built_at.len() != n || self.drift(world) > 0.5 * SKIN;
        if stale {
            self.rebuild(world);
        }
    }

    /// How far (m) an agent has moved since the list was built, beyond the
    /// rigid motion (a turn about the team's centre and a shift) that best
    /// carries the positions then onto those now: a rigid motion keeps
    /// every distance, so no pair has closed by more than twice this.
    fn drift(&self, world: &Surroundings<'_>) -> f64 {
        let n = world.x.len();
        let now = |i: usize| Vec2::new(world.x[i], world.y[i]);
        let (then_centre, now_centre) = (
            self.built_at.iter().fold(Vec2::zeros(), |s, p| s + p) / n as f64,
            (0..n).fold(Vec2::zeros(), |s, i| s + now(i)) / n as f64,
        );
        // The best turn (2-D Procrustes): atan2(Σ a × b, Σ a · b).
        let (mut sin, mut cos) = (0.0, 0.0);
        for (i, p) in self.built_at.iter().enumerate() {
            let (a, b) = (p - then_centre, now(i) - now_centre);
            sin += crate::geometry::cross(a, b);
            cos += a.dot(&b);
        }
        let norm = sin.hypot(cos);
        let (sin, cos) = if norm > 0.0 { (sin / norm, cos / norm) } else { (0.0, 1.0) };
        self.built_at
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let a = p - then_centre;
                let carried = now_centre + Vec2::new(cos * a.x - sin * a.y, sin * a.x + cos * a.y);
                (now(i) - carried).norm_squared()
            })
            .fold(0.0, f64::max)
            .sqrt()
    }

    /// The team's rigid motion at `p`, m/s.
    fn rigid(&self, p: Vec2) -> Vec2 {
        let r = p - self.centre;
        self.mean_velocity + self.spin * Vec2::new(-r.y, r.x)
    }

    /// The Verlet list from the positions now (see the module docs).
    fn rebuild(&mut self, world: &Surroundings<'_>) {
        let n = world.x.len();
        self.grid.update(world.x, world.y, self.radius, 0.0);
        self.built_at.clear();
        self.built_at.extend((0..n).map(|i| Vec2::new(world.x[i], world.y[i])));
        self.start.clear();
        self.entries.clear();
        self.start.push(0);
        for i in 0..n {
            let from = self.entries.len();
            let p = self.built_at[i];
            for &j in self.grid.neighbours(i) {
                self.entries.push(((self.built_at[j as usize] - p).norm() - SKIN, j));
            }
            self.entries[from..].sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            // A floor beyond the horizon ends the scan: +∞ from there on.
            let reach = 2.0 * self.radius + self.settings.horizon;
            for e in &mut self.entries[from..] {
                if e.0 > reach {
                    e.0 = f64::INFINITY;
                }
            }
            self.start.push(self.entries.len() as u32);
        }
        let longest = self.start.windows(2).map(|w| (w[1] - w[0]) as usize).max().unwrap_or(0);
        self.work.reserve(longest + self.obstacles.len() + 1);
    }

    /// Marks agent `i` as not filtered this step (failed, or not yet there).
    pub fn skip(&mut self, i: usize) {
        self.make_room(i + 1);
        self.planned[i] = None;
    }

    /// Every live agent's command (`commands[i]`, None for one not
    /// filtered) at `time` (s), filtered in index order; `to_go[i]` (m) as
    /// in [`filter`](Self::filter). An agent found without a feasible
    /// command brakes, and its partners take over its share of their
    /// barriers: those decided before it was found are decided again, in
    /// up to [`ROUNDS`] more rounds (a round's new finds start the next).
    pub fn filter_team(
        &mut self,
        time: f64,
        commands: &mut [Option<Command>],
        to_go: &[f64],
        world: &Surroundings<'_>,
    ) {
        for (i, c) in commands.iter_mut().enumerate() {
            if let Some(c) = c {
                *c = self.filter(time, i, *c, world, to_go[i]);
            }
        }
        let mut seen = 0;
        for _ in 0..ROUNDS {
            if self.marks == seen {
                // No one was found short since the last round began (none
                // decided again in it finds no one new).
                break;
            }
            seen = self.marks;
            for i in 0..commands.len() {
                // The command it was handed, before the filter.
                let Some(c) = self.planned[i].map(|p| p.wanted) else { continue };
                if self.marked_at[i] != NOT_MARKED {
                    continue;
                }
                let decided = self.decided_at[i];
                let near = &self.entries[self.start[i] as usize..self.start[i + 1] as usize];
                if near.iter().any(|&(_, j)| {
                    let m = self.marked_at[j as usize];
                    m != NOT_MARKED && m > decided
                }) {
                    commands[i] = Some(self.filter(time, i, c, world, to_go[i]));
                }
            }
        }
    }

    /// Agent `i`'s command `command` at `time` (s), filtered against its
    /// neighbours and the rest of `world`, within the limits given to
    /// [`prepare`](Self::prepare); `to_go` (m) is how far it is from its
    /// slot point or goal, for the deadlock watch.
    pub fn filter(&mut self, time: f64, i: usize, command: Command, world: &Surroundings<'_>, to_go: f64) -> Command {
        self.make_room(i + 1);
        let p = Vec2::new(world.x[i], world.y[i]);
        let (speed, heading) = (world.speed[i], world.heading[i]);
        let own = world.velocity[i];
        let agent = Agent { position: p, velocity: own, speed, heading };
        let s = self.settings;
        let r = self.radius;
        let neighbours = Near {
            dt: self.dt,
            entries: &self.entries[self.start[i] as usize..self.start[i + 1] as usize],
            world,
            bounds: &self.bounds,
            packed: &self.packed,
            marked_at: &self.marked_at,
            clearance: 2.0 * r + s.margin,
            reach: 2.0 * r + s.horizon,
            // |ṙᵢ − Vⱼ| ≤ |ṙᵢ − V(pᵢ)| + |V(pᵢ) − V(pⱼ)| + |V(pⱼ) − Vⱼ|, the middle |ω|ρ.
            speed_bound: (own - self.rigid(p)).norm() + self.deviation_max,
            speed_per_metre: self.spin.abs(),
            capability_floor: self.capability_floor,
        };
        // Every obstacle and the target (the horizon is for neighbours): the
        // filter leaves out those that cannot bind anywhere in the limits.
        let obstacles = self.obstacles.iter().filter_map(|o| nearest(o, p, r + s.margin));
        let target = world.target.zip(self.target_radius).map(|(t, radius)| Other {
            point: t.position,
            velocity: t.velocity,
            acceleration: t.acceleration,
            curved: true,
            clearance: radius + r + s.margin,
            partner: None,
        });
        let fixed = obstacles.chain(target);
        let bounds = self.bounds[i];
        let law = [command.turn_rate, command.accel];
        let detouring = self.watch[i].detouring(time);
        let nominal = if detouring { detour(law, bounds.turn_rate_max) } else { law };
        let mut decision = decide(nominal, &agent, &neighbours, fixed, s.gain, &bounds, &mut self.work);
        if detouring && decision.verdict == Verdict::Unchanged {
            // The detour's command, not the law's.
            decision.verdict = Verdict::Filtered;
        }
        let law_accel = law[1].clamp(bounds.accel[0], bounds.accel[1]);
        self.planned[i] = Some(Planned { time, speed, law_accel, to_go, decision, wanted: command });
        self.calls += 1;
        if let Some(at) = self.decided_at.get_mut(i) {
            *at = self.calls;
        }
        if decision.verdict == Verdict::Infeasible && self.marked_at.get(i) == Some(&NOT_MARKED) {
            // Its partners take over what it cannot carry: from now on they
            // see only what its braking gives (its floor with it).
            self.marked_at[i] = self.calls;
            self.marks += 1;
            let least = -bounds.most_accel(speed);
            self.packed[i][4] = self.packed[i][4].min(least);
            self.capability_floor = self.capability_floor.min(least);
        }
        match decision.verdict {
            Verdict::Unchanged => command,
            _ => Command { turn_rate: decision.command[0], accel: decision.command[1], ..command },
        }
    }
}

/// A failed agent's acceleration along its heading (rolling resistance), m/s².
fn coast_decel(speed: f64, dt: f64) -> f64 {
    coast(speed, dt).accel
}

/// One agent's listed neighbours, as [`decide`] reads them.
struct Near<'a> {
    dt: f64,
    entries: &'a [(f64, u32)],
    world: &'a Surroundings<'a>,
    bounds: &'a [Bounds],
    packed: &'a [[f64; 5]],
    /// Who has been found without a feasible command this step.
    marked_at: &'a [u32],
    clearance: f64,
    /// 2r + horizon, m: centres farther apart are beyond the horizon.
    reach: f64,
    /// |ṙ_rel| ≤ speed_bound + speed_per_metre·ρ.
    speed_bound: f64,
    speed_per_metre: f64,
    capability_floor: f64,
}

impl Neighbours for Near<'_> {
    fn len(&self) -> usize {
        self.entries.len()
    }

    fn entry(&self, k: usize) -> (f64, [f64; 5]) {
        let (floor, j) = self.entries[k];
        (floor, self.packed[j as usize])
    }

    fn bounds(&self) -> (f64, f64, f64) {
        (self.speed_bound, self.speed_per_metre, self.capability_floor)
    }

    fn horizon(&self) -> f64 {
        self.reach
    }

    fn other(&self, k: usize, position: Vec2) -> Other {
        let j = self.entries[k].1 as usize;
        let w = self.world;
        let point = Vec2::new(w.x[j], w.y[j]);
        let cooperative = w.alive.is_none_or(|a| a[j]);
        let partner = cooperative.then(|| {
            let away = (point - position).try_normalize(0.0).unwrap_or_else(Vec2::zeros);
            let b = &self.bounds[j];
            if self.marked_at.get(j).is_some_and(|&m| m != NOT_MARKED) {
                // It has no feasible command this step: it brakes, turning
                // whichever way, and carries only what that gives.
                let (sin, cos) = w.heading[j];
                let lateral = w.speed[j] * (-away.x * sin + away.y * cos);
                b.accel[0] * (away.x * cos + away.y * sin) + (lateral * b.turn[0]).min(lateral * b.turn[1])
            } else {
                capability(w.speed[j], w.heading[j], away, b)
            }
        });
        // A failed agent coasts: its braking is known.
        let acceleration = if cooperative {
            Vec2::zeros()
        } else {
            let (sin, cos) = w.heading[j];
            coast_decel(w.speed[j], self.dt) * Vec2::new(cos, sin)
        };
        Other { point, velocity: w.velocity[j], acceleration, curved: true, clearance: self.clearance, partner }
    }

    fn clearance(&self) -> f64 {
        self.clearance
    }
}
