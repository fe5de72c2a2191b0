//! An SVM with Platt probabilities fitted on cross-validated decision values.

use ndarray::{Array1, ArrayView2};
use serde::{Deserialize, Serialize};

use crate::cv::{cv_decisions, flat, gram_for};
use crate::data::check_training;
use crate::error::Result;
use crate::folds::stratified_folds;
use crate::platt::Sigmoid;
use crate::svm::{Svm, SvmParams};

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
    /// here they are stratified and seeded by `seed`).
    ///
    /// # Errors
    /// As [`Svm::fit`], plus [`crate::ClassifyError::TooFewSamples`] when a class has fewer samples than
    /// `folds`, and [`crate::ClassifyError::InvalidParameter`] for `folds` < 2.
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
        let (svm, dec) = rayon::join(
            || Svm::fit(x, y, params),
            || {
                let gram = gram_for(&xf, x.ncols(), params.gamma);
                cv_decisions(
                    &xf,
                    x.ncols(),
                    y,
                    &fold,
                    folds,
                    params,
                    &[params.c],
                    gram.as_ref(),
                )
            },
        );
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
