//! `[controller]`: the law's gains λ and γ, its speed floor and leader
//! clearance, and when it runs: every `period` (a whole number of steps),
//! its commands arriving `latency` later.

use toml::Spanned;

use super::rules::{Checker, Result, show};
use crate::formation::{Gains, Law};
use crate::world::GripMode;
use crate::world::limits::MIN_POSITIVE;
use crate::world::schema;

/// `[controller] period` and `latency` in steps: the period a whole number
/// of steps (within 1e-9 relative), the latency rounded to whole steps.
pub(super) fn resolve_timing(c: &Checker<'_>, s: &schema::ControllerSection, dt: f64) -> Result<(u64, u64)> {
    let period = match &s.period {
        None => 1,
        Some(v) => {
            let p = c.positive(v, "controller.period")?;
            let steps = (p / dt).round();
            if steps < 1.0 {
                return Err(c.fail(v.span(), "controller.period", format!("expected a period ≥ dt ({dt} s), got {p}")));
            }
            if (p / dt - steps).abs() > 1e-9 * steps {
                return Err(c.fail(
                    v.span(),
                    "controller.period",
                    format!(
                        "expected a whole number of steps of dt = {dt} s, got {p} s = {} steps (nearest: {steps} steps, {} s)",
                        p / dt,
                        steps * dt
                    ),
                ));
            }
            steps as u64
        }
    };
    let latency = match &s.latency {
        None => 0,
        Some(v) => {
            let l = c.check(v, "controller.latency", |x| (0.0..=10.0).contains(&x), "0 ≤ latency ≤ 10 s")?;
            (l / dt).round() as u64
        }
    };
    Ok((period, latency))
}

/// `[controller] grip`: "aware" (the default) or "unaware".
pub(super) fn resolve_grip(c: &Checker<'_>, s: &schema::ControllerSection) -> Result<GripMode> {
    match &s.grip {
        None => Ok(GripMode::Aware),
        Some(v) => match v.get_ref().as_str() {
            "aware" => Ok(GripMode::Aware),
            "unaware" => Ok(GripMode::Unaware),
            other => {
                Err(c.fail(v.span(), "controller.grip", format!("expected \"aware\" or \"unaware\", got {other:?}")))
            }
        },
    }
}

pub(super) fn resolve_controller(c: &Checker<'_>, s: &schema::ControllerSection, speed_max: f64) -> Result<Law> {
    let positive_pair = |v: &Spanned<[f64; 2]>, key: &str| -> Result<[f64; 2]> {
        let p = c.positive_pair(v, key, "two gains")?;
        Ok([p.x, p.y])
    };
    let [lambda_distance, lambda_angle] =
        s.lambda.as_ref().map_or(Ok([1.0, 1.0]), |v| positive_pair(v, "controller.lambda"))?;
    let [gamma_distance, gamma_angle] =
        s.gamma.as_ref().map_or(Ok([2.0, 2.0]), |v| positive_pair(v, "controller.gamma"))?;
    let mut law = Law::new(Gains { lambda_distance, lambda_angle, gamma_distance, gamma_angle });
    law.speed_floor = c.or(s.speed_floor.as_ref(), law.speed_floor, |v| c.positive(v, "controller.speed_floor"))?;
    if let Some(v) = s.speed_floor.as_ref().filter(|_| law.speed_floor >= speed_max) {
        return Err(c.fail(
            v.span(),
            "controller.speed_floor",
            format!("expected a speed floor below speed_max ({speed_max} m/s), got {}", show(law.speed_floor)),
        ));
    }
    law.leader_clearance = c.or(s.leader_clearance.as_ref(), law.leader_clearance, |v| {
        c.check(v, "controller.leader_clearance", |x| (MIN_POSITIVE..1.0).contains(&x), "1e-9 ≤ leader_clearance < 1")
    })?;
    Ok(law)
}
