//! Grid search over (C, γ) with stratified k-fold cross-validation, in parallel and seeded.

use ndarray::ArrayView2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cv::{accuracy, balanced_accuracy, cv_decisions, flat, gram_for};
use crate::data::check_training;
use crate::error::{ClassifyError, Result};
use crate::folds::stratified_folds;
use crate::svm::{SvmParams, positive};

/// How a grid point's cross-validated decision values are scored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Scoring {
    /// Fraction of samples classified correctly (scikit-learn's default for `GridSearchCV`).
    #[default]
    Accuracy,
    /// Mean of the two per-class recalls.
    BalancedAccuracy,
}

impl Scoring {
    pub(crate) fn score(&self, dec: &[f64], y: &[bool]) -> f64 {
        match self {
            Self::Accuracy => accuracy(dec, y),
            Self::BalancedAccuracy => balanced_accuracy(dec, y),
        }
    }
}

/// The grid and the fits it runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridParams {
    /// Candidate C values. Default 2⁻², 2⁻¹, …, 2⁵ (8 values).
    pub cs: Vec<f64>,
    /// Candidate γ values (on standardised features). Default 2⁻³, 2⁻², …, 2⁴ (8 values).
    pub gammas: Vec<f64>,
    /// Cross-validation folds. Default 3 (the benchmark's and scikit-learn's old default).
    pub folds: usize,
    /// Scoring of a grid point. Default [`Scoring::Accuracy`].
    pub scoring: Scoring,
    /// Everything else of a fit (its `c` and `gamma` are ignored).
    pub svm: SvmParams,
}

impl Default for GridParams {
    fn default() -> Self {
        Self {
            cs: (-2..=5).map(|e| 2f64.powi(e)).collect(),
            gammas: (-3..=4).map(|e| 2f64.powi(e)).collect(),
            folds: 3,
            scoring: Scoring::Accuracy,
            svm: SvmParams::default(),
        }
    }
}

impl GridParams {
    /// Validates every field.
    ///
    /// # Errors
    /// [`ClassifyError::InvalidParameter`] naming the first bad field.
    pub fn check(&self) -> Result<()> {
        if self.cs.is_empty() {
            return Err(ClassifyError::invalid(
                "grid.cs",
                "[]",
                "needs at least one value",
            ));
        }
        if self.gammas.is_empty() {
            return Err(ClassifyError::invalid(
                "grid.gammas",
                "[]",
                "needs at least one value",
            ));
        }
        for &c in &self.cs {
            positive("grid.cs", c)?;
        }
        for &g in &self.gammas {
            positive("grid.gammas", g)?;
        }
        if self.folds < 2 {
            return Err(ClassifyError::invalid(
                "grid.folds",
                self.folds,
                "must be at least 2",
            ));
        }
        self.svm.check()
    }
}

/// One evaluated grid point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridPoint {
    /// C.
    pub c: f64,
    /// γ.
    pub gamma: f64,
    /// The score of the pooled cross-validated decision values.
    pub score: f64,
}

/// The outcome of a grid search.
#[derive(Clone, Debug, PartialEq)]
pub struct GridSearch {
    /// Every point, γ-major then C, in the order of the grid.
    pub points: Vec<GridPoint>,
    /// Index into `points` of the best point (the first of equal scores).
    pub best: usize,
    /// The cross-validated decision values of the best point, one per sample.
    pub best_decisions: Vec<f64>,
    /// The fold of each sample.
    pub folds: Vec<usize>,
}

impl GridSearch {
    /// The best point.
    pub fn best_point(&self) -> GridPoint {
        self.points[self.best]
    }
}

/// Evaluates every (C, γ) by stratified k-fold CV. For each γ one kernel matrix, each row
/// computed the first time a fit reads it, is shared by every C and fold (when n ≤ 4000).
/// Within a fold the Cs are solved in ascending order, each from the previous solution (α
/// seeding: a solution for C stays feasible for a larger C), which stops at the same
/// tolerance as a cold start. The γs and folds run in parallel on the rayon pool; the result
/// depends on `seed` (through the folds) and not on the thread count.
///
/// # Errors
/// Bad parameters or data as [`crate::Svm::fit`]; [`ClassifyError::TooFewSamples`] when a class
/// has fewer samples than folds.
pub fn svm_grid_search(
    x: ArrayView2<'_, f64>,
    y: &[bool],
    params: &GridParams,
    seed: u64,
) -> Result<GridSearch> {
    params.check()?;
    check_training(x, y, "grid search data")?;
    let fold = stratified_folds(y, params.folds, seed)?;
    Ok(grid_with_folds(x, y, params, fold))
}

pub(crate) fn grid_with_folds(
    x: ArrayView2<'_, f64>,
    y: &[bool],
    params: &GridParams,
    fold: Vec<usize>,
) -> GridSearch {
    let _span = tracing::info_span!(
        "grid_search",
        n = x.nrows(),
        cs = params.cs.len(),
        gammas = params.gammas.len(),
        folds = params.folds
    )
    .entered();
    let dim = x.ncols();
    let xf = flat(x);
    let per_gamma: Vec<Vec<Vec<f64>>> = params
        .gammas
        .par_iter()
        .map(|&gamma| {
            let base = SvmParams {
                gamma,
                ..params.svm.clone()
            };
            let gram = gram_for(&xf, dim, gamma);
            cv_decisions(
                &xf,
                dim,
                y,
                &fold,
                params.folds,
                &base,
                &params.cs,
                gram.as_ref(),
            )
        })
        .collect();
    let mut points = Vec::new();
    let mut decisions = Vec::new();
    for (&gamma, decs) in params.gammas.iter().zip(per_gamma) {
        for (&c, dec) in params.cs.iter().zip(decs) {
            points.push(GridPoint {
                c,
                gamma,
                score: params.scoring.score(&dec, y),
            });
            decisions.push(dec);
        }
    }
    let mut best = 0;
    for (i, p) in points.iter().enumerate() {
        if p.score > points[best].score {
            best = i;
        }
    }
    GridSearch {
        best_decisions: std::mem::take(&mut decisions[best]),
        points,
        best,
        folds: fold,
    }
}
