//! k-fold cross-validation of the bandwidth by held-out log-likelihood.

use rand::seq::SliceRandom;
use rayon::prelude::*;

use crate::kernel::{cutoff_sq, log_norm, sq_dists_into, sum_exp_neg};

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
                held_out_log_densities(&train, x, &sorted, &thresholds, &offsets, buf)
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

#[derive(Default)]
struct Buffers {
    d2: Vec<f64>,
    cand: Vec<f64>,
}

/// log p_h(x) for every (ascending) bandwidth, against `train`.
///
/// Going from the largest bandwidth down, the candidate terms t = d² − d²_min are filtered in
/// place to those within the current cut-off (a stable compaction, so the summation order is
/// fixed), and each bandwidth sums exactly its own terms.
fn held_out_log_densities(
    train: &[f64],
    x: &[f64],
    hs: &[f64],
    thresholds: &[f64],
    offsets: &[f64],
    b: &mut Buffers,
) -> Vec<f64> {
    let min = sq_dists_into(train, x, &mut b.d2);
    b.cand.clear();
    b.cand.extend(b.d2.iter().map(|d| d - min));
    let mut len = b.cand.len();
    let mut out = vec![0.0; hs.len()];
    for j in (0..hs.len()).rev() {
        let th = thresholds[j];
        let mut w = 0;
        for r in 0..len {
            let t = b.cand[r];
            b.cand[w] = t;
            w += usize::from(t <= th);
        }
        len = w;
        let inv_h2 = 1.0 / (hs[j] * hs[j]);
        let s = sum_exp_neg(&b.cand[..len], 0.5 * inv_h2);
        out[j] = -0.5 * min * inv_h2 + s.ln() - offsets[j];
    }
    out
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
    fn ties_go_to_the_larger_bandwidth() {
        assert_eq!(best(&[0.0, 0.0, -1.0], &[0.1, 0.2, 0.3]), 1);
        assert_eq!(best(&[-2.0, -1.0, -3.0], &[0.1, 0.2, 0.3]), 1);
    }
}
