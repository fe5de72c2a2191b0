//! Input checks shared by the fitting functions.

use ndarray::ArrayView2;

use crate::error::{ClassifyError, Result};

/// Refuses NaN and infinite values, naming the first one found.
pub(crate) fn check_finite(x: ArrayView2<'_, f64>, what: &str) -> Result<()> {
    for (row, r) in x.outer_iter().enumerate() {
        for (column, &value) in r.iter().enumerate() {
            if !value.is_finite() {
                return Err(ClassifyError::NonFinite {
                    what: what.to_string(),
                    row,
                    column,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// Checks a labelled training set: rows, labels, finite values, both classes present.
pub(crate) fn check_training(x: ArrayView2<'_, f64>, y: &[bool], what: &str) -> Result<()> {
    if x.nrows() == 0 {
        return Err(ClassifyError::Empty(what.to_string()));
    }
    if x.ncols() == 0 {
        return Err(ClassifyError::Empty(format!("{what} (no features)")));
    }
    if y.len() != x.nrows() {
        return Err(ClassifyError::DimensionMismatch {
            what: format!("{what}: labels"),
            expected: x.nrows(),
            got: y.len(),
        });
    }
    check_finite(x, what)?;
    let pos = y.iter().filter(|&&b| b).count();
    if pos == 0 || pos == y.len() {
        return Err(ClassifyError::OneClass {
            what: what.to_string(),
            present: if pos == 0 { "negative" } else { "positive" },
            count: y.len(),
        });
    }
    Ok(())
}

/// Counts (positives, negatives).
pub(crate) fn class_counts(y: &[bool]) -> (usize, usize) {
    let pos = y.iter().filter(|&&b| b).count();
    (pos, y.len() - pos)
}
