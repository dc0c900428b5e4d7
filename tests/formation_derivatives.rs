//! Every derivative the law uses, checked against central finite
//! differences of the quantity it differentiates, along the exact model.

mod common;

use common::{exact_unicycle, random_leaders};
use vigil::formation::{AgentState, Law, LawCase, Slot, error_terms, formation_error};
use vigil::geometry::{unit, wrap_angle};
use vigil::rng::Rng;

const STATES: usize = 2000;
/// Step of the fourth-order central difference
/// f' ≈ [8(f(h) − f(−h)) − (f(2h) − f(−2h))]/(12h), truncation O(h⁴).
const H: f64 = 1e-3;

fn central(f: impl Fn(f64) -> f64) -> f64 {
    (8.0 * (f(H) - f(-H)) - (f(2.0 * H) - f(-2.0 * H))) / (12.0 * H)
}

struct Case {
    leaders: vigil::formation::Leaders,
    t: f64,
    agent: AgentState,
    slot: Slot,
}

fn random_case(rng: &mut Rng) -> Case {
    let leaders = random_leaders(rng);
    let t = rng.uniform(0.0, 100.0);
    let vl1 = leaders.at(t).first.position;
    let rel = rng.uniform(0.5, 10.0) * unit(rng.uniform(-3.2, 3.2));
    let agent = AgentState::new(vl1.x + rel.x, vl1.y + rel.y, rng.uniform(-3.2, 3.2), rng.uniform(-2.0, 3.0));
    let slot = Slot::new(rng.uniform(1.0, 8.0), rng.uniform(-3.2, 3.2));
    Case { leaders, t, agent, slot }
}

/// (ė_l, ė_θ) at t + τ after driving with (ω, u) from the case's state.
fn rates_after(case: &Case, turn_rate: f64, accel: f64, tau: f64) -> (f64, f64) {
    let z = exact_unicycle(case.agent, turn_rate, accel, tau);
    let e = formation_error(&case.slot, &z, &case.leaders.at(case.t + tau)).unwrap();
    (e.distance_sq_rate, e.angle_rate)
}

/// Central difference of (ė_l, ė_θ) along the exact model under (ω, u).
fn second_derivatives(case: &Case, turn_rate: f64, accel: f64) -> (f64, f64) {
    (
        central(|tau| rates_after(case, turn_rate, accel, tau).0),
        central(|tau| rates_after(case, turn_rate, accel, tau).1),
    )
}

/// Relative error below 1e-6 where the term is not near zero (|term| above
/// 1e-3 of the equation's scale); an absolute bound of 1e-9·scale otherwise.
fn assert_term(name: &str, exact: f64, differenced: f64, scale: f64, worst: &mut f64) {
    let err = (exact - differenced).abs();
    if exact.abs() > 1e-3 * scale {
        let rel = err / exact.abs();
        *worst = worst.max(rel);
        assert!(rel < 1e-6, "{name}: exact {exact}, differenced {differenced}, relative error {rel}");
    } else {
        assert!(err < 1e-9 * scale.max(1.0), "{name}: exact {exact} near zero, differenced {differenced}");
    }
}

#[test]
fn error_rates_match_finite_differences_of_the_errors() {
    let mut rng = Rng::new(11);
    let mut worst: f64 = 0.0;
    for _ in 0..STATES {
        let case = random_case(&mut rng);
        let (w, u) = (rng.uniform(-2.0, 2.0), rng.uniform(-3.0, 3.0));
        let at = |tau: f64| {
            let z = exact_unicycle(case.agent, w, u, tau);
            formation_error(&case.slot, &z, &case.leaders.at(case.t + tau)).unwrap()
        };
        let now = at(0.0);
        let d_l = central(|tau| at(tau).distance_sq);
        // Unwrap e_θ about its value now before differencing.
        let d_th = central(|tau| wrap_angle(at(tau).angle - now.angle));
        let scale = now.distance_sq_rate.abs() + 1.0;
        assert_term("ė_l", now.distance_sq_rate, d_l, scale, &mut worst);
        assert_term("ė_θ", now.angle_rate, d_th, now.angle_rate.abs() + 1e-2, &mut worst);
        // |r̃| − d agrees with e_l = R − d².
        let d = case.slot.distance;
        assert!(((now.distance + d).powi(2) - d * d - now.distance_sq).abs() < 1e-9 * (1.0 + now.distance_sq.abs()));
    }
    println!("worst relative error of ė: {worst:.2e}");
}

#[test]
fn eq4_terms_match_finite_differences_of_the_rates() {
    let mut rng = Rng::new(12);
    let (mut worst_l, mut worst_th): (f64, f64) = (0.0, 0.0);
    for _ in 0..STATES {
        let case = random_case(&mut rng);
        let terms = error_terms(&case.agent, &case.leaders.at(case.t)).unwrap();
        let drift = second_derivatives(&case, 0.0, 0.0);
        let with_u = second_derivatives(&case, 0.0, 1.0);
        let with_w = second_derivatives(&case, 1.0, 0.0);
        let scale_l = terms.a.abs() + terms.b.abs() + terms.c.abs();
        let scale_th = terms.aa.abs() + terms.bb.abs() + terms.cc.abs();
        assert_term("A", terms.a, drift.0, scale_l, &mut worst_l);
        assert_term("B", terms.b, with_u.0 - drift.0, scale_l, &mut worst_l);
        assert_term("C", terms.c, with_w.0 - drift.0, scale_l, &mut worst_l);
        assert_term("AA", terms.aa, drift.1, scale_th, &mut worst_th);
        assert_term("BB", terms.bb, with_u.1 - drift.1, scale_th, &mut worst_th);
        assert_term("CC", terms.cc, with_w.1 - drift.1, scale_th, &mut worst_th);
        // The whole of eq. (4) at random controls.
        let (w, u) = (rng.uniform(-2.0, 2.0), rng.uniform(-3.0, 3.0));
        let both = second_derivatives(&case, w, u);
        let (e_l, e_th) = (terms.a + terms.b * u + terms.c * w, terms.aa + terms.bb * u + terms.cc * w);
        assert_term("ë_l", e_l, both.0, scale_l * 3.0, &mut worst_l);
        assert_term("ë_θ", e_th, both.1, scale_th * 3.0, &mut worst_th);
    }
    println!("worst relative error: distance terms {worst_l:.2e}, angle terms {worst_th:.2e}");
}

#[test]
fn the_printed_bb_is_a_typo() {
    // Eq. (4) prints BB = (x̃ cos θ − ỹ sin θ)/R; finite differences reject it.
    let mut rng = Rng::new(13);
    let mut rejected = 0;
    for _ in 0..200 {
        let case = random_case(&mut rng);
        let vl1 = case.leaders.at(case.t).first.position;
        let rel = case.agent.position() - vl1;
        let (s, c) = case.agent.heading.sin_cos();
        let printed = (rel.x * c - rel.y * s) / rel.norm_squared();
        let differenced = second_derivatives(&case, 0.0, 1.0).1 - second_derivatives(&case, 0.0, 0.0).1;
        if (printed - differenced).abs() > 1e-3 * differenced.abs().max(1e-3) {
            rejected += 1;
        }
    }
    assert!(rejected > 190, "printed BB agreed at {} of 200 states", 200 - rejected);
}

#[test]
fn eq5_determinant_is_minus_two_v_and_the_law_solves_eq5() {
    let mut rng = Rng::new(14);
    let law = Law::default();
    for _ in 0..STATES {
        let case = random_case(&mut rng);
        let leaders = case.leaders.at(case.t);
        let t = error_terms(&case.agent, &leaders).unwrap();
        let det = t.c * t.bb - t.b * t.cc;
        assert!((det + 2.0 * case.agent.speed).abs() < 1e-9 * (1.0 + t.c.abs() * t.bb.abs()), "det {det}");
        let command = law.command(&case.slot, &case.agent, &leaders);
        if command.case != LawCase::Regular {
            continue;
        }
        let e = formation_error(&case.slot, &case.agent, &leaders).unwrap();
        let g = law.gains;
        let f = -g.lambda_distance * e.distance_sq_rate
            - g.gamma_distance * (e.distance_sq_rate + g.lambda_distance * e.distance_sq)
            - t.a;
        let gg = -g.lambda_angle * e.angle_rate - g.gamma_angle * (e.angle_rate + g.lambda_angle * e.angle) - t.aa;
        let (w, u) = (command.turn_rate, command.accel);
        let r1 = t.c * w + t.b * u - f;
        let r2 = t.cc * w + t.bb * u - gg;
        assert!(r1.abs() < 1e-9 * (1.0 + f.abs() + t.c.abs() * w.abs()), "first row residual {r1}");
        assert!(r2.abs() < 1e-9 * (1.0 + gg.abs() + t.cc.abs() * w.abs()), "second row residual {r2}");
    }
}

#[test]
fn angle_error_is_undefined_only_on_vl1_and_the_law_still_answers_there() {
    let mut rng = Rng::new(15);
    let law = Law::default();
    for _ in 0..100 {
        let case = random_case(&mut rng);
        let leaders = case.leaders.at(case.t);
        let on_vl1 = AgentState { x: leaders.first.position.x, y: leaders.first.position.y, ..case.agent };
        assert!(formation_error(&case.slot, &on_vl1, &leaders).is_err());
        let c = law.command(&case.slot, &on_vl1, &leaders);
        assert_eq!(c.case, LawCase::NearLeader);
        assert!(c.turn_rate.is_finite() && c.accel.is_finite());
        // At rest, the law drives forwards.
        let at_rest = AgentState { speed: 0.0, ..case.agent };
        let c = law.command(&case.slot, &at_rest, &leaders);
        assert!(c.turn_rate.is_finite() && c.accel > 0.0, "{c:?}");
    }
}

/// Leaders whose frame is not rigid: VL2 on a path of its own, so the
/// frame angle's second derivative φ̈_B (the last term of AA) is not zero.
fn free_leaders(rng: &mut Rng) -> impl Fn(f64) -> vigil::formation::LeaderState + use<> {
    use vigil::formation::{LeaderState, Path};
    use vigil::geometry::Vec2;
    let first = Path::Circle {
        center: Vec2::new(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)),
        radius: rng.uniform(3.0, 10.0),
        speed: rng.uniform(-2.0, 2.0),
        phase: rng.uniform(-3.0, 3.0),
    };
    let second = Path::Line {
        start: Vec2::new(rng.uniform(10.0, 20.0), rng.uniform(-5.0, 5.0)),
        velocity: Vec2::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)),
    };
    move |t| LeaderState::from_points(first.at(t), second.at(t)).unwrap()
}

#[test]
fn a_non_rigid_frame_is_differentiated_and_enters_aa() {
    let mut rng = Rng::new(16);
    let mut largest_frame_accel: f64 = 0.0;
    for _ in 0..STATES {
        let leaders = free_leaders(&mut rng);
        let t = rng.uniform(0.0, 10.0);
        let now = leaders(t);
        let rate = central(|tau| wrap_angle(leaders(t + tau).frame_angle() - now.frame_angle()));
        let accel = central(|tau| leaders(t + tau).frame_rate());
        let mut worst = 0.0;
        assert_term("φ̇_B", now.frame_rate(), rate, now.frame_rate().abs() + 1e-3, &mut worst);
        assert_term("φ̈_B", now.frame_accel(), accel, now.frame_accel().abs() + 1e-3, &mut worst);
        largest_frame_accel = largest_frame_accel.max(now.frame_accel().abs());
        // AA with this frame, against the difference of ė_θ along the motion.
        let rel = rng.uniform(1.0, 8.0) * unit(rng.uniform(-3.2, 3.2));
        let vl1 = now.first.position;
        let agent = AgentState::new(vl1.x + rel.x, vl1.y + rel.y, rng.uniform(-3.2, 3.2), rng.uniform(0.5, 2.5));
        let slot = Slot::new(4.0, 0.3);
        let terms = error_terms(&agent, &now).unwrap();
        let drift = central(|tau| {
            let z = exact_unicycle(agent, 0.0, 0.0, tau);
            formation_error(&slot, &z, &leaders(t + tau)).unwrap().angle_rate
        });
        assert_term("AA (free frame)", terms.aa, drift, terms.aa.abs() + terms.bb.abs() + terms.cc.abs(), &mut worst);
    }
    assert!(largest_frame_accel > 1e-2, "the frames tried were all but rigid");
}

#[test]
fn below_the_speed_floor_the_law_turns_with_the_floor_and_drives_forwards() {
    let mut rng = Rng::new(17);
    let law = Law::default();
    let g = law.gains;
    let mut seen = 0;
    for _ in 0..STATES {
        let case = random_case(&mut rng);
        let leaders = case.leaders.at(case.t);
        let agent = AgentState { speed: rng.uniform(-0.5, 0.99 * law.speed_floor), ..case.agent };
        let command = law.command(&case.slot, &agent, &leaders);
        if command.case != LawCase::LowSpeed {
            continue;
        }
        seen += 1;
        // a* = F/(2R)·r̃ + G·perp(r̃), rebuilt here from eqs. (3)–(5).
        let e = formation_error(&case.slot, &agent, &leaders).unwrap();
        let t = error_terms(&agent, &leaders).unwrap();
        let f = -g.lambda_distance * e.distance_sq_rate
            - g.gamma_distance * (e.distance_sq_rate + g.lambda_distance * e.distance_sq)
            - t.a;
        let gg = -g.lambda_angle * e.angle_rate - g.gamma_angle * (e.angle_rate + g.lambda_angle * e.angle) - t.aa;
        let rel = agent.position() - leaders.first.position;
        let wanted = f / (2.0 * rel.norm_squared()) * rel + gg * vigil::geometry::perp(rel);
        let (h, n) = (unit(agent.heading), unit(agent.heading + std::f64::consts::FRAC_PI_2));
        let turn_rate = wanted.dot(&n) / law.speed_floor;
        let accel = wanted.dot(&h).max(law.speed_recovery * (law.speed_floor - agent.speed));
        assert!(
            (command.turn_rate - turn_rate).abs() <= 1e-9 * (1.0 + turn_rate.abs()),
            "{command:?} vs ω {turn_rate}"
        );
        assert!((command.accel - accel).abs() <= 1e-9 * (1.0 + accel.abs()), "{command:?} vs u {accel}");
        assert!(command.accel > 0.0, "an agent below the floor must drive forwards");
    }
    assert!(seen > 100, "only {seen} low-speed cases");
}

/// A slot whose angle moves along a respacing ramp: α̇ in ė_θ and α̈ in AA,
/// against central differences along the exact model.
#[test]
fn a_moving_slot_angle_enters_the_rate_and_the_drift() {
    use vigil::formation::respace::AngleRamp;
    use vigil::formation::slot_error_terms;
    let mut rng = Rng::new(13);
    let mut worst: f64 = 0.0;
    for _ in 0..STATES {
        let case = random_case(&mut rng);
        // Mid-ramp at t: a ramp of 0.2–0.8 rad at 2–6°/s (4–25 s long, as
        // a respacing is) started up to 3 s before.
        let delta = rng.uniform(0.2, 0.8) * if rng.unit() < 0.5 { -1.0 } else { 1.0 };
        let ramp = AngleRamp::to(
            case.t - rng.uniform(0.1, 3.0),
            (case.slot.alpha, rng.uniform(-0.02, 0.02), 0.0),
            delta,
            rng.uniform(2.0, 6.0).to_radians(),
        );
        let slot_at = |t: f64| {
            let (a, v, c) = ramp.at(t);
            Slot::moving(case.slot.distance, a, v, c)
        };
        if !ramp.moving_at(case.t + 3.0 * H) {
            continue;
        }
        let (w, u) = (rng.uniform(-2.0, 2.0), rng.uniform(-3.0, 3.0));
        let at = |tau: f64| {
            let z = exact_unicycle(case.agent, w, u, tau);
            formation_error(&slot_at(case.t + tau), &z, &case.leaders.at(case.t + tau)).unwrap()
        };
        let now = at(0.0);
        let d_th = central(|tau| wrap_angle(at(tau).angle - now.angle));
        assert_term("ė_θ with α̇", now.angle_rate, d_th, now.angle_rate.abs() + 1e-2, &mut worst);
        let terms = slot_error_terms(&slot_at(case.t), &case.agent, &case.leaders.at(case.t)).unwrap();
        let dd_th = central(|tau| at(tau).angle_rate);
        let scale = terms.aa.abs() + terms.bb.abs() + terms.cc.abs();
        assert_term("ë_θ with α̈", terms.aa + terms.bb * u + terms.cc * w, dd_th, scale * 3.0, &mut worst);
    }
    println!("worst relative error with a moving slot: {worst:.2e}");
}
