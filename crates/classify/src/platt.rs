//! Platt probabilities P(y = +1 | f) = 1 / (1 + exp(A f + B)), fitted to decision values f by
//! the Newton method with backtracking line search of Lin, Lin & Weng (2007, "A note on Platt's
//! probabilistic outputs for support vector machines", Machine Learning 68), exactly as LIBSVM's
//! `sigmoid_train`: targets t₊ = (N₊+1)/(N₊+2) and t₋ = 1/(N₋+2), start A = 0,
//! B = log((N₋+1)/(N₊+1)), Hessian regularised by σ = 10⁻¹², at most 100 iterations, stop when
//! both gradient components are below 10⁻⁵, Armijo constant 10⁻⁴, minimum step 10⁻¹⁰.

use serde::{Deserialize, Serialize};

use crate::data::class_counts;
use crate::error::{ClassifyError, Result};

/// A fitted Platt sigmoid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sigmoid {
    /// Slope A (negative when larger f means the positive class).
    pub a: f64,
    /// Offset B.
    pub b: f64,
}

/// The negative log-likelihood term t·z + log(1 + e^{−z}) written stably, z = A f + B. It is
/// `log(1 + x)` rather than `ln_1p`, as in LIBSVM, so that the iterates round the same way.
#[inline]
fn nll_term(t: f64, z: f64) -> f64 {
    if z >= 0.0 {
        t * z + (1.0 + (-z).exp()).ln()
    } else {
        (t - 1.0) * z + (1.0 + z.exp()).ln()
    }
}

impl Sigmoid {
    /// Fits A and B to decision values `dec` with labels `y` (true = positive).
    ///
    /// # Errors
    /// [`ClassifyError::DimensionMismatch`] when the lengths differ, [`ClassifyError::Empty`]
    /// for no values, [`ClassifyError::NonFinite`] for a NaN or infinite value.
    pub fn fit(dec: &[f64], y: &[bool]) -> Result<Self> {
        if dec.len() != y.len() {
            return Err(ClassifyError::DimensionMismatch {
                what: "Platt labels".into(),
                expected: dec.len(),
                got: y.len(),
            });
        }
        if dec.is_empty() {
            return Err(ClassifyError::Empty("Platt decision values".into()));
        }
        if let Some((row, &value)) = dec.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ClassifyError::NonFinite {
                what: "Platt decision values".into(),
                row,
                column: 0,
                value,
            });
        }
        let (np, nn) = class_counts(y);
        let (prior1, prior0) = (np as f64, nn as f64);
        let max_iter = 100;
        let min_step = 1e-10;
        let sigma = 1e-12;
        let eps = 1e-5;
        let hi = (prior1 + 1.0) / (prior1 + 2.0);
        let lo = 1.0 / (prior0 + 2.0);
        let t: Vec<f64> = y.iter().map(|&b| if b { hi } else { lo }).collect();
        let mut a = 0.0;
        let mut b = ((prior0 + 1.0) / (prior1 + 1.0)).ln();
        let objective = |a: f64, b: f64| -> f64 {
            dec.iter()
                .zip(&t)
                .map(|(&f, &ti)| nll_term(ti, f * a + b))
                .sum()
        };
        let mut fval = objective(a, b);
        for _ in 0..max_iter {
            let (mut h11, mut h22, mut h21, mut g1, mut g2) = (sigma, sigma, 0.0, 0.0, 0.0);
            for (&f, &ti) in dec.iter().zip(&t) {
                let z = f * a + b;
                let (p, q) = if z >= 0.0 {
                    let e = (-z).exp();
                    (e / (1.0 + e), 1.0 / (1.0 + e))
                } else {
                    let e = z.exp();
                    (1.0 / (1.0 + e), e / (1.0 + e))
                };
                let d2 = p * q;
                h11 += f * f * d2;
                h22 += d2;
                h21 += f * d2;
                let d1 = ti - p;
                g1 += f * d1;
                g2 += d1;
            }
            if g1.abs() < eps && g2.abs() < eps {
                break;
            }
            let det = h11 * h22 - h21 * h21;
            let da = -(h22 * g1 - h21 * g2) / det;
            let db = -(-h21 * g1 + h11 * g2) / det;
            let gd = g1 * da + g2 * db;
            let mut step = 1.0;
            while step >= min_step {
                let (na, nb) = (a + step * da, b + step * db);
                let nf = objective(na, nb);
                if nf < fval + 0.0001 * step * gd {
                    a = na;
                    b = nb;
                    fval = nf;
                    break;
                }
                step /= 2.0;
            }
            if step < min_step {
                tracing::debug!("Platt line search failed; keeping the last iterate");
                break;
            }
        }
        Ok(Self { a, b })
    }

    /// P(y = +1 | f) (LIBSVM's `sigmoid_predict`).
    pub fn probability(&self, f: f64) -> f64 {
        let z = f * self.a + self.b;
        if z >= 0.0 {
            let e = (-z).exp();
            e / (1.0 + e)
        } else {
            1.0 / (1.0 + z.exp())
        }
    }
}
