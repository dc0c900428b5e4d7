//! `vigil plan`'s library entry point and the world file's ring slots.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use vigil::surveillance::{
    AgentRule, Aperture, Case, Envelope, PlanError, PlanRequest, RingSpec, SizingError, SpeedLimits, ring_slots,
};

#[test]
fn plan_json_has_the_documented_keys() {
    let plan = PlanRequest::new(90f64.to_radians(), 1.0, 2.0).build().unwrap();
    let v = serde_json::to_value(&plan).unwrap();
    for key in ["naive", "paper", "exact", "case", "spacing_deg", "spin_d", "target_speed"] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["naive"], 4);
    assert_eq!(v["paper"], 6);
    assert_eq!(v["exact"], 6);
    assert_eq!(v["case"], "I");
    assert_eq!(v["spacing_deg"], 60.0);
    assert_eq!(v["naive_sees_all"], false);
    assert_eq!(v["paper_sees_all"], true);
    assert_eq!(v["spin_d"], -0.5, "region I binds at the φ̇ < 0 apex");
    assert_eq!(v["certificate"], "exact");
}

#[test]
fn plan_table_prints_every_rule() {
    let plan = PlanRequest::new(20f64.to_radians(), 1.0, 2.0).envelope(Envelope::Region(Case::II)).build().unwrap();
    assert_eq!((plan.naive, plan.paper, plan.exact), (18, Some(5), 3));
    let text = plan.to_string();
    for needle in ["naive", "paper", "exact", "eq. (16)", "half circle", "full circle", "case II", "φ̇d = 1.5000"] {
        assert!(text.contains(needle), "{needle} missing from\n{text}");
    }
    assert_eq!(plan.paper_spacing_deg, Some(36.0));
    assert!((plan.spacing_deg - 120.0).abs() < 1e-12);
}

#[test]
fn plan_for_a_world_point_and_off_axis() {
    // d = 5, φ̇ = 0.1 rad/s, V_t = 0.5: φ̇d = 0.5, infeasible for [1, 2].
    let err = PlanRequest::new(1.0, 1.0, 2.0).ring(5.0, 0.1, 0.5).build().unwrap_err();
    assert!(matches!(err, PlanError::Sizing(SizingError::Envelope(_))));
    assert!(err.to_string().contains("below speed_min"), "{err}");
    // d = 5, φ̇ = 0.3 rad/s, V_t = 0.5: case II.
    let plan = PlanRequest::new(20f64.to_radians(), 1.0, 2.0).ring(5.0, 0.3, 0.5).build().unwrap();
    assert_eq!(plan.case, Case::II);
    assert_eq!(plan.spin_d, 1.5);
    // Axis ≠ 90° in case II: no paper rule, exact still answers.
    let plan =
        PlanRequest::new(40f64.to_radians(), 1.0, 2.0).axis(100f64.to_radians()).ring(5.0, 0.3, 0.5).build().unwrap();
    assert_eq!(plan.paper, None);
    assert!(plan.to_string().contains("no rule"));
    assert!(plan.exact >= 1);
}

fn ring(spin: f64, v_t: f64) -> RingSpec {
    RingSpec { radius: 5.0, spin, target_speed: v_t, target_speed_max: v_t, first_alpha: 0.25 }
}

#[test]
fn ring_slots_follow_each_rule() {
    let l = SpeedLimits::new(1.0, 2.0).unwrap();
    let ap = Aperture::paper(FRAC_PI_2).unwrap();
    let gaps = |a: &[f64]| -> Vec<f64> { (1..a.len()).map(|i| (a[i] - a[i - 1]).rem_euclid(TAU)).collect() };
    // Case I point V_t = 1.5, φ̇d = −0.5.
    let r = ring(-0.1, 1.5);
    let naive = ring_slots(AgentRule::Naive, &ap, &l, &r).unwrap();
    assert_eq!(naive.len(), 4);
    assert!((naive[0] - 0.25).abs() < 1e-15);
    assert!(gaps(&naive).iter().all(|g| (g - FRAC_PI_2).abs() < 1e-12));
    let paper = ring_slots(AgentRule::Paper, &ap, &l, &r).unwrap();
    assert_eq!(paper.len(), 6);
    let exact = ring_slots(AgentRule::Exact, &ap, &l, &r).unwrap();
    assert_eq!(exact.len(), 6);
    let seven = ring_slots(AgentRule::Count(7), &ap, &l, &r).unwrap();
    assert!(gaps(&seven).iter().all(|g| (g - TAU / 7.0).abs() < 1e-12));
    assert!(seven.iter().all(|a| *a > -PI && *a <= PI));
    // Case II point: the paper's half circle.
    let ap20 = Aperture::paper(20f64.to_radians()).unwrap();
    let paper = ring_slots(AgentRule::Paper, &ap20, &l, &ring(0.3, 0.5)).unwrap();
    assert_eq!(paper.len(), 5);
    assert!(gaps(&paper).iter().all(|g| (g - PI / 5.0).abs() < 1e-12));
    // Errors.
    assert_eq!(ring_slots(AgentRule::Count(0), &ap, &l, &r), Err(PlanError::ZeroAgents));
    let bad = RingSpec { radius: 0.0, ..r };
    assert!(matches!(ring_slots(AgentRule::Naive, &ap, &l, &bad), Err(PlanError::BadRadius { .. })));
    assert_eq!(ring_slots(AgentRule::Paper, &ap20, &l, &ring(-0.3, 0.5)), Err(PlanError::NoPaperRule));
}
