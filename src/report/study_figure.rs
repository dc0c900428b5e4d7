//! A study's `plot.svg`: one panel per `[[figure]]`, the metric's median
//! over the runs at each x (pooled over the axes the figure does not name)
//! with its p05–p95 band, one line per value of `group`. Where x is
//! `formation.agents`, the base world's naive count, N_I* (or N_II*) and
//! the exact count are marked.

use std::fmt::Write;

use super::figure::escape;
use super::study::{point_values, value_text};
use crate::study::aggregate::quantile;
use crate::study::file::number;
use crate::study::{Figure, RunRecord, Study};

const WIDTH: f64 = 900.0;
const PANEL_HEIGHT: f64 = 380.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 190.0;
const PALETTE: [&str; 8] = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"];

/// Counts to mark on a `formation.agents` axis: (label, N).
pub type Marks = Vec<(String, usize)>;

/// The base world's ring counts, for the marks.
#[must_use]
pub fn agent_marks(study: &Study) -> Marks {
    let Ok(base) = crate::world::parse(&study.base_text, &study.base_path.display().to_string(), Default::default())
    else {
        return Vec::new();
    };
    let Some(plan) = base.plan_request().and_then(|r| r.build().ok()) else {
        return Vec::new();
    };
    let mut marks = vec![(format!("naive {}", plan.naive), plan.naive)];
    if let (Some(n), Some(rule)) = (plan.paper, plan.paper_rule) {
        marks.push((format!("paper {n}, {rule}"), n));
    }
    marks.push((format!("exact {}", plan.exact), plan.exact));
    marks
}

/// (median, p05, p95) of the `y` metric at each x, for one group.
type Series = Vec<(f64, f64, f64, f64)>;

/// The distinct values of `key` over the points, in first-seen order.
fn distinct(study: &Study, key: &str) -> Vec<toml::Value> {
    let mut out: Vec<toml::Value> = Vec::new();
    for p in &study.points {
        if let Some((_, v)) = p.iter().find(|(k, _)| k == key)
            && !out.contains(v)
        {
            out.push(v.clone());
        }
    }
    out
}

/// The index of each point's value of `key` among `values`.
fn value_index(study: &Study, key: &str, values: &[toml::Value]) -> Vec<Option<usize>> {
    study
        .points
        .iter()
        .map(|p| p.iter().find(|(k, _)| k == key).and_then(|(_, v)| values.iter().position(|x| x == v)))
        .collect()
}

/// (x, median, p05, p95) at each x with runs, for one group, in x order.
fn series(
    per_point: &[Vec<f64>],
    x_of: &[Option<usize>],
    group_of: Option<(&[Option<usize>], usize)>,
    xs: &[toml::Value],
) -> Series {
    let numeric = xs.iter().all(|v| number(v).is_some());
    let mut pooled: Vec<Vec<f64>> = vec![Vec::new(); xs.len()];
    for (p, values) in per_point.iter().enumerate() {
        let Some(x) = x_of[p] else { continue };
        if group_of.is_some_and(|(groups, g)| groups[p] != Some(g)) {
            continue;
        }
        pooled[x].extend_from_slice(values);
    }
    let mut out: Series = pooled
        .into_iter()
        .enumerate()
        .filter(|(_, v)| !v.is_empty())
        .map(|(i, mut v)| {
            v.sort_by(f64::total_cmp);
            let at = if numeric { number(&xs[i]).unwrap_or(i as f64) } else { i as f64 };
            (at, quantile(&v, 0.5), quantile(&v, 0.05), quantile(&v, 0.95))
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Round ticks covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / 5.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step =
        [1.0, 2.0, 2.5, 5.0, 10.0].iter().map(|m| m * magnitude).find(|s| span / s <= 6.0).unwrap_or(magnitude * 10.0);
    let first = (lo / step).ceil() * step;
    (0..=((hi - first) / step + 1e-9).floor() as usize).map(|k| first + step * k as f64).collect()
}

/// The whole figure.
#[must_use]
pub fn render(study: &Study, records: &[RunRecord], marks: &Marks) -> String {
    let panels = study.figures.len().max(1);
    let height = PANEL_HEIGHT * panels as f64 + 40.0;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        svg,
        r#"<text x="{LEFT}" y="24" font-size="15">{} — {} runs, {} points × {} seeds</text>"#,
        escape(&study.file_name()),
        study.runs(),
        study.points.len(),
        study.seeds
    );
    if study.figures.is_empty() {
        let _ = writeln!(
            svg,
            r#"<text x="{LEFT}" y="60">No [[figure]] in the study: see runs.csv and aggregate.csv.</text>"#
        );
    }
    for (k, f) in study.figures.iter().enumerate() {
        panel(&mut svg, study, records, f, 40.0 + PANEL_HEIGHT * k as f64, marks);
    }
    svg.push_str("</svg>\n");
    svg
}

fn panel(svg: &mut String, study: &Study, records: &[RunRecord], f: &Figure, top: f64, marks: &Marks) {
    let xs = distinct(study, &f.x);
    let numeric = xs.iter().all(|v| number(v).is_some());
    let groups: Vec<Option<toml::Value>> = match &f.group {
        Some(g) => distinct(study, g).into_iter().map(Some).collect(),
        None => vec![None],
    };
    let per_point = point_values(study, records, &f.y);
    let x_of = value_index(study, &f.x, &xs);
    let group_values: Vec<toml::Value> = groups.iter().flatten().cloned().collect();
    let group_of = f.group.as_ref().map(|g| value_index(study, g, &group_values));
    let all: Vec<(Option<toml::Value>, Series)> = groups
        .iter()
        .enumerate()
        .map(|(k, g)| (g.clone(), series(&per_point, &x_of, group_of.as_deref().map(|v| (v, k)), &xs)))
        .collect();
    let sampled = study.sample.as_ref().is_some_and(|s| s.uniform.iter().any(|u| u.0 == f.x));
    let (plot_top, plot_h) = (top + 30.0, PANEL_HEIGHT - 90.0);
    let plot_w = WIDTH - LEFT - RIGHT;
    let (mut x_lo, mut x_hi) = if numeric {
        let v: Vec<f64> = xs.iter().filter_map(number).collect();
        (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    } else {
        (0.0, xs.len().saturating_sub(1) as f64)
    };
    let marks: &[(String, usize)] = if f.x == "formation.agents" && numeric { marks } else { &[] };
    for (_, n) in marks {
        x_lo = x_lo.min(*n as f64);
        x_hi = x_hi.max(*n as f64);
    }
    if x_hi.partial_cmp(&x_lo) != Some(std::cmp::Ordering::Greater) {
        (x_lo, x_hi) = (x_lo - 1.0, x_hi + 1.0);
    }
    let ys = all.iter().flat_map(|(_, s)| s.iter().flat_map(|&(_, m, a, b)| [m, a, b]));
    let (mut y_lo, mut y_hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| (lo.min(y), hi.max(y)));
    if !y_lo.is_finite() {
        (y_lo, y_hi) = (0.0, 1.0);
    }
    if y_hi.partial_cmp(&y_lo) != Some(std::cmp::Ordering::Greater) {
        let pad = if y_lo == 0.0 { 1.0 } else { 0.1 * y_lo.abs() };
        (y_lo, y_hi) = (y_lo - pad, y_hi + pad);
    }
    let pad = 0.05 * (y_hi - y_lo);
    (y_lo, y_hi) = (y_lo - pad, y_hi + pad);
    let px = |x: f64| LEFT + (x - x_lo) / (x_hi - x_lo) * plot_w;
    let py = |y: f64| plot_top + plot_h - (y - y_lo) / (y_hi - y_lo) * plot_h;
    let title = match &f.group {
        Some(g) => format!("{} against {}, by {} (median, p05–p95)", f.y, f.x, g),
        None => format!("{} against {} (median, p05–p95)", f.y, f.x),
    };
    let _ = writeln!(svg, r#"<text x="{LEFT}" y="{:.1}" font-size="13">{}</text>"#, top + 18.0, escape(&title));
    let _ = writeln!(
        svg,
        r##"<rect x="{LEFT}" y="{plot_top:.1}" width="{plot_w:.1}" height="{plot_h:.1}" fill="none" stroke="#999"/>"##
    );
    for t in ticks(y_lo, y_hi) {
        let _ = writeln!(
            svg,
            r##"<line x1="{LEFT}" x2="{:.1}" y1="{y:.1}" y2="{y:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
            LEFT + plot_w,
            LEFT - 6.0,
            py(t) + 4.0,
            trim(t),
            y = py(t),
        );
    }
    let x_ticks: Vec<(f64, String)> = if numeric {
        if xs.len() <= 12 {
            xs.iter().filter_map(|v| number(v).map(|n| (n, value_text(v)))).collect()
        } else {
            ticks(x_lo, x_hi).into_iter().map(|t| (t, trim(t))).collect()
        }
    } else {
        xs.iter().enumerate().map(|(i, v)| (i as f64, value_text(v))).collect()
    };
    for (x, label) in &x_ticks {
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            px(*x),
            plot_top + plot_h + 16.0,
            escape(label)
        );
    }
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
        LEFT + plot_w / 2.0,
        plot_top + plot_h + 34.0,
        escape(&f.x)
    );
    {
        for (k, (label, n)) in marks.iter().enumerate() {
            let x = px(*n as f64);
            let _ = writeln!(
                svg,
                r##"<line x1="{x:.1}" x2="{x:.1}" y1="{plot_top:.1}" y2="{:.1}" stroke="#555" stroke-dasharray="4 3"/><text x="{:.1}" y="{:.1}" fill="#333">{}</text>"##,
                plot_top + plot_h,
                x + 4.0,
                plot_top + 14.0 + 14.0 * k as f64,
                escape(label)
            );
        }
    }
    for (g, (group, s)) in all.iter().enumerate() {
        let colour = PALETTE[g % PALETTE.len()];
        if s.is_empty() {
            continue;
        }
        let band: Vec<String> = s
            .iter()
            .map(|&(x, _, lo, _)| format!("{:.1},{:.1}", px(x), py(lo)))
            .chain(s.iter().rev().map(|&(x, _, _, hi)| format!("{:.1},{:.1}", px(x), py(hi))))
            .collect();
        // A sampled x is a cloud, not a curve: points only.
        if !sampled {
            let _ = writeln!(
                svg,
                r#"<polygon points="{}" fill="{colour}" fill-opacity="0.18" stroke="none"/>"#,
                band.join(" ")
            );
            let line: Vec<String> = s.iter().map(|&(x, m, _, _)| format!("{:.1},{:.1}", px(x), py(m))).collect();
            let _ = writeln!(
                svg,
                r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="1.8"/>"#,
                line.join(" ")
            );
        }
        for &(x, m, _, _) in s {
            let _ = writeln!(svg, r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{colour}"/>"#, px(x), py(m));
        }
        // The group's key heads the legend; each line shows its value.
        let label = match group {
            Some(v) => value_text(v),
            None => f.y.clone(),
        };
        if g == 0
            && let Some(k) = &f.group
        {
            let _ = writeln!(
                svg,
                r#"<text x="{:.1}" y="{:.1}" font-size="11">{}</text>"#,
                LEFT + plot_w + 14.0,
                plot_top - 4.0,
                escape(k)
            );
        }
        let ly = plot_top + 10.0 + 16.0 * g as f64;
        let lx = LEFT + plot_w + 14.0;
        let _ = writeln!(
            svg,
            r#"<line x1="{lx:.1}" x2="{:.1}" y1="{ly:.1}" y2="{ly:.1}" stroke="{colour}" stroke-width="2"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            lx + 18.0,
            lx + 24.0,
            ly + 4.0,
            escape(&label)
        );
    }
}

/// A tick label without binary noise.
fn trim(v: f64) -> String {
    let text = format!("{v:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" { "0".to_owned() } else { text.to_owned() }
}
