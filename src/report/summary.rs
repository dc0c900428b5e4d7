//! `summary.json` and the `[expect]` check.
//!
//! The summary's top-level keys are the metrics of DESIGN.md ("Metrics"),
//! then `version`, `plant`, `expectations` (each bound with its measured
//! value and whether it held) and the resolved `scenario`.

use serde_json::{Map, Value, json};

use super::scenario::scenario_json;
use crate::sim::{PlantKind, Summary};
use crate::world::{Bound, Expectation, Scenario};

/// The keys that change from run to run of the same world (timings).
pub const TIMING_KEYS: [&str; 2] = ["wall_s", "agent_steps_per_s"];

/// One `[expect]` bound, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Checked {
    pub expectation: Expectation,
    /// The metric's value; None when the metric is null (e.g. coverage without a target).
    pub actual: Option<f64>,
    pub met: bool,
}

impl Checked {
    /// `coverage_settled ≥ 0.999: 1.000000 (met)`.
    #[must_use]
    pub fn describe(&self) -> String {
        let e = &self.expectation;
        let op = match e.bound {
            Bound::Min => "≥",
            Bound::Max => "≤",
        };
        let actual = self.actual.map_or_else(|| "null".to_owned(), |a| format!("{a:.6}"));
        format!("{} {op} {}: {actual} ({})", e.key, e.value, if self.met { "met" } else { "NOT met" })
    }
}

/// The metrics as a JSON object with DESIGN.md's keys.
#[must_use]
pub fn metrics_json(summary: &Summary) -> Map<String, Value> {
    match serde_json::to_value(summary) {
        Ok(Value::Object(map)) => map,
        _ => Map::new(),
    }
}

/// Checks every expectation against the summary; a null metric fails its bound.
#[must_use]
pub fn check_expectations(summary: &Summary, expect: &[Expectation]) -> Vec<Checked> {
    let metrics = metrics_json(summary);
    expect
        .iter()
        .map(|e| {
            // `success` is a bool: 1 or 0 against its bound.
            let actual = metrics.get(&e.key).and_then(|v| v.as_f64().or_else(|| v.as_bool().map(f64::from)));
            let met = actual.is_some_and(|a| match e.bound {
                Bound::Min => a >= e.value,
                Bound::Max => a <= e.value,
            });
            Checked { expectation: e.clone(), actual, met }
        })
        .collect()
}

/// The whole of `summary.json`.
#[must_use]
pub fn summary_json(summary: &Summary, scenario: &Scenario, plant: PlantKind, checked: &[Checked]) -> Value {
    summary_json_by(summary, scenario, plant, checked, BUILT_IN)
}

/// `controller`'s value for a run the world's own law drove (eq. 5, or the
/// go-to-goal law of a navigation task).
pub const BUILT_IN: &str = "law";

/// [`summary_json`] for a run driven by `controller` (a
/// [`Controller::name`](crate::control::Controller::name), or [`BUILT_IN`]).
#[must_use]
pub fn summary_json_by(
    summary: &Summary,
    scenario: &Scenario,
    plant: PlantKind,
    checked: &[Checked],
    controller: &str,
) -> Value {
    let mut map = metrics_json(summary);
    map.insert("version".into(), json!(env!("CARGO_PKG_VERSION")));
    map.insert("plant".into(), json!(plant.name()));
    map.insert("controller".into(), json!(controller));
    map.insert(
        "expectations".into(),
        Value::Array(
            checked
                .iter()
                .map(|c| {
                    json!({
                        "key": c.expectation.key,
                        "bound": match c.expectation.bound { Bound::Min => "min", Bound::Max => "max" },
                        "value": c.expectation.value,
                        "actual": c.actual,
                        "met": c.met,
                    })
                })
                .collect(),
        ),
    );
    map.insert("scenario".into(), scenario_json(scenario));
    Value::Object(map)
}
