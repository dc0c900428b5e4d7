//! `trajectory.csv`: one row per agent per recorded step, plus the target's
//! row, streamed to a temporary file that is renamed into place only when the
//! run completes.
//!
//! Columns: `t, agent, x, y, heading_deg, speed, turn_rate_deg_s, accel,
//! e_dist, e_angle_deg, sees_target`. Target rows have `agent = target` and
//! empty error columns. Numbers are written in Rust's shortest round-trip
//! form, so equal runs give equal bytes.

use std::io::Write;
use std::path::Path;

use super::atomic::{AtomicFile, Sealed};
use crate::geometry::cross;
use crate::sim::{Observer, StepView};

pub const HEADER: &str = "t,agent,x,y,heading_deg,speed,turn_rate_deg_s,accel,e_dist,e_angle_deg,sees_target\n";

/// Streams trajectory rows; commit with [`TrajectoryCsv::finish`].
pub struct TrajectoryCsv {
    file: AtomicFile,
    line: String,
    /// Decimals that hold a multiple of the step exactly.
    decimals: usize,
}

impl TrajectoryCsv {
    /// Starts `path` for a run with steps of `dt` (s).
    pub fn create(path: &Path, dt: f64) -> std::io::Result<Self> {
        let mut file = AtomicFile::create(path)?;
        file.write_all(HEADER.as_bytes())?;
        // dt's own decimals and three more: k·dt printed without the noise
        // of its binary product (0.8999999999999999 for 90 × 0.01).
        let decimals = ((-dt.log10()).ceil().max(0.0) as usize + 3).min(17);
        Ok(Self { file, line: String::with_capacity(256), decimals })
    }

    /// The complete file, synced, ready to be renamed into place.
    pub fn finish(self) -> std::io::Result<Sealed> {
        self.file.seal()
    }
}

/// `t` (s) with `decimals` decimals, trailing zeros dropped.
fn time_text(t: f64, decimals: usize) -> String {
    let text = format!("{t:.decimals$}");
    if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_owned() } else { text }
}

impl Observer for TrajectoryCsv {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        use std::fmt::Write as _;
        let t = time_text(v.time, self.decimals);
        for i in 0..v.x.len() {
            self.line.clear();
            let sees = v.sees_target.map_or("", |s| if s[i] { "1" } else { "0" });
            let _ = writeln!(
                self.line,
                "{t},{i},{},{},{},{},{},{},{},{},{sees}",
                v.x[i],
                v.y[i],
                v.heading.angle(i).to_degrees(),
                v.speed[i],
                v.turn_rate[i].to_degrees(),
                v.accel[i],
                v.distance_error[i],
                v.angle_error[i].to_degrees(),
            );
            self.file.write_all(self.line.as_bytes()).map_err(|e| format!("cannot write trajectory.csv: {e}"))?;
        }
        if let Some(target) = &v.target {
            self.line.clear();
            let speed = target.velocity.norm();
            let turn_rate =
                if speed > 0.0 { cross(target.velocity, target.acceleration) / (speed * speed) } else { 0.0 };
            let _ = writeln!(
                self.line,
                "{t},target,{},{},{},{speed},{},0,,,",
                target.position.x,
                target.position.y,
                crate::geometry::wrap_angle(target.heading).to_degrees(),
                turn_rate.to_degrees(),
            );
            self.file.write_all(self.line.as_bytes()).map_err(|e| format!("cannot write trajectory.csv: {e}"))?;
        }
        Ok(())
    }
}
