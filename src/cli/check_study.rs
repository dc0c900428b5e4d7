//! `vigil check STUDY`: a study file (recognised by its top-level `base` or
//! `[[axis]]`) checked without running it: the file itself, then every
//! point's world, in parallel; the grid's size, the runs, an estimate of
//! the work, and the invalid points (the first ten and the count).
//!
//! Exit 2 when the study file is wrong or no point is valid; 0 otherwise,
//! with the invalid points listed.

use std::path::Path;
use std::process::ExitCode;

use rayon::prelude::*;
use serde_json::json;

use super::{CliError, say};
use crate::sim::PlantKind;
use crate::study::{self, Study, points};

/// Whole-run rates the estimate assumes, agent-steps per second per core
/// (the README's `swarm-1000` runs: physics 1.4–1.7 M, kinematic 2.9–3.8 M).
const PHYSICS_RATE: f64 = 1.5e6;
const KINEMATIC_RATE: f64 = 3.0e6;

/// Invalid points listed by name.
const LISTED: usize = 10;

/// Whether `text` is a study file rather than a world: a top-level `base`
/// key or `[[axis]]` table (read from the text's lines when it is not
/// valid TOML, so that a broken study is still checked as one).
#[must_use]
pub fn is_study(text: &str) -> bool {
    match toml::from_str::<toml::Table>(text) {
        Ok(t) => t.contains_key("base") || t.get("axis").is_some_and(toml::Value::is_array),
        Err(_) => text.lines().map(str::trim_start).any(|l| {
            l.starts_with("[[axis]]") || l.strip_prefix("base").is_some_and(|r| r.trim_start().starts_with('='))
        }),
    }
}

/// What checking every point found.
struct Survey {
    valid: usize,
    /// Σ agents × steps over the valid points' runs.
    agent_steps: f64,
    /// (point, error), in point order.
    invalid: Vec<(usize, String)>,
}

fn survey(study: &Study) -> Survey {
    let seeds = study.seeds as f64;
    let checked: Vec<(usize, Result<f64, String>)> = (0..study.points.len())
        .into_par_iter()
        .map(|p| {
            let work = points::run_world(study, p * study.seeds as usize)
                .map(|s| s.slots.len() as f64 * (s.duration / s.dt).round().max(1.0) * seeds)
                .map_err(|e| e.to_string());
            (p, work)
        })
        .collect();
    let mut survey = Survey { valid: 0, agent_steps: 0.0, invalid: Vec::new() };
    for (p, work) in checked {
        match work {
            Ok(w) => {
                survey.valid += 1;
                survey.agent_steps += w;
            }
            Err(e) => survey.invalid.push((p, e)),
        }
    }
    survey
}

/// A duration for the estimate, s → "40 s", "12 min", "3.5 h", "2.1 days".
fn duration_text(s: f64) -> String {
    match s {
        s if s < 90.0 => format!("{s:.0} s"),
        s if s < 5400.0 => format!("{:.0} min", s / 60.0),
        s if s < 172_800.0 => format!("{:.1} h", s / 3600.0),
        s => format!("{:.1} days", s / 86_400.0),
    }
}

pub fn check_study(path: &Path, json: bool) -> Result<ExitCode, CliError> {
    let study = study::load(path)?;
    let survey = survey(&study);
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let rate = match study.plant {
        PlantKind::Physics => PHYSICS_RATE,
        PlantKind::Kinematic => KINEMATIC_RATE,
    };
    let seconds = survey.agent_steps / (rate * cores as f64);
    let points = study.points.len();
    if json {
        let document = json!({
            "study": path.display().to_string(),
            "base": study.base_name,
            "plant": study.plant.name(),
            "points": points,
            "seeds": study.seeds,
            "runs": study.runs(),
            "valid_points": survey.valid,
            "invalid_points": survey.invalid.len(),
            "agent_steps": survey.agent_steps,
            "estimated_s": seconds,
            "cores": cores,
            "invalid": survey.invalid.iter().take(LISTED).map(|(p, e)| json!({"point": p, "error": e})).collect::<Vec<_>>(),
        });
        let text = serde_json::to_string_pretty(&document).map_err(|e| CliError::Failed(e.to_string()))?;
        super::emit_json(&format!("{text}\n"))?;
    } else {
        let mut out = String::new();
        let shape: Vec<String> = study.axes.iter().map(|a| a.values.len().to_string()).collect();
        let shape = match (&study.sample, shape.is_empty()) {
            (Some(s), true) => format!("{} sampled", s.count),
            (Some(s), false) => format!("{} × {} sampled", shape.join(" × "), s.count),
            (None, _) => shape.join(" × "),
        };
        let verdict = if survey.valid == 0 { "no valid point" } else { "ok" };
        say!(out, "{}: {verdict} — a study of {} on the {} plant", path.display(), study.base_name, study.plant.name());
        say!(out, "  {points} points ({shape}) × {} seeds = {} runs", study.seeds, study.runs());
        for a in &study.axes {
            let shown: Vec<String> = a.values.iter().take(6).map(ToString::to_string).collect();
            let more = if a.values.len() > 6 { ", …" } else { "" };
            say!(out, "  axis {}: {} values ({}{more})", a.key, a.values.len(), shown.join(", "));
        }
        if let Some(s) = &study.sample {
            for (k, lo, hi) in &s.uniform {
                say!(out, "  sampled {k}: uniform in [{lo}, {hi}], {} draws (seed {})", s.count, s.seed);
            }
        }
        say!(
            out,
            "  work: {:.3e} agent-steps in the valid points' runs, about {} on {cores} core(s) at {:.1} M agent-steps/s each",
            survey.agent_steps,
            duration_text(seconds),
            rate / 1e6
        );
        if survey.invalid.is_empty() {
            say!(out, "  every point is valid");
        } else {
            say!(out, "  invalid points: {} of {points}", survey.invalid.len());
            for (p, e) in survey.invalid.iter().take(LISTED) {
                say!(out, "    point {p}: {e}");
            }
            if survey.invalid.len() > LISTED {
                say!(out, "    … and {} more", survey.invalid.len() - LISTED);
            }
        }
        super::emit(&out)?;
    }
    if survey.valid == 0 {
        let first = survey.invalid.first().map_or_else(String::new, |(p, e)| format!(": point {p}: {e}"));
        return Err(CliError::Input(format!("{}: no point of the study is valid{first}", path.display())));
    }
    Ok(ExitCode::SUCCESS)
}
