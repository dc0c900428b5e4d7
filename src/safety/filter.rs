// size: about 400 lines of code, then its unit tests (the file's last
// third), which check the steps below one by one.

//! One agent's safety filter: the command nearest the law's that meets its
//! barrier constraints ([`barrier`](super::barrier)) and its actuator
//! limits, or, when none does, the braking fallback.
//!
//! # The norm
//!
//! The command x = (ω, u) is chosen nearest the law's x₀ in
//!
//! ```text
//! ‖x − x₀‖²_W = ℓ² (ω − ω₀)² + (u − u₀)²,   ℓ = max(|v|, SPEED_FLOOR)
//! ```
//!
//! At speed v a turn rate ω is a lateral acceleration v·ω and u the
//! tangential one, so (with ℓ = |v|) the cost is the squared change of the
//! agent's acceleration vector r̈, in (m/s²)². One barrier constraint,
//! e·r̈ ≥ b, then moves r̈ straight along e, away from the other: the
//! filter neither prefers braking to steering nor the reverse, it takes
//! whichever the geometry says. The floor keeps W positive definite at
//! rest, where turning costs (almost) nothing and changes nothing.
//!
//! # The steps
//!
//! 1. The law's command clamped to the limits (|ω| ≤ ω_max, u in the
//!    speed window over the step, |u| ≤ u_max: [`Bounds`]).
//! 2. Each obstacle's and the target's constraint, and each neighbour's
//!    that could be violated: a neighbour is passed over when its share of
//!    R cannot exceed −|r̈| at the command (e·r̈ ≥ −|r̈| whatever e), from a
//!    bound on R that needs only the squared distance and the relative
//!    velocity ([`Neighbours::entry`]): R ≤ 2γ|ṙ_rel| − γ²h, as
//!    ḣ ≥ −|ṙ_rel| and the curvature term is never positive.
//! 3. If the clamped command meets them all, it stands: [`Verdict::Unchanged`].
//! 4. Otherwise the exact QP ([`qp::minimiser`](super::qp::minimiser)) over
//!    those constraints and the limits' box, then the neighbours passed
//!    over are tested again at its answer (whose |r̈| may be larger): any
//!    it violates joins and the QP is solved again. The answer meets every
//!    constraint and is optimal for a subset of them, so it is the QP's
//!    over all: [`Verdict::Filtered`].
//! 5. Nothing feasible: brake as hard as the limits allow (u at its lower
//!    bound), turning at the rate that leaves the worst barrier least short
//!    (exact: the best of a concave piecewise-linear function of ω); when
//!    ω changes nothing (a stopped agent), at ω_max away from the nearest
//!    other (to the right when it is dead ahead or behind):
//!    [`Verdict::Infeasible`]. Before, it always turned away from the
//!    nearest, at ω_max, which in a crowd could turn it into a third.

use super::barrier::{Agent, Other, constraint, shared};
use super::qp::{Constraint, minimiser};
use crate::formation::Limits;
use crate::geometry::Vec2;

/// m/s: the least ℓ in the norm (see the module docs).
pub const SPEED_FLOOR: f64 = 0.1;

/// The commands an agent's limits allow over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// ω_max, rad/s.
    pub turn_rate_max: f64,
    /// [u_lo, u_hi], m/s²: the speed window over the step within ±u_max.
    pub accel: [f64; 2],
    /// [ω_lo, ω_hi], rad/s: within ±ω_max and, under a bounded dω/dt, what
    /// the turn-rate loop can reach by the step's end.
    pub turn: [f64; 2],
}

impl Bounds {
    /// What [`Limits::saturate`] allows an agent at `speed` (m/s) holding
    /// its command for `dt` (s): the same clamps, as a box.
    #[must_use]
    pub fn new(limits: &Limits, speed: f64, dt: f64) -> Self {
        let u = limits.accel_max;
        let lo = ((limits.speed_min - speed) / dt).clamp(-u, u);
        let hi = ((limits.speed_max - speed) / dt).clamp(-u, u);
        let w = limits.turn_rate_max;
        Self { turn_rate_max: w, accel: [lo, hi.max(lo)], turn: [-w, w] }
    }

    /// The same, with ω also within what a turn-rate loop at `turn_rate`
    /// (rad/s) can reach in `dt` under |dω/dt| ≤ `turn_accel_max` (rad/s²).
    #[must_use]
    pub fn with_turn_loop(mut self, turn_rate: f64, turn_accel_max: f64, dt: f64) -> Self {
        if turn_accel_max.is_finite() {
            let reach = turn_accel_max * dt;
            let [lo, hi] = self.turn;
            let (a, b) = ((turn_rate - reach).max(lo), (turn_rate + reach).min(hi));
            // A rate beyond ±ω_max is brought back towards the box.
            self.turn = if a <= b {
                [a, b]
            } else if b < lo {
                [b, b]
            } else {
                [a, a]
            };
        }
        self
    }

    /// The most |r̈| = |(v·ω, u)| the box allows at `speed`, m/s².
    #[must_use]
    pub fn most_accel(&self, speed: f64) -> f64 {
        let turn = speed * self.turn[0].abs().max(self.turn[1].abs());
        let accel = self.accel[0].abs().max(self.accel[1].abs());
        (turn * turn + accel * accel).sqrt()
    }

    fn clamp(&self, x: [f64; 2]) -> [f64; 2] {
        [x[0].clamp(self.turn[0], self.turn[1]), x[1].clamp(self.accel[0], self.accel[1])]
    }

    /// The most a·x over the box.
    #[must_use]
    pub fn max_of(&self, a: [f64; 2]) -> f64 {
        -self.min_of([-a[0], -a[1]])
    }

    /// The least a·x over the box.
    #[must_use]
    pub fn min_of(&self, a: [f64; 2]) -> f64 {
        let pick = |k: f64, [lo, hi]: [f64; 2]| {
            let v = if k >= 0.0 { k * lo } else { k * hi };
            if v.is_nan() { 0.0 } else { v }
        };
        pick(a[0], self.turn) + pick(a[1], self.accel)
    }

    fn constraints(&self, out: &mut Vec<Constraint>) {
        let [lo, hi] = self.turn;
        if lo.is_finite() {
            out.push(Constraint { a: [1.0, 0.0], b: lo });
        }
        if hi.is_finite() {
            out.push(Constraint { a: [-1.0, 0.0], b: -hi });
        }
        let [lo, hi] = self.accel;
        if lo.is_finite() {
            out.push(Constraint { a: [0.0, 1.0], b: lo });
        }
        if hi.is_finite() {
            out.push(Constraint { a: [0.0, -1.0], b: -hi });
        }
    }
}

/// What the filter did to a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The law's command (clamped to the limits) met every constraint.
    Unchanged,
    /// Changed to the nearest command that meets them.
    Filtered,
    /// None met them all: the braking fallback.
    Infeasible,
}

impl Verdict {
    /// 0, 1 or 2, as trajectory.csv's `filtered` column writes it.
    #[must_use]
    pub fn code(self) -> u8 {
        match self {
            Verdict::Unchanged => 0,
            Verdict::Filtered => 1,
            Verdict::Infeasible => 2,
        }
    }
}

/// The filter's answer: the command (ω rad/s, u m/s²) and how it was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    pub command: [f64; 2],
    pub verdict: Verdict,
}

/// The filter's settings: the world's `[safety]` table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// m kept between surfaces.
    pub margin: f64,
    /// γ, 1/s: both roots of the barrier condition.
    pub gain: f64,
    /// m: others whose surfaces are farther than this are not considered.
    pub horizon: f64,
}

/// Reused buffers, so filtering allocates nothing once warm.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    constraints: Vec<Constraint>,
    /// Which neighbours' constraints are in `constraints`, or were tested.
    taken: Vec<bool>,
}

impl Workspace {
    /// Room for `others` constraints besides the limits', so that deciding
    /// does not grow the buffers.
    pub fn reserve(&mut self, others: usize) {
        let want = others + 4;
        self.constraints.reserve(want.saturating_sub(self.constraints.len()));
        self.taken.reserve(others.saturating_sub(self.taken.len()));
    }
}

/// The weights (ℓ², 1) of the norm at `speed` (see the module docs).
#[must_use]
pub fn weights(speed: f64) -> [f64; 2] {
    let l = speed.abs().max(SPEED_FLOOR);
    [l * l, 1.0]
}

/// An agent's capability along `away` (a unit vector): the most
/// `away`·r̈ its limits `bounds` allow at `speed` and `heading` (sin θ, cos θ),
/// m/s². r̈ = u·h_θ + v·ω·n_θ, so it is the most of (v·away·n_θ, away·h_θ)·(ω, u).
#[must_use]
pub fn capability(speed: f64, heading: (f64, f64), away: Vec2, bounds: &Bounds) -> f64 {
    let (sin, cos) = heading;
    bounds.max_of([speed * (-away.x * sin + away.y * cos), away.x * cos + away.y * sin])
}

/// The other agents near one agent, as [`decide`] reads them: in order of
/// a lower bound on their distance, so that the scan can stop at the first
/// one too far to matter.
pub trait Neighbours {
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// A lower bound on neighbour `k`'s centre distance now (m,
    /// non-decreasing in `k`; +∞ from the first beyond the horizon on),
    /// and its centre (x, y, m), its velocity over the ground (m/s) and a
    /// lower bound on its capability along any direction (m/s²: 0 when it
    /// can hold its speed), for the cheap test.
    fn entry(&self, k: usize) -> (f64, [f64; 5]);
    /// Bounds for the scan: every neighbour at centre distance ρ has
    /// |ṙ_rel| ≤ `.0` + `.1`·ρ (m/s, and 1/s), and no neighbour's
    /// capability is below `.2` (m/s², as in [`entry`](Self::entry)).
    fn bounds(&self) -> (f64, f64, f64);
    /// Centres farther than this (m) are beyond the horizon.
    fn horizon(&self) -> f64;
    /// Neighbour `k` as a barrier's other side seen from `position`, its
    /// capability along the direction away from `position` as `partner`
    /// (None for one that does not filter its own command).
    fn other(&self, k: usize, position: Vec2) -> Other;
    /// Radii and margin kept between two agents' centres, m.
    fn clearance(&self) -> f64;
}

/// Filters the law's command `law` = (ω, u) for `agent` against its
/// `neighbours` and the `fixed` others (obstacles, the target), with the
/// barrier gain γ = `gain` (see the module docs for the steps).
pub fn decide(
    law: [f64; 2],
    agent: &Agent,
    neighbours: &impl Neighbours,
    fixed: impl IntoIterator<Item = Other>,
    gain: f64,
    bounds: &Bounds,
    work: &mut Workspace,
) -> Decision {
    let clamped = bounds.clamp(law);
    let Workspace { constraints, taken } = work;
    constraints.clear();
    taken.clear();
    // The nearest other, for the fallback: (h, the unit vector from it).
    let mut nearest: Option<(f64, Vec2)> = None;
    let mut add = |other: &Other, constraints: &mut Vec<Constraint>| -> Option<Constraint> {
        let (h, _, c) = constraint(agent, other, gain)?;
        if nearest.is_none_or(|(best, _)| h < best) {
            nearest = Some((h, (agent.position - other.point).normalize()));
        }
        let c = other.partner.map_or(c, |partner| shared(c, bounds.max_of(c.a), partner));
        constraints.push(c);
        Some(c)
    };
    let own = agent.velocity;
    let most = bounds.most_accel(agent.speed);
    for other in fixed {
        // Kept alone, b ≤ 2γ|ṙ_rel| − γ²h + |r̈_other|, and a·x ≥ −|r̈| for
        // every command: one that cannot bind anywhere in the limits' box
        // is left out (it cannot change the answer).
        let h = (2.0 * gain * (own - other.velocity).norm() + most + other.acceleration.norm()) / (gain * gain);
        if other.partner.is_none() && (agent.position - other.point).norm_squared() >= (other.clearance + h).powi(2) {
            continue;
        }
        add(&other, constraints);
    }
    // |r̈| at a command: e·r̈ ≥ −|r̈| whatever e.
    let reach = |x: [f64; 2]| ((agent.speed * x[0]).powi(2) + x[1] * x[1]).sqrt();
    let clearance = neighbours.clearance();
    let horizon_sq = neighbours.horizon().powi(2);
    let (vx, vy) = (agent.velocity.x, agent.velocity.y);
    let (px, py) = (agent.position.x, agent.position.y);
    let (two_gain, inv_gain_sq) = (2.0 * gain, 1.0 / (gain * gain));
    let (speed_bound, speed_per_metre, capability_floor) = neighbours.bounds();
    // |ṙ_rel| ≤ s₀ + s₁ρ: the threshold grows with ρ, and ρ clears it when
    // ρ(1 − 2s₁/γ) ≥ clearance + (2γ s₀ + need)/γ².
    let shrink = 1.0 - 2.0 * speed_per_metre / gain;
    // One pass, nearest first, over the neighbours not yet taken at the
    // command whose |r̈| is `accel`: those the cheap test cannot clear join;
    // the pass stops at the first whose distance floor is beyond any
    // threshold the test could give. Returns whether a joiner violates `x`.
    let mut scan = |accel: f64, x: Option<[f64; 2]>, taken: &mut Vec<bool>, constraints: &mut Vec<Constraint>| {
        let need_most = (2.0 * accel).max(accel - capability_floor);
        // Centres beyond this clear any threshold the test could give.
        let farthest = if shrink > 0.0 {
            (clearance + (two_gain * speed_bound + need_most) * inv_gain_sq) / shrink
        } else {
            f64::INFINITY
        };
        let beyond_sq = (farthest * farthest).min(horizon_sq);
        let mut violated = false;
        for k in 0..neighbours.len() {
            let (floor, [qx, qy, qvx, qvy, capability_low]) = neighbours.entry(k);
            if floor >= farthest {
                break;
            }
            let (dx, dy) = (px - qx, py - qy);
            let d_sq = dx * dx + dy * dy;
            if d_sq >= beyond_sq || taken.get(k).copied().unwrap_or(false) {
                continue;
            }
            // Rᵢ ≤ max(R/2, R − cⱼ) ≤ −|r̈| when R̄ ≤ min(−2|r̈|, cⱼ − |r̈|).
            let need = (2.0 * accel).max(accel - capability_low);
            let (rx, ry) = (vx - qvx, vy - qvy);
            let h = (two_gain * (rx * rx + ry * ry).sqrt() + need) * inv_gain_sq;
            if d_sq >= (clearance + h) * (clearance + h) {
                continue;
            }
            if taken.len() <= k {
                taken.resize(k + 1, false);
            }
            taken[k] = true;
            let c = add(&neighbours.other(k, agent.position), constraints);
            violated |= x.is_some_and(|x| c.is_some_and(|c| c.a[0] * x[0] + c.a[1] * x[1] < c.b));
        }
        violated
    };
    scan(reach(clamped), None, taken, constraints);
    let meets = |x: [f64; 2], c: &Constraint| c.a[0] * x[0] + c.a[1] * x[1] >= c.b;
    if constraints.iter().all(|c| meets(clamped, c)) {
        return Decision { command: law, verdict: Verdict::Unchanged };
    }
    bounds.constraints(constraints);
    let weights = weights(agent.speed);
    loop {
        let Some(x) = minimiser(law, weights, constraints) else {
            let (sin, cos) = agent.heading;
            // e · n_θ: which side of the heading points away from the nearest.
            let side = nearest.map_or(0.0, |(_, e)| -e.x * sin + e.y * cos);
            let turn = best_turn_braking(constraints, bounds, side);
            return Decision { command: [turn, bounds.accel[0]], verdict: Verdict::Infeasible };
        };
        let x = bounds.clamp(x);
        // The neighbours passed over, tested again at the answer: one it
        // violates joins, and the QP is solved again.
        if !scan(reach(x), Some(x), taken, constraints) {
            return Decision { command: x, verdict: Verdict::Filtered };
        }
    }
}

/// Step 5's turn: braking as hard as the limits allow (u = u_lo), the ω
/// in the box that leaves the worst barrier least short, the most over ω
/// of minₖ (aₖ·(ω, u_lo) − bₖ), a concave piecewise-linear function whose
/// maximum is at an end of the box or where two of its lines cross. Ties
/// (a stopped agent, whose r̈ does not depend on ω) go to the end of the
/// box away from the nearest other (`side` > 0: to the left).
fn best_turn_braking(constraints: &[Constraint], bounds: &Bounds, side: f64) -> f64 {
    let [lo, hi] = bounds.turn;
    let (lo, hi) = (if lo.is_finite() { lo } else { -1e3 }, if hi.is_finite() { hi } else { 1e3 });
    let u = bounds.accel[0];
    let worst = |w: f64| constraints.iter().map(|c| c.a[0] * w + c.a[1] * u - c.b).fold(f64::INFINITY, f64::min);
    let preferred = if side > 0.0 { hi } else { lo };
    let (mut best, mut value) = (preferred, worst(preferred));
    let mut consider = |w: f64| {
        if (lo..=hi).contains(&w) {
            let v = worst(w);
            // Strictly better by more than rounding: ties keep the preferred end.
            if v > value + 1e-12 * (1.0 + value.abs()) {
                (best, value) = (w, v);
            }
        }
    };
    consider(if side > 0.0 { lo } else { hi });
    for (k, p) in constraints.iter().enumerate() {
        for q in &constraints[k + 1..] {
            let slope = p.a[0] - q.a[0];
            if slope.abs() > 1e-12 {
                consider(((q.a[1] - p.a[1]) * u - q.b + p.b) / slope);
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    const LIMITS: Limits = Limits { turn_rate_max: 3.0, accel_max: 3.0, speed_min: 0.0, speed_max: 3.0 };

    fn agent(x: f64, y: f64, heading: f64, speed: f64) -> Agent {
        Agent::rolling(Vec2::new(x, y), speed, heading.sin_cos())
    }

    /// No neighbours: every other is passed as fixed.
    struct Alone;

    impl Neighbours for Alone {
        fn len(&self) -> usize {
            0
        }
        fn entry(&self, _: usize) -> (f64, [f64; 5]) {
            unreachable!()
        }
        fn bounds(&self) -> (f64, f64, f64) {
            (0.0, 0.0, 0.0)
        }
        fn horizon(&self) -> f64 {
            f64::INFINITY
        }
        fn other(&self, _: usize, _: Vec2) -> Other {
            unreachable!()
        }
        fn clearance(&self) -> f64 {
            0.7
        }
    }

    /// Neighbours as a list, nearest first; each shares its barrier with
    /// the capability given. `.1` is the agent's velocity.
    struct Listed(Vec<Other>, Vec2);

    impl Neighbours for Listed {
        fn len(&self) -> usize {
            self.0.len()
        }
        fn entry(&self, k: usize) -> (f64, [f64; 5]) {
            let o = &self.0[k];
            // The partners' capabilities are drawn ≥ 0 below.
            (o.point.norm(), [o.point.x, o.point.y, o.velocity.x, o.velocity.y, 0.0])
        }
        fn bounds(&self) -> (f64, f64, f64) {
            (self.0.iter().map(|o| (o.velocity - self.1).norm()).fold(0.0, f64::max), 0.0, 0.0)
        }
        fn horizon(&self) -> f64 {
            f64::INFINITY
        }
        fn other(&self, k: usize, _: Vec2) -> Other {
            self.0[k]
        }
        fn clearance(&self) -> f64 {
            0.7
        }
    }

    /// Passing far neighbours over and testing them again at the answer
    /// gives the decision of taking every neighbour's constraint.
    #[test]
    fn passing_neighbours_over_changes_no_decision() {
        let mut rng = crate::rng::Rng::new(8);
        let (mut changed, mut passed) = (0, 0);
        for _ in 0..3000 {
            let speed = rng.uniform(0.0, 3.0);
            let a = agent(0.0, 0.0, rng.uniform(-3.2, 3.2), speed);
            let bounds = Bounds::new(&LIMITS, speed, 0.01);
            let mut others: Vec<Other> = (0..1 + rng.next_u64() % 8)
                .map(|_| {
                    let (r, bearing, heading) = (rng.uniform(0.5, 6.0), rng.uniform(-3.2, 3.2), rng.uniform(-3.2, 3.2));
                    Other {
                        point: r * Vec2::new(bearing.cos(), bearing.sin()),
                        velocity: rng.uniform(0.0, 3.0) * Vec2::new(heading.cos(), heading.sin()),
                        acceleration: Vec2::zeros(),
                        curved: true,
                        clearance: 0.7,
                        partner: Some(rng.uniform(0.0, 5.0)),
                    }
                })
                .collect();
            others.sort_by(|p, q| p.point.norm().total_cmp(&q.point.norm()));
            let law = [rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0)];
            let mut work = Workspace::default();
            let all = decide(law, &a, &Alone, others.iter().copied(), 2.0, &bounds, &mut work);
            let own = a.velocity;
            let lazy = decide(law, &a, &Listed(others.clone(), own), [], 2.0, &bounds, &mut work);
            passed += others.len() - work.taken.iter().filter(|&&t| t).count();
            assert_eq!(all.verdict, lazy.verdict);
            if all.verdict == Verdict::Filtered {
                changed += 1;
                let gap = (all.command[0] - lazy.command[0]).abs().max((all.command[1] - lazy.command[1]).abs());
                assert!(gap < 1e-9, "{all:?} against {lazy:?}");
            }
        }
        assert!(changed > 300 && passed > 1000, "{changed} filtered, {passed} neighbours passed over");
    }

    fn disc(x: f64, y: f64) -> Other {
        Other {
            point: Vec2::new(x, y),
            velocity: Vec2::zeros(),
            acceleration: Vec2::zeros(),
            curved: true,
            clearance: 0.7,
            partner: None,
        }
    }

    #[test]
    fn a_far_other_leaves_the_law_alone() {
        let a = agent(0.0, 0.0, 0.0, 1.0);
        let bounds = Bounds::new(&LIMITS, 1.0, 0.01);
        let d = decide([0.4, 1.0], &a, &Alone, [disc(10.0, 0.0)], 2.0, &bounds, &mut Workspace::default());
        assert_eq!(d, Decision { command: [0.4, 1.0], verdict: Verdict::Unchanged });
    }

    /// Closing on a disc ahead and a little to the left: the command moves
    /// along e (braking and turning right), to the constraint's boundary,
    /// and the change is the smallest in the norm: moving further along
    /// the boundary either way costs more.
    #[test]
    fn a_near_other_moves_the_command_to_the_boundary_along_e() {
        let a = agent(0.0, 0.0, 0.0, 2.0);
        let other = disc(2.5, 0.5);
        let bounds = Bounds::new(&LIMITS, 2.0, 0.01);
        let law = [0.0, 1.0];
        let d = decide(law, &a, &Alone, [other], 2.0, &bounds, &mut Workspace::default());
        assert_eq!(d.verdict, Verdict::Filtered);
        let (_, _, c) = constraint(&a, &other, 2.0).unwrap();
        let [w, u] = d.command;
        assert!((c.a[0] * w + c.a[1] * u - c.b).abs() < 1e-9, "on the boundary");
        assert!(w < 0.0 && u < law[1], "turns right and brakes: {w}, {u}");
        let cost = |x: [f64; 2]| {
            let k = weights(2.0);
            k[0] * (x[0] - law[0]).powi(2) + k[1] * (x[1] - law[1]).powi(2)
        };
        // Along the boundary: (ω, u) + t·(a₁, −a₀).
        for t in [-1e-3, 1e-3] {
            let moved = [w + t * c.a[1], u - t * c.a[0]];
            assert!(cost(moved) > cost(d.command));
        }
        // The change of r̈ is along e: (v·Δω, Δu) ∥ e in the heading's frame.
        let e = (a.position - other.point).normalize();
        let change = Vec2::new(u - law[1], 2.0 * (w - law[0]));
        assert!((change.normalize() - e).norm() < 1e-9, "{change:?} against {e:?}");
    }

    #[test]
    fn with_no_feasible_command_it_brakes_and_turns_away() {
        // Overlapping deep, closing fast, ahead on the left: no command can
        // meet the condition; turn right, brake fully.
        let a = agent(0.0, 0.0, 0.0, 3.0);
        let bounds = Bounds::new(&LIMITS, 3.0, 0.01);
        let d = decide([0.0, 0.0], &a, &Alone, [disc(0.6, 0.1)], 5.0, &bounds, &mut Workspace::default());
        assert_eq!(d, Decision { command: [-3.0, -3.0], verdict: Verdict::Infeasible });
        // Dead ahead: to the right.
        let d = decide([0.0, 0.0], &a, &Alone, [disc(0.6, 0.0)], 5.0, &bounds, &mut Workspace::default());
        assert_eq!(d.command[0], -3.0);
        let d = decide([0.0, 0.0], &a, &Alone, [disc(0.6, -0.1)], 5.0, &bounds, &mut Workspace::default());
        assert_eq!(d.command[0], 3.0);
    }

    /// Braking with no feasible command, the turn leaves the worst barrier
    /// least short: checked against a sweep of 20,001 turn rates over the
    /// box, on random sets of constraints.
    #[test]
    fn braking_the_turn_is_the_best_for_the_worst_barrier() {
        let mut rng = crate::rng::Rng::new(5);
        let bounds = Bounds::new(&LIMITS, 2.0, 0.01);
        let u = bounds.accel[0];
        for _ in 0..500 {
            let constraints: Vec<Constraint> = (0..1 + rng.next_u64() % 6)
                .map(|_| Constraint { a: [rng.uniform(-2.0, 2.0), rng.uniform(-1.0, 1.0)], b: rng.uniform(0.0, 8.0) })
                .collect();
            let worst =
                |w: f64| constraints.iter().map(|c| c.a[0] * w + c.a[1] * u - c.b).fold(f64::INFINITY, f64::min);
            let w = best_turn_braking(&constraints, &bounds, rng.uniform(-1.0, 1.0));
            assert!((bounds.turn[0]..=bounds.turn[1]).contains(&w));
            let swept = (0..=20_000)
                .map(|k| bounds.turn[0] + (bounds.turn[1] - bounds.turn[0]) * f64::from(k) / 20_000.0)
                .map(worst)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(worst(w) >= swept - 1e-9, "ω {w}: {} against the sweep's {swept}", worst(w));
        }
        // Squeezed ahead on both sides: straight on, not the preferred end.
        let both = [Constraint { a: [1.0, 0.5], b: 5.0 }, Constraint { a: [-1.0, 0.5], b: 5.0 }];
        assert!(best_turn_braking(&both, &bounds, 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_bounds_are_the_saturation_box() {
        let limits = Limits { turn_rate_max: 2.0, accel_max: 3.0, speed_min: 1.0, speed_max: 2.0 };
        // Near V_max: u ≤ (2 − 1.99)/0.01 = 1.
        let b = Bounds::new(&limits, 1.99, 0.01);
        assert!((b.accel[0] + 3.0).abs() < 1e-12 && (b.accel[1] - 1.0).abs() < 1e-9);
        // Far below V_min: the actuator wins, u = u_max only.
        assert_eq!(Bounds::new(&limits, 0.0, 0.01).accel, [3.0, 3.0]);
        // min of ω − u over the box: −2 − 1.
        assert!((b.min_of([1.0, -1.0]) + 3.0).abs() < 1e-9);
    }
}
