//! The closed-form two-variable solver against a general QP solver
//! (clarabel, an interior-point method) on thousands of random problems:
//! the same minimiser to 1e-9 (relative to the command's size), the same
//! active constraints, the same verdict on feasibility.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
use vigil::rng::Rng;
use vigil::safety::{Constraint, Solution, box_constraints, solve};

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

fn random_problem(rng: &mut Rng) -> ([f64; 2], [f64; 2], Vec<Constraint>) {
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

#[test]
fn the_closed_form_solver_agrees_with_clarabel() {
    let mut rng = Rng::new(15);
    let (mut feasible, mut infeasible, mut constrained, mut unsettled) = (0, 0, 0, 0);
    let mut worst: f64 = 0.0;
    for k in 0..4000 {
        let (x0, w, c) = random_problem(&mut rng);
        let Some(theirs) = reference(x0, w, &c) else {
            unsettled += 1;
            continue;
        };
        match (solve(x0, w, &c), theirs) {
            (Solution::Feasible { x, active }, Some(r)) => {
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
    assert!(constrained > 1000 && infeasible > 100 && feasible - constrained > 100 && unsettled < 40);
}
