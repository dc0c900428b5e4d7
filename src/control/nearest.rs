//! The k nearest live agents of each agent, by a uniform grid rebuilt per
//! call: cells holding about two agents each on average, searched ring by ring
//! outwards until the k-th nearest found is closer than any unsearched
//! cell can be. Ties are broken by index, so the order is the same
//! whatever the grid.

/// A grid of the live agents' positions (counting sort into cells).
#[derive(Debug, Default, Clone)]
pub struct NearestGrid {
    cell: f64,
    origin: (f64, f64),
    cols: usize,
    rows: usize,
    /// Cell c holds `items[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl NearestGrid {
    /// Files the agents at `(x, y)` that are `alive` (positions finite).
    pub fn build(&mut self, x: &[f64], y: &[f64], alive: &[bool]) {
        let live = || (0..x.len()).filter(|&i| alive[i] && x[i].is_finite() && y[i].is_finite());
        let (mut lo, mut hi) = ((f64::INFINITY, f64::INFINITY), (f64::NEG_INFINITY, f64::NEG_INFINITY));
        let mut count = 0usize;
        for i in live() {
            lo = (lo.0.min(x[i]), lo.1.min(y[i]));
            hi = (hi.0.max(x[i]), hi.1.max(y[i]));
            count += 1;
        }
        self.items.clear();
        if count == 0 {
            (self.cols, self.rows, self.cell) = (0, 0, 1.0);
            self.start.clear();
            return;
        }
        let (w, h) = ((hi.0 - lo.0).max(1e-9), (hi.1 - lo.1).max(1e-9));
        // About two agents per cell; at most 4N + 1 cells a side.
        self.cell = (2.0 * w * h / count as f64).sqrt().max(w.max(h) / (4.0 * count as f64)).max(1e-9);
        self.origin = lo;
        // cell ≥ max(w, h)/4N: at most 4N + 1 cells a side.
        self.cols = (w / self.cell) as usize + 1;
        self.rows = (h / self.cell) as usize + 1;
        self.start.clear();
        self.start.resize(self.cols * self.rows + 1, 0);
        for i in live() {
            let c = self.cell_of(x[i], y[i]);
            self.start[c + 1] += 1;
        }
        for c in 0..self.cols * self.rows {
            self.start[c + 1] += self.start[c];
        }
        self.items.resize(count, 0);
        let mut fill = self.start.clone();
        for i in live() {
            let c = self.cell_of(x[i], y[i]);
            self.items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
    }

    fn coords(&self, x: f64, y: f64) -> (usize, usize) {
        let cx = (((x - self.origin.0) / self.cell).max(0.0) as usize).min(self.cols - 1);
        let cy = (((y - self.origin.1) / self.cell).max(0.0) as usize).min(self.rows - 1);
        (cx, cy)
    }

    fn cell_of(&self, x: f64, y: f64) -> usize {
        let (cx, cy) = self.coords(x, y);
        cy * self.cols + cx
    }

    /// Agent `i`'s `k` nearest others within `range` (m), nearest first
    /// (ties by index), into `out` as (distance², index).
    pub fn nearest(&self, x: &[f64], y: &[f64], i: usize, k: usize, range: f64, out: &mut Vec<(f64, usize)>) {
        out.clear();
        if k == 0 || self.cols == 0 {
            return;
        }
        let (px, py) = (x[i], y[i]);
        let (cx, cy) = self.coords(px, py);
        let range_sq = range * range;
        let widest = self.cols.max(self.rows);
        let visit = |gx: isize, gy: isize, out: &mut Vec<(f64, usize)>| {
            let c = gy as usize * self.cols + gx as usize;
            for &j in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                let j = j as usize;
                let d2 = (x[j] - px) * (x[j] - px) + (y[j] - py) * (y[j] - py);
                if j != i && d2 <= range_sq {
                    insert(out, k, (d2, j));
                }
            }
        };
        let (cols, rows) = (self.cols as isize, self.rows as isize);
        let (cx, cy) = (cx as isize, cy as isize);
        for ring in 0..=widest as isize {
            // The cells at Chebyshev distance `ring` from (cx, cy).
            let (x0, x1, y0, y1) = (cx - ring, cx + ring, cy - ring, cy + ring);
            for gy in y0.max(0)..=y1.min(rows - 1) {
                if gy == y0 || gy == y1 {
                    for gx in x0.max(0)..=x1.min(cols - 1) {
                        visit(gx, gy, out);
                    }
                } else {
                    if x0 >= 0 {
                        visit(x0, gy, out);
                    }
                    if x1 < cols {
                        visit(x1, gy, out);
                    }
                }
            }
            // How far the searched square reaches from the agent on every
            // side the grid goes on: nothing unsearched is nearer.
            let (ox, oy) = (px - self.origin.0, py - self.origin.1);
            let reach = [
                if x0 > 0 { ox - x0 as f64 * self.cell } else { f64::INFINITY },
                if x1 < cols - 1 { (x1 + 1) as f64 * self.cell - ox } else { f64::INFINITY },
                if y0 > 0 { oy - y0 as f64 * self.cell } else { f64::INFINITY },
                if y1 < rows - 1 { (y1 + 1) as f64 * self.cell - oy } else { f64::INFINITY },
            ]
            .into_iter()
            .fold(f64::INFINITY, f64::min);
            let all_found = out.len() == k && reach >= 0.0 && out[k - 1].0 <= reach * reach;
            let beyond_range = reach >= 0.0 && reach * reach > range_sq;
            if all_found || beyond_range || reach == f64::INFINITY {
                break;
            }
        }
    }
}

/// Inserts `item` into the sorted `out`, keeping at most `k`.
fn insert(out: &mut Vec<(f64, usize)>, k: usize, item: (f64, usize)) {
    let before = |a: &(f64, usize), b: &(f64, usize)| a.0 < b.0 || (a.0 == b.0 && a.1 < b.1);
    if out.len() == k && !before(&item, &out[k - 1]) {
        return;
    }
    let at = out.iter().position(|o| before(&item, o)).unwrap_or(out.len());
    out.insert(at, item);
    out.truncate(k);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn the_grid_finds_what_a_sweep_of_every_pair_finds() {
        let mut rng = Rng::new(7);
        let mut grid = NearestGrid::default();
        let mut out = Vec::new();
        for trial in 0..200 {
            let n = 1 + (rng.next_u64() % 60) as usize;
            let spread = [0.1, 5.0, 100.0][trial % 3];
            // Some agents stacked on one point, some dead.
            let x: Vec<f64> = (0..n).map(|i| if i % 7 == 3 { 0.5 } else { rng.uniform(-spread, spread) }).collect();
            let y: Vec<f64> =
                (0..n).map(|i| if i % 7 == 3 { 0.5 } else { rng.uniform(-spread, 0.2 * spread) }).collect();
            let alive: Vec<bool> = (0..n).map(|i| i % 5 != 4).collect();
            grid.build(&x, &y, &alive);
            let k = (rng.next_u64() % 6) as usize;
            let range = [f64::INFINITY, spread, 0.3 * spread][trial % 3];
            for i in 0..n {
                grid.nearest(&x, &y, i, k, range, &mut out);
                let mut all: Vec<(f64, usize)> = (0..n)
                    .filter(|&j| j != i && alive[j])
                    .map(|j| ((x[j] - x[i]).powi(2) + (y[j] - y[i]).powi(2), j))
                    .filter(|&(d2, _)| d2 <= range * range)
                    .collect();
                all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                all.truncate(k);
                let want: Vec<usize> = all.iter().map(|a| a.1).collect();
                let got: Vec<usize> = out.iter().map(|a| a.1).collect();
                assert_eq!(got, want, "trial {trial}, agent {i}, k {k}");
            }
        }
    }
}
