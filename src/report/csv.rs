//! `trajectory.csv`: one row per agent per recorded step, plus the target's
//! row, streamed to a temporary file that is renamed into place only when the
//! run completes.
//!
//! Columns: `t, agent, x, y, heading_deg, speed, turn_rate_deg_s, accel,
//! e_dist, e_angle_deg, sees_target`. Target rows have `agent = target` and
//! empty error columns. With `[tracking]` a last column `position_sigma`
//! joins, and `agent = estimate` rows give the team's estimate of the
//! target: its position, heading, speed and turn rate, and in
//! `position_sigma` the semi-major axis of its 1σ position ellipse (m);
//! the column is empty in the other rows. With per-agent estimates
//! (`[tracking] fusion = "local"` or `"ci"`) a column `estimate_error`
//! follows it: each agent's own estimate's distance from the target (m),
//! empty in the target's and the estimate's rows (the estimate's rows are
//! agent 0's). With `[safety] filter = "cbf"`
//! a last column `filtered` joins: 0 where the safety filter left the
//! agent's command alone that step, 1 where it changed it, 2 where no
//! command met every barrier (the braking fallback); empty in the target's
//! and the estimate's rows. Numbers are written in Rust's
//! shortest round-trip form, so equal runs give equal bytes; magnitudes
//! below 1e-6 (but 0) and from 1e16 up in exponent form ([`Num`]), so no
//! cell runs to hundreds of digits (a coasting agent's last speeds reach
//! 1e-279).

use std::io::Write;
use std::path::Path;

use super::atomic::{AtomicFile, Sealed};
use crate::sim::{Observer, StepView};

pub const HEADER: &str = "t,agent,x,y,heading_deg,speed,turn_rate_deg_s,accel,e_dist,e_angle_deg,sees_target\n";
/// The column that joins with `[tracking]`.
pub const TRACKING_COLUMN: &str = "position_sigma";
/// The column that joins with per-agent estimates.
pub const ESTIMATE_ERROR_COLUMN: &str = "estimate_error";
/// The column that joins with `[safety]`.
pub const SAFETY_COLUMN: &str = "filtered";

/// Which optional columns a trajectory has.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Columns {
    /// `position_sigma` and the estimate's rows (`[tracking]`).
    pub tracking: bool,
    /// `estimate_error` (per-agent estimates).
    pub estimate_error: bool,
    /// `filtered` (`[safety]`).
    pub filtered: bool,
}

impl Columns {
    /// The columns `scenario`'s trajectory has.
    #[must_use]
    pub fn of(scenario: &crate::world::Scenario) -> Self {
        Self {
            tracking: scenario.tracking.is_some(),
            estimate_error: scenario.tracking.is_some_and(|t| t.fusion.per_agent()),
            filtered: scenario.safety.is_some(),
        }
    }
}

/// Streams trajectory rows; commit with [`TrajectoryCsv::finish`].
pub struct TrajectoryCsv {
    file: AtomicFile,
    path: std::path::PathBuf,
    line: String,
    /// "," when the tracking column is there: the other rows' empty cell.
    tracking_cell: &'static str,
    /// "," when the estimate error's column is there: the target's and estimate's empty cell.
    estimate_error_cell: &'static str,
    /// "," when the filter's column is there: the target's and estimate's empty cell.
    filtered_cell: &'static str,
}

impl TrajectoryCsv {
    /// Starts `path` with the optional `columns`.
    pub fn create(path: &Path, columns: Columns) -> std::io::Result<Self> {
        let mut file = AtomicFile::create(path)?;
        let mut header = HEADER.trim_end().to_owned();
        if columns.tracking {
            header = format!("{header},{TRACKING_COLUMN}");
        }
        if columns.estimate_error {
            header = format!("{header},{ESTIMATE_ERROR_COLUMN}");
        }
        if columns.filtered {
            header = format!("{header},{SAFETY_COLUMN}");
        }
        file.write_all(format!("{header}\n").as_bytes())?;
        let cell = |on: bool| if on { "," } else { "" };
        Ok(Self {
            file,
            path: path.to_owned(),
            line: String::with_capacity(256),
            tracking_cell: cell(columns.tracking),
            estimate_error_cell: cell(columns.estimate_error),
            filtered_cell: cell(columns.filtered),
        })
    }

    /// The complete file, synced, ready to be renamed into place.
    pub fn finish(self) -> std::io::Result<Sealed> {
        self.file.seal()
    }
}

/// A number as trajectory.csv writes it: shortest round-trip digits, in
/// exponent form when its magnitude is below 1e-6 (but not 0) or at least
/// 1e16, plain otherwise. Either form reads back to the same f64.
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v != 0.0 && v.is_finite() && !(1e-6..1e16).contains(&v.abs()) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

/// `t` (s) to 12 significant digits, trailing zeros dropped: k·dt without
/// the noise of its binary product (0.9, not 0.8999999999999999), exact for
/// any step written with up to 12 digits.
pub fn time_text(t: f64) -> String {
    if t == 0.0 || !t.is_finite() {
        return format!("{t}");
    }
    let decimals = (11 - t.abs().log10().floor() as i64).clamp(0, 30) as usize;
    let text = format!("{t:.decimals$}");
    if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_owned() } else { text }
}

impl Observer for TrajectoryCsv {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        use std::fmt::Write as _;
        let t = time_text(v.time);
        for i in 0..v.x.len() {
            self.line.clear();
            let sees = v.sees_target.map_or("", |s| if s[i] { "1" } else { "0" });
            let _ = write!(
                self.line,
                "{t},{i},{},{},{},{},{},{},{},{},{sees}{}",
                Num(v.x[i]),
                Num(v.y[i]),
                Num(v.heading.angle(i).to_degrees()),
                Num(v.speed[i]),
                Num(v.turn_rate[i].to_degrees()),
                Num(v.accel[i]),
                Num(v.distance_error[i]),
                Num(v.angle_error[i].to_degrees()),
                self.tracking_cell,
            );
            if !self.estimate_error_cell.is_empty() {
                match v.estimate_error(i) {
                    Some(e) => {
                        let _ = write!(self.line, ",{}", Num(e));
                    }
                    None => self.line.push(','),
                }
            }
            if !self.filtered_cell.is_empty() {
                let code = v.filtered.and_then(|f| f.get(i)).copied().unwrap_or(0);
                let _ = write!(self.line, ",{code}");
            }
            self.line.push('\n');
            self.file
                .write_all(self.line.as_bytes())
                .map_err(|e| format!("cannot write {}: {e}", self.path.display()))?;
        }
        if let Some(target) = &v.target {
            self.line.clear();
            let speed = target.velocity.norm();
            let turn_rate = target.turn_rate();
            let _ = writeln!(
                self.line,
                "{t},target,{},{},{},{},{},0,,,{}{}{}",
                Num(target.position.x),
                Num(target.position.y),
                Num(crate::geometry::wrap_angle(target.heading).to_degrees()),
                Num(speed),
                Num(turn_rate.to_degrees()),
                self.tracking_cell,
                self.estimate_error_cell,
                self.filtered_cell,
            );
            self.file
                .write_all(self.line.as_bytes())
                .map_err(|e| format!("cannot write {}: {e}", self.path.display()))?;
        }
        if let Some(estimate) = &v.estimate {
            self.line.clear();
            let p = estimate.point;
            let _ = writeln!(
                self.line,
                "{t},estimate,{},{},{},{},{},0,,,,{}{}{}",
                Num(p.position.x),
                Num(p.position.y),
                Num(crate::geometry::wrap_angle(p.heading).to_degrees()),
                Num(estimate.speed),
                Num(estimate.turn_rate.to_degrees()),
                Num(estimate.position_sigma()),
                self.estimate_error_cell,
                self.filtered_cell,
            );
            self.file
                .write_all(self.line.as_bytes())
                .map_err(|e| format!("cannot write {}: {e}", self.path.display()))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::time_text;

    #[test]
    fn numbers_read_back_exactly_and_stay_short() {
        use super::Num;
        for v in [0.0, -0.0, 1.5, -2.25e-7, 6.857882189660159e-115, 5e-324, 1e-6, 9.99e-7, 1e16, 123456.789, -1e300] {
            let text = Num(v).to_string();
            assert_eq!(text.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{v} as {text}");
            assert!(text.len() <= 24, "{v} as {text}");
        }
        assert_eq!(Num(0.25).to_string(), "0.25");
        assert_eq!(Num(1e-6).to_string(), "0.000001");
        assert_eq!(Num(-2.5e-7).to_string(), "-2.5e-7");
        assert_eq!(Num(-0.0).to_string(), "-0");
    }

    #[test]
    fn times_print_as_their_step_multiples() {
        assert_eq!(time_text(90.0 * 0.01), "0.9");
        assert_eq!(time_text(8.0 * 0.0123456), "0.0987648");
        assert_eq!(time_text(26.0 / 256.0), "0.1015625");
        assert_eq!(time_text(1000.5), "1000.5");
        assert_eq!(time_text(0.0), "0");
        assert_eq!(time_text(12345.0 * 0.02), "246.9");
    }
}
