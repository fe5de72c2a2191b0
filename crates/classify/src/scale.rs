//! Feature standardisation fitted on training data and stored in the model.

use ndarray::{Array2, ArrayView2};
use serde::{Deserialize, Serialize};

use crate::data::check_finite;
use crate::error::{ClassifyError, Result};

/// z = (x − mean) / std per feature, with the population standard deviation of the training
/// data (scikit-learn's `StandardScaler`). A feature of zero variance keeps std = 1, so it maps
/// to the constant 0 instead of dividing by zero (the documented fallback).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scaler {
    mean: Vec<f64>,
    std: Vec<f64>,
}

impl Scaler {
    /// Fits the scaler to the rows of `x`.
    ///
    /// # Errors
    /// [`ClassifyError::Empty`] for no rows or columns, [`ClassifyError::NonFinite`] for NaN or
    /// infinite values.
    pub fn fit(x: ArrayView2<'_, f64>) -> Result<Self> {
        if x.nrows() == 0 || x.ncols() == 0 {
            return Err(ClassifyError::Empty("scaler training data".into()));
        }
        check_finite(x, "scaler training data")?;
        let n = x.nrows() as f64;
        let mut mean = Vec::with_capacity(x.ncols());
        let mut std = Vec::with_capacity(x.ncols());
        for col in x.columns() {
            let m = col.sum() / n;
            let v = col.iter().map(|&u| (u - m) * (u - m)).sum::<f64>() / n;
            let s = v.sqrt();
            mean.push(m);
            // Relative threshold: a column equal up to rounding is treated as constant.
            std.push(if s > 1e-12 * (1.0 + m.abs()) { s } else { 1.0 });
        }
        Ok(Self { mean, std })
    }

    /// The number of features.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// The fitted means.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// The fitted standard deviations (1 for a constant feature).
    pub fn std(&self) -> &[f64] {
        &self.std
    }

    /// Standardises one row in place (no width check).
    pub fn transform_row(&self, row: &mut [f64]) {
        for ((v, m), s) in row.iter_mut().zip(&self.mean).zip(&self.std) {
            *v = (*v - m) / s;
        }
    }

    /// Standardises every row of `x`.
    ///
    /// # Errors
    /// [`ClassifyError::DimensionMismatch`] when the width differs from the fitted one.
    pub fn transform(&self, x: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        if x.ncols() != self.dim() {
            return Err(ClassifyError::DimensionMismatch {
                what: "scaler input columns".into(),
                expected: self.dim(),
                got: x.ncols(),
            });
        }
        let mut out = x.to_owned();
        for mut row in out.rows_mut() {
            for ((v, m), s) in row.iter_mut().zip(&self.mean).zip(&self.std) {
                *v = (*v - m) / s;
            }
        }
        Ok(out)
    }
}
