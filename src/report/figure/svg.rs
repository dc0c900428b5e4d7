//! The scales and helpers the panels share: [`View`] maps the plane to the
//! plan view (equal scale on both axes, y up), [`TimeAxis`] maps time to
//! the bottom panel's x and draws its ticks, [`nice_length`] picks round
//! steps for a scale bar or ticks, and [`escape`] makes text safe in SVG.

use std::fmt::Write;

use super::page::{MARGIN, WIDTH};
use crate::geometry::Vec2;

/// World-to-screen mapping of the plan view (equal scale on both axes, y up).
pub(super) struct View {
    min: Vec2,
    /// Pixels per metre.
    pub(super) scale: f64,
    left: f64,
    top: f64,
    height: f64,
}

impl View {
    pub(super) fn fit(points: impl Iterator<Item = Vec2>, left: f64, top: f64, width: f64, height: f64) -> Self {
        let (mut min, mut max) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
        for p in points.filter(|p| p.x.is_finite() && p.y.is_finite()) {
            min = min.inf(&p);
            max = max.sup(&p);
        }
        if !min.x.is_finite() {
            (min, max) = (Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0));
        }
        let span = (max - min).sup(&Vec2::repeat(1e-6));
        let scale = (width / span.x).min(height / span.y);
        // Centre the drawing in the panel.
        let used = span * scale;
        let left = left + 0.5 * (width - used.x);
        let top = top + 0.5 * (height - used.y);
        Self { min, scale, left, top, height: used.y }
    }

    pub(super) fn x(&self, p: Vec2) -> f64 {
        self.left + (p.x - self.min.x) * self.scale
    }

    pub(super) fn y(&self, p: Vec2) -> f64 {
        self.top + self.height - (p.y - self.min.y) * self.scale
    }

    fn point(&self, p: Vec2) -> String {
        format!("{:.1},{:.1}", self.x(p), self.y(p))
    }

    pub(super) fn polyline(&self, points: &[Vec2]) -> String {
        let mut s = String::with_capacity(points.len() * 12);
        for p in points {
            s.push_str(&self.point(*p));
            s.push(' ');
        }
        s
    }
}

/// Time axis of the bottom panel.
pub(super) struct TimeAxis {
    pub(super) left: f64,
    pub(super) width: f64,
    pub(super) t0: f64,
    t1: f64,
}

impl TimeAxis {
    pub(super) fn new(times: &[f64]) -> Self {
        let t0 = times.first().copied().unwrap_or(0.0);
        let t1 = times.last().copied().unwrap_or(1.0).max(t0 + 1e-9);
        Self { left: MARGIN + 70.0, width: WIDTH - 2.0 * MARGIN - 70.0, t0, t1 }
    }

    pub(super) fn x(&self, t: f64) -> f64 {
        self.left + (t - self.t0) / (self.t1 - self.t0) * self.width
    }

    pub(super) fn draw(&self, svg: &mut String, y: f64) {
        let _ = writeln!(
            svg,
            r#"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="black"/>"#,
            self.left,
            self.left + self.width
        );
        let step = nice_length((self.t1 - self.t0) / 8.0);
        let mut t = (self.t0 / step).ceil() * step;
        while t <= self.t1 + 1e-9 {
            let x = self.x(t);
            let _ = writeln!(
                svg,
                r#"<line x1="{x:.1}" y1="{y:.1}" x2="{x:.1}" y2="{:.1}" stroke="black"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{t}</text>"#,
                y + 4.0,
                y + 16.0
            );
            t += step;
        }
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="end">t (s)</text>"#,
            self.left + self.width,
            y + 30.0
        );
    }

    /// Runs of consecutive indices where `on(i)` holds, as (start, end) times.
    pub(super) fn runs(&self, times: &[f64], on: impl Fn(usize) -> bool) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let mut start = None;
        for i in 0..times.len() {
            let next = times.get(i + 1).copied().unwrap_or(times[i]);
            match (on(i), start) {
                (true, None) => start = Some(times[i]),
                (false, Some(s)) => {
                    out.push((s, times[i]));
                    start = None;
                }
                _ => {}
            }
            if i + 1 == times.len()
                && let Some(s) = start
            {
                out.push((s, next));
            }
        }
        out
    }
}

/// 1, 2 or 5 times a power of ten, near `x`.
pub(super) fn nice_length(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// Text for an SVG element: XML's special characters as entities, and
/// characters XML 1.0 does not allow (controls other than tab, newline and
/// carriage return) as U+FFFD.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if c.is_control() || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}
