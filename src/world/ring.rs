//! Laying out a ring of slots from `formation.agents`: a whole number, or a
//! sizing rule of [`crate::surveillance`] (`naive`, `paper`, `exact`).

use std::f64::consts::TAU;

use toml::Spanned;

use super::error::{Source, WorldError};
use super::limits::MAX_AGENTS;
use super::scenario::{AgentSpec, RingChoice, TargetSpec};
use crate::geometry::wrap_angle;
use crate::surveillance::plan::BadAgentRule;
use crate::surveillance::{AgentRule, RingSpec, SpeedLimits, ring_slots};

/// Where the ring is: its radius d (m), the frame's spin φ̇ (rad/s) and the
/// first slot's angle α₁ (rad).
#[derive(Debug, Clone, Copy)]
pub struct RingGeometry {
    pub radius: f64,
    pub spin: f64,
    pub first_alpha: f64,
}

/// Ring slot angles αᵢ (rad) and how their number was chosen.
pub fn layout(
    src: Source<'_>,
    formation_span: std::ops::Range<usize>,
    rule: Option<&Spanned<toml::Value>>,
    agent: &AgentSpec,
    target: Option<&TargetSpec>,
    ring: RingGeometry,
) -> Result<(Vec<f64>, RingChoice), WorldError> {
    let RingGeometry { radius, spin, first_alpha } = ring;
    let key = "formation.agents";
    let Some(rule) = rule else {
        return Err(src.error(
            Some(formation_span.clone()),
            key,
            "a ring needs `agents`: \"paper\", \"exact\", \"naive\" or a whole number",
        ));
    };
    let fail = |message: String| src.error(Some(rule.span()), key, message);
    let evenly = |n: usize, spacing: f64| (0..n).map(|i| first_alpha + spacing * i as f64).collect::<Vec<_>>();
    match rule.get_ref() {
        toml::Value::Integer(n) if (1..=MAX_AGENTS as i64).contains(n) => {
            let n = *n as usize;
            let spacing = TAU / n as f64;
            Ok((evenly(n, spacing), RingChoice { rule: "fixed".into(), agents: n, spacing, case: None }))
        }
        toml::Value::Integer(n) => {
            Err(fail(format!("expected a whole number of agents from 1 to {MAX_AGENTS}, got {n}")))
        }
        toml::Value::String(name) if matches!(name.as_str(), "paper" | "exact" | "naive") => {
            let rule: AgentRule = name.parse().map_err(|e: BadAgentRule| fail(e.to_string()))?;
            let sensor = agent.sensor.ok_or_else(|| {
                fail(format!(
                    "agents = \"{name}\" sizes the ring for a sensor: add agent.sensor = {{ fov_deg = …, range_max = … }}"
                ))
            })?;
            let target = target.ok_or_else(|| fail(format!("agents = \"{name}\" sizes the ring around a [target]")))?;
            let limits =
                SpeedLimits::new(agent.limits.speed_min, agent.limits.speed_max).map_err(|e| fail(e.to_string()))?;
            // Sized for every target speed the run will see (before and after each maneuver).
            let (slowest, fastest) = target.speed_range();
            let ring = RingSpec { radius, spin, target_speed: slowest, target_speed_max: fastest, first_alpha };
            let alphas = ring_slots(rule, &sensor.aperture(), &limits, &ring).map_err(|e| fail(e.to_string()))?;
            let case = limits.classify(target.speed, spin * radius).ok().map(|c| c.to_string());
            let n = alphas.len();
            let spacing = if n > 1 { wrap_angle(alphas[1] - alphas[0]).rem_euclid(TAU) } else { TAU };
            Ok((alphas, RingChoice { rule: name.clone(), agents: n, spacing, case }))
        }
        other => Err(fail(format!("expected \"paper\", \"exact\", \"naive\" or a whole number, got {other}"))),
    }
}
