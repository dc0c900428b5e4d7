//! A neighbour list kept across steps (a Verlet list) for [`Proximity`]:
//! every pair of agents whose centres were closer than `reach` when it
//! was built, kept while it still holds every pair that can be closer than
//! `reach − skin` now.
//!
//! A common motion of the whole team changes no distance between agents,
//! so what counts is each agent's displacement δᵢ since the build less the
//! team's mean displacement δ̄. While every |δᵢ − δ̄| ≤ skin/2, no pair's
//! distance has changed by more than |δᵢ − δⱼ| ≤ skin, so a pair not on the
//! list is still at least `reach − skin` apart. A formation that moves
//! together keeps its list for many steps; the check costs one pass over
//! the positions.
//!
//! [`Proximity`]: super::Proximity

/// Pairs (i < j, ascending) within `reach` at the build, and the positions
/// they were found at.
#[derive(Debug, Clone, Default)]
pub(super) struct PairList {
    pairs: Vec<(u32, u32)>,
    x0: Vec<f64>,
    y0: Vec<f64>,
    /// The team's mean position at the build, m.
    mean0: (f64, f64),
    /// Every pair closer than this (m) at the build is listed.
    reach: f64,
    /// How much closer than `reach` a pair may have come, m.
    skin: f64,
    built: bool,
}

impl PairList {
    /// The listed pairs, ascending.
    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// Centre distance (m) below which every pair now is on the list, if
    /// the list still holds for the positions `(x, y)`.
    pub fn holds(&self, x: &[f64], y: &[f64]) -> Option<f64> {
        if !self.built || x.len() != self.x0.len() {
            return None;
        }
        let (mx, my) = mean(x, y);
        let (dx, dy) = (mx - self.mean0.0, my - self.mean0.1);
        // A hair inside skin/2, for the round-off in the displacements.
        let allowed = 0.5 * self.skin * (1.0 - 1e-9);
        let allowed_sq = allowed * allowed;
        let moved = |i: usize| {
            let (ex, ey) = (x[i] - self.x0[i] - dx, y[i] - self.y0[i] - dy);
            ex * ex + ey * ey
        };
        (0..x.len()).all(|i| moved(i) <= allowed_sq).then_some(self.reach - self.skin)
    }

    /// Keeps `pairs` (every pair closer than `reach`, in any order) for the
    /// positions `(x, y)`, good until some pair may be closer than
    /// `reach − skin`.
    pub fn build(&mut self, pairs: &[(u32, u32)], x: &[f64], y: &[f64], reach: f64, skin: f64) {
        self.pairs.clear();
        self.pairs.extend_from_slice(pairs);
        self.pairs.sort_unstable();
        self.x0.clear();
        self.x0.extend_from_slice(x);
        self.y0.clear();
        self.y0.extend_from_slice(y);
        self.mean0 = mean(x, y);
        (self.reach, self.skin) = (reach, skin);
        self.built = true;
    }

    /// Forgets the list (the next update rebuilds it).
    pub fn forget(&mut self) {
        self.built = false;
    }
}

/// The mean of the points `(x[i], y[i])`.
fn mean(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len().max(1) as f64;
    (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_common_motion_keeps_the_list_and_a_relative_one_ends_it() {
        let mut list = PairList::default();
        let (x, y) = (vec![0.0, 1.0, 5.0], vec![0.0, 0.0, 0.0]);
        assert_eq!(list.holds(&x, &y), None);
        list.build(&[(0, 1)], &x, &y, 1.5, 0.4);
        assert_eq!(list.holds(&x, &y), Some(1.5 - 0.4));
        // The whole team 30 m on: the same distances.
        let far: Vec<f64> = x.iter().map(|v| v + 30.0).collect();
        assert!(list.holds(&far, &y).is_some());
        // One agent 0.35 m off the others: 0.23 m from the mean motion, over skin/2.
        let mut moved = x.clone();
        moved[2] -= 0.35;
        assert_eq!(list.holds(&moved, &y), None);
        let mut y_moved = y.clone();
        y_moved[1] += 0.1;
        assert!(list.holds(&x, &y_moved).is_some());
        assert_eq!(list.holds(&x[..2], &y[..2]), None);
        list.forget();
        assert_eq!(list.holds(&x, &y), None);
    }
}
