//! L1-regularised logistic regression by proximal Newton with coordinate descent (the glmnet
//! scheme: a quadratic model of the log-loss at the current point, minimised with the L1 term
//! coordinate by coordinate, then a backtracking line search on the true objective).

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use crate::data::check_training;
use crate::error::{ClassifyError, Result};

/// A fitted model P(y = 1 | x) = σ(b + xᵀβ).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct L1Logistic {
    /// The intercept b (not penalised).
    pub intercept: f64,
    /// The coefficients β; the L1 penalty makes some exactly zero.
    pub coef: Vec<f64>,
}

fn sigmoid(z: f64) -> f64 {
    if z >= 0.0 {
        1.0 / (1.0 + (-z).exp())
    } else {
        let e = z.exp();
        e / (1.0 + e)
    }
}

/// log(1 + e^z) − y z, stably.
fn loss(z: f64, y: f64) -> f64 {
    let sp = if z > 0.0 {
        z + (-z).exp().ln_1p()
    } else {
        z.exp().ln_1p()
    };
    sp - y * z
}

impl L1Logistic {
    /// Minimises (1/n) Σ_i [log(1 + e^{η_i}) − y_i η_i] + λ‖β‖₁ with η_i = b + x_iᵀβ.
    ///
    /// # Errors
    /// As [`crate::Svm::fit`] for bad data; [`ClassifyError::InvalidParameter`] for λ < 0 or
    /// non-finite.
    pub fn fit(x: ArrayView2<'_, f64>, y: &[bool], lambda: f64) -> Result<Self> {
        if !(lambda.is_finite() && lambda >= 0.0) {
            return Err(ClassifyError::invalid(
                "lambda",
                lambda,
                "must be finite and non-negative",
            ));
        }
        check_training(x, y, "logistic regression data")?;
        let xs = x.as_standard_layout();
        let yf: Vec<f64> = y.iter().map(|&b| f64::from(u8::from(b))).collect();
        Ok(fit_rows(
            xs.as_slice().unwrap_or(&[]),
            x.ncols(),
            &yf,
            lambda,
        ))
    }
}

/// The solver on row-major data; `y` in {0, 1} with both present.
pub(crate) fn fit_rows(x: &[f64], d: usize, y: &[f64], lambda: f64) -> L1Logistic {
    let n = y.len();
    let nf = n as f64;
    let m = d + 1;
    let pbar = (y.iter().sum::<f64>() / nf).clamp(1e-6, 1.0 - 1e-6);
    // v = (b, β₁, …, β_d).
    let mut v = vec![0.0; m];
    v[0] = (pbar / (1.0 - pbar)).ln();
    let eta_of = |v: &[f64], eta: &mut Vec<f64>| {
        eta.clear();
        eta.extend(
            x.chunks_exact(d)
                .map(|r| v[0] + r.iter().zip(&v[1..]).map(|(a, b)| a * b).sum::<f64>()),
        );
    };
    let objective = |eta: &[f64], v: &[f64]| -> f64 {
        eta.iter().zip(y).map(|(&z, &t)| loss(z, t)).sum::<f64>() / nf
            + lambda * v[1..].iter().map(|b| b.abs()).sum::<f64>()
    };
    let mut eta = Vec::with_capacity(n);
    eta_of(&v, &mut eta);
    let mut fval = objective(&eta, &v);
    let mut g = vec![0.0; m];
    let mut h = vec![0.0; m * m];
    let mut row = vec![0.0; m];
    for _outer in 0..100 {
        g.iter_mut().for_each(|a| *a = 0.0);
        h.iter_mut().for_each(|a| *a = 0.0);
        for (i, r) in x.chunks_exact(d).enumerate() {
            let p = sigmoid(eta[i]);
            let w = (p * (1.0 - p)).max(1e-6);
            row[0] = 1.0;
            row[1..].copy_from_slice(r);
            let res = p - y[i];
            for a in 0..m {
                g[a] += row[a] * res;
                let wa = w * row[a];
                for b in a..m {
                    h[a * m + b] += wa * row[b];
                }
            }
        }
        for a in 0..m {
            g[a] /= nf;
            for b in a..m {
                h[a * m + b] /= nf;
                h[b * m + a] = h[a * m + b];
            }
        }
        let delta = quadratic_cd(&g, &h, &v, lambda);
        // Directional measure of the composite objective for the Armijo test.
        let l1 = |u: &[f64]| u[1..].iter().map(|b| b.abs()).sum::<f64>();
        let mut cand: Vec<f64> = v.iter().zip(&delta).map(|(a, b)| a + b).collect();
        let decrease =
            g.iter().zip(&delta).map(|(a, b)| a * b).sum::<f64>() + lambda * (l1(&cand) - l1(&v));
        let mut t = 1.0;
        let mut new_eta = Vec::with_capacity(n);
        let accepted = loop {
            eta_of(&cand, &mut new_eta);
            let f_new = objective(&new_eta, &cand);
            if f_new <= fval + 1e-4 * t * decrease.min(0.0) {
                break Some(f_new);
            }
            t *= 0.5;
            if t < 1e-10 {
                break None;
            }
            cand = v.iter().zip(&delta).map(|(a, b)| a + t * b).collect();
        };
        let Some(f_new) = accepted else { break };
        let step = v
            .iter()
            .zip(&cand)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        v = cand;
        eta = new_eta;
        let rel = (fval - f_new).abs() / fval.abs().max(1e-12);
        fval = f_new;
        if step < 1e-8 || rel < 1e-12 {
            break;
        }
    }
    L1Logistic {
        intercept: v[0],
        coef: v[1..].to_vec(),
    }
}

/// Minimises gᵀΔ + ½ΔᵀHΔ + λ‖β + Δ_β‖₁ over Δ by cyclic coordinate descent (index 0, the
/// intercept, is not penalised).
fn quadratic_cd(g: &[f64], h: &[f64], v: &[f64], lambda: f64) -> Vec<f64> {
    let m = g.len();
    let mut delta = vec![0.0; m];
    let mut hd = vec![0.0; m];
    for _sweep in 0..1000 {
        let mut max_change: f64 = 0.0;
        for j in 0..m {
            let hjj = h[j * m + j];
            if hjj <= 1e-12 {
                continue;
            }
            let grad = g[j] + hd[j];
            let new = if j == 0 {
                delta[0] - grad / hjj
            } else {
                let u = v[j] + delta[j] - grad / hjj;
                let thr = lambda / hjj;
                let shrunk = if u > thr {
                    u - thr
                } else if u < -thr {
                    u + thr
                } else {
                    0.0
                };
                shrunk - v[j]
            };
            let diff = new - delta[j];
            if diff != 0.0 {
                delta[j] = new;
                for (k, hk) in hd.iter_mut().enumerate() {
                    *hk += h[k * m + j] * diff;
                }
                max_change = max_change.max(hjj * diff * diff);
            }
        }
        if max_change < 1e-14 {
            break;
        }
    }
    delta
}
