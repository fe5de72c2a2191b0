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

/// log(1 + e^z) − y z, stably, and σ(z), from the one exponential e^{−|z|}; each in its stable
/// branch (z + log1p(e^{−z}) and 1/(1 + e^{−z}) for z ≥ 0, log1p(e^z) and e^z/(1 + e^z) below).
#[inline]
fn loss_and_sigmoid(z: f64, y: f64) -> (f64, f64) {
    let e = (-z.abs()).exp();
    let sp = if z > 0.0 { z + e.ln_1p() } else { e.ln_1p() };
    let s = if z >= 0.0 {
        1.0 / (1.0 + e)
    } else {
        e / (1.0 + e)
    };
    (sp - y * z, s)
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
    // Column-major copy with the intercept's column of ones first: the gradient, the Hessian
    // and η are then sums along contiguous columns.
    let mut cols = vec![1.0; m * n];
    for (i, r) in x.chunks_exact(d).enumerate() {
        for (a, &xa) in r.iter().enumerate() {
            cols[(a + 1) * n + i] = xa;
        }
    }
    let eta_of = |v: &[f64], eta: &mut Vec<f64>| {
        eta.clear();
        eta.resize(n, 0.0);
        for (col, &va) in cols.chunks_exact(n).zip(v).skip(1) {
            for (e, &c) in eta.iter_mut().zip(col) {
                *e += c * va;
            }
        }
        for e in eta.iter_mut() {
            *e += v[0];
        }
    };
    // The objective at η, and σ(η_i) into `p` (one exponential per row serves both).
    let objective = |eta: &[f64], v: &[f64], p: &mut Vec<f64>| -> f64 {
        p.clear();
        let mut sum = 0.0;
        for (&z, &t) in eta.iter().zip(y) {
            let (l, s) = loss_and_sigmoid(z, t);
            sum += l;
            p.push(s);
        }
        sum / nf + lambda * v[1..].iter().map(|b| b.abs()).sum::<f64>()
    };
    let mut eta = Vec::with_capacity(n);
    let mut prob = Vec::with_capacity(n);
    let mut new_prob = Vec::with_capacity(n);
    eta_of(&v, &mut eta);
    let mut fval = objective(&eta, &v, &mut prob);
    let mut g = vec![0.0; m];
    let mut h = vec![0.0; m * m];
    let (mut res, mut wcols) = (vec![0.0; n], vec![0.0; m * n]);
    for _outer in 0..100 {
        // ∇ = (1/n) Σ_i (p_i − y_i) x_i and H = (1/n) Σ_i w_i x_i x_iᵀ, w_i = p_i(1 − p_i).
        for ((r, &p), &t) in res.iter_mut().zip(&prob).zip(y) {
            *r = p - t;
        }
        for (wc, col) in wcols.chunks_exact_mut(n).zip(cols.chunks_exact(n)) {
            for ((o, &c), &p) in wc.iter_mut().zip(col).zip(&prob) {
                *o = (p * (1.0 - p)).max(1e-6) * c;
            }
        }
        for (a, col_a) in cols.chunks_exact(n).enumerate() {
            g[a] = dot(col_a, &res) / nf;
            let wa = &wcols[a * n..(a + 1) * n];
            for (b, col_b) in cols.chunks_exact(n).enumerate().skip(a) {
                let hab = dot(wa, col_b) / nf;
                h[a * m + b] = hab;
                h[b * m + a] = hab;
            }
        }
        let delta = quadratic_cd(&g, &h, &v, lambda);
        // Directional measure of the composite objective for the Armijo test.
        let l1 = |u: &[f64]| u[1..].iter().map(|b| b.abs()).sum::<f64>();
        let mut cand: Vec<f64> = v.iter().zip(&delta).map(|(a, b)| a + b).collect();
        let decrease =
            g.iter().zip(&delta).map(|(a, b)| a * b).sum::<f64>() + lambda * (l1(&cand) - l1(&v));
        let mut t = 1.0;
        let accepted = loop {
            eta_of(&cand, &mut eta);
            let f_new = objective(&eta, &cand, &mut new_prob);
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
        std::mem::swap(&mut prob, &mut new_prob);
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

/// Σ_i a_i b_i over four interleaved partial sums (independent additions, so the loop
/// vectorises).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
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

#[cfg(test)]
mod tests {
    use super::loss_and_sigmoid;

    #[test]
    fn loss_and_sigmoid_match_the_direct_formulas() {
        for &z in &[-30.0, -2.5, -1e-9, 0.0, 1e-9, 0.7, 3.0, 30.0] {
            for &y in &[0.0, 1.0] {
                let (l, s) = loss_and_sigmoid(z, y);
                let direct_s = 1.0 / (1.0 + f64::exp(-z));
                let direct_l = f64::ln(1.0 + f64::exp(z)) - y * z;
                assert!(
                    (s - direct_s).abs() <= 1e-15,
                    "σ({z}) = {s}, direct {direct_s}"
                );
                assert!(
                    (l - direct_l).abs() <= 1e-12 * direct_l.abs().max(1.0),
                    "loss({z}, {y}) = {l}, direct {direct_l}"
                );
            }
        }
        // Far out the stable branches keep what the direct formulas lose.
        let (l, s) = loss_and_sigmoid(800.0, 0.0);
        assert_eq!((l, s), (800.0, 1.0));
        let (l, s) = loss_and_sigmoid(-800.0, 0.0);
        assert_eq!((l, s), (0.0, 0.0));
    }
}
