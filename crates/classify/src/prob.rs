//! An SVM with Platt probabilities fitted on cross-validated decision values.

use ndarray::{Array1, ArrayView2};
use serde::{Deserialize, Serialize};

use crate::cv::{cv_decisions, flat, gram_for};
use crate::data::check_training;
use crate::error::Result;
use crate::folds::stratified_folds;
use crate::kernel::GatherRows;
use crate::platt::Sigmoid;
use crate::svm::{Svm, SvmParams, solve_rows};

/// An RBF SVM whose decision values f are mapped to P(y = +1 | x) by a Platt [`Sigmoid`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProbabilisticSvm {
    /// The SVM fitted on all the data.
    pub svm: Svm,
    /// The sigmoid fitted on cross-validated decision values.
    pub sigmoid: Sigmoid,
}

impl ProbabilisticSvm {
    /// Fits the SVM on all rows and the sigmoid on `folds`-fold stratified cross-validated
    /// decision values (LIBSVM's `svm_binary_svc_probability` uses 5 folds, with random folds;
    /// here they are stratified and seeded by `seed`). The final fit and the fold fits run in
    /// parallel; up to 4,000 rows, one kernel matrix (f32, as LIBSVM stores Q), each row
    /// computed the first time any of them reads it, serves them all. The result does not
    /// depend on the thread count.
    ///
    /// # Errors
    /// As [`Svm::fit`], plus [`crate::ClassifyError::TooFewSamples`] when a class has fewer
    /// samples than `folds`, and [`crate::ClassifyError::InvalidParameter`] for `folds` < 2.
    pub fn fit(
        x: ArrayView2<'_, f64>,
        y: &[bool],
        params: &SvmParams,
        folds: usize,
        seed: u64,
    ) -> Result<Self> {
        params.check()?;
        check_training(x, y, "SVM training data")?;
        let fold = stratified_folds(y, folds, seed)?;
        let xf = flat(x);
        // One kernel matrix serves the final fit and every fold (when n ≤ 4000).
        let gram = gram_for(&xf, x.ncols(), params.gamma);
        let full_fit = || match &gram {
            Some(g) => {
                let all: Vec<usize> = (0..y.len()).collect();
                let ys: Vec<f64> = y.iter().map(|&b| if b { 1.0 } else { -1.0 }).collect();
                let rows = GatherRows {
                    gram: g,
                    idx: &all,
                    y: &ys,
                };
                let sol = solve_rows(&rows, &ys, y, params, None);
                Ok(Svm::from_solution(
                    &sol,
                    &ys,
                    |i| x.row(i),
                    x.ncols(),
                    params.gamma,
                ))
            }
            None => Svm::fit(x, y, params),
        };
        let cv = || {
            let (d, c) = (x.ncols(), [params.c]);
            cv_decisions(&xf, d, y, &fold, folds, params, &c, gram.as_ref())
        };
        let (svm, dec) = rayon::join(full_fit, cv);
        let dec = dec.into_iter().next().unwrap_or_default();
        Ok(Self {
            svm: svm?,
            sigmoid: Sigmoid::fit(&dec, y)?,
        })
    }

    /// P(y = +1 | x) for every row of `x`.
    ///
    /// # Errors
    /// As [`Svm::decision_function`].
    pub fn predict_proba(&self, x: ArrayView2<'_, f64>) -> Result<Array1<f64>> {
        Ok(self
            .svm
            .decision_function(x)?
            .mapv(|f| self.sigmoid.probability(f)))
    }
}
