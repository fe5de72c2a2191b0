//! The RBF-kernel C-SVC: hyperparameters, fitting by SMO, decision values.

use ndarray::{Array1, Array2, ArrayView1, ArrayView2};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::data::{check_finite, check_training, class_counts};
use crate::error::{ClassifyError, Result};
use crate::kernel::{QRows, RbfRows, RowCache, rbf};
use crate::smo::{SmoSolution, WarmStart, solve};

/// How the box constraint C is weighted per class: C₊ = C·w₊, C₋ = C·w₋.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub enum ClassWeight {
    /// w_c = n / (2 n_c), scikit-learn's `class_weight="balanced"` (the default).
    #[default]
    Balanced,
    /// w₊ = w₋ = 1.
    Uniform,
    /// Given weights (both must be positive and finite).
    Manual {
        /// Weight of the positive class.
        positive: f64,
        /// Weight of the negative class.
        negative: f64,
    },
}

impl ClassWeight {
    /// (w₊, w₋) for `n_pos` positives and `n_neg` negatives.
    pub fn weights(&self, n_pos: usize, n_neg: usize) -> (f64, f64) {
        match *self {
            Self::Balanced => {
                let n = (n_pos + n_neg) as f64;
                (n / (2.0 * n_pos as f64), n / (2.0 * n_neg as f64))
            }
            Self::Uniform => (1.0, 1.0),
            Self::Manual { positive, negative } => (positive, negative),
        }
    }

    fn check(&self) -> Result<()> {
        if let Self::Manual { positive, negative } = *self {
            for (name, v) in [
                ("class_weight.positive", positive),
                ("class_weight.negative", negative),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(ClassifyError::invalid(
                        name,
                        v,
                        "must be positive and finite",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Hyperparameters of one SVM fit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SvmParams {
    /// Box constraint C (> 0). Default 1.
    pub c: f64,
    /// RBF width γ in K(x, z) = exp(−γ‖x − z‖²) (> 0). Default 1.
    pub gamma: f64,
    /// Per-class weights of C. Default [`ClassWeight::Balanced`].
    pub class_weight: ClassWeight,
    /// Stopping tolerance on the maximal violating pair (LIBSVM's `eps`). Default 1e-3.
    pub tol: f64,
    /// Kernel cache budget in MiB (LIBSVM's `cache_size`). Default 200.
    pub cache_mb: f64,
    /// LIBSVM's shrinking heuristic: bounded variables unlikely to move leave the working set
    /// for a while (speed only; the solution is the same to the tolerance). Default true.
    pub shrinking: bool,
}

impl Default for SvmParams {
    fn default() -> Self {
        Self {
            c: 1.0,
            gamma: 1.0,
            class_weight: ClassWeight::Balanced,
            tol: 1e-3,
            cache_mb: 200.0,
            shrinking: true,
        }
    }
}

impl SvmParams {
    /// Validates every field.
    ///
    /// # Errors
    /// [`ClassifyError::InvalidParameter`] naming the first bad field.
    pub fn check(&self) -> Result<()> {
        positive("c", self.c)?;
        positive("gamma", self.gamma)?;
        positive("tol", self.tol)?;
        positive("cache_mb", self.cache_mb)?;
        self.class_weight.check()
    }

    pub(crate) fn bounds(&self, y: &[bool]) -> Vec<f64> {
        let (np, nn) = class_counts(y);
        let (wp, wn) = self.class_weight.weights(np, nn);
        y.iter()
            .map(|&b| if b { self.c * wp } else { self.c * wn })
            .collect()
    }

    pub(crate) fn cache_bytes(&self) -> usize {
        (self.cache_mb * 1024.0 * 1024.0) as usize
    }
}

pub(crate) fn positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ClassifyError::invalid(
            name,
            v,
            "must be positive and finite",
        ))
    }
}

/// A fitted RBF SVM: f(x) = Σ_i coef_i K(sv_i, x) − ρ, with coef_i = α_i y_i over the support
/// vectors. Positive f means the positive class.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Svm {
    support_vectors: Array2<f64>,
    support: Vec<usize>,
    coef: Vec<f64>,
    rho: f64,
    gamma: f64,
    iterations: usize,
    converged: bool,
}

/// SMO's iteration cap, as LIBSVM: max(10⁷, 100 l).
pub(crate) fn max_iter(l: usize) -> usize {
    10_000_000usize.max(l.saturating_mul(100))
}

impl Svm {
    /// Fits an RBF C-SVC to the rows of `x` with labels `y` (true = positive).
    ///
    /// # Errors
    /// [`ClassifyError::InvalidParameter`] for bad `params`; [`ClassifyError::Empty`],
    /// [`ClassifyError::DimensionMismatch`], [`ClassifyError::NonFinite`] for bad data;
    /// [`ClassifyError::OneClass`] when `y` has one class only.
    pub fn fit(x: ArrayView2<'_, f64>, y: &[bool], params: &SvmParams) -> Result<Self> {
        params.check()?;
        check_training(x, y, "SVM training data")?;
        let _span =
            tracing::debug_span!("svm_fit", n = x.nrows(), c = params.c, gamma = params.gamma)
                .entered();
        let xs = x.as_standard_layout();
        let flat = xs.as_slice().unwrap_or(&[]);
        let ys: Vec<f64> = y.iter().map(|&b| if b { 1.0 } else { -1.0 }).collect();
        let rows = RbfRows {
            x: flat,
            dim: x.ncols(),
            y: &ys,
            gamma: params.gamma,
        };
        let sol = solve_rows(&rows, &ys, y, params, None);
        Ok(Self::from_solution(
            &sol,
            &ys,
            |i| x.row(i),
            x.ncols(),
            params.gamma,
        ))
    }

    pub(crate) fn from_solution<'a>(
        sol: &SmoSolution,
        ys: &[f64],
        row: impl Fn(usize) -> ArrayView1<'a, f64>,
        dim: usize,
        gamma: f64,
    ) -> Self {
        let support: Vec<usize> = (0..ys.len()).filter(|&i| sol.alpha[i] > 0.0).collect();
        let mut sv = Array2::zeros((support.len(), dim));
        for (k, &i) in support.iter().enumerate() {
            sv.row_mut(k).assign(&row(i));
        }
        Self {
            support_vectors: sv,
            coef: support.iter().map(|&i| sol.alpha[i] * ys[i]).collect(),
            support,
            rho: sol.rho,
            gamma,
            iterations: sol.iterations,
            converged: sol.converged,
        }
    }

    /// Indices (into the training rows) of the support vectors, ascending.
    pub fn support(&self) -> &[usize] {
        &self.support
    }

    /// The support vectors, one per row.
    pub fn support_vectors(&self) -> ArrayView2<'_, f64> {
        self.support_vectors.view()
    }

    /// α_i y_i of each support vector (scikit-learn's `dual_coef_` up to its sign convention).
    pub fn dual_coef(&self) -> &[f64] {
        &self.coef
    }

    /// The bias ρ; scikit-learn's `intercept_` is −ρ in this crate's sign convention.
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// The RBF width γ.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The number of features the model reads.
    pub fn dim(&self) -> usize {
        self.support_vectors.ncols()
    }

    /// SMO iterations taken by the fit.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Whether SMO met its stopping tolerance (false: it stopped at the iteration cap of
    /// max(10⁷, 100 n), as LIBSVM, and the model is the last iterate).
    pub fn converged(&self) -> bool {
        self.converged
    }

    /// f(x) for one point whose length is [`Svm::dim`] (not checked; use
    /// [`Svm::decision_function`] for checked input).
    pub fn decision_value(&self, x: &[f64]) -> f64 {
        let mut s = 0.0;
        for (sv, &c) in self.support_vectors.outer_iter().zip(&self.coef) {
            let sv = sv.as_slice().unwrap_or(&[]);
            s += c * rbf(sv, x, self.gamma);
        }
        s - self.rho
    }

    /// f(x) for every row of `x`, in parallel.
    ///
    /// # Errors
    /// [`ClassifyError::DimensionMismatch`] when the width is not [`Svm::dim`];
    /// [`ClassifyError::NonFinite`] for NaN or infinite input.
    pub fn decision_function(&self, x: ArrayView2<'_, f64>) -> Result<Array1<f64>> {
        if x.ncols() != self.dim() {
            return Err(ClassifyError::DimensionMismatch {
                what: "SVM input columns".into(),
                expected: self.dim(),
                got: x.ncols(),
            });
        }
        check_finite(x, "SVM input")?;
        let xs = x.as_standard_layout();
        let d = self.dim().max(1);
        let flat = xs.as_slice().unwrap_or(&[]);
        let mut out = vec![0.0; x.nrows()];
        out.par_chunks_mut(256)
            .zip(flat.par_chunks(256 * d))
            .for_each(|(o, rows)| {
                for (v, r) in o.iter_mut().zip(rows.chunks_exact(d)) {
                    *v = self.decision_value(r);
                }
            });
        Ok(Array1::from(out))
    }
}

/// Runs SMO on a row source with the bounds and tolerance of `params`, from α = 0 or from a
/// previous solution for bounds no larger (see [`WarmStart`]).
pub(crate) fn solve_rows<S: QRows>(
    rows: &S,
    ys: &[f64],
    y: &[bool],
    params: &SvmParams,
    warm: Option<WarmStart<'_>>,
) -> SmoSolution {
    let mut cache = RowCache::new(rows, params.cache_bytes());
    solve(
        &mut cache,
        ys,
        params.bounds(y),
        params.tol,
        max_iter(ys.len()),
        params.shrinking,
        warm,
    )
}
