//! The paper's alternative route to θ ranges: a gradient-boosted classifier of θ → "the next
//! skill can run", whose predicted probability is thresholded into ranges (§IV-B: "θ probability
//! clustering was performed using xgboost with 100 trees and α = 1").
//!
//! The boosting is forust-ml's log-loss gradient-boosted trees (pure Rust, histogram splits),
//! run single-threaded inside so the model is the same for a seed whatever the thread count.

use forust_ml::objective::ObjectiveType;
use forust_ml::{GradientBooster, Matrix};
use ndarray::ArrayView2;
use pamdp_core::ThetaRange;

use crate::{BoostParams, Error, Result, SampledCurve, ScoredRange, ranges_above};

/// A gradient-boosted classifier of θ → P(next skill can run).
pub struct BoostedClassifier {
    booster: GradientBooster,
    dim: usize,
}

impl std::fmt::Debug for BoostedClassifier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BoostedClassifier")
            .field("theta_dim", &self.dim)
            .field("trees", &self.booster.trees.len())
            .finish()
    }
}

impl BoostedClassifier {
    /// Fits the classifier to θ samples (one row each) and whether the next skill could run
    /// after each (for instance from [`Intersection::labelled_samples`](crate::Intersection::labelled_samples)
    /// or from execution logs).
    ///
    /// # Errors
    /// [`BoostParams::check`]'s errors; [`Error::DimensionMismatch`] when `labels` does not
    /// have one entry per row; [`Error::Empty`] for no rows or no θ columns;
    /// [`Error::NonFinite`] for a non-finite θ; [`Error::InvalidParameter`] (`labels`) when only
    /// one outcome occurs; [`Error::Classifier`] when the booster fails.
    pub fn fit(theta: ArrayView2<'_, f64>, labels: &[bool], params: &BoostParams) -> Result<Self> {
        params.check()?;
        let (rows, dim) = theta.dim();
        if rows == 0 {
            return Err(Error::Empty("θ samples".into()));
        }
        if dim == 0 {
            return Err(Error::Empty("θ columns".into()));
        }
        if labels.len() != rows {
            return Err(Error::DimensionMismatch {
                what: "labels".into(),
                expected: rows,
                got: labels.len(),
            });
        }
        let data = column_major(theta, "θ sample")?;
        let positives = labels.iter().filter(|&&l| l).count();
        if positives == 0 || positives == rows {
            return Err(Error::invalid_parameter(
                "labels",
                format!("{positives} of {rows} true"),
                "need both outcomes to fit a classifier",
            ));
        }
        let _span = tracing::info_span!("boosted_fit", rows, dim, trees = params.trees).entered();
        let y: Vec<f64> = labels.iter().map(|&l| f64::from(u8::from(l))).collect();
        let weights = vec![1.0; rows];
        let matrix = Matrix::new(&data, rows, dim);
        let bins = u16::try_from(params.bins).unwrap_or(u16::MAX);
        let mut booster = GradientBooster::default()
            .set_objective_type(ObjectiveType::LogLoss)
            .set_iterations(params.trees)
            .set_learning_rate(params.learning_rate as f32)
            .set_max_depth(params.max_depth)
            .set_l1(params.l1 as f32)
            .set_l2(params.l2 as f32)
            .set_min_leaf_weight(params.min_leaf_weight as f32)
            .set_nbins(bins)
            .set_seed(params.seed)
            .set_parallel(false)
            .set_initialize_base_score(true);
        booster
            .fit(&matrix, &y, &weights, None)
            .map_err(|e| Error::Classifier(e.to_string()))?;
        Ok(Self { booster, dim })
    }

    /// The θ dimension the classifier was fitted on.
    pub fn theta_dim(&self) -> usize {
        self.dim
    }

    /// P(next skill can run | θ) for each row of `theta`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for the wrong number of columns; [`Error::NonFinite`] for a
    /// non-finite θ.
    pub fn predict_proba(&self, theta: ArrayView2<'_, f64>) -> Result<Vec<f64>> {
        if theta.ncols() != self.dim {
            return Err(Error::DimensionMismatch {
                what: "θ columns".into(),
                expected: self.dim,
                got: theta.ncols(),
            });
        }
        let data = column_major(theta, "θ")?;
        let matrix = Matrix::new(&data, theta.nrows(), self.dim);
        let log_odds = self.booster.predict(&matrix, false);
        Ok(log_odds.iter().map(|&z| 1.0 / (1.0 + (-z).exp())).collect())
    }

    /// The predicted probability on the grid of spacing `delta` over `range`, as a curve (with
    /// zero standard errors).
    ///
    /// # Errors
    /// As [`BoostedClassifier::predict_proba`]; [`Error::Core`] for a bad `delta`.
    pub fn curve(&self, range: &ThetaRange, delta: f64) -> Result<SampledCurve> {
        let grid = range.grid(delta)?;
        let mut points = ndarray::Array2::zeros((grid.len(), range.dim()));
        for (i, mut row) in points.outer_iter_mut().enumerate() {
            row.assign(&ndarray::Array1::from(grid.point(i)));
        }
        let p = self.predict_proba(points.view())?;
        SampledCurve::new(range, delta, p, vec![0.0; grid.len()])
    }

    /// The θ ranges of `range` (sampled at spacing `delta`) where the predicted probability is
    /// at least `threshold`, best first, each with its mean predicted probability.
    ///
    /// # Errors
    /// As [`BoostedClassifier::curve`]; [`Error::InvalidParameter`] unless `0 < threshold < 1`.
    pub fn ranges(
        &self,
        range: &ThetaRange,
        delta: f64,
        threshold: f64,
    ) -> Result<Vec<ScoredRange>> {
        if !(threshold > 0.0 && threshold < 1.0) {
            return Err(Error::invalid_parameter(
                "threshold",
                threshold,
                "must lie strictly between 0 and 1",
            ));
        }
        ranges_above(&self.curve(range, delta)?, threshold)
    }
}

/// Fits a [`BoostedClassifier`] and thresholds its prediction on the grid of spacing `delta`
/// over `range` at [`BoostParams::threshold`]: the paper's θ probability clustering in one call.
///
/// # Errors
/// As [`BoostedClassifier::fit`] and [`BoostedClassifier::ranges`].
pub fn boosted_ranges(
    theta: ArrayView2<'_, f64>,
    labels: &[bool],
    range: &ThetaRange,
    delta: f64,
    params: &BoostParams,
) -> Result<(BoostedClassifier, Vec<ScoredRange>)> {
    let model = BoostedClassifier::fit(theta, labels, params)?;
    let ranges = model.ranges(range, delta, params.threshold)?;
    Ok((model, ranges))
}

fn column_major(theta: ArrayView2<'_, f64>, what: &str) -> Result<Vec<f64>> {
    let mut data = Vec::with_capacity(theta.len());
    for (c, column) in theta.columns().into_iter().enumerate() {
        for (r, &v) in column.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: format!("{what} row {r}, column {c}"),
                    value: v,
                });
            }
            data.push(v);
        }
    }
    Ok(data)
}
