//! Batch prediction: Pre(o, s) = P(s ∈ I_o) for many states at once, as the Monte-Carlo
//! estimate of skill intersection (Definition 3, Eq. 1) asks for it — a thousand next states
//! s′ per θ.
//!
//! The states are gathered (selected variables), standardised and evaluated in blocks laid out
//! by column, so that for each support vector the squared distances to a whole block are one
//! vectorizable loop and its kernel values are accumulated into the block's decision values.
//! The arithmetic per state is that of [`Svm::decision_value`] in the same order (the distance
//! as Σ (sv_k − x_k)², not the expanded ‖sv‖² + ‖x‖² − 2 sv·x, whose cancellation would lose
//! digits for nearby points), so batch and single values agree bit for bit. The cost is the
//! `exp` of each (state, support vector) pair; with few selected variables a matrix product
//! would save nothing.

use ndarray::{Array1, ArrayView2};
use rayon::prelude::*;

use crate::platt::Sigmoid;
use crate::scale::Scaler;
use crate::svm::Svm;

/// States per block: the block's columns and decision values stay in L1 cache.
const BLOCK: usize = 256;

impl Svm {
    /// f(x) for each row of the row-major block `x` ([`Svm::dim`] columns, not checked) into
    /// `out` (one value per row); equal bit for bit to [`Svm::decision_value`] of each row.
    pub(crate) fn decision_values_into(&self, x: &[f64], out: &mut [f64]) {
        let d = self.dim();
        let n = out.len();
        let mut cols = vec![0.0; d * n];
        for (i, row) in x.chunks_exact(d.max(1)).take(n).enumerate() {
            for (k, &v) in row.iter().enumerate() {
                cols[k * n + i] = v;
            }
        }
        let gamma = self.gamma();
        let mut acc = vec![0.0; n];
        let mut d2 = vec![0.0; n];
        for (sv, &c) in self.support_vectors().outer_iter().zip(self.dual_coef()) {
            d2.fill(0.0);
            for (k, &s) in sv.iter().enumerate() {
                for (q, &v) in d2.iter_mut().zip(&cols[k * n..(k + 1) * n]) {
                    let t = s - v;
                    *q += t * t;
                }
            }
            for (a, &q) in acc.iter_mut().zip(&d2) {
                *a += c * (-gamma * q).exp();
            }
        }
        let rho = self.rho();
        for (o, a) in out.iter_mut().zip(acc) {
            *o = a - rho;
        }
    }
}

/// P(s ∈ I_o) for each row of `states` (full states) under the SVM model: the selected
/// `variables`, standardised by `scaler`, decision values of `svm`, Platt's `sigmoid`. A row
/// that lacks a selected variable or holds a non-finite one gives NaN, as
/// [`pamdp_core::PreconditionModel::probability`] does for it. Blocks run in parallel; each
/// value depends on its row only, so the result does not depend on the thread count.
pub(crate) fn svm_probabilities(
    variables: &[usize],
    scaler: &Scaler,
    svm: &Svm,
    sigmoid: &Sigmoid,
    states: ArrayView2<'_, f64>,
) -> Array1<f64> {
    let n = states.nrows();
    let d = variables.len();
    if variables.iter().any(|&v| v >= states.ncols()) {
        return Array1::from_elem(n, f64::NAN);
    }
    let mut out = vec![0.0; n];
    out.par_chunks_mut(BLOCK).enumerate().for_each(|(b, out)| {
        let first = b * BLOCK;
        let mut x = vec![0.0; out.len() * d];
        let mut bad = vec![false; out.len()];
        for (i, (row, bad)) in x.chunks_exact_mut(d.max(1)).zip(&mut bad).enumerate() {
            let state = states.row(first + i);
            for (o, &v) in row.iter_mut().zip(variables) {
                *o = state[v];
            }
            *bad = row.iter().any(|v| !v.is_finite());
            if *bad {
                row.fill(0.0);
            }
            scaler.transform_row(row);
        }
        svm.decision_values_into(&x, out);
        for (o, &bad) in out.iter_mut().zip(&bad) {
            *o = if bad {
                f64::NAN
            } else {
                sigmoid.probability(*o)
            };
        }
    });
    Array1::from(out)
}
