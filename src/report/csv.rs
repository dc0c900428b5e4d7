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
}

impl TrajectoryCsv {
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut file = AtomicFile::create(path)?;
        file.write_all(HEADER.as_bytes())?;
        Ok(Self { file, line: String::with_capacity(256) })
    }

    /// The complete file, synced, ready to be renamed into place.
    pub fn finish(self) -> std::io::Result<Sealed> {
        self.file.seal()
    }
}

impl Observer for TrajectoryCsv {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        use std::fmt::Write as _;
        let t = v.time;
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
                target.heading.to_degrees(),
                turn_rate.to_degrees(),
            );
            self.file.write_all(self.line.as_bytes()).map_err(|e| format!("cannot write trajectory.csv: {e}"))?;
        }
        Ok(())
    }
}
