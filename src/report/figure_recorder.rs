//! Collects what `plot.svg` draws while a run goes: thinned trajectories,
//! formation snapshots at four instants, and per-step coverage and errors.

use super::figure::{AgentPose, FigureData, MAX_RASTER_ROWS, Snapshot};
use crate::formation::Leaders;
use crate::geometry::Vec2;
use crate::sim::{Observer, StepView};
use crate::world::Scenario;

/// Agents whose trajectories are drawn at most.
pub const MAX_DRAWN_PATHS: usize = 300;
/// Points kept per trajectory at most.
pub const MAX_PATH_POINTS: usize = 1500;

/// An [`Observer`] that fills a [`FigureData`].
pub struct FigureRecorder {
    data: FigureData,
    leaders: Leaders,
    snapshot_times: Vec<f64>,
    next_snapshot: usize,
    stride: usize,
    seen: usize,
}

impl FigureRecorder {
    #[must_use]
    pub fn new(s: &Scenario) -> Self {
        let views = (s.duration / s.dt / s.record_every as f64).ceil().max(1.0) as usize;
        let settle = if s.settle_time > 0.0 { s.settle_time } else { s.duration / 3.0 };
        let title = format!("{} ({} agents)", s.name, s.slots.len());
        let data = FigureData {
            title,
            agent_paths: vec![Vec::new(); s.slots.len().min(MAX_DRAWN_PATHS)],
            sensor: s.agent.sensor,
            agent_radius: s.agent.radius,
            obstacles: s.obstacles.clone(),
            has_target: s.target.is_some() && s.agent.sensor.is_some(),
            settle_time: s.settle_time,
            ..FigureData::default()
        };
        Self {
            data,
            leaders: s.leaders.clone(),
            snapshot_times: vec![0.0, settle, 0.5 * (settle + s.duration), s.duration],
            next_snapshot: 0,
            stride: views.div_ceil(MAX_PATH_POINTS),
            seen: 0,
        }
    }

    /// The figure's data, complete.
    #[must_use]
    pub fn finish(self) -> FigureData {
        self.data
    }
}

impl Observer for FigureRecorder {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        let d = &mut self.data;
        let leaders = self.leaders.at(v.time);
        let keep_point = self.seen % self.stride == 0;
        self.seen += 1;
        if keep_point {
            for (i, path) in d.agent_paths.iter_mut().enumerate() {
                path.push(Vec2::new(v.x[i], v.y[i]));
            }
            match &v.target {
                Some(t) => d.target_path.push(t.position),
                None => d.leader_path.push(leaders.first.position),
            }
        }
        d.times.push(v.time);
        let sees = v.sees_target.unwrap_or(&[]);
        let mut rows = 0u64;
        for (i, _) in sees.iter().enumerate().take(MAX_RASTER_ROWS).filter(|&(_, &s)| s) {
            rows |= 1 << i;
        }
        d.seen_rows.push(rows);
        d.seen_count.push(sees.iter().filter(|&&s| s).count() as u32);
        let worst_distance =
            v.distance_error.iter().zip(v.slot_distance).map(|(e, dist)| (e / dist).abs()).fold(0.0, f64::max);
        let worst_angle = v.angle_error.iter().map(|e| e.abs().to_degrees()).fold(0.0, f64::max);
        d.errors.push((worst_distance, worst_angle));
        // Snapshot at the first view at or after each chosen instant (the last at the end).
        while self.next_snapshot < self.snapshot_times.len()
            && (v.time + 1e-9 >= self.snapshot_times[self.next_snapshot] || self.next_snapshot == 0)
        {
            let agents = (0..v.x.len())
                .map(|i| AgentPose {
                    position: Vec2::new(v.x[i], v.y[i]),
                    heading: v.heading[i],
                    sees_target: v.sees_target.is_some_and(|s| s[i]),
                })
                .collect();
            d.snapshots.push(Snapshot {
                time: v.time,
                agents,
                target: v.target.map(|t| t.position),
                leaders: [leaders.first.position, leaders.second.position],
            });
            self.next_snapshot += 1;
        }
        Ok(())
    }
}
