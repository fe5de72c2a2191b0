//! Stability selection with randomised L1 logistic regression (Meinshausen & Bühlmann 2010),
//! the feature selection of the catapult experiment (paper §IV-A2: a feature is kept if it
//! appears in more than 55 % of 500 random re-samplings).

use ndarray::ArrayView2;
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::data::check_training;
use crate::error::{ClassifyError, Result};
use crate::logistic::fit_rows;
use crate::scale::Scaler;

/// Hyperparameters of stability selection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StabilityParams {
    /// Number of random resamples. Default 500 (the paper).
    pub resamples: usize,
    /// A feature is selected when its selection frequency is strictly above this. Default 0.55
    /// (the paper).
    pub threshold: f64,
    /// Each feature is multiplied by 1 or by 1 − `scaling`, at random, per resample. Default
    /// 0.5 (scikit-learn's `RandomizedLogisticRegression`).
    pub scaling: f64,
    /// Each row is kept with this probability, per resample. Default 0.75.
    pub sample_fraction: f64,
    /// Inverse regularisation C of the L1 logistic regression, on standardised features: the
    /// penalty is λ = 1 / (C √n) on the mean log-loss over the n kept rows, which equals
    /// scikit-learn's `RandomizedLogisticRegression(C=1, normalize=True)` (unit-norm columns,
    /// summed loss). Default 1.
    pub c: f64,
}

impl Default for StabilityParams {
    fn default() -> Self {
        Self {
            resamples: 500,
            threshold: 0.55,
            scaling: 0.5,
            sample_fraction: 0.75,
            c: 1.0,
        }
    }
}

impl StabilityParams {
    /// Validates every field.
    ///
    /// # Errors
    /// [`ClassifyError::InvalidParameter`] naming the first bad field.
    pub fn check(&self) -> Result<()> {
        if self.resamples == 0 {
            return Err(ClassifyError::invalid(
                "stability.resamples",
                0,
                "must be at least 1",
            ));
        }
        if !(0.0..1.0).contains(&self.threshold) {
            return Err(ClassifyError::invalid(
                "stability.threshold",
                self.threshold,
                "must lie in [0, 1)",
            ));
        }
        if !(0.0..1.0).contains(&self.scaling) {
            return Err(ClassifyError::invalid(
                "stability.scaling",
                self.scaling,
                "must lie in [0, 1)",
            ));
        }
        if !(self.sample_fraction > 0.0 && self.sample_fraction <= 1.0) {
            return Err(ClassifyError::invalid(
                "stability.sample_fraction",
                self.sample_fraction,
                "must lie in (0, 1]",
            ));
        }
        crate::svm::positive("stability.c", self.c)
    }
}

/// The outcome of stability selection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stability {
    /// Per feature, the fraction of resamples in which its coefficient was non-zero.
    pub frequencies: Vec<f64>,
    /// The features whose frequency exceeds the threshold, ascending.
    pub selected: Vec<usize>,
}

/// Runs stability selection: standardises the features, then per resample r (generator
/// `task_rng(seed, r)`) scales each feature by 1 or 1 − `scaling`, keeps each row with
/// probability `sample_fraction`, fits L1 logistic regression and records which coefficients
/// are non-zero. Resamples run in parallel; the result does not depend on the thread count. A
/// resample that keeps only one class counts as selecting nothing.
///
/// # Errors
/// Bad parameters; bad data as [`crate::Svm::fit`].
pub fn stability_selection(
    x: ArrayView2<'_, f64>,
    y: &[bool],
    params: &StabilityParams,
    seed: u64,
) -> Result<Stability> {
    let (counts, _) = resample_counts(x, y, params, seed, false)?;
    let frequencies: Vec<f64> = counts
        .iter()
        .map(|&c| c as f64 / params.resamples as f64)
        .collect();
    let selected = selected(&counts, params);
    Ok(Stability {
        frequencies,
        selected,
    })
}

/// The features [`stability_selection`] selects, exactly, with fewer resamples where it can:
/// the resamples run in order in parallel batches, and stop once every feature's decision is
/// settled, that is once neither selecting a feature in every remaining resample nor in none
/// could move its frequency across the threshold. Each resample draws from its own generator,
/// so the counts after any batch are those of the full run's first resamples, and the selection
/// equals the full run's. At the paper's 500 resamples and 0.55 threshold a feature chosen in
/// every resample is settled after 276 of them, one chosen in none after 225.
/// Returns the selected features (ascending) and the number of resamples run.
///
/// # Errors
/// As [`stability_selection`].
pub fn stability_selected(
    x: ArrayView2<'_, f64>,
    y: &[bool],
    params: &StabilityParams,
    seed: u64,
) -> Result<(Vec<usize>, usize)> {
    let (counts, run) = resample_counts(x, y, params, seed, true)?;
    Ok((selected(&counts, params), run))
}

/// Whether a feature selected in `count` of all the resamples is kept: its frequency exceeds
/// the threshold.
fn kept(count: usize, params: &StabilityParams) -> bool {
    count as f64 / params.resamples as f64 > params.threshold
}

/// The kept features, ascending, from each feature's count over all the resamples.
fn selected(counts: &[usize], params: &StabilityParams) -> Vec<usize> {
    (0..counts.len())
        .filter(|&j| kept(counts[j], params))
        .collect()
}

/// Resamples per batch of [`stability_selected`]: enough to keep both cores busy, few enough
/// that a settled selection stops soon after.
const BATCH: usize = 32;

/// Per feature, the number of resamples that selected it, and the number of resamples run: all
/// of them, or (`settle`) batches until every decision is settled.
fn resample_counts(
    x: ArrayView2<'_, f64>,
    y: &[bool],
    params: &StabilityParams,
    seed: u64,
    settle: bool,
) -> Result<(Vec<usize>, usize)> {
    params.check()?;
    check_training(x, y, "stability selection data")?;
    let _span = tracing::info_span!("stability_selection", n = x.nrows(), d = x.ncols()).entered();
    let z = Scaler::fit(x)?.transform(x)?;
    let d = z.ncols();
    let resample = |r: usize| -> Vec<bool> {
        let mut rng = pamdp_core::rng::task_rng(seed, r as u64);
        let weights: Vec<f64> = (0..d)
            .map(|_| {
                if rng.random_bool(0.5) {
                    1.0 - params.scaling
                } else {
                    1.0
                }
            })
            .collect();
        let mut rows = Vec::new();
        let mut ys = Vec::new();
        for (row, &label) in z.outer_iter().zip(y) {
            if rng.random_bool(params.sample_fraction) {
                rows.extend(row.iter().zip(&weights).map(|(a, w)| a * w));
                ys.push(f64::from(u8::from(label)));
            }
        }
        let pos = ys.iter().filter(|&&t| t > 0.5).count();
        if pos == 0 || pos == ys.len() {
            return vec![false; d];
        }
        let lambda = 1.0 / (params.c * (ys.len() as f64).sqrt());
        fit_rows(&rows, d, &ys, lambda)
            .coef
            .iter()
            .map(|&b| b != 0.0)
            .collect()
    };
    let total = params.resamples;
    let batch = if settle { BATCH } else { total };
    let mut counts = vec![0usize; d];
    let mut run = 0;
    while run < total {
        let end = (run + batch).min(total);
        let picks: Vec<Vec<bool>> = (run..end).into_par_iter().map(resample).collect();
        for p in &picks {
            for (c, &on) in counts.iter_mut().zip(p) {
                *c += usize::from(on);
            }
        }
        run = end;
        let left = total - run;
        if counts
            .iter()
            .all(|&c| kept(c, params) == kept(c + left, params))
        {
            break;
        }
    }
    Ok((counts, run))
}
