//! Collects what `plot.svg` draws while a run goes: thinned trajectories,
//! formation snapshots at four instants, and per-step coverage and errors.

use super::figure::{AgentPose, FigureData, MAX_FILTER_MARKS, MAX_RASTER_ROWS, Snapshot};
use crate::geometry::Vec2;
use crate::sim::{Observer, StepView};
use crate::world::Scenario;

/// Agents whose trajectories are drawn at most.
pub const MAX_DRAWN_PATHS: usize = 300;
/// Agents drawn in each formation snapshot at most: a larger team's every
/// k-th, the title says which.
pub const MAX_SNAPSHOT_AGENTS: usize = 2000;
/// Points kept per trajectory at most.
pub const MAX_PATH_POINTS: usize = 1500;
/// Columns of the coverage and error timeline at most; past it, neighbouring
/// columns merge so memory stays bounded however long the run. A merged
/// column keeps the fewest agents seeing (so the "any agent" row keeps every
/// gap), the worst errors, and in each agent's row whether it saw the target
/// at any time in the column.
pub const MAX_TIMELINE: usize = 8192;

/// Every how many agents a snapshot draws one, for a team of `n`: 1 up to
/// [`MAX_SNAPSHOT_AGENTS`], else the least stride that keeps under it and
/// shares no factor with `n` (so a team laid out in rings is not sampled
/// at the same few angles of every ring).
fn snapshot_stride(n: usize) -> usize {
    let mut k = n.div_ceil(MAX_SNAPSHOT_AGENTS).max(1);
    if k == 1 {
        return 1;
    }
    let gcd = |mut a: usize, mut b: usize| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    };
    while gcd(k, n) != 1 {
        k += 1;
    }
    k
}

/// Halves the timeline by merging neighbouring columns.
fn compact(d: &mut FigureData) {
    let pairs = d.times.len() / 2;
    for k in 0..pairs {
        let (a, b) = (2 * k, 2 * k + 1);
        d.times[k] = d.times[a];
        d.seen_rows[k] = d.seen_rows[a] | d.seen_rows[b];
        d.seen_count[k] = d.seen_count[a].min(d.seen_count[b]);
        d.hidden_rows[k] = d.hidden_rows[a] | d.hidden_rows[b];
        d.occluded[k] = d.occluded[a] || d.occluded[b];
        d.errors[k] = (d.errors[a].0.max(d.errors[b].0), d.errors[a].1.max(d.errors[b].1));
    }
    let keep = if d.times.len() % 2 == 1 {
        let last = d.times.len() - 1;
        d.times[pairs] = d.times[last];
        d.seen_rows[pairs] = d.seen_rows[last];
        d.seen_count[pairs] = d.seen_count[last];
        d.hidden_rows[pairs] = d.hidden_rows[last];
        d.occluded[pairs] = d.occluded[last];
        d.errors[pairs] = d.errors[last];
        pairs + 1
    } else {
        pairs
    };
    d.times.truncate(keep);
    d.seen_rows.truncate(keep);
    d.seen_count.truncate(keep);
    d.hidden_rows.truncate(keep);
    d.occluded.truncate(keep);
    d.errors.truncate(keep);
}

/// An [`Observer`] that fills a [`FigureData`].
pub struct FigureRecorder {
    data: FigureData,
    snapshot_times: Vec<f64>,
    next_snapshot: usize,
    stride: usize,
    seen: usize,
    /// Views per timeline column, and views already in the last column.
    bin: usize,
    filled: usize,
}

impl FigureRecorder {
    #[must_use]
    pub fn new(s: &Scenario) -> Self {
        let views = (s.duration / s.dt / s.record_every as f64).ceil().max(1.0) as usize;
        // The run ends at steps × dt, which rounding may put just before `duration`.
        let end = crate::sim::run::step_count(s) as f64 * s.dt;
        let settle = if s.settle_time > 0.0 { s.settle_time.min(end) } else { end / 3.0 };
        let every = snapshot_stride(s.slots.len());
        let title = if every > 1 {
            format!("{} ({} agents; one in {every} drawn in the snapshots)", s.name, s.slots.len())
        } else {
            format!("{} ({} agents)", s.name, s.slots.len())
        };
        let data = FigureData {
            title,
            agent_paths: vec![Vec::new(); s.slots.len().min(MAX_DRAWN_PATHS)],
            sensor: s.agent.sensor,
            agent_radius: s.agent.radius,
            obstacles: s.obstacles.clone(),
            has_target: s.target.is_some() && s.agent.sensor.is_some(),
            settle_time: s.settle_time,
            events: s
                .events
                .iter()
                .map(|e| {
                    let who = e.kind.agent().map_or_else(String::new, |a| format!(" {a}"));
                    (e.at, format!("{}{who}", e.kind.name()))
                })
                .collect(),
            filter_marks: s.safety.map(|_| Vec::new()),
            goals: s.navigation.as_ref().map_or_else(Vec::new, |n| n.goals.clone()),
            goal_tolerance: s.navigation.as_ref().map_or(0.0, |n| n.tolerance),
            ..FigureData::default()
        };
        Self {
            data,
            snapshot_times: vec![0.0, settle, 0.5 * (settle + end), end],
            next_snapshot: 0,
            stride: views.div_ceil(MAX_PATH_POINTS),
            seen: 0,
            bin: 1,
            filled: 0,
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
        let leaders = v.leaders_used();
        let keep_point = self.seen.is_multiple_of(self.stride);
        self.seen += 1;
        if keep_point {
            for (i, path) in d.agent_paths.iter_mut().enumerate() {
                path.push(Vec2::new(v.x[i], v.y[i]));
            }
            match &v.target {
                Some(t) => d.target_path.push(t.position),
                // A navigation task's leaders are a placeholder: not drawn.
                None if !d.goals.is_empty() => {}
                None => d.leader_path.push(leaders.first.position),
            }
            if let Some(e) = &v.estimate {
                d.estimate_path.push(e.point.position);
            }
        }
        if let (Some(marks), Some(codes)) = (d.filter_marks.as_mut(), v.filtered) {
            for (i, _) in codes.iter().enumerate().take(MAX_DRAWN_PATHS).filter(|&(_, &c)| c != 0) {
                if marks.len() < MAX_FILTER_MARKS {
                    marks.push(Vec2::new(v.x[i], v.y[i]));
                }
            }
        }
        let sees = v.sees_target.unwrap_or(&[]);
        let mut rows = 0u64;
        for (i, _) in sees.iter().enumerate().take(MAX_RASTER_ROWS).filter(|&(_, &s)| s) {
            rows |= 1 << i;
        }
        let count = sees.iter().filter(|&&s| s).count() as u32;
        let blocked = v.blocked.unwrap_or(&[]);
        d.occlusion |= v.blocked.is_some();
        let mut hidden = 0u64;
        for (i, _) in blocked.iter().enumerate().take(MAX_RASTER_ROWS).filter(|&(_, &b)| b) {
            hidden |= 1 << i;
        }
        let occluded = count == 0 && blocked.iter().any(|&b| b);
        let worst_distance = if d.goals.is_empty() {
            v.distance_error.iter().zip(v.slot_distance).map(|(e, dist)| (e / dist).abs()).fold(0.0, f64::max)
        } else {
            // A navigation task: the distance to the goal, m.
            v.distance_error.iter().map(|e| e.abs()).fold(0.0, f64::max)
        };
        let worst_angle = v.angle_error.iter().map(|e| e.abs().to_degrees()).fold(0.0, f64::max);
        if self.filled == 0 {
            d.times.push(v.time);
            d.seen_rows.push(rows);
            d.seen_count.push(count);
            d.hidden_rows.push(hidden);
            d.occluded.push(occluded);
            d.errors.push((worst_distance, worst_angle));
        } else if let (Some(r), Some(c), Some(e), Some(h), Some(o)) = (
            d.seen_rows.last_mut(),
            d.seen_count.last_mut(),
            d.errors.last_mut(),
            d.hidden_rows.last_mut(),
            d.occluded.last_mut(),
        ) {
            // Merge into the open column: anyone who saw, the fewest who saw,
            // anyone hidden, any step seen only through walls, the worst errors.
            *r |= rows;
            *c = (*c).min(count);
            *h |= hidden;
            *o |= occluded;
            *e = (e.0.max(worst_distance), e.1.max(worst_angle));
        }
        self.filled = (self.filled + 1) % self.bin;
        if d.times.len() >= MAX_TIMELINE && self.filled == 0 {
            compact(d);
            self.bin *= 2;
        }
        // Snapshot at the first view at or after each chosen instant (the last at the end).
        while self.next_snapshot < self.snapshot_times.len()
            && (v.time + 1e-9 >= self.snapshot_times[self.next_snapshot] || self.next_snapshot == 0)
        {
            let every = snapshot_stride(v.x.len());
            let agents = (0..v.x.len())
                .step_by(every)
                .map(|i| AgentPose {
                    index: i,
                    position: Vec2::new(v.x[i], v.y[i]),
                    heading: v.heading.angle(i),
                    sees_target: v.sees_target.is_some_and(|s| s[i]),
                    blocked: v.blocked.is_some_and(|b| b[i]),
                    estimate: v.agent_estimates.and_then(|e| e.positions.get(i).copied()),
                })
                .collect();
            d.snapshots.push(Snapshot {
                time: v.time,
                agents,
                target: v.target.map(|t| t.position),
                leaders: [leaders.first.position, leaders.second.position],
                estimate: v.estimate.map(|e| (e.point.position, e.position_covariance)),
            });
            self.next_snapshot += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_large_teams_snapshot_samples_every_angle_of_its_rings() {
        assert_eq!(snapshot_stride(1), 1);
        assert_eq!(snapshot_stride(MAX_SNAPSHOT_AGENTS), 1);
        for (n, per_ring) in [(100_000, 100), (2001, 23), (50_000, 50)] {
            let k = snapshot_stride(n);
            assert!(n.div_ceil(k) <= MAX_SNAPSHOT_AGENTS, "n {n}: stride {k}");
            // Slot j of each ring (index mod per_ring): the sample reaches them all.
            let mut hit = vec![false; per_ring];
            for i in (0..n).step_by(k) {
                hit[i % per_ring] = true;
            }
            assert!(hit.iter().all(|&h| h), "n {n}, {per_ring} a ring: stride {k} misses angles");
        }
    }
}
