//! Per-agent passes on every core of the current rayon pool, with the
//! same bits as on one thread.
//!
//! A pass here maps each agent's inputs to its own outputs and nothing
//! else (no sums, no shared state), so how the agents are split among
//! threads cannot change a result: one thread and many give identical
//! bytes. Sums over agents stay with the caller, in index order. Below
//! [`PARALLEL_MIN_AGENTS`], or in a pool of one thread (`vigil run
//! --threads 1`, a study's workers), a pass is a plain loop.

use rayon::prelude::*;

/// Teams smaller than this run their passes on one thread: below it the
/// pool's hand-off costs more than the work it shares.
pub const PARALLEL_MIN_AGENTS: usize = 512;

/// The fewest agents per task when a pass is shared.
const MIN_AGENTS_PER_TASK: usize = 256;

/// Agents per task for a shared pass over `n`: about four tasks per thread
/// (for the balance between them), and not fewer than
/// [`MIN_AGENTS_PER_TASK`].
#[must_use]
pub fn task_len(n: usize) -> usize {
    (n / (4 * rayon::current_num_threads())).max(MIN_AGENTS_PER_TASK)
}

/// Whether a pass over `n` agents is shared among the pool's threads.
#[inline]
#[must_use]
pub fn shared(n: usize) -> bool {
    n >= PARALLEL_MIN_AGENTS && rayon::current_num_threads() > 1
}

/// `out[i] = f(i)` for every agent i.
pub fn fill<T: Send>(out: &mut [T], f: impl Fn(usize) -> T + Sync + Send) {
    if shared(out.len()) {
        let task = task_len(out.len());
        out.par_iter_mut().enumerate().with_min_len(task).for_each(|(i, o)| *o = f(i));
    } else {
        for (i, o) in out.iter_mut().enumerate() {
            *o = f(i);
        }
    }
}

/// `f(i, &mut a[i], &mut b[i])` for every agent i, over two arrays of one
/// agent each.
pub fn each_pair<A: Send, B: Send>(a: &mut [A], b: &mut [B], f: impl Fn(usize, &mut A, &mut B) + Sync + Send) {
    let n = a.len().min(b.len());
    if shared(n) {
        a.par_iter_mut().zip(b.par_iter_mut()).enumerate().with_min_len(task_len(n)).for_each(|(i, (a, b))| f(i, a, b));
    } else {
        for (i, (a, b)) in a.iter_mut().zip(b.iter_mut()).enumerate() {
            f(i, a, b);
        }
    }
}

/// Per-agent output arrays that a pass fills together, split between
/// tasks by agent.
pub trait Columns: Send + Sized {
    /// Agents `..mid` and `mid..`.
    fn split_at(self, mid: usize) -> (Self, Self);
}

/// `f(start, columns)` over disjoint runs of the `n` agents' columns, the
/// run's first agent being `start`: the whole team in one run, or, shared,
/// runs of about [`task_len`].
pub fn by_runs<C: Columns>(columns: C, n: usize, f: &(impl Fn(usize, C) + Sync)) {
    fn halves<C: Columns>(columns: C, start: usize, len: usize, task: usize, f: &(impl Fn(usize, C) + Sync)) {
        if len < 2 * task {
            f(start, columns);
        } else {
            let mid = len / 2;
            let (a, b) = columns.split_at(mid);
            rayon::join(|| halves(a, start, mid, task, f), || halves(b, start + mid, len - mid, task, f));
        }
    }
    if shared(n) { halves(columns, 0, n, task_len(n), f) } else { f(0, columns) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap()
    }

    #[test]
    fn a_shared_pass_gives_one_threads_bits() {
        let n = 10 * PARALLEL_MIN_AGENTS + 7;
        let run = |threads| {
            pool(threads).install(|| {
                assert_eq!(shared(n), threads > 1);
                let mut out = vec![0.0; n];
                fill(&mut out, |i| (i as f64 * 0.37).sin() / (1.0 + i as f64).sqrt());
                let mut b = vec![1.0_f64; n];
                each_pair(&mut out, &mut b, |i, a, b| {
                    *b = a.mul_add(i as f64, 0.5).exp_m1();
                    *a += 1.0;
                });
                (out, b)
            })
        };
        let one = run(1);
        let two = run(2);
        assert!(one.0.iter().zip(&two.0).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(one.1.iter().zip(&two.1).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert_eq!(one.0[3], (3.0_f64 * 0.37).sin() / 2.0 + 1.0);
    }

    struct Two<'a>(&'a mut [usize], &'a mut [f64]);

    impl Columns for Two<'_> {
        fn split_at(self, mid: usize) -> (Self, Self) {
            let (a, b) = (self.0.split_at_mut(mid), self.1.split_at_mut(mid));
            (Two(a.0, b.0), Two(a.1, b.1))
        }
    }

    #[test]
    fn runs_cover_every_agent_once_at_its_index() {
        let n = 5 * PARALLEL_MIN_AGENTS + 3;
        for threads in [1, 2] {
            let (mut hits, mut values) = (vec![0_usize; n], vec![0.0; n]);
            pool(threads).install(|| {
                by_runs(Two(&mut hits, &mut values), n, &|start, c: Two<'_>| {
                    for (k, (h, v)) in c.0.iter_mut().zip(c.1.iter_mut()).enumerate() {
                        *h += 1;
                        *v = (start + k) as f64;
                    }
                });
            });
            assert!(hits.iter().all(|&h| h == 1));
            assert!(values.iter().enumerate().all(|(i, &v)| v == i as f64));
        }
    }

    #[test]
    fn small_teams_stay_on_one_thread() {
        pool(2).install(|| assert!(!shared(PARALLEL_MIN_AGENTS - 1)));
    }
}
