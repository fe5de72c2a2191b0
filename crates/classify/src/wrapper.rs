//! The JAIR authors' wrapper feature selection (Konidaris, Kaelbling & Lozano-Pérez 2018,
//! skills-to-symbols): starting from a set of features, drop each one whose removal does not
//! lower the cross-validated score by more than a tolerance, then add each remaining one whose
//! addition raises it by more than the tolerance.

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use crate::cv::{cv_decisions, flat, gram_for, select};
use crate::data::check_training;
use crate::error::{ClassifyError, Result};
use crate::folds::stratified_folds;
use crate::grid::Scoring;
use crate::scale::Scaler;
use crate::svm::{SvmParams, positive};

/// Hyperparameters of the wrapper.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WrapperParams {
    /// C of the SVM that scores a feature set. Default 1.
    pub c: f64,
    /// γ of that SVM on standardised features; `None` (the default) uses 1 / (number of
    /// features in the set), scikit-learn's `gamma="auto"`.
    pub gamma: Option<f64>,
    /// Cross-validation folds. Default 3.
    pub folds: usize,
    /// Score tolerance of a drop or an add. Default 0.01.
    pub tolerance: f64,
    /// Scoring of a feature set. Default [`Scoring::Accuracy`].
    pub scoring: Scoring,
}

impl Default for WrapperParams {
    fn default() -> Self {
        Self {
            c: 1.0,
            gamma: None,
            folds: 3,
            tolerance: 0.01,
            scoring: Scoring::Accuracy,
        }
    }
}

impl WrapperParams {
    /// Validates every field.
    ///
    /// # Errors
    /// [`ClassifyError::InvalidParameter`] naming the first bad field.
    pub fn check(&self) -> Result<()> {
        positive("wrapper.c", self.c)?;
        if let Some(g) = self.gamma {
            positive("wrapper.gamma", g)?;
        }
        if self.folds < 2 {
            return Err(ClassifyError::invalid(
                "wrapper.folds",
                self.folds,
                "must be at least 2",
            ));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(ClassifyError::invalid(
                "wrapper.tolerance",
                self.tolerance,
                "must be finite and non-negative",
            ));
        }
        Ok(())
    }
}

/// Drop-one then add-one selection starting from `initial` (all features when `None`). Returns
/// the kept features, ascending; never empty. Features constant over `x` are never kept (unless
/// every feature is: then the first of `initial`).
///
/// # Errors
/// Bad parameters; bad data as [`crate::Svm::fit`]; [`ClassifyError::TooFewSamples`] for fewer
/// samples of a class than folds; [`ClassifyError::DimensionMismatch`] for an initial feature
/// out of range.
pub fn wrapper_selection(
    x: ArrayView2<'_, f64>,
    y: &[bool],
    initial: Option<&[usize]>,
    params: &WrapperParams,
    seed: u64,
) -> Result<Vec<usize>> {
    params.check()?;
    check_training(x, y, "wrapper selection data")?;
    let d = x.ncols();
    let mut set: Vec<usize> = match initial {
        Some(s) if !s.is_empty() => s.to_vec(),
        _ => (0..d).collect(),
    };
    if let Some(&bad) = set.iter().find(|&&j| j >= d) {
        return Err(ClassifyError::DimensionMismatch {
            what: "wrapper initial feature index (bound)".into(),
            expected: d,
            got: bad,
        });
    }
    set.sort_unstable();
    set.dedup();
    // A feature constant over the data moves no kernel distance, so no SVM can use it: it is
    // left out from the start and never added (else each of a thousand constant features costs
    // a cross-validated fit to drop). When every feature is constant, the first one stays.
    let varies: Vec<bool> = (0..d)
        .map(|j| {
            let c = x.column(j);
            c.iter().any(|&v| v != c[0])
        })
        .collect();
    if set.iter().any(|&j| varies[j]) {
        set.retain(|&j| varies[j]);
    } else {
        set.truncate(1);
    }
    let fold = stratified_folds(y, params.folds, seed)?;
    let z = Scaler::fit(x)?.transform(x)?;
    let all: Vec<usize> = (0..x.nrows()).collect();
    let score = |cols: &[usize]| -> f64 {
        let sub = select(z.view(), &all, cols);
        let gamma = params.gamma.unwrap_or(1.0 / cols.len() as f64);
        let p = SvmParams {
            c: params.c,
            gamma,
            ..SvmParams::default()
        };
        let xf = flat(sub.view());
        let gram = gram_for(&xf, cols.len(), gamma);
        let dec = cv_decisions(
            &xf,
            cols.len(),
            y,
            &fold,
            params.folds,
            &p,
            &[p.c],
            gram.as_ref(),
        );
        params.scoring.score(&dec[0], y)
    };
    let _span = tracing::info_span!("wrapper_selection", d).entered();
    let mut best = score(&set);
    for f in set.clone() {
        if set.len() == 1 {
            break;
        }
        let without: Vec<usize> = set.iter().copied().filter(|&j| j != f).collect();
        let s = score(&without);
        if s >= best - params.tolerance {
            set = without;
            best = s;
        }
    }
    for (f, &moves) in varies.iter().enumerate() {
        if !moves || set.contains(&f) {
            continue;
        }
        let mut with = set.clone();
        with.push(f);
        with.sort_unstable();
        let s = score(&with);
        if s > best + params.tolerance {
            set = with;
            best = s;
        }
    }
    Ok(set)
}
