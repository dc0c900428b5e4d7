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
//! 2. Each other's constraint; one that every command within the limits
//!    meets is dropped (it cannot change the answer).
//! 3. If the clamped command meets the rest, it stands: [`Verdict::Unchanged`].
//! 4. Otherwise the exact QP ([`qp::solve`](super::qp::solve)) over the
//!    constraints and the limits' box: [`Verdict::Filtered`].
//! 5. Nothing feasible: brake as hard as the limits allow (u at its lower
//!    bound) and turn at ω_max away from the nearest other (to the right
//!    when it is dead ahead or behind): [`Verdict::Infeasible`].

use super::barrier::{Agent, Other, constraint, shared};
use super::qp::{Constraint, Solution, solve};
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
}

impl Bounds {
    /// What [`Limits::saturate`] allows an agent at `speed` (m/s) holding
    /// its command for `dt` (s): the same clamps, as a box.
    #[must_use]
    pub fn new(limits: &Limits, speed: f64, dt: f64) -> Self {
        let u = limits.accel_max;
        let lo = ((limits.speed_min - speed) / dt).clamp(-u, u);
        let hi = ((limits.speed_max - speed) / dt).clamp(-u, u);
        Self { turn_rate_max: limits.turn_rate_max, accel: [lo, hi.max(lo)] }
    }

    fn clamp(&self, x: [f64; 2]) -> [f64; 2] {
        [x[0].clamp(-self.turn_rate_max, self.turn_rate_max), x[1].clamp(self.accel[0], self.accel[1])]
    }

    /// The most a·x over the box.
    #[must_use]
    pub fn max_of(&self, a: [f64; 2]) -> f64 {
        -self.min_of([-a[0], -a[1]])
    }

    /// The least a·x over the box.
    #[must_use]
    pub fn min_of(&self, a: [f64; 2]) -> f64 {
        let w = self.turn_rate_max;
        let turn = if w.is_finite() {
            -a[0].abs() * w
        } else if a[0] == 0.0 {
            0.0
        } else {
            f64::NEG_INFINITY
        };
        let [lo, hi] = self.accel;
        let accel = if a[1] >= 0.0 { a[1] * lo } else { a[1] * hi };
        turn + if accel.is_nan() { 0.0 } else { accel }
    }

    fn constraints(&self, out: &mut Vec<Constraint>) {
        let w = self.turn_rate_max;
        if w.is_finite() {
            out.push(Constraint { a: [1.0, 0.0], b: -w });
            out.push(Constraint { a: [-1.0, 0.0], b: -w });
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
    /// A deadlock was detected at this step (see [`deadlock`](super::deadlock)):
    /// a detour starts. The command was changed.
    Deadlock,
}

impl Verdict {
    /// 0, 1, 2 or 3, as trajectory.csv's `filtered` column writes it.
    #[must_use]
    pub fn code(self) -> u8 {
        match self {
            Verdict::Unchanged => 0,
            Verdict::Filtered => 1,
            Verdict::Infeasible => 2,
            Verdict::Deadlock => 3,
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

/// Filters the law's command `law` = (ω, u) for `agent` against `others`
/// (see the module docs for the steps).
pub fn decide(
    law: [f64; 2],
    agent: &Agent,
    others: impl IntoIterator<Item = Other>,
    gain: f64,
    bounds: &Bounds,
    work: &mut Workspace,
) -> Decision {
    let clamped = bounds.clamp(law);
    let constraints = &mut work.constraints;
    constraints.clear();
    let mut violated = false;
    // The nearest other, for the fallback: (h, the unit vector from it).
    let mut nearest: Option<(f64, [f64; 2])> = None;
    for other in others {
        let Some((h, _, c)) = constraint(agent, &other, gain) else { continue };
        let c = match other.partner {
            Some(partner) => shared(c, bounds.max_of(c.a), partner),
            None => c,
        };
        if nearest.is_none_or(|(best, _)| h < best) {
            let d = agent.position - other.point;
            let rho = d.norm();
            nearest = Some((h, [d.x / rho, d.y / rho]));
        }
        if bounds.min_of(c.a) >= c.b {
            continue;
        }
        violated |= c.a[0] * clamped[0] + c.a[1] * clamped[1] < c.b;
        constraints.push(c);
    }
    if !violated {
        return Decision { command: law, verdict: Verdict::Unchanged };
    }
    bounds.constraints(constraints);
    match solve(law, weights(agent.speed), constraints) {
        Solution::Feasible { x, .. } => Decision { command: bounds.clamp(x), verdict: Verdict::Filtered },
        Solution::Infeasible => {
            let (sin, cos) = agent.heading;
            // e · n_θ: which side of the heading points away from the nearest.
            let side = nearest.map_or(0.0, |(_, e)| -e[0] * sin + e[1] * cos);
            let w = if bounds.turn_rate_max.is_finite() { bounds.turn_rate_max } else { 0.0 };
            let turn = if side > 0.0 { w } else { -w };
            Decision { command: [turn, bounds.accel[0]], verdict: Verdict::Infeasible }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    const LIMITS: Limits = Limits { turn_rate_max: 3.0, accel_max: 3.0, speed_min: 0.0, speed_max: 3.0 };

    fn agent(x: f64, y: f64, heading: f64, speed: f64) -> Agent {
        Agent { position: Vec2::new(x, y), speed, heading: heading.sin_cos() }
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
        let d = decide([0.4, 1.0], &a, [disc(10.0, 0.0)], 2.0, &bounds, &mut Workspace::default());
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
        let d = decide(law, &a, [other], 2.0, &bounds, &mut Workspace::default());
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
        let d = decide([0.0, 0.0], &a, [disc(0.6, 0.1)], 5.0, &bounds, &mut Workspace::default());
        assert_eq!(d, Decision { command: [-3.0, -3.0], verdict: Verdict::Infeasible });
        // Dead ahead: to the right.
        let d = decide([0.0, 0.0], &a, [disc(0.6, 0.0)], 5.0, &bounds, &mut Workspace::default());
        assert_eq!(d.command[0], -3.0);
        let d = decide([0.0, 0.0], &a, [disc(0.6, -0.1)], 5.0, &bounds, &mut Workspace::default());
        assert_eq!(d.command[0], 3.0);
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
