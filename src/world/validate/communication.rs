//! `[communication]`: the team's radio, for `[tracking] fusion = "ci"`
//! (each agent fuses the estimates its neighbours broadcast). Range (m),
//! drop probability, latency and broadcast period (s, whole steps), the
//! topology ("range", the default, or "complete") and line of sight;
//! defaults in [`COMMUNICATION_DEFAULTS`].

use toml::Spanned;

use super::rules::{Checker, Result};
use crate::comms::{RadioSpec, Topology};
use crate::tracking::{Fusion, TrackingSpec};
use crate::world::schema;

/// `[communication]`'s defaults: 20 m, nothing lost, no latency, a
/// broadcast every step, by range, through obstacles.
pub const COMMUNICATION_DEFAULTS: (f64, RadioSpec) = (
    20.0,
    RadioSpec { topology: Topology::Range(20.0), drop: 0.0, latency_steps: 0, period_steps: 1, line_of_sight: false },
);

/// The radio, checked against `[tracking]`'s fusion: `ci` needs it, and it
/// is refused without `ci` (nothing would read it).
pub(super) fn resolve_communication(
    c: &Checker<'_>,
    spanned: Option<&Spanned<schema::CommunicationSection>>,
    tracking: Option<(&TrackingSpec, &Spanned<schema::TrackingSection>)>,
    dt: f64,
) -> Result<Option<RadioSpec>> {
    let ci = tracking.is_some_and(|(t, _)| matches!(t.fusion, Fusion::Intersection(_)));
    let Some(spanned) = spanned else {
        if let (true, Some((_, t))) = (ci, tracking) {
            let span = t.get_ref().fusion.as_ref().map_or(t.span(), Spanned::span);
            return Err(c.fail(
                span,
                "tracking.fusion",
                "fusion = \"ci\" fuses what the radio brings: add a [communication] table (range, drop, latency, period)",
            ));
        }
        return Ok(None);
    };
    if !ci {
        return Err(c.fail(
            spanned.span(),
            "communication",
            "[communication] carries the agents' estimates for [tracking] fusion = \"ci\": set it, or drop the table",
        ));
    }
    let s = spanned.get_ref();
    let (default_range, d) = COMMUNICATION_DEFAULTS;
    let range = c.or(s.range.as_ref(), default_range, |v| c.positive(v, "communication.range"))?;
    let topology = match s.topology.as_ref().map(|t| (t.get_ref().as_str(), t.span())) {
        None | Some(("range", _)) => Topology::Range(range),
        Some(("complete", _)) => {
            if let Some(r) = &s.range {
                return Err(c.fail(
                    r.span(),
                    "communication.range",
                    "a complete topology links every pair: drop `range`",
                ));
            }
            Topology::Complete
        }
        Some((other, span)) => {
            return Err(c.fail(
                span,
                "communication.topology",
                format!("expected \"range\" or \"complete\", got \"{other}\""),
            ));
        }
    };
    let drop = c.or(s.drop.as_ref(), d.drop, |v| {
        c.check(v, "communication.drop", |x| (0.0..1.0).contains(&x), "0 ≤ drop < 1")
    })?;
    let latency = c.or(s.latency.as_ref(), 0.0, |v| {
        c.check(v, "communication.latency", |x| (0.0..=10.0).contains(&x), "0 ≤ latency ≤ 10 s")
    })?;
    let period = c.or(s.period.as_ref(), dt, |v| {
        c.check(v, "communication.period", |x| x >= 0.5 * dt && x <= 60.0, &format!("dt ({dt} s) ≤ period ≤ 60 s"))
    })?;
    Ok(Some(RadioSpec {
        topology,
        drop,
        latency_steps: (latency / dt).round() as u64,
        period_steps: ((period / dt).round() as u64).max(1),
        line_of_sight: s.line_of_sight.as_ref().is_some_and(|b| *b.get_ref()),
    }))
}
