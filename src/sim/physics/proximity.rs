//! Inter-agent proximity: the smallest distance between agent surfaces and
//! the pairs closer than a safety distance, in O(N) per step.
//!
//! # How it works
//!
//! A uniform grid of square cells of side c, kept as a *sorted cell list*:
//! the agents sorted by cell, row by row (cy, then cx). Every pair of
//! centres closer than c lies in the same or adjacent cells, and a
//! half-stencil visits each such pair once: from a cell, the rest of the
//! cell and the cell to its right follow it in the order, and the three
//! cells above it, (cx − 1 … cx + 1, cy + 1), are one contiguous run that
//! a second cursor reaches by only moving forwards. No hashing, no buckets.
//!
//! The order persists between updates. Agents move a small fraction of a
//! cell per step, so only the few that crossed a cell edge are out of
//! place, and an insertion sort puts them back in about N comparisons
//! (a full sort takes over when too many moved: a new cell size, a jump).
//!
//! With c ≥ 2r + safety every near pair is found. For the minimum
//! separation c is kept within [1.25 d, 2 d] of the closest centre
//! distance d of the previous update (reset to 1.5 d when it leaves that
//! band, so that it rarely changes): if some pair is closer than c the
//! closest pair found is the true closest pair, and if none is, c doubles
//! and the pass repeats. Cells hold a few agents at most, so the cost is
//! linear in N. Results (the distance, the pair, ties broken by index, and
//! the sorted near pairs) depend only on the positions, not on c or on the
//! order.
//!
//! Without a horizon, the pass also lists the pairs a little farther
//! apart than the closest (or than the safety distance), and the updates
//! after it read only those pairs while the list still holds
//! ([`PairList`]: no agent has moved more than half the list's skin
//! relative to the team's mean motion). They find the same distances, so
//! the results are the same bits as a full pass; when the closest listed
//! pair is not surely the closest of all, a full pass runs.
//!
//! With a horizon ([`Proximity::set_horizon`], the safety filter's), the
//! same pass also lists every agent's neighbours whose surfaces are within
//! it (c ≥ 2r + horizon then), as one flat array indexed by agent; every
//! update is a full pass.

use super::pair_list::PairList;

/// Per-step proximity results over a set of equal discs.
#[derive(Debug, Clone, Default)]
pub struct Proximity {
    /// Agents sorted by cell key, with what the pair test reads, contiguous.
    sorted: Vec<Entry>,
    /// The cell side the order in `sorted` was built for, m.
    cell: f64,
    near_pairs: Vec<(u32, u32)>,
    min_separation: f64,
    closest: Option<(u32, u32)>,
    /// Closest centre distance found at the last update, m.
    spacing: f64,
    /// Surface distance within which neighbours are listed, m (None: not listed).
    horizon: Option<f64>,
    horizon_pairs: Vec<(u32, u32)>,
    /// Agent i's neighbours are `neighbours[start[i]..start[i + 1]]`, ascending.
    neighbour_start: Vec<u32>,
    neighbours: Vec<u32>,
    /// Where each agent's list is being filled.
    cursor: Vec<u32>,
    /// Without a horizon: the pairs near enough to matter, kept across updates.
    list: PairList,
    /// Updates that ran a full grid pass.
    full_passes: u64,
}

#[derive(Debug, Clone, Copy, Default)]
struct Entry {
    /// (cy, cx): the cell, row first.
    key: (i64, i64),
    x: f64,
    y: f64,
    index: u32,
}

impl Proximity {
    #[must_use]
    pub fn new() -> Self {
        Self { min_separation: f64::INFINITY, ..Self::default() }
    }

    /// Smallest surface distance between two agents at the last update, m
    /// (negative: overlap; +∞ with fewer than two agents; NaN when a
    /// position is not finite or centres are more than ~1e154 m apart).
    #[must_use]
    pub fn min_separation(&self) -> f64 {
        self.min_separation
    }

    /// The pair at [`min_separation`](Self::min_separation), lower index first.
    #[must_use]
    pub fn closest_pair(&self) -> Option<(u32, u32)> {
        self.closest
    }

    /// Pairs (i < j) whose surfaces were closer than the safety distance.
    #[must_use]
    pub fn near_pairs(&self) -> &[(u32, u32)] {
        &self.near_pairs
    }

    /// Updates so far that ran a full grid pass (the others read the kept
    /// pair list).
    #[must_use]
    pub fn full_passes(&self) -> u64 {
        self.full_passes
    }

    /// Lists, from the next update on, each agent's neighbours whose
    /// surfaces are within `horizon` (m) of its own.
    pub fn set_horizon(&mut self, horizon: f64) {
        self.horizon = Some(horizon.max(0.0));
    }

    /// Agent `i`'s neighbours within the horizon at the last update (empty
    /// without a horizon).
    #[must_use]
    pub fn neighbours(&self, i: usize) -> &[u32] {
        match (self.neighbour_start.get(i), self.neighbour_start.get(i + 1)) {
            (Some(&a), Some(&b)) => &self.neighbours[a as usize..b as usize],
            _ => &[],
        }
    }

    /// Recomputes everything for discs of `radius` centred at `(x[i], y[i])`.
    pub fn update(&mut self, x: &[f64], y: &[f64], radius: f64, safety_distance: f64) {
        let n = x.len().min(y.len());
        self.compute(x, y, n, radius, safety_distance);
        if self.horizon.is_some() {
            self.index_neighbours(n);
        }
    }

    /// Agent by agent, from the horizon's pairs (in the grid's order: it
    /// depends only on the positions and the order kept from the last update,
    /// so the same run lists them the same way).
    fn index_neighbours(&mut self, n: usize) {
        self.neighbour_start.clear();
        self.neighbour_start.resize(n + 1, 0);
        for &(i, j) in &self.horizon_pairs {
            self.neighbour_start[i as usize + 1] += 1;
            self.neighbour_start[j as usize + 1] += 1;
        }
        for k in 0..n {
            self.neighbour_start[k + 1] += self.neighbour_start[k];
        }
        self.neighbours.clear();
        self.neighbours.resize(self.horizon_pairs.len() * 2, 0);
        let cursor = &mut self.cursor;
        cursor.clear();
        cursor.extend_from_slice(&self.neighbour_start[..n]);
        for &(i, j) in &self.horizon_pairs {
            self.neighbours[cursor[j as usize] as usize] = i;
            cursor[j as usize] += 1;
        }
        for &(i, j) in &self.horizon_pairs {
            self.neighbours[cursor[i as usize] as usize] = j;
            cursor[i as usize] += 1;
        }
    }

    fn compute(&mut self, x: &[f64], y: &[f64], n: usize, radius: f64, safety_distance: f64) {
        self.near_pairs.clear();
        self.horizon_pairs.clear();
        self.closest = None;
        self.min_separation = f64::INFINITY;
        if n < 2 {
            return;
        }
        if !x[..n].iter().chain(&y[..n]).all(|v| v.is_finite()) {
            // A diverged state has no closest pair; the run reports the divergence.
            self.min_separation = f64::NAN;
            self.list.forget();
            return;
        }
        let near = 2.0 * radius + safety_distance.max(0.0);
        if self.horizon.is_none()
            && let Some(sure) = self.list.holds(&x[..n], &y[..n])
            && self.update_from_list(&x[..n], &y[..n], radius, near, sure)
        {
            return;
        }
        self.full_passes += 1;
        let d = if self.spacing > 0.0 && self.spacing.is_finite() { self.spacing } else { initial_cell(x, y) / 1.5 };
        // Without a horizon, the pairs to keep for the next updates: those
        // within 1.25 times the closest distance or the near distance, and
        // a skin of a quarter of that.
        let kept = (1.25 * d).max(near);
        let skin = 0.25 * d.max(near);
        let listed = match self.horizon {
            Some(h) => Some(2.0 * radius + h),
            None => Some(kept + skin),
        };
        let reach = listed.map_or(near, |l| l.max(near));
        let in_band = self.cell >= (1.25 * d).max(reach) && self.cell <= (2.0 * d).max(reach);
        let mut cell = if in_band { self.cell } else { (1.5 * d).max(reach) };
        loop {
            if let Some((d, pair)) = self.scan(&x[..n], &y[..n], cell, near, listed) {
                self.min_separation = d - 2.0 * radius;
                self.closest = Some(pair);
                self.spacing = d;
                if self.horizon.is_none() {
                    self.list.build(&self.horizon_pairs, &x[..n], &y[..n], kept + skin, skin);
                }
                return;
            }
            // No pair closer than c: the closest pair is farther apart.
            self.near_pairs.clear();
            self.horizon_pairs.clear();
            cell *= 2.0;
            if !(cell * cell).is_finite() {
                // Centres more than ~1e154 m apart: squared distances overflow.
                self.min_separation = f64::NAN;
                return;
            }
        }
    }

    /// The results from the kept list alone, when its closest pair is
    /// surely the closest of all (every pair closer than `sure`, m, is
    /// listed) and `near` is within `sure`: the same distances, tests and
    /// tie-break as a full pass. Returns whether it could.
    fn update_from_list(&mut self, x: &[f64], y: &[f64], radius: f64, near: f64, sure: f64) -> bool {
        if near > sure {
            return false;
        }
        let near_sq = near * near;
        let mut best: Option<(f64, (u32, u32))> = None;
        self.near_pairs.clear();
        for &(i, j) in self.list.pairs() {
            let (a, b) = (i as usize, j as usize);
            let d_sq = (x[b] - x[a]) * (x[b] - x[a]) + (y[b] - y[a]) * (y[b] - y[a]);
            if d_sq < near_sq {
                self.near_pairs.push((i, j));
            }
            // Ascending pairs: the first of equal distances is the lower pair.
            if best.is_none_or(|(bd, _)| d_sq < bd) {
                best = Some((d_sq, (i, j)));
            }
        }
        match best {
            Some((d_sq, pair)) if d_sq < sure * sure => {
                let d = d_sq.sqrt();
                self.min_separation = d - 2.0 * radius;
                self.closest = Some(pair);
                self.spacing = d;
                true
            }
            _ => false,
        }
    }

    /// One grid pass with cells of side `cell`: near pairs (centres closer
    /// than `near`), pairs with centres closer than `listed`, and the closest
    /// pair if it is closer than `cell`.
    fn scan(&mut self, x: &[f64], y: &[f64], cell: f64, near: f64, listed: Option<f64>) -> Option<(f64, (u32, u32))> {
        let n = x.len();
        if self.sorted.len() != n {
            self.sorted.clear();
            self.sorted.extend((0..n as u32).map(|index| Entry { index, ..Entry::default() }));
            self.cell = f64::NAN; // not sorted for any cell size
        }
        let inv = 1.0 / cell;
        for e in &mut self.sorted {
            let i = e.index as usize;
            (e.x, e.y) = (x[i], y[i]);
            e.key = (cell_index(e.y * inv), cell_index(e.x * inv));
        }
        if cell == self.cell {
            sort_nearly_sorted(&mut self.sorted);
        } else {
            self.sorted.sort_unstable_by_key(|e| e.key);
            self.cell = cell;
        }

        let (near_sq, cell_sq) = (near * near, cell * cell);
        let listed_sq = listed.map_or(f64::NEG_INFINITY, |l| l * l);
        let mut best: Option<(f64, (u32, u32))> = None;
        let near_pairs = &mut self.near_pairs;
        let horizon_pairs = &mut self.horizon_pairs;
        let mut visit = |a: &Entry, b: &Entry| {
            let d_sq = (b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y);
            if d_sq < cell_sq {
                let pair = (a.index.min(b.index), a.index.max(b.index));
                if d_sq < near_sq {
                    near_pairs.push(pair);
                }
                if d_sq < listed_sq {
                    horizon_pairs.push(pair);
                }
                if best.is_none_or(|(bd, bp)| d_sq < bd || (d_sq == bd && pair < bp)) {
                    best = Some((d_sq, pair));
                }
            }
        };
        let sorted = &self.sorted;
        // First entry at or after the row above's run, (cy + 1, cx − 1): it
        // only moves forwards as the sweep does.
        let mut above = 0;
        for (k, a) in sorted.iter().enumerate() {
            let (cy, cx) = a.key;
            // The rest of the own cell, then the cell to the right.
            for b in sorted[k + 1..].iter().take_while(|b| b.key <= (cy, cx + 1)) {
                visit(a, b);
            }
            // The three cells above.
            while above < n && sorted[above].key < (cy + 1, cx - 1) {
                above += 1;
            }
            for b in sorted[above..].iter().take_while(|b| b.key <= (cy + 1, cx + 1)) {
                visit(a, b);
            }
        }
        self.near_pairs.sort_unstable();
        best.map(|(d_sq, pair)| (d_sq.sqrt(), pair))
    }
}

/// ⌊v⌋ as a cell index, clamped to ±2⁵² so that neighbour indices cannot
/// overflow (cells that far out are beyond f64's resolution anyway). NaN
/// lands in cell 0. (`f64::floor` is a library call on baseline x86-64.)
#[inline]
fn cell_index(v: f64) -> i64 {
    const LIMIT: f64 = 4_503_599_627_370_496.0; // 2⁵²
    let v = v.clamp(-LIMIT, LIMIT);
    let t = v as i64;
    t - i64::from((t as f64) > v)
}

/// Insertion sort for an order that is sorted but for a few entries; falls
/// back to a full sort once it has moved more than a few entries per agent.
fn sort_nearly_sorted(v: &mut [Entry]) {
    let mut budget = 4 * v.len() + 64;
    for k in 1..v.len() {
        let e = v[k];
        let mut j = k;
        while j > 0 && e.key < v[j - 1].key {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = e;
        budget = budget.saturating_sub(k - j);
        if budget == 0 {
            v.sort_unstable_by_key(|e| e.key);
            return;
        }
    }
}

/// A first cell size: the mean spacing of N points over their bounding box.
fn initial_cell(x: &[f64], y: &[f64]) -> f64 {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (&a, &b) in x.iter().zip(y) {
        (x0, x1, y0, y1) = (x0.min(a), x1.max(a), y0.min(b), y1.max(b));
    }
    let area = ((x1 - x0) * (y1 - y0)).max(f64::MIN_POSITIVE);
    (area / x.len() as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn brute(x: &[f64], y: &[f64], r: f64, s: f64) -> (f64, Vec<(u32, u32)>) {
        let mut min = f64::INFINITY;
        let mut pairs = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let d = (x[i] - x[j]).hypot(y[i] - y[j]) - 2.0 * r;
                min = min.min(d);
                if d < s {
                    pairs.push((i as u32, j as u32));
                }
            }
        }
        (min, pairs)
    }

    #[test]
    fn grid_matches_all_pairs() {
        let mut rng = Rng::new(11);
        let mut prox = Proximity::new();
        for trial in 0..200 {
            let n = 2 + (rng.next_u64() % 300) as usize;
            let spread = [1.0, 10.0, 100.0, 1e4][trial % 4];
            let x: Vec<f64> = (0..n).map(|_| rng.uniform(-spread, spread)).collect();
            let y: Vec<f64> = (0..n).map(|_| rng.uniform(-spread, spread) * 0.3).collect();
            let (min, pairs) = brute(&x, &y, 0.25, 0.3);
            prox.update(&x, &y, 0.25, 0.3);
            assert!((prox.min_separation() - min).abs() < 1e-9, "trial {trial}: {} vs {min}", prox.min_separation());
            assert_eq!(prox.near_pairs(), &pairs[..], "trial {trial}");
        }
        prox.update(&[1.0], &[2.0], 0.25, 0.3);
        assert_eq!(prox.min_separation(), f64::INFINITY);
    }

    #[test]
    fn neighbours_within_the_horizon_match_all_pairs() {
        let mut rng = Rng::new(3);
        let mut prox = Proximity::new();
        prox.set_horizon(2.0);
        for trial in 0..100 {
            let n = 2 + (rng.next_u64() % 200) as usize;
            let spread = [3.0, 10.0, 40.0][trial % 3];
            let x: Vec<f64> = (0..n).map(|_| rng.uniform(-spread, spread)).collect();
            let y: Vec<f64> = (0..n).map(|_| rng.uniform(-spread, spread)).collect();
            let (min, pairs) = brute(&x, &y, 0.25, 0.3);
            prox.update(&x, &y, 0.25, 0.3);
            assert!((prox.min_separation() - min).abs() < 1e-9);
            assert_eq!(prox.near_pairs(), &pairs[..]);
            let (_, within) = brute(&x, &y, 0.25, 2.0);
            for i in 0..n as u32 {
                let mut expected: Vec<u32> =
                    within.iter().filter_map(|&(a, b)| (a == i).then_some(b).or((b == i).then_some(a))).collect();
                expected.sort_unstable();
                let mut listed = prox.neighbours(i as usize).to_vec();
                listed.sort_unstable();
                assert_eq!(listed, expected, "trial {trial}, agent {i}");
            }
        }
    }

    /// Agents drifting a little every update, so that the kept order is
    /// repaired rather than rebuilt, and now and then one jumps far.
    #[test]
    fn kept_order_matches_all_pairs_as_agents_move() {
        let mut rng = Rng::new(5);
        let mut prox = Proximity::new();
        let n = 150;
        let mut x: Vec<f64> = (0..n).map(|_| rng.uniform(-10.0, 10.0)).collect();
        let mut y: Vec<f64> = (0..n).map(|_| rng.uniform(-10.0, 10.0)).collect();
        for step in 0..400 {
            for i in 0..n {
                x[i] += rng.uniform(-0.1, 0.1);
                y[i] += rng.uniform(-0.1, 0.1);
            }
            if step % 37 == 0 {
                let i = (rng.next_u64() % n as u64) as usize;
                x[i] = rng.uniform(-30.0, 30.0);
            }
            let (min, pairs) = brute(&x, &y, 0.25, 0.3);
            prox.update(&x, &y, 0.25, 0.3);
            assert!((prox.min_separation() - min).abs() < 1e-9, "step {step}");
            assert_eq!(prox.near_pairs(), &pairs[..], "step {step}");
        }
    }

    /// A team moving together with a little relative motion: most updates
    /// read the kept list, and each gives the bits of a fresh full pass.
    #[test]
    fn the_kept_list_gives_a_full_passs_bits() {
        let mut rng = Rng::new(17);
        let mut kept = Proximity::new();
        let side = 20;
        let n = side * side;
        let mut x: Vec<f64> = (0..n).map(|i| 0.6 * (i % side) as f64 + rng.uniform(-0.05, 0.05)).collect();
        let mut y: Vec<f64> = (0..n).map(|i| 0.6 * (i / side) as f64 + rng.uniform(-0.05, 0.05)).collect();
        let steps = 500;
        for step in 0..steps {
            for i in 0..n {
                x[i] += 0.02 + rng.uniform(-0.002, 0.002);
                y[i] += 0.01 + rng.uniform(-0.002, 0.002);
            }
            if step % 97 == 0 {
                let i = (rng.next_u64() % n as u64) as usize;
                x[i] += 0.25;
            }
            kept.update(&x, &y, 0.2, 0.05);
            let mut fresh = Proximity::new();
            fresh.update(&x, &y, 0.2, 0.05);
            assert_eq!(kept.min_separation().to_bits(), fresh.min_separation().to_bits(), "step {step}");
            assert_eq!(kept.closest_pair(), fresh.closest_pair(), "step {step}");
            assert_eq!(kept.near_pairs(), fresh.near_pairs(), "step {step}");
        }
        let (min, pairs) = brute(&x, &y, 0.2, 0.05);
        assert!((kept.min_separation() - min).abs() < 1e-12);
        assert_eq!(kept.near_pairs(), &pairs[..]);
        assert!(!pairs.is_empty());
        assert!(kept.full_passes() < steps / 5, "{} full passes in {steps}", kept.full_passes());
    }
}
