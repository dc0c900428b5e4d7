//! The closed-form two-variable solver against a general QP solver
//! (clarabel, an interior-point method) on 12,000 random problems, a third
//! of them the filter's own (barriers from random neighbours, the limits'
//! box, the norm's weights): the same minimiser to 1e-9 (relative to the
//! command's size) as clarabel's answer polished on its active set, within
//! 1e-7 of its raw answer, the same active constraints, the same verdict on
//! feasibility.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
use vigil::formation::Limits;
use vigil::geometry::Vec2;
use vigil::rng::Rng;
use vigil::safety::{
    Agent, Bounds, Constraint, Other, Solution, box_constraints, capability, constraint, filter, shared, solve,
};

/// clarabel's answer: Some(Some(x)) when solved, Some(None) when primal
/// infeasible, None when it did not settle at this tolerance.
fn reference(x0: [f64; 2], w: [f64; 2], constraints: &[Constraint]) -> Option<Option<[f64; 2]>> {
    let m = constraints.len();
    let p = CscMatrix::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![w[0], w[1]]);
    let q = vec![-w[0] * x0[0], -w[1] * x0[1]];
    // a·x ≥ b as −a·x + s = −b, s ≥ 0.
    let mut nz = Vec::with_capacity(2 * m);
    for col in 0..2 {
        nz.extend(constraints.iter().map(|c| -c.a[col]));
    }
    let rows: Vec<usize> = (0..2).flat_map(|_| 0..m).collect();
    let a = CscMatrix::new(m, 2, vec![0, m, 2 * m], rows, nz);
    let b: Vec<f64> = constraints.iter().map(|c| -c.b).collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-13)
        .tol_gap_rel(1e-13)
        .tol_feas(1e-13)
        .max_iter(200)
        .build()
        .unwrap();
    let cones = [NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved => Some(Some([solver.solution.x[0], solver.solution.x[1]])),
        SolverStatus::PrimalInfeasible => Some(None),
        _ => None,
    }
}

/// Every third problem is the filter's own: an agent's barriers against
/// random neighbours (shared) and an obstacle, its limits' box, the norm's
/// weights at its speed; the rest are arbitrary half-planes in a box.
/// clarabel's answer polished, as OSQP polishes its own: the constraints it
/// leaves within 1e-7 of equality are taken as the active set, and the
/// minimiser with exactly those at equality is solved from the KKT
/// conditions (x₀ itself, a weighted projection on one line, or the
/// vertex of two). An interior-point answer stops a few 1e-9 inside its
/// bounds; the polished one is exact when the active set is right.
fn polished(x0: [f64; 2], w: [f64; 2], constraints: &[Constraint], raw: [f64; 2]) -> [f64; 2] {
    let active: Vec<&Constraint> = constraints
        .iter()
        .filter(|q| {
            let scale = 1.0 + q.b.abs() + (q.a[0] * raw[0]).abs() + (q.a[1] * raw[1]).abs();
            (q.a[0] * raw[0] + q.a[1] * raw[1] - q.b).abs() <= 1e-7 * scale
        })
        .collect();
    match active.as_slice() {
        [] => x0,
        [q] => {
            // x = x₀ + λ W⁻¹ a with a·x = b.
            let wa = [q.a[0] / w[0], q.a[1] / w[1]];
            let lambda = (q.b - q.a[0] * x0[0] - q.a[1] * x0[1]) / (q.a[0] * wa[0] + q.a[1] * wa[1]);
            [x0[0] + lambda * wa[0], x0[1] + lambda * wa[1]]
        }
        [p, q, ..] => {
            let det = p.a[0] * q.a[1] - p.a[1] * q.a[0];
            if det.abs() < 1e-12 {
                return raw;
            }
            [(p.b * q.a[1] - q.b * p.a[1]) / det, (p.a[0] * q.b - q.a[0] * p.b) / det]
        }
    }
}

fn random_problem(rng: &mut Rng) -> ([f64; 2], [f64; 2], Vec<Constraint>) {
    if rng.next_u64().is_multiple_of(3) {
        return filter_problem(rng);
    }
    let x0 = [rng.uniform(-4.0, 4.0), rng.uniform(-6.0, 6.0)];
    let w = [rng.uniform(0.1, 10.0), rng.uniform(0.1, 10.0)];
    let mut c = box_constraints([-3.0, -5.0], [3.0, 5.0]);
    for _ in 0..(rng.next_u64() % 7) {
        let angle = rng.uniform(-3.2, 3.2);
        let scale = rng.uniform(0.2, 20.0);
        c.push(Constraint { a: [scale * angle.cos(), scale * angle.sin()], b: scale * rng.uniform(-4.0, 3.0) });
    }
    (x0, w, c)
}

fn filter_problem(rng: &mut Rng) -> ([f64; 2], [f64; 2], Vec<Constraint>) {
    let limits = Limits { turn_rate_max: 3.0, accel_max: 3.0, speed_min: 0.0, speed_max: 3.0 };
    let speed = rng.uniform(0.0, 3.0);
    let heading = rng.uniform(-3.2, 3.2);
    let agent = Agent::rolling(Vec2::zeros(), speed, heading.sin_cos());
    let bounds = Bounds::new(&limits, speed, 0.01);
    let mut c = box_constraints([-bounds.turn_rate_max, bounds.accel[0]], [bounds.turn_rate_max, bounds.accel[1]]);
    for _ in 0..1 + rng.next_u64() % 4 {
        let bearing = rng.uniform(-3.2, 3.2);
        let point = rng.uniform(0.6, 2.5) * Vec2::new(bearing.cos(), bearing.sin());
        let other_heading = rng.uniform(-3.2, 3.2);
        let other_speed = rng.uniform(0.0, 3.0);
        let partner = rng.next_u64().is_multiple_of(2);
        let other = Other {
            point,
            velocity: other_speed * Vec2::new(other_heading.cos(), other_heading.sin()),
            acceleration: Vec2::zeros(),
            curved: true,
            clearance: 0.7,
            partner: partner.then(|| {
                let away = point.normalize();
                capability(other_speed, other_heading.sin_cos(), away, &Bounds::new(&limits, other_speed, 0.01))
            }),
        };
        if let Some((_, _, k)) = constraint(&agent, &other, 2.0) {
            c.push(match other.partner {
                Some(p) => shared(k, bounds.max_of(k.a), p),
                None => k,
            });
        }
    }
    let x0 = [rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0)];
    (x0, filter::weights(speed), c)
}

#[test]
fn the_closed_form_solver_agrees_with_clarabel() {
    let mut rng = Rng::new(15);
    let (mut feasible, mut infeasible, mut constrained, mut unsettled) = (0, 0, 0, 0);
    let mut worst: f64 = 0.0;
    for k in 0..12_000 {
        let (x0, w, c) = random_problem(&mut rng);
        let Some(theirs) = reference(x0, w, &c) else {
            unsettled += 1;
            continue;
        };
        match (solve(x0, w, &c), theirs) {
            (Solution::Feasible { x, active }, Some(raw)) => {
                let r = polished(x0, w, &c, raw);
                let raw_err =
                    ((x[0] - raw[0]).abs() / (1.0 + raw[0].abs())).max((x[1] - raw[1]).abs() / (1.0 + raw[1].abs()));
                assert!(raw_err < 1e-7, "problem {k}: ours {x:?}, clarabel unpolished {raw:?}");
                // To 1e-9 of the command's size: an interior-point answer
                // sits a few 1e-9 inside a constraint it almost touches.
                let err = ((x[0] - r[0]).abs() / (1.0 + r[0].abs())).max((x[1] - r[1]).abs() / (1.0 + r[1].abs()));
                worst = worst.max(err);
                assert!(err < 1e-9, "problem {k}: ours {x:?}, clarabel {r:?} (x0 {x0:?}, w {w:?}, {c:?})");
                // The same active set, read off the reference solution.
                let theirs: Vec<usize> = c
                    .iter()
                    .enumerate()
                    .filter(|(_, q)| {
                        let scale = 1.0 + q.b.abs() + (q.a[0] * r[0]).abs() + (q.a[1] * r[1]).abs();
                        (q.a[0] * r[0] + q.a[1] * r[1] - q.b).abs() <= 1e-8 * scale
                    })
                    .map(|(i, _)| i)
                    .collect();
                assert_eq!(active, theirs, "problem {k}: active constraints differ");
                feasible += 1;
                constrained += usize::from(!active.is_empty());
            }
            (Solution::Infeasible, None) => infeasible += 1,
            (ours, theirs) => panic!("problem {k}: ours {ours:?}, clarabel {theirs:?} ({c:?})"),
        }
    }
    println!(
        "{feasible} feasible ({constrained} with active constraints), {infeasible} infeasible, {unsettled} where \
         clarabel did not settle at 1e-13; worst gap {worst:.1e}"
    );
    assert!(constrained > 3000 && infeasible > 300 && feasible - constrained > 300 && unsettled < 120);
}
