//! The links among the agents at one step: a pair of live agents is linked
//! when within the radio's range (or always, for a complete topology) and,
//! with line of sight, when nothing stands between them.
//!
//! Range links come from a uniform grid of cells one range wide: a pair
//! within range lies in the same or adjacent cells, so each agent tests
//! the agents of nine cells, O(N·k) for k neighbours. Each agent's list is
//! ascending by index, whatever the grid's order.

use crate::geometry::Vec2;

/// Who may hear whom.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Topology {
    /// Pairs whose centres are at most this far apart (m).
    Range(f64),
    /// Every pair.
    Complete,
}

/// Each agent's linked agents, as one flat array.
#[derive(Debug, Clone, Default)]
pub struct Links {
    /// Agent i's links are `linked[start[i]..start[i + 1]]`, ascending.
    start: Vec<usize>,
    linked: Vec<u32>,
    /// Scratch: agents sorted by cell, and one agent's links as found.
    order: Vec<(i64, i64, u32)>,
    heard: Vec<u32>,
}

impl Links {
    /// Agent `i`'s linked agents at the last update, ascending.
    #[must_use]
    pub fn of(&self, i: usize) -> &[u32] {
        match (self.start.get(i), self.start.get(i + 1)) {
            (Some(&a), Some(&b)) => &self.linked[a..b],
            _ => &[],
        }
    }

    /// Links counted once per direction.
    #[must_use]
    pub fn directed(&self) -> usize {
        self.linked.len()
    }

    /// The links among `n` agents at `position(i)`, the live ones
    /// (`alive(i)`) only, under `topology`; `blocked(a, b)` says whether
    /// something stands between two positions (line of sight).
    pub fn update(
        &mut self,
        n: usize,
        topology: Topology,
        position: impl Fn(usize) -> Vec2,
        alive: impl Fn(usize) -> bool,
        blocked: impl Fn(Vec2, Vec2) -> bool,
    ) {
        self.start.clear();
        self.linked.clear();
        self.start.push(0);
        match topology {
            Topology::Complete => {
                for i in 0..n {
                    if alive(i) {
                        let p = position(i);
                        let heard = (0..n).filter(|&j| j != i && alive(j) && !blocked(p, position(j)));
                        self.linked.extend(heard.map(|j| j as u32));
                    }
                    self.start.push(self.linked.len());
                }
            }
            Topology::Range(range) => self.by_grid(n, range, &position, &alive, &blocked),
        }
    }

    fn by_grid(
        &mut self,
        n: usize,
        range: f64,
        position: &impl Fn(usize) -> Vec2,
        alive: &impl Fn(usize) -> bool,
        blocked: &impl Fn(Vec2, Vec2) -> bool,
    ) {
        let Self { start, linked, order, heard } = self;
        let cell = |p: Vec2| ((p.y / range).floor() as i64, (p.x / range).floor() as i64);
        order.clear();
        order.extend((0..n).filter(|&i| alive(i)).map(|i| {
            let (cy, cx) = cell(position(i));
            (cy, cx, i as u32)
        }));
        order.sort_unstable();
        let range_sq = range * range;
        let order = &*order;
        // The first entry of cell (cy, cx) or after it.
        let first = |cy: i64, cx: i64| order.partition_point(|&(y, x, _)| (y, x) < (cy, cx));
        for i in 0..n {
            if alive(i) {
                let p = position(i);
                let (cy, cx) = cell(p);
                heard.clear();
                for dy in -1..=1 {
                    let from = first(cy + dy, cx - 1);
                    for &(y, x, j) in &order[from..] {
                        if (y, x) > (cy + dy, cx + 1) {
                            break;
                        }
                        let q = position(j as usize);
                        if j as usize != i && (q - p).norm_squared() <= range_sq && !blocked(p, q) {
                            heard.push(j);
                        }
                    }
                }
                heard.sort_unstable();
                linked.extend_from_slice(heard);
            }
            start.push(linked.len());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn range_links_match_every_pair_within_range() {
        let mut rng = Rng::new(3);
        let mut links = Links::default();
        for trial in 0..50 {
            let n = 1 + (rng.next_u64() % 120) as usize;
            let spread = [5.0, 30.0, 200.0][trial % 3];
            let points: Vec<Vec2> =
                (0..n).map(|_| Vec2::new(rng.uniform(-spread, spread), rng.uniform(-spread, spread))).collect();
            let alive: Vec<bool> = (0..n).map(|_| rng.unit() > 0.1).collect();
            // A wall along x = 0 blocks pairs on opposite sides, in half the trials.
            let wall = trial % 2 == 0;
            let blocked = |a: Vec2, b: Vec2| wall && (a.x < 0.0) != (b.x < 0.0);
            let range = 12.0;
            links.update(n, Topology::Range(range), |i| points[i], |i| alive[i], blocked);
            let mut directed = 0;
            for i in 0..n {
                let expected: Vec<u32> = (0..n)
                    .filter(|&j| {
                        alive[i]
                            && alive[j]
                            && j != i
                            && (points[j] - points[i]).norm() <= range
                            && !blocked(points[i], points[j])
                    })
                    .map(|j| j as u32)
                    .collect();
                assert_eq!(links.of(i), &expected[..], "trial {trial}, agent {i}");
                directed += expected.len();
            }
            assert_eq!(links.directed(), directed);
            links.update(n, Topology::Complete, |i| points[i], |i| alive[i], blocked);
            for i in 0..n {
                let expected =
                    (0..n).filter(|&j| alive[i] && alive[j] && j != i && !blocked(points[i], points[j])).count();
                assert_eq!(links.of(i).len(), expected);
            }
        }
    }
}
