//! `[tracking]`: the leaders ride on an estimate of the target rather than
//! the truth. Detections (range and bearing noise, drops, latency), the
//! motion model and its process noise, and the prior's spread; defaults in
//! [`TRACKING_DEFAULTS`]. Needs a `[target]` and leader = "target".

use std::f64::consts::PI;

use toml::Spanned;

use super::rules::{Checker, Result, deg};
use crate::tracking::{Criterion, DetectionModel, Fusion, ModelKind, PriorSigma, TrackingSpec};
use crate::world::limits::MAX_COMMANDS_IN_FLIGHT;
use crate::world::scenario::TargetSpec;
use crate::world::schema::{self, Number};

/// Defaults of `[tracking]`: DESIGN.md's example sensing, a constant-turn
/// model, and a start known to within half a metre.
pub const TRACKING_DEFAULTS: TrackingSpec = TrackingSpec {
    detection: DetectionModel { range_sigma: 0.1, bearing_sigma: 1.0 * PI / 180.0, drop: 0.0 },
    latency_steps: 0,
    model: ModelKind::ConstantTurn,
    process_noise: 0.5,
    turn_noise: 5.0 * PI / 180.0,
    initial_sigma: PriorSigma { position: 0.5, heading: 5.0 * PI / 180.0, speed: 0.2, turn_rate: 1.0 * PI / 180.0 },
    fusion: Fusion::Shared,
    clock_sigma: 0.0,
};

pub(super) fn resolve_tracking(
    c: &Checker<'_>,
    spanned: &Spanned<schema::TrackingSection>,
    target: Option<&TargetSpec>,
    formation: &Spanned<schema::FormationSection>,
    dt: f64,
    agents: usize,
) -> Result<TrackingSpec> {
    let t = spanned.get_ref();
    if target.is_none() {
        return Err(c.fail(spanned.span(), "tracking", "[tracking] needs a [target] table to track"));
    }
    let leader = formation.get_ref().leader.get_ref();
    if leader != "target" {
        return Err(c.fail(
            formation.get_ref().leader.span(),
            "formation.leader",
            format!("[tracking] needs leader = \"target\" (VL1 rides on the estimate), got \"{leader}\""),
        ));
    }
    let d = TRACKING_DEFAULTS;
    let non_negative = |v: Option<&Number>, key: &str, default: f64| c.or(v, default, |v| c.non_negative(v, key));
    let range_sigma = non_negative(t.range_sigma.as_ref(), "tracking.range_sigma", d.detection.range_sigma)?;
    let bearing_sigma = deg(non_negative(
        t.bearing_sigma_deg.as_ref(),
        "tracking.bearing_sigma_deg",
        d.detection.bearing_sigma.to_degrees(),
    )?);
    let drop =
        c.or(t.drop.as_ref(), 0.0, |v| c.check(v, "tracking.drop", |x| (0.0..1.0).contains(&x), "0 ≤ drop < 1"))?;
    let latency = c.or(t.latency.as_ref(), 0.0, |v| {
        c.check(v, "tracking.latency", |x| (0.0..=10.0).contains(&x), "0 ≤ latency ≤ 10 s")
    })?;
    let latency_steps = (latency / dt).round() as u64;
    let in_flight = (latency_steps + 1) as f64 * agents as f64;
    if in_flight > MAX_COMMANDS_IN_FLIGHT {
        let span = t.latency.as_ref().map_or(0..0, Spanned::span);
        return Err(c.fail(
            span,
            "tracking.latency",
            format!(
                "a latency of {latency_steps} steps may keep {in_flight:.3e} detections in flight ({agents} agents), \
                 above {MAX_COMMANDS_IN_FLIGHT:e}: lengthen dt or shorten the latency"
            ),
        ));
    }
    let model = match &t.model {
        None => d.model,
        Some(m) => match m.get_ref().as_str() {
            "constant_velocity" => ModelKind::ConstantVelocity,
            "constant_turn" => ModelKind::ConstantTurn,
            other => {
                return Err(c.fail(
                    m.span(),
                    "tracking.model",
                    format!("expected \"constant_velocity\" or \"constant_turn\", got \"{other}\""),
                ));
            }
        },
    };
    let process_noise = non_negative(t.process_noise.as_ref(), "tracking.process_noise", d.process_noise)?;
    let turn_noise =
        deg(non_negative(t.turn_noise_deg_s2.as_ref(), "tracking.turn_noise_deg_s2", d.turn_noise.to_degrees())?);
    let s0 = d.initial_sigma;
    let initial_sigma = match &t.initial_sigma {
        None => s0,
        Some(s) => {
            let s = s.get_ref();
            PriorSigma {
                position: non_negative(s.position.as_ref(), "tracking.initial_sigma.position", s0.position)?,
                heading: deg(non_negative(
                    s.heading_deg.as_ref(),
                    "tracking.initial_sigma.heading_deg",
                    s0.heading.to_degrees(),
                )?),
                speed: non_negative(s.speed.as_ref(), "tracking.initial_sigma.speed", s0.speed)?,
                turn_rate: deg(non_negative(
                    s.turn_rate_deg_s.as_ref(),
                    "tracking.initial_sigma.turn_rate_deg_s",
                    s0.turn_rate.to_degrees(),
                )?),
            }
        }
    };
    let fusion = resolve_fusion(c, t)?;
    let clock_sigma = c.or(t.clock_sigma.as_ref(), 0.0, |v| {
        c.check(v, "tracking.clock_sigma", |x| (0.0..=60.0).contains(&x), "0 ≤ clock_sigma ≤ 60 s")
    })?;
    if let (Some(v), false) = (&t.clock_sigma, fusion.per_agent()) {
        return Err(c.fail(
            v.span(),
            "tracking.clock_sigma",
            "each agent's clock offsets its own leaders: set fusion = \"local\" or \"ci\"",
        ));
    }
    Ok(TrackingSpec {
        detection: DetectionModel { range_sigma, bearing_sigma, drop },
        latency_steps,
        model,
        process_noise,
        turn_noise,
        initial_sigma,
        fusion,
        clock_sigma,
    })
}

/// `fusion` ("shared", "local" or "ci") and, for "ci", `criterion`
/// ("determinant", the default, or "trace").
fn resolve_fusion(c: &Checker<'_>, t: &schema::TrackingSection) -> Result<Fusion> {
    let criterion = match &t.criterion {
        None => Criterion::Determinant,
        Some(s) => match s.get_ref().as_str() {
            "determinant" => Criterion::Determinant,
            "trace" => Criterion::Trace,
            other => {
                return Err(c.fail(
                    s.span(),
                    "tracking.criterion",
                    format!("expected \"determinant\" or \"trace\", got \"{other}\""),
                ));
            }
        },
    };
    let fusion = match &t.fusion {
        None => Fusion::Shared,
        Some(f) => match f.get_ref().as_str() {
            "shared" => Fusion::Shared,
            "local" => Fusion::Local,
            "ci" => Fusion::Intersection(criterion),
            other => {
                return Err(c.fail(
                    f.span(),
                    "tracking.fusion",
                    format!("expected \"shared\", \"local\" or \"ci\", got \"{other}\""),
                ));
            }
        },
    };
    if let (Some(s), false) = (&t.criterion, matches!(fusion, Fusion::Intersection(_))) {
        return Err(c.fail(
            s.span(),
            "tracking.criterion",
            "a criterion weighs covariance intersection: set fusion = \"ci\"",
        ));
    }
    Ok(fusion)
}
