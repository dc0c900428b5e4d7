//! Inter-agent proximity: the smallest distance between agent surfaces and
//! the pairs closer than a safety distance, in O(N) per step.
//!
//! # How it works
//!
//! A uniform-grid broad phase rebuilt every step: each agent's centre is
//! binned into square cells of side c, the cells are hashed into 2N buckets
//! and the agents sorted by bucket (a counting sort into preallocated
//! arrays, so no allocation once the arrays have grown to N). Every pair of
//! centres closer than c lies in the same or adjacent cells, and a
//! half-stencil (the cell itself and 4 of its 8 neighbours) visits each
//! such pair once.
//!
//! With c ≥ 2r + safety every near pair is found. For the minimum
//! separation c is also kept above the closest centre distance of the
//! previous step (times 1.25): if some pair is closer than c the closest
//! pair found is the true closest pair, and if none is, c doubles and the
//! pass repeats. Cells never hold more than a few agents (they are at most
//! ~1.25× the closest spacing, or 2r + safety, across), so the cost is
//! linear in N. Results are in index order and independent of hashing.

/// Per-step proximity results over a set of equal discs.
#[derive(Debug, Clone, Default)]
pub struct Proximity {
    bucket: Vec<u32>,
    bucket_start: Vec<u32>,
    /// Agents sorted by bucket, with what the pair test reads, contiguous.
    sorted: Vec<Entry>,
    near_pairs: Vec<(u32, u32)>,
    min_separation: f64,
    closest: Option<(u32, u32)>,
    /// Closest centre distance found at the last update, the next cell hint.
    spacing_hint: f64,
}

#[derive(Debug, Clone, Copy, Default)]
struct Entry {
    x: f64,
    y: f64,
    cell: (i64, i64),
    index: u32,
}

impl Proximity {
    #[must_use]
    pub fn new() -> Self {
        Self { min_separation: f64::INFINITY, ..Self::default() }
    }

    /// Smallest surface distance between two agents at the last update, m
    /// (negative: overlap; +∞ with fewer than two agents).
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

    /// Recomputes everything for discs of `radius` centred at (x[i], y[i]).
    pub fn update(&mut self, x: &[f64], y: &[f64], radius: f64, safety_distance: f64) {
        let n = x.len().min(y.len());
        self.near_pairs.clear();
        self.closest = None;
        self.min_separation = f64::INFINITY;
        if n < 2 {
            return;
        }
        let near = 2.0 * radius + safety_distance.max(0.0);
        let mut cell = if self.spacing_hint > 0.0 && self.spacing_hint.is_finite() {
            (1.25 * self.spacing_hint).max(near)
        } else {
            initial_cell(x, y).max(near)
        };
        loop {
            if let Some((d, pair)) = self.scan(&x[..n], &y[..n], cell, near) {
                self.min_separation = d - 2.0 * radius;
                self.closest = Some(pair);
                self.spacing_hint = d;
                return;
            }
            // No pair closer than c: the closest pair is farther apart.
            self.near_pairs.clear();
            cell *= 2.0;
        }
    }

    /// One grid pass with cells of side `cell`: near pairs (centres closer
    /// than `near`) and the closest pair if it is closer than `cell`.
    fn scan(&mut self, x: &[f64], y: &[f64], cell: f64, near: f64) -> Option<(f64, (u32, u32))> {
        let n = x.len();
        let buckets = (2 * n).next_power_of_two();
        let shift = 64 - buckets.trailing_zeros();
        self.bucket.resize(n, 0);
        self.sorted.resize(n, Entry::default());
        self.bucket_start.clear();
        self.bucket_start.resize(buckets + 1, 0);
        let inv = 1.0 / cell;
        // Counting sort by bucket: count, prefix sums, scatter (stable).
        for i in 0..n {
            let b = hash(((x[i] * inv).floor() as i64, (y[i] * inv).floor() as i64), shift);
            self.bucket[i] = b as u32;
            self.bucket_start[b + 1] += 1;
        }
        for b in 0..buckets {
            self.bucket_start[b + 1] += self.bucket_start[b];
        }
        for i in 0..n {
            let b = self.bucket[i] as usize;
            let cell = ((x[i] * inv).floor() as i64, (y[i] * inv).floor() as i64);
            self.sorted[self.bucket_start[b] as usize] = Entry { x: x[i], y: y[i], cell, index: i as u32 };
            self.bucket_start[b] += 1;
        }
        // The scatter moved every start to the next bucket's: shift back.
        self.bucket_start.copy_within(0..buckets, 1);
        self.bucket_start[0] = 0;

        let (near_sq, cell_sq) = (near * near, cell * cell);
        let mut best: Option<(f64, (u32, u32))> = None;
        const HALF_STENCIL: [(i64, i64); 4] = [(1, 0), (1, 1), (0, 1), (-1, 1)];
        let sorted = &self.sorted;
        let starts = &self.bucket_start;
        let near_pairs = &mut self.near_pairs;
        let mut visit = |a: &Entry, b: &Entry| {
            let d_sq = (b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y);
            if d_sq < cell_sq {
                let pair = (a.index.min(b.index), a.index.max(b.index));
                if d_sq < near_sq {
                    near_pairs.push(pair);
                }
                if best.is_none_or(|(bd, bp)| d_sq < bd || (d_sq == bd && pair < bp)) {
                    best = Some((d_sq, pair));
                }
            }
        };
        for (k, a) in sorted.iter().enumerate() {
            let own = hash(a.cell, shift);
            // The agent's own cell: later entries of its bucket only.
            for b in &sorted[k + 1..starts[own + 1] as usize] {
                if b.cell == a.cell {
                    visit(a, b);
                }
            }
            for &(dx, dy) in &HALF_STENCIL {
                let target = (a.cell.0 + dx, a.cell.1 + dy);
                let h = hash(target, shift);
                for b in &sorted[starts[h] as usize..starts[h + 1] as usize] {
                    if b.cell == target {
                        visit(a, b);
                    }
                }
            }
        }
        self.near_pairs.sort_unstable();
        best.map(|(d_sq, pair)| (d_sq.sqrt(), pair))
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

#[inline]
fn hash((cx, cy): (i64, i64), shift: u32) -> usize {
    let h = (cx as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (cy as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    (h.wrapping_mul(0x1656_67B1_9E37_79F9) >> shift) as usize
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
}
