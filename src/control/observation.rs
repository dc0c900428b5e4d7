//! A fixed-shape observation of each agent and the team's reward, for
//! learning code (`vigil.env`). Everything is in the agent's own frame —
//! x forward along its heading h = (cos θ, sin θ), y to its left — and
//! relative to it, so a policy learnt at one place works at another:
//!
//! | index | value |
//! | --- | --- |
//! | 0, 1 | its speed v (m/s) and turn rate ω (rad/s) |
//! | 2 | 1 when the team knows a target, else 0 (and 3–6 are 0) |
//! | 3, 4 | the target's position, relative (m) |
//! | 5, 6 | the target's velocity, relative to the agent's (m/s) |
//! | 7, 8 | its slot point (its goal in a navigation task), relative (m) |
//! | 9, 10 | the slot point's velocity, relative to the agent's (m/s) |
//! | 11 + 5j … 15 + 5j | its j-th nearest live neighbour within the sensing range: position (2, m), velocity (2, m/s), relative, and 1 (all 0 when there is none) |
//!
//! Its width is `11 + 5k` for k neighbours. The team's reward for a step
//! is 1 when some footprint held the target after it (0 otherwise), or,
//! in a world without a target and sensors, minus the mean distance of
//! the live agents to their slot points (m); less `contact_penalty` per
//! contact that started in the step.

use super::TeamView;
use super::nearest::NearestGrid;
use crate::geometry::Vec2;

/// Width of an agent's observation with `neighbours` neighbours.
#[must_use]
pub const fn width(neighbours: usize) -> usize {
    11 + 5 * neighbours
}

/// Scratch the observations reuse from call to call.
#[derive(Debug, Default, Clone)]
pub struct Observations {
    grid: NearestGrid,
    x: Vec<f64>,
    y: Vec<f64>,
    near: Vec<(f64, usize)>,
}

impl Observations {
    /// Every agent's observation with `neighbours` neighbours, row by row
    /// into `out` (`view.len() × width(neighbours)` values).
    pub fn observe(&mut self, view: &TeamView<'_>, neighbours: usize, out: &mut [f32]) {
        let w = width(neighbours);
        assert_eq!(out.len(), view.len() * w, "one row of width(neighbours) per agent");
        self.x.clear();
        self.y.clear();
        self.x.extend(view.agents.iter().map(|a| a.position.x));
        self.y.extend(view.agents.iter().map(|a| a.position.y));
        self.grid.build(&self.x, &self.y, view.alive);
        let velocity = |i: usize| {
            let a = &view.agents[i];
            a.speed * Vec2::new(a.sin_cos.1, a.sin_cos.0)
        };
        for (i, row) in out.chunks_exact_mut(w).enumerate() {
            let a = &view.agents[i];
            let (sin, cos) = a.sin_cos;
            // Into the agent's frame: forward, left.
            let body = |v: Vec2| [(cos * v.x + sin * v.y) as f32, (cos * v.y - sin * v.x) as f32];
            let own = velocity(i);
            row.fill(0.0);
            row[0] = a.speed as f32;
            row[1] = view.turn_rates[i] as f32;
            if let Some(t) = view.target {
                row[2] = 1.0;
                row[3..5].copy_from_slice(&body(t.position - a.position));
                row[5..7].copy_from_slice(&body(t.velocity - own));
            }
            let slot = view.slots[i].point(view.leaders);
            row[7..9].copy_from_slice(&body(slot.position - a.position));
            row[9..11].copy_from_slice(&body(slot.velocity - own));
            self.grid.nearest(&self.x, &self.y, i, neighbours, view.sensing_range, &mut self.near);
            for (j, &(_, other)) in self.near.iter().enumerate() {
                let cell = &mut row[11 + 5 * j..16 + 5 * j];
                cell[0..2].copy_from_slice(&body(view.agents[other].position - a.position));
                cell[2..4].copy_from_slice(&body(velocity(other) - own));
                cell[4] = 1.0;
            }
        }
    }
}

/// The team's reward for a step after which some footprint held the
/// target (`covered`; None: no target or no sensors) and `contacts`
/// contacts started (see the module docs).
#[must_use]
pub fn team_reward(view: &TeamView<'_>, covered: Option<bool>, contacts: u64, contact_penalty: f64) -> f64 {
    let task = match covered {
        Some(c) => f64::from(u8::from(c)),
        None => {
            let (mut sum, mut live) = (0.0, 0usize);
            for i in (0..view.len()).filter(|&i| view.alive[i]) {
                sum += (view.slot_point(i) - view.agents[i].position).norm();
                live += 1;
            }
            if live == 0 { 0.0 } else { -sum / live as f64 }
        }
    };
    task - contact_penalty * contacts as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::{HeadingVectorState, LeaderState, Path, Slot};

    #[test]
    fn an_observation_is_in_the_agents_frame() {
        // Agent 0 at (1, 1) heading +y at 2 m/s; agent 1 at (1, 3) still;
        // agent 2 dead; the target at (0, 1) moving +x at 1 m/s.
        let agents = [
            HeadingVectorState { position: Vec2::new(1.0, 1.0), speed: 2.0, sin_cos: (1.0, 0.0) },
            HeadingVectorState { position: Vec2::new(1.0, 3.0), speed: 0.0, sin_cos: (0.0, 1.0) },
            HeadingVectorState { position: Vec2::new(1.0, 1.5), speed: 0.0, sin_cos: (0.0, 1.0) },
        ];
        let line = Path::Line { start: Vec2::new(0.0, 0.0), velocity: Vec2::new(0.0, 0.0) };
        let leader = line.at(0.0);
        let second = Path::Line { start: Vec2::new(1.0, 0.0), velocity: Vec2::new(0.0, 0.0) }.at(0.0);
        let leaders = LeaderState::from_points(leader, second).unwrap();
        let target = Path::Line { start: Vec2::new(0.0, 1.0), velocity: Vec2::new(1.0, 0.0) }.at(0.0);
        let slots = [Slot::new(2.0, 0.0); 3];
        let view = TeamView {
            time: 0.0,
            hold: 0.01,
            agents: &agents,
            turn_rates: &[0.5, 0.0, 0.0],
            alive: &[true, true, false],
            slots: &slots,
            leaders: &leaders,
            target: Some(target),
            sensing_range: 10.0,
        };
        let mut out = vec![0.0_f32; 3 * width(2)];
        Observations::default().observe(&view, 2, &mut out);
        let row = &out[..width(2)];
        let close = |got: &[f32], want: &[f32]| got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-6);
        assert!(close(&row[0..3], &[2.0, 0.5, 1.0]));
        // The target 1 m to the agent's left... its (1, −2) m/s relative
        // velocity is 2 m/s backwards and 1 m/s to the right.
        assert!(close(&row[3..7], &[0.0, 1.0, -2.0, -1.0]), "{:?}", &row[3..7]);
        // Slot point (2, 0): 1 m to the right, 1 m back.
        assert!(close(&row[7..11], &[-1.0, -1.0, -2.0, 0.0]), "{:?}", &row[7..11]);
        // One live neighbour, 2 m ahead; the dead one is not seen.
        assert!(close(&row[11..16], &[2.0, 0.0, -2.0, 0.0, 1.0]), "{:?}", &row[11..16]);
        assert!(row[16..21].iter().all(|&v| v == 0.0));
        assert_eq!(team_reward(&view, Some(true), 2, 0.5), 0.0);
        let mean = ((1.0f64 + 1.0).sqrt() + (1.0f64 + 9.0).sqrt()) / 2.0;
        assert!((team_reward(&view, None, 0, 0.5) + mean).abs() < 1e-12);
    }
}
