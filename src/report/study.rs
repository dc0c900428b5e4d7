//! A study's files: `runs.csv` (a row per run), `aggregate.csv` (a row per
//! point), `study.json` (the resolved study and its points) and
//! `timing.csv` (each run's wall clock, the one file that differs between
//! equal sweeps). Everything here is a function of the study and its
//! records in index order, so equal sweeps give equal bytes.
//!
//! Columns of `runs.csv`: `index`, each varied key, `seed`, every summary
//! metric but the timing ones (`wall_s`, `agent_steps_per_s`), `status`
//! (`ok`, `invalid`, `failed`), `error`. Of `aggregate.csv`: `point`, each
//! varied key, `runs`, `ok`, then per metric its `_count` (the `ok` runs
//! where it is not null), `_mean`, `_std`, `_min`, `_p05`, `_p50`, `_p95`
//! and `_max` over them. An empty cell is a null.

use std::fmt::Write;

use serde_json::{Value, json};

use crate::study::aggregate::{STAT_NAMES, stats};
use crate::study::{RunRecord, Status, Study};

/// The metric columns: every summary metric but the timing ones.
#[must_use]
pub fn metric_keys() -> Vec<&'static str> {
    crate::world::EXPECTABLE_KEYS.to_vec()
}

/// A CSV cell: quoted when it holds a comma, a quote or a line break.
fn cell(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text.to_owned() }
}

/// A TOML value as a cell: numbers in their shortest form, strings as is.
#[must_use]
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(f) => f.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

fn json_text(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => String::new(),
        Some(Value::String(s)) => s.clone(),
        Some(other) => other.to_string(),
    }
}

/// `runs.csv` for `records`, one per run in index order.
#[must_use]
pub fn runs_csv(study: &Study, records: &[RunRecord]) -> String {
    let keys = study.keys();
    let metrics = metric_keys();
    let mut out = String::new();
    let header: Vec<String> = ["index".to_owned()]
        .into_iter()
        .chain(keys.iter().cloned())
        .chain(["seed".to_owned()])
        .chain(metrics.iter().map(|m| (*m).to_owned()))
        .chain(["status".to_owned(), "error".to_owned()])
        .collect();
    out.push_str(&header.iter().map(|h| cell(h)).collect::<Vec<_>>().join(","));
    out.push('\n');
    for r in records {
        let (point, seed) = study.run_at(r.index);
        let mut row = vec![r.index.to_string()];
        row.extend(study.points[point].iter().map(|(_, v)| cell(&value_text(v))));
        row.push(seed.to_string());
        row.extend(metrics.iter().map(|m| json_text(r.metrics.as_ref().and_then(|x| x.get(*m)))));
        row.push(r.status.name().to_owned());
        row.push(cell(r.error.as_deref().unwrap_or("")));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// `timing.csv`: each run's wall clock, whole and in the simulation, s.
#[must_use]
pub fn timing_csv(records: &[RunRecord]) -> String {
    let mut out = String::from("index,wall_s,sim_s\n");
    for r in records {
        let _ = writeln!(out, "{},{},{}", r.index, r.wall_s, r.sim_s);
    }
    out
}

/// Per point, the finite values of `metric` over its `ok` runs.
#[must_use]
pub fn point_values(study: &Study, records: &[RunRecord], metric: &str) -> Vec<Vec<f64>> {
    let mut values = vec![Vec::new(); study.points.len()];
    for r in records.iter().filter(|r| r.status == Status::Ok) {
        if let Some(v) = r
            .metrics
            .as_ref()
            .and_then(|m| m.get(metric))
            .and_then(|v| v.as_f64().or_else(|| v.as_bool().map(f64::from)))
            .filter(|v| v.is_finite())
        {
            values[study.run_at(r.index).0].push(v);
        }
    }
    values
}

/// `aggregate.csv`: one row per point.
#[must_use]
pub fn aggregate_csv(study: &Study, records: &[RunRecord]) -> String {
    let keys = study.keys();
    let metrics = metric_keys();
    let mut out = String::new();
    let mut header: Vec<String> = vec!["point".into()];
    header.extend(keys.iter().cloned());
    header.extend(["runs".into(), "ok".into()]);
    for m in &metrics {
        header.extend(STAT_NAMES.iter().map(|s| format!("{m}_{s}")));
    }
    out.push_str(&header.iter().map(|h| cell(h)).collect::<Vec<_>>().join(","));
    out.push('\n');
    let mut runs = vec![0usize; study.points.len()];
    let mut ok = vec![0usize; study.points.len()];
    for r in records {
        let p = study.run_at(r.index).0;
        runs[p] += 1;
        ok[p] += usize::from(r.status == Status::Ok);
    }
    let columns: Vec<Vec<Vec<f64>>> = metrics.iter().map(|m| point_values(study, records, m)).collect();
    for (p, point) in study.points.iter().enumerate() {
        let mut row = vec![p.to_string()];
        row.extend(point.iter().map(|(_, v)| cell(&value_text(v))));
        row.push(runs[p].to_string());
        row.push(ok[p].to_string());
        for column in &columns {
            match stats(&column[p]) {
                Some(s) => row.extend(s.values().iter().map(|v| v.map_or(String::new(), |x| x.to_string()))),
                None => {
                    row.push("0".into());
                    row.extend(std::iter::repeat_n(String::new(), STAT_NAMES.len() - 1));
                }
            }
        }
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

fn toml_json(v: &toml::Value) -> Value {
    serde_json::to_value(v).unwrap_or(Value::Null)
}

/// The resolved study as JSON: what `study.json` holds and what the
/// journal's fingerprint is taken of (with the base world's text).
#[must_use]
pub fn study_document(study: &Study) -> Value {
    json!({
        "version": env!("CARGO_PKG_VERSION"),
        "study": {
            "file": study.file_name(),
            "base": study.base_name,
            "plant": study.plant.name(),
            "seeds": study.seeds,
            "base_seed": study.base_seed,
            "keep": if study.keep_trajectory {
                json!("trajectory")
            } else if study.keep_recording {
                json!("mcap")
            } else {
                Value::Null
            },
            "axes": study.axes.iter().map(|a| json!({
                "key": a.key,
                "values": a.values.iter().map(toml_json).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "sample": study.sample.as_ref().map(|s| json!({
                "count": s.count,
                "seed": s.seed,
                "uniform": s.uniform.iter().map(|(k, lo, hi)| json!({ "key": k, "low": lo, "high": hi })).collect::<Vec<_>>(),
            })),
            "figures": study.figures.iter().map(|f| json!({ "x": f.x, "y": f.y, "group": f.group })).collect::<Vec<_>>(),
        },
        "runs": study.runs(),
        "points": study.points.iter().enumerate().map(|(i, p)| {
            let values: serde_json::Map<String, Value> = p.iter().map(|(k, v)| (k.clone(), toml_json(v))).collect();
            json!({ "point": i, "values": values })
        }).collect::<Vec<_>>(),
    })
}

/// The study's fingerprint: its resolved form and its base world's text.
#[must_use]
pub fn fingerprint(study: &Study) -> String {
    let mut document = study_document(study);
    // Where the files were read from is not what the study is: the same
    // study resumed or sharded from another folder is the same study.
    document["study"]["file"] = Value::Null;
    document["study"]["base"] = Value::Null;
    let mut bytes = document.to_string().into_bytes();
    bytes.extend_from_slice(study.base_text.as_bytes());
    crate::study::journal::fingerprint(&bytes)
}
