//! Cross-validated decision values: the shared core of the grid search and of Platt scaling.

use ndarray::{Array2, ArrayView2};
use rayon::prelude::*;

use crate::folds::split;
use crate::kernel::{GatherRows, GramMatrix, RbfRows, rbf};
use crate::smo::{SmoSolution, WarmStart};
use crate::svm::{SvmParams, solve_rows};

/// Up to this many rows the kernel matrix of a γ (f32, n² entries at most, each row computed
/// when first needed) is shared by every C and fold; above it each fit computes its rows
/// through its own LRU cache.
pub(crate) const GRAM_LIMIT: usize = 4000;

/// Row-major copy of `x`.
pub(crate) fn flat(x: ArrayView2<'_, f64>) -> Vec<f64> {
    x.as_standard_layout().iter().copied().collect()
}

/// The shared kernel matrix of `x` for γ when it is small enough to keep.
pub(crate) fn gram_for(x: &[f64], dim: usize, gamma: f64) -> Option<GramMatrix<'_>> {
    let n = x.len() / dim.max(1);
    (n <= GRAM_LIMIT).then(|| GramMatrix::new(x, dim, gamma))
}

/// Fits on the rows `train` (from `warm`, a solution on the same rows for a C no larger, when
/// given) and returns f at the rows `test` and the solution.
#[allow(clippy::too_many_arguments)] // the data, the split, the fit and its seed, all borrowed
pub(crate) fn fit_predict(
    x: &[f64],
    dim: usize,
    y: &[bool],
    train: &[usize],
    test: &[usize],
    params: &SvmParams,
    gram: Option<&GramMatrix<'_>>,
    warm: Option<&SmoSolution>,
) -> (Vec<f64>, SmoSolution) {
    let warm = warm.map(|w| WarmStart {
        alpha: &w.alpha,
        grad: &w.grad,
    });
    let yb: Vec<bool> = train.iter().map(|&i| y[i]).collect();
    let ys: Vec<f64> = yb.iter().map(|&b| if b { 1.0 } else { -1.0 }).collect();
    match gram {
        Some(g) => {
            let rows = GatherRows {
                gram: g,
                idx: train,
                y: &ys,
            };
            let sol = solve_rows(&rows, &ys, &yb, params, warm);
            let sv: Vec<(usize, f64)> = (0..train.len())
                .filter(|&s| sol.alpha[s] > 0.0)
                .map(|s| (train[s], sol.alpha[s] * ys[s]))
                .collect();
            let sv: Vec<(&[f32], f64)> = sv.iter().map(|&(s, c)| (g.row(s), c)).collect();
            let dec = test
                .iter()
                .map(|&t| {
                    sv.iter()
                        .map(|&(row, c)| c * f64::from(row[t]))
                        .sum::<f64>()
                        - sol.rho
                })
                .collect();
            (dec, sol)
        }
        None => {
            let xt: Vec<f64> = train
                .iter()
                .flat_map(|&i| x[i * dim..(i + 1) * dim].iter().copied())
                .collect();
            let rows = RbfRows {
                x: &xt,
                dim,
                y: &ys,
                gamma: params.gamma,
            };
            let sol = solve_rows(&rows, &ys, &yb, params, warm);
            let sv: Vec<(&[f64], f64)> = (0..train.len())
                .filter(|&s| sol.alpha[s] > 0.0)
                .map(|s| (&xt[s * dim..(s + 1) * dim], sol.alpha[s] * ys[s]))
                .collect();
            let dec = test
                .iter()
                .map(|&t| {
                    let xt = &x[t * dim..(t + 1) * dim];
                    sv.iter()
                        .map(|&(s, c)| c * rbf(s, xt, params.gamma))
                        .sum::<f64>()
                        - sol.rho
                })
                .collect();
            (dec, sol)
        }
    }
}

/// Cross-validated decision values for each of `cs` at one γ: entry c holds, for every sample,
/// f of the model trained without its fold. Fits run in parallel; results do not depend on the
/// thread count.
#[allow(clippy::too_many_arguments)] // the data, the split and the fit, all borrowed
pub(crate) fn cv_decisions(
    x: &[f64],
    dim: usize,
    y: &[bool],
    fold: &[usize],
    k: usize,
    base: &SvmParams,
    cs: &[f64],
    gram: Option<&GramMatrix<'_>>,
) -> Vec<Vec<f64>> {
    let splits: Vec<(Vec<usize>, Vec<usize>)> = (0..k).map(|f| split(fold, f)).collect();
    // Per fold the Cs in ascending order, each fit seeded with the previous one's solution
    // (α seeding, see `WarmStart`), unless that one stopped at the iteration cap.
    let mut order: Vec<usize> = (0..cs.len()).collect();
    order.sort_by(|&a, &b| cs[a].total_cmp(&cs[b]).then(a.cmp(&b)));
    let results: Vec<Vec<(usize, Vec<f64>)>> = (0..k)
        .into_par_iter()
        .map(|f| {
            let (train, test) = &splits[f];
            let mut last: Option<SmoSolution> = None;
            order
                .iter()
                .map(|&ci| {
                    let p = SvmParams {
                        c: cs[ci],
                        ..base.clone()
                    };
                    let warm = last.as_ref().filter(|s| s.converged);
                    let (dec, sol) = fit_predict(x, dim, y, train, test, &p, gram, warm);
                    last = Some(sol);
                    (ci, dec)
                })
                .collect()
        })
        .collect();
    let mut out = vec![vec![0.0; y.len()]; cs.len()];
    for (f, fold_results) in results.into_iter().enumerate() {
        for (ci, dec) in fold_results {
            for (&t, v) in splits[f].1.iter().zip(dec) {
                out[ci][t] = v;
            }
        }
    }
    out
}

/// Accuracy of sign(f) against `y` (f > 0 predicts positive, as LIBSVM).
pub(crate) fn accuracy(dec: &[f64], y: &[bool]) -> f64 {
    let hits = dec.iter().zip(y).filter(|&(&f, &b)| (f > 0.0) == b).count();
    hits as f64 / y.len().max(1) as f64
}

/// Balanced accuracy: the mean of the per-class recalls.
pub(crate) fn balanced_accuracy(dec: &[f64], y: &[bool]) -> f64 {
    let mut hit = [0usize; 2];
    let mut tot = [0usize; 2];
    for (&f, &b) in dec.iter().zip(y) {
        let c = usize::from(b);
        tot[c] += 1;
        if (f > 0.0) == b {
            hit[c] += 1;
        }
    }
    (0..2)
        .filter(|&c| tot[c] > 0)
        .map(|c| hit[c] as f64 / tot[c] as f64)
        .sum::<f64>()
        / (0..2).filter(|&c| tot[c] > 0).count().max(1) as f64
}

/// Copies the rows `idx` of `x` and the columns `cols`.
pub(crate) fn select(x: ArrayView2<'_, f64>, idx: &[usize], cols: &[usize]) -> Array2<f64> {
    Array2::from_shape_fn((idx.len(), cols.len()), |(r, c)| x[[idx[r], cols[c]]])
}
