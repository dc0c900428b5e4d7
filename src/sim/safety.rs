//! The safety filter between the controller and the actuators: for each
//! agent, the other sides of its barriers (neighbours within the horizon,
//! from the proximity grid; every obstacle's nearest point; the target)
//! handed to [`safety::decide`](crate::safety::decide), and what it did.
//!
//! The filter reads everyone's true state now, as a bumper or a lidar
//! would, not the target's estimate or the law's noisy self-knowledge: it
//! is the robot's own last line of defence, separate from what the
//! formation law believes. It runs at every step, on the command acting
//! then (after the controller's period and latency), before the limits.
//!
//! Another live agent shares each pair's barrier, each taking its
//! capability less half the pair's slack (see
//! [`barrier`](crate::safety::barrier)); a failed agent, coasting and not
//! filtering, is kept away from in full. The target's acceleration is known.

use crate::formation::{Command, Limits, PointState};
use crate::geometry::Vec2;
use crate::safety::deadlock::{Watch, detour};
use crate::safety::obstacle::nearest;
use crate::safety::{Agent, Bounds, Other, Settings, Verdict, Workspace, capability, decide};
use crate::world::Obstacle;

/// The filter's state in a plant.
#[derive(Debug, Clone)]
pub struct SafetyLayer {
    settings: Settings,
    /// The agents' radius, m.
    radius: f64,
    obstacles: Vec<Obstacle>,
    /// The target's collider radius, m (None: no target).
    target_radius: Option<f64>,
    work: Workspace,
    /// What the filter did to each agent's command at the last step (as [`Verdict::code`]).
    verdict: Vec<u8>,
    /// Each agent's deadlock watch.
    watch: Vec<Watch>,
}

/// Everyone's state now, by agent index, as the filter reads it.
#[derive(Debug, Clone, Copy)]
pub struct Surroundings<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    /// Velocity over the ground, m/s.
    pub velocity: &'a [Vec2],
    /// v along the heading, m/s, and (sin θ, cos θ).
    pub speed: &'a [f64],
    pub heading: &'a [(f64, f64)],
    /// Agent j is alive and filters its own command (None: all are).
    pub alive: Option<&'a [bool]>,
    pub target: Option<PointState>,
}

impl SafetyLayer {
    #[must_use]
    pub fn new(settings: Settings, radius: f64, obstacles: Vec<Obstacle>, target_radius: Option<f64>) -> Self {
        Self {
            settings,
            radius,
            obstacles,
            target_radius,
            work: Workspace::default(),
            verdict: Vec::new(),
            watch: Vec::new(),
        }
    }

    #[must_use]
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// What the filter did to each agent's command at the last step: 0 left
    /// alone, 1 changed, 2 no feasible command (the braking fallback), 3 a
    /// deadlock detected (a detour starts).
    #[must_use]
    pub fn verdicts(&self) -> &[u8] {
        &self.verdict
    }

    /// Marks agent `i` as not filtered this step (failed, or not yet there).
    pub fn skip(&mut self, i: usize) {
        self.set(i, Verdict::Unchanged);
    }

    fn set(&mut self, i: usize, verdict: Verdict) {
        if self.verdict.len() <= i {
            self.verdict.resize(i + 1, 0);
            self.watch.resize(i + 1, Watch::default());
        }
        self.verdict[i] = verdict.code();
    }

    /// Agent `i`'s command `command` at `time` (s; held for `dt` s, within
    /// `limits`), filtered against its `neighbours` and the rest of `world`.
    #[allow(clippy::too_many_arguments)]
    pub fn filter(
        &mut self,
        time: f64,
        i: usize,
        command: Command,
        speed: f64,
        heading: (f64, f64),
        neighbours: &[u32],
        world: &Surroundings<'_>,
        limits: &Limits,
        dt: f64,
    ) -> Command {
        self.set(i, Verdict::Unchanged);
        let p = Vec2::new(world.x[i], world.y[i]);
        let agent = Agent { position: p, speed, heading };
        let s = self.settings;
        let r = self.radius;
        // Surfaces farther than the horizon are left out (as neighbours are).
        let within = |other: &Other| (p - other.point).norm() - other.clearance + s.margin <= s.horizon;
        let agents = neighbours.iter().map(|&j| {
            let j = j as usize;
            let point = Vec2::new(world.x[j], world.y[j]);
            let cooperative = world.alive.is_none_or(|a| a[j]);
            let partner = cooperative.then(|| {
                let away = (point - p).try_normalize(0.0).unwrap_or_else(Vec2::zeros);
                capability(world.speed[j], world.heading[j], away, &Bounds::new(limits, world.speed[j], dt))
            });
            Other {
                point,
                velocity: world.velocity[j],
                acceleration: Vec2::zeros(),
                curved: true,
                clearance: 2.0 * r + s.margin,
                partner,
            }
        });
        let obstacles = self.obstacles.iter().filter_map(|o| nearest(o, p, r + s.margin)).filter(within);
        let target = world.target.zip(self.target_radius).map(|(t, radius)| Other {
            point: t.position,
            velocity: t.velocity,
            acceleration: t.acceleration,
            curved: true,
            clearance: radius + r + s.margin,
            partner: None,
        });
        let others = agents.chain(obstacles).chain(target.filter(within));
        let bounds = Bounds::new(limits, speed, dt);
        let law = [command.turn_rate, command.accel];
        let watch = &mut self.watch[i];
        let detouring = watch.detouring(time);
        let nominal = if detouring { detour(law, bounds.turn_rate_max) } else { law };
        let mut decision = decide(nominal, &agent, others, s.gain, &bounds, &mut self.work);
        let law_accel = law[1].clamp(bounds.accel[0], bounds.accel[1]);
        if watch.observe(time, speed, law_accel, &decision) {
            decision.verdict = Verdict::Deadlock;
        } else if detouring {
            decision.verdict = Verdict::Filtered;
        }
        self.verdict[i] = decision.verdict.code();
        match decision.verdict {
            Verdict::Unchanged => command,
            _ => Command { turn_rate: decision.command[0], accel: decision.command[1], ..command },
        }
    }
}
