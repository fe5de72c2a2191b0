//! Checked input data and per-variable standardization.

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use crate::{DensityError, Result};

/// Copies `data` into a row-major vector after checking that it has rows and columns and that
/// every value is finite. `what` names the input in errors.
pub(crate) fn checked_rows(data: ArrayView2<'_, f64>, what: &str) -> Result<Vec<f64>> {
    if data.nrows() == 0 || data.ncols() == 0 {
        return Err(DensityError::Empty {
            what: what.to_string(),
        });
    }
    let mut out = Vec::with_capacity(data.len());
    for (row, r) in data.outer_iter().enumerate() {
        for (column, &value) in r.iter().enumerate() {
            if !value.is_finite() {
                return Err(DensityError::NonFinite {
                    what: what.to_string(),
                    row,
                    column,
                    value,
                });
            }
            out.push(value);
        }
    }
    Ok(out)
}

/// Checks a row-major block read from a file: `dim` ≥ 1 columns, at least one row, all finite.
pub(crate) fn validate_rows(rows: &[f64], dim: usize, what: &str) -> Result<usize> {
    if dim == 0 || rows.is_empty() {
        return Err(DensityError::Empty {
            what: what.to_string(),
        });
    }
    if !rows.len().is_multiple_of(dim) {
        return Err(DensityError::DimensionMismatch {
            what: format!("{what}: values (a multiple of the dimension)"),
            expected: rows.len() / dim * dim + dim,
            got: rows.len(),
        });
    }
    if let Some((i, &value)) = rows.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(DensityError::NonFinite {
            what: what.to_string(),
            row: i / dim,
            column: i % dim,
            value,
        });
    }
    Ok(rows.len() / dim)
}

/// Checks that a query point is finite and has `dim` values.
pub(crate) fn check_point(x: &[f64], dim: usize, what: &str) -> Result<()> {
    if x.len() != dim {
        return Err(DensityError::DimensionMismatch {
            what: what.to_string(),
            expected: dim,
            got: x.len(),
        });
    }
    if let Some((column, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(DensityError::NonFinite {
            what: what.to_string(),
            row: 0,
            column,
            value,
        });
    }
    Ok(())
}

/// The affine map z = (x − μ) / σ applied to every variable before the kernel sees it.
///
/// σ is the population standard deviation (ddof = 0, as scikit-learn's `StandardScaler`),
/// floored at a minimum scale: a variable that never changes (a wall lying flat always has the
/// same height) has σ = 0, and dividing by it is undefined. Such a variable gets σ = `min_scale`,
/// so its kernel is a narrow Gaussian of width `h · min_scale` in original units instead of an
/// error. Variables floored this way are *degenerate* (see [`Standardizer::degenerate`]).
///
/// A density in standardized units turns into one in original units by the Jacobian of the map:
/// p_x(x) = p_z(z) · ∏_j 1/σ_j, i.e. log p_x(x) = log p_z(z) − Σ_j log σ_j.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Standardizer {
    /// μ_j, per variable.
    pub mean: Vec<f64>,
    /// σ_j, per variable (after the floor).
    pub scale: Vec<f64>,
    /// Whether σ_j was floored (the variable is constant, or nearly so).
    pub degenerate: Vec<bool>,
}

impl Standardizer {
    /// Checks a scaler read from a file: `dim` variables, finite means, finite positive scales.
    pub(crate) fn validate(&self, dim: usize, what: &str) -> Result<()> {
        for (name, len) in [
            ("mean", self.mean.len()),
            ("scale", self.scale.len()),
            ("degenerate", self.degenerate.len()),
        ] {
            if len != dim {
                return Err(DensityError::DimensionMismatch {
                    what: format!("{what}: scaler {name}"),
                    expected: dim,
                    got: len,
                });
            }
        }
        let bad = |v: &f64| !v.is_finite();
        if let Some((column, &value)) = self.mean.iter().enumerate().find(|(_, v)| bad(v)) {
            return Err(DensityError::NonFinite {
                what: format!("{what}: scaler mean"),
                row: 0,
                column,
                value,
            });
        }
        if let Some((column, &value)) = self
            .scale
            .iter()
            .enumerate()
            .find(|(_, v)| bad(v) || **v <= 0.0)
        {
            return Err(DensityError::NonFinite {
                what: format!("{what}: scaler scale"),
                row: 0,
                column,
                value,
            });
        }
        Ok(())
    }

    /// The identity map over `dim` variables (standardization off).
    pub fn identity(dim: usize) -> Self {
        Self {
            mean: vec![0.0; dim],
            scale: vec![1.0; dim],
            degenerate: vec![false; dim],
        }
    }

    /// Fits μ and σ (ddof = 0, floored at `min_scale`) to row-major `rows` of width `dim`.
    pub(crate) fn fit(rows: &[f64], dim: usize, min_scale: f64) -> Self {
        let n = (rows.len() / dim.max(1)) as f64;
        let mut mean = vec![0.0; dim];
        for r in rows.chunks_exact(dim) {
            for (m, v) in mean.iter_mut().zip(r) {
                *m += v;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        let mut var = vec![0.0; dim];
        for r in rows.chunks_exact(dim) {
            for ((s, v), m) in var.iter_mut().zip(r).zip(&mean) {
                *s += (v - m) * (v - m);
            }
        }
        let mut scale = Vec::with_capacity(dim);
        let mut degenerate = Vec::with_capacity(dim);
        for s in var {
            let sd = (s / n).sqrt();
            degenerate.push(sd < min_scale);
            scale.push(sd.max(min_scale));
        }
        Self {
            mean,
            scale,
            degenerate,
        }
    }

    /// The number of variables.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Σ_j log σ_j: subtract from a standardized log-density to get one in original units.
    pub fn log_jacobian(&self) -> f64 {
        self.scale.iter().map(|s| s.ln()).sum()
    }

    /// z = (x − μ) / σ, written into `out`.
    pub(crate) fn forward_into(&self, x: &[f64], out: &mut [f64]) {
        for (((o, v), m), s) in out.iter_mut().zip(x).zip(&self.mean).zip(&self.scale) {
            *o = (v - m) / s;
        }
    }

    /// Standardizes row-major `rows` in place.
    pub(crate) fn forward_rows(&self, rows: &mut [f64]) {
        let dim = self.dim();
        for r in rows.chunks_exact_mut(dim) {
            for ((v, m), s) in r.iter_mut().zip(&self.mean).zip(&self.scale) {
                *v = (*v - m) / s;
            }
        }
    }

    /// x = μ + σ z, in place.
    pub(crate) fn inverse_in_place(&self, z: &mut [f64]) {
        for ((v, m), s) in z.iter_mut().zip(&self.mean).zip(&self.scale) {
            *v = m + s * *v;
        }
    }
}
