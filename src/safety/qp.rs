//! The safety filter's per-agent problem, solved exactly: the command
//! nearest the law's in a weighted norm that meets every linear constraint.
//!
//! ```text
//! minimise   ½ (x − x₀)ᵀ W (x − x₀),   W = diag(w_ω, w_u) > 0,   x = (ω, u)
//! subject to aₖ · x ≥ bₖ  (k = 1 … m)
//! ```
//!
//! With y = W^½ x the problem is the Euclidean projection of y₀ = W^½ x₀
//! onto a convex polygon (the intersection of the half-planes). In the plane
//! that projection is y₀ itself when y₀ is feasible; otherwise it lies on
//! the boundary: either the projection of y₀ onto one constraint's line (if
//! that point is feasible), or a vertex where two lines meet. The nearest
//! feasible candidate among those m + m(m−1)/2 points is the exact minimiser
//! (the polygon's boundary is made of those edges and vertices); none means
//! the constraints cannot all be met. Only lines that x₀ violates (v of
//! them) can be active alone, and every vertex optimum has one among its
//! two ([`minimiser`]): O(v·m²) with m the constraints, v usually 1.

/// One constraint a · x ≥ b on x = (ω, u).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    pub a: [f64; 2],
    pub b: f64,
}

/// What the problem's solution is.
#[derive(Debug, Clone, PartialEq)]
pub enum Solution {
    /// The nearest command that meets every constraint, and which of them
    /// hold with equality (indices, ascending).
    Feasible { x: [f64; 2], active: Vec<usize> },
    /// No command meets every constraint.
    Infeasible,
}

/// A constraint with its slack below this (scaled by its size) counts as met.
pub const FEASIBILITY_TOL: f64 = 1e-12;
/// A constraint within this of equality at the solution counts as active.
pub const ACTIVE_TOL: f64 = 1e-9;

/// Solves the problem above (see the module docs).
#[must_use]
pub fn solve(x0: [f64; 2], weights: [f64; 2], constraints: &[Constraint]) -> Solution {
    match minimiser(x0, weights, constraints) {
        None => Solution::Infeasible,
        Some(x) => {
            let active = constraints
                .iter()
                .enumerate()
                .filter(|(_, c)| {
                    let scale = 1.0 + c.b.abs() + (c.a[0] * x[0]).abs() + (c.a[1] * x[1]).abs();
                    (c.a[0] * x[0] + c.a[1] * x[1] - c.b).abs() <= ACTIVE_TOL * scale
                })
                .map(|(k, _)| k)
                .collect();
            Solution::Feasible { x, active }
        }
    }
}

/// The minimiser alone (None: infeasible), without allocating.
///
/// Only constraints that x₀ violates can be active alone at the optimum,
/// and every vertex optimum has at least one of them among its two (the
/// KKT conditions: if x₀ met both, moving from x₀ to the vertex could not
/// shorten the distance), so the candidates are the feet on the violated
/// lines and the vertices they make with every other line. A violated
/// line's foot is the nearest point of its half-plane, a lower bound on the
/// optimum: the first foot that is feasible is the answer.
#[must_use]
pub fn minimiser(x0: [f64; 2], weights: [f64; 2], constraints: &[Constraint]) -> Option<[f64; 2]> {
    let root = [weights[0].sqrt(), weights[1].sqrt()];
    // In y = W^½ x: a·x ≥ b becomes (a / W^½)·y ≥ b.
    let line = |c: &Constraint| ([c.a[0] / root[0], c.a[1] / root[1]], c.b);
    let y0 = [x0[0] * root[0], x0[1] * root[1]];
    let slack = |(a, b): ([f64; 2], f64), y: [f64; 2]| {
        let scale = 1.0 + b.abs() + (a[0] * y[0]).abs() + (a[1] * y[1]).abs();
        (a[0] * y[0] + a[1] * y[1] - b, FEASIBILITY_TOL * scale)
    };
    let feasible = |y: [f64; 2]| {
        constraints.iter().all(|c| {
            let (s, tol) = slack(line(c), y);
            s >= -tol
        })
    };
    let violated = |c: &Constraint| {
        let (s, tol) = slack(line(c), y0);
        s < -tol
    };
    if !constraints.iter().any(violated) {
        return Some(x0);
    }
    let back = |y: [f64; 2]| [y[0] / root[0], y[1] / root[1]];
    let distance = |y: [f64; 2]| (y[0] - y0[0]).powi(2) + (y[1] - y0[1]).powi(2);
    for c in constraints.iter().filter(|c| violated(c)) {
        let (a, b) = line(c);
        let norm = a[0] * a[0] + a[1] * a[1];
        if norm > 0.0 {
            // The foot of y₀ on the line a·y = b.
            let t = (b - (a[0] * y0[0] + a[1] * y0[1])) / norm;
            let foot = [y0[0] + t * a[0], y0[1] + t * a[1]];
            if foot[0].is_finite() && foot[1].is_finite() && feasible(foot) {
                return Some(back(foot));
            }
        }
    }
    let mut best: Option<[f64; 2]> = None;
    for (i, ci) in constraints.iter().enumerate() {
        if !violated(ci) {
            continue;
        }
        let (a, b) = line(ci);
        for (j, cj) in constraints.iter().enumerate() {
            // A pair of violated lines once, from its lower index.
            if j == i || (j < i && violated(cj)) {
                continue;
            }
            let (c, d) = line(cj);
            let det = a[0] * c[1] - a[1] * c[0];
            let scale = (a[0].hypot(a[1])) * (c[0].hypot(c[1]));
            if det.abs() > 1e-14 * scale {
                let y = [(b * c[1] - d * a[1]) / det, (a[0] * d - c[0] * b) / det];
                if y[0].is_finite() && y[1].is_finite() && best.is_none_or(|b| distance(y) < distance(b)) && feasible(y)
                {
                    best = Some(y);
                }
            }
        }
    }
    best.map(back)
}

/// The box lo ≤ x ≤ hi as four constraints (bounds that are not finite are left out).
#[must_use]
pub fn box_constraints(lo: [f64; 2], hi: [f64; 2]) -> Vec<Constraint> {
    let mut out = Vec::with_capacity(4);
    for k in 0..2 {
        let mut a = [0.0; 2];
        a[k] = 1.0;
        if lo[k].is_finite() {
            out.push(Constraint { a, b: lo[k] });
        }
        a[k] = -1.0;
        if hi[k].is_finite() {
            out.push(Constraint { a, b: -hi[k] });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_feasible_command_is_kept_and_one_constraint_projects() {
        let c = [Constraint { a: [1.0, 0.0], b: -1.0 }];
        assert_eq!(solve([0.5, 2.0], [1.0, 1.0], &c), Solution::Feasible { x: [0.5, 2.0], active: vec![] });
        // u ≤ 1 (−u ≥ −1) from u = 3: u moves to 1, ω stays.
        let c = [Constraint { a: [0.0, -1.0], b: -1.0 }];
        assert_eq!(solve([0.5, 3.0], [1.0, 4.0], &c), Solution::Feasible { x: [0.5, 1.0], active: vec![0] });
        // ω + u ≥ 2 from (0, 0), weights (1, 4): the weighted projection
        // moves ω four times as far as u: (1.6, 0.4).
        let c = [Constraint { a: [1.0, 1.0], b: 2.0 }];
        let Solution::Feasible { x, active } = solve([0.0, 0.0], [1.0, 4.0], &c) else { panic!() };
        assert!((x[0] - 1.6).abs() < 1e-12 && (x[1] - 0.4).abs() < 1e-12 && active == vec![0]);
        // ω ≥ 1 and ω ≤ −1: none.
        let c = [Constraint { a: [1.0, 0.0], b: 1.0 }, Constraint { a: [-1.0, 0.0], b: 1.0 }];
        assert_eq!(solve([0.0, 0.0], [1.0, 1.0], &c), Solution::Infeasible);
        assert_eq!(box_constraints([-1.0, f64::NEG_INFINITY], [1.0, 2.0]).len(), 3);
    }
}
