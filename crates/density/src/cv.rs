//! k-fold cross-validation of the bandwidth by held-out log-likelihood.

use rand::seq::SliceRandom;
use rayon::prelude::*;

use crate::kernel::{cutoff_sq, exp_neg_into, log_norm, sq_dists_into, sum_exp_neg, sum_fixed};

/// The test indices of each fold, as scikit-learn's `KFold`: `k` contiguous blocks of the
/// (optionally seeded-shuffled) order, the first `n % k` of size ⌊n/k⌋ + 1.
pub fn kfold(n: usize, k: usize, shuffle: bool, seed: u64) -> Vec<Vec<usize>> {
    let mut order: Vec<usize> = (0..n).collect();
    if shuffle {
        order.shuffle(&mut pamdp_core::rng::rng(seed));
    }
    let k = k.clamp(1, n.max(1));
    let mut out = Vec::with_capacity(k);
    let mut start = 0;
    for f in 0..k {
        let size = n / k + usize::from(f < n % k);
        out.push(order[start..start + size].to_vec());
        start += size;
    }
    out
}

/// The training rows (row-major, width `dim`) that are not in `test`.
pub(crate) fn complement_rows(points: &[f64], dim: usize, test: &[usize]) -> Vec<f64> {
    let n = points.len() / dim;
    let mut held = vec![false; n];
    test.iter().for_each(|&i| held[i] = true);
    points
        .chunks_exact(dim)
        .zip(&held)
        .filter(|(_, h)| !**h)
        .flat_map(|(r, _)| r.iter().copied())
        .collect()
}

/// Mean over folds of the total held-out log-likelihood of a KDE with each bandwidth of `hs`
/// (scikit-learn's `GridSearchCV(KernelDensity(...)).cv_results_["mean_test_score"]`), on
/// row-major `points` of width `dim` > 0.
///
/// Every held-out point's squared distances to the training fold are computed once and shared
/// by all bandwidths; bandwidth h_k sums exactly the terms within its cut-off (see
/// [`crate::kernel`]). Held-out points run in parallel; their values are added in index order,
/// so the result does not depend on the thread count.
pub(crate) fn kde_cv_scores(
    points: &[f64],
    dim: usize,
    hs: &[f64],
    folds: &[Vec<usize>],
    tol: f64,
) -> Vec<f64> {
    let mut order: Vec<usize> = (0..hs.len()).collect();
    order.sort_by(|&a, &b| hs[a].total_cmp(&hs[b]));
    let sorted: Vec<f64> = order.iter().map(|&i| hs[i]).collect();
    let sources = squaring_sources(&sorted);
    let mut total = vec![0.0; hs.len()];
    for test in folds {
        let train = complement_rows(points, dim, test);
        let n_train = train.len() / dim;
        let cut2 = cutoff_sq(n_train, tol);
        let thresholds: Vec<f64> = sorted.iter().map(|h| cut2 * h * h).collect();
        let offsets: Vec<f64> = sorted
            .iter()
            .map(|&h| (n_train as f64).ln() + log_norm(dim, h))
            .collect();
        let per_point: Vec<Vec<f64>> = test
            .par_iter()
            .map_init(Buffers::default, |buf, &i| {
                let x = &points[i * dim..(i + 1) * dim];
                held_out_log_densities(&train, x, &sorted, &thresholds, &offsets, &sources, buf)
            })
            .collect();
        for lls in per_point {
            for (k, ll) in lls.into_iter().enumerate() {
                total[order[k]] += ll;
            }
        }
    }
    total.iter_mut().for_each(|t| *t /= folds.len() as f64);
    total
}

/// How many bandwidths back a squaring source may be (see [`squaring_sources`]).
const RING: usize = 4;

/// The longest chain of squarings before a term is recomputed by an exponential: each squaring
/// doubles the relative rounding error, so 2⁶ · 1.1·10⁻¹⁶ < 10⁻¹⁴ at the end of a chain.
const MAX_CHAIN: usize = 6;

/// For each bandwidth j of an ascending grid, the offset s ∈ 1..=RING with h_{j+s}² = 2·h_j²
/// (to 10⁻¹² relative), so that exp(−t/2h_j²) = exp(−t/2h_{j+s}²)²: one multiplication instead
/// of an exponential. 0 where there is none, or where the chain of squarings would pass
/// [`MAX_CHAIN`]. The default grid (ratio √2) needs an exponential for one bandwidth in seven.
pub(crate) fn squaring_sources(hs: &[f64]) -> Vec<usize> {
    let mut src = vec![0; hs.len()];
    let mut depth = vec![0; hs.len()];
    for j in (0..hs.len()).rev() {
        let found = (1..=RING).find(|&s| {
            j + s < hs.len()
                && ((hs[j + s] * hs[j + s]) / (2.0 * hs[j] * hs[j]) - 1.0).abs() <= 1e-12
        });
        if let Some(s) = found
            && depth[j + s] < MAX_CHAIN
        {
            src[j] = s;
            depth[j] = depth[j + s] + 1;
        }
    }
    src
}

#[derive(Default)]
struct Buffers {
    d2: Vec<f64>,
    cand: Vec<f64>,
    /// Kernel terms of the last RING bandwidths, slot j % RING, aligned with `cand`.
    ring: [Vec<f64>; RING],
}

/// log p_h(x) for every (ascending) bandwidth, against `train`.
///
/// Going from the largest bandwidth down, the candidate terms t = d² − d²_min are filtered in
/// place to those within the current cut-off (a stable compaction, so the summation order is
/// fixed), and each bandwidth sums exactly its own terms. Where `sources[j]` = s > 0, bandwidth
/// j's terms are the squares of bandwidth j+s's (kept, compacted alongside, in a ring of
/// buffers); chains are short enough (see [`MAX_CHAIN`]) that terms stay within 10⁻¹⁴.
fn held_out_log_densities(
    train: &[f64],
    x: &[f64],
    hs: &[f64],
    thresholds: &[f64],
    offsets: &[f64],
    sources: &[usize],
    b: &mut Buffers,
) -> Vec<f64> {
    let min = sq_dists_into(train, x, &mut b.d2);
    b.cand.clear();
    b.cand.extend(b.d2.iter().map(|d| d - min));
    let use_ring = sources.iter().any(|&s| s > 0);
    if use_ring {
        b.ring.iter_mut().for_each(|r| r.resize(b.cand.len(), 0.0));
    }
    // The smallest bandwidth that squares bandwidth m's terms: m's slot is live until then.
    let mut last_use = vec![usize::MAX; hs.len()];
    for (j, &s) in sources.iter().enumerate() {
        if s > 0 {
            last_use[j + s] = last_use[j + s].min(j);
        }
    }
    let mut len = b.cand.len();
    let mut out = vec![0.0; hs.len()];
    for j in (0..hs.len()).rev() {
        let th = thresholds[j];
        let w: usize = b.cand[..len].iter().map(|&t| usize::from(t <= th)).sum();
        if w < len {
            if use_ring {
                let live = (j + 1..).zip(&last_use[j + 1..]).take(RING);
                for (m, _) in live.filter(|(_, u)| **u <= j) {
                    compact_by(&mut b.ring[m % RING], &b.cand[..len], th);
                }
            }
            let mut k = 0;
            for r in 0..len {
                let t = b.cand[r];
                b.cand[k] = t;
                k += usize::from(t <= th);
            }
        }
        len = w;
        let inv_h2 = 1.0 / (hs[j] * hs[j]);
        let s = if use_ring {
            let slot = j % RING;
            if sources[j] > 0 {
                let from = (j + sources[j]) % RING;
                if from == slot {
                    b.ring[slot][..len].iter_mut().for_each(|e| *e *= *e);
                } else {
                    let (src, dst) = two_slots(&mut b.ring, from, slot);
                    dst[..len]
                        .iter_mut()
                        .zip(&src[..len])
                        .for_each(|(d, e)| *d = e * e);
                }
            } else {
                exp_neg_into(&b.cand[..len], 0.5 * inv_h2, &mut b.ring[slot][..len]);
            }
            sum_fixed(&b.ring[slot][..len])
        } else {
            sum_exp_neg(&b.cand[..len], 0.5 * inv_h2)
        };
        out[j] = -0.5 * min * inv_h2 + s.ln() - offsets[j];
    }
    out
}

/// Keeps the entries of `v` whose `key` is at most `th`, in order (`v` at least as long as `key`).
fn compact_by(v: &mut [f64], key: &[f64], th: f64) {
    let mut w = 0;
    for (r, &t) in key.iter().enumerate() {
        v[w] = v[r];
        w += usize::from(t <= th);
    }
}

/// Two distinct ring slots, the first shared, the second mutable.
fn two_slots(ring: &mut [Vec<f64>; RING], a: usize, b: usize) -> (&[f64], &mut [f64]) {
    if a < b {
        let (lo, hi) = ring.split_at_mut(b);
        (&lo[a], &mut hi[0])
    } else {
        let (lo, hi) = ring.split_at_mut(a);
        (&hi[0], &mut lo[b])
    }
}

/// The index of the best score; ties go to the larger bandwidth (the smoother density).
pub(crate) fn best(scores: &[f64], hs: &[f64]) -> usize {
    let mut best = 0;
    for i in 1..scores.len() {
        if scores[i] > scores[best] || (scores[i] == scores[best] && hs[i] > hs[best]) {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kfold_matches_sklearn_sizes_and_covers_everything() {
        // KFold(3).split(range(10)): test blocks [0..4), [4..7), [7..10).
        let f = kfold(10, 3, false, 0);
        assert_eq!(f, vec![vec![0, 1, 2, 3], vec![4, 5, 6], vec![7, 8, 9]]);
        let mut all: Vec<usize> = kfold(10, 3, true, 5).concat();
        all.sort_unstable();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
        assert_eq!(kfold(10, 3, true, 5), kfold(10, 3, true, 5));
    }

    #[test]
    fn squaring_sources_find_the_root_two_steps() {
        let hs = crate::logspace(-1.0, 0.0, 1)
            .into_iter()
            .chain([0.5, 0.5 * 2f64.sqrt(), 1.0])
            .collect::<Vec<_>>();
        // [0.1, 0.5, 0.707, 1.0]: 0.5 → 0.707 (s = 1), 0.707 → 1.0 (s = 1).
        assert_eq!(squaring_sources(&hs), vec![0, 1, 1, 0]);
        let quarter: Vec<f64> = (0..9).map(|k| 2f64.powf((k as f64 - 8.0) / 4.0)).collect();
        assert_eq!(squaring_sources(&quarter), vec![2, 2, 2, 2, 2, 2, 2, 0, 0]);
        // Chains stop after MAX_CHAIN squarings: the default grid recomputes every 7th.
        let src = squaring_sources(&crate::KdeParams::default().bandwidths);
        let exps: Vec<usize> = (0..20).filter(|&j| src[j] == 0).collect();
        assert_eq!(exps, vec![5, 12, 19]);
    }

    #[test]
    fn squared_terms_equal_exponentials_within_1e_13() {
        use rand::RngExt;
        let mut rng = pamdp_core::rng::rng(3);
        let train: Vec<f64> = (0..3000).map(|_| rng.random::<f64>() * 4.0 - 2.0).collect();
        let hs = crate::root_two_grid(20);
        let cut2 = cutoff_sq(1000, 1e-12);
        let th: Vec<f64> = hs.iter().map(|h| cut2 * h * h).collect();
        let off: Vec<f64> = hs.iter().map(|&h| log_norm(3, h)).collect();
        let src = squaring_sources(&hs);
        assert!(src.iter().filter(|&&s| s > 0).count() == 17);
        let mut b = Buffers::default();
        for q in [[0.0, 0.0, 0.0], [1.9, -1.5, 0.3], [5.0, 5.0, 5.0]] {
            let fast = held_out_log_densities(&train, &q, &hs, &th, &off, &src, &mut b);
            let plain = held_out_log_densities(&train, &q, &hs, &th, &off, &[0; 20], &mut b);
            for (x, y) in fast.iter().zip(&plain) {
                assert!((x - y).abs() <= 1e-13 * x.abs().max(1.0), "{q:?}: {x} {y}");
            }
        }
    }

    #[test]
    fn ties_go_to_the_larger_bandwidth() {
        assert_eq!(best(&[0.0, 0.0, -1.0], &[0.1, 0.2, 0.3]), 1);
        assert_eq!(best(&[-2.0, -1.0, -3.0], &[0.1, 0.2, 0.3]), 1);
    }
}
