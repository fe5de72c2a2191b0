//! The first Wasserstein (earth mover's) distance between two one-dimensional samples: the
//! effect size by which parasym decides that two grounding sets describe one situation.
//!
//! W₁(A, B) = ∫ |F_A(x) − F_B(x)| dx, the area between the two empirical distribution
//! functions, which equals scipy's `scipy.stats.wasserstein_distance(a, b)`. Unlike a
//! two-sample test's p-value it does not grow more sensitive as the samples grow: it measures
//! how far apart the distributions are, in the variable's own units, and converges to the
//! distance of the true distributions. Two point masses d apart are d apart; a sample and
//! itself shifted by d are d apart; a jitter of a pixel stays a pixel whatever the sample
//! size.

use crate::{DensityError, Result};

/// W₁ between the empirical distributions of `a` and `b` (each sorted ascending, finite).
fn sorted_w1(a: &[f64], b: &[f64]) -> f64 {
    let (m, n) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j) = (0usize, 0usize);
    let mut area = 0.0;
    let mut x = a[0].min(b[0]);
    // Walk the merged sorted values; between consecutive values both CDFs are constant.
    while i < a.len() || j < b.len() {
        let next = match (a.get(i), b.get(j)) {
            (Some(&p), Some(&q)) => p.min(q),
            (Some(&p), None) => p,
            (None, Some(&q)) => q,
            (None, None) => break,
        };
        area += (i as f64 / m - j as f64 / n).abs() * (next - x);
        x = next;
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
    }
    area
}

fn sorted(values: &[f64], what: &str, column: usize) -> Result<Vec<f64>> {
    if values.is_empty() {
        return Err(DensityError::Empty { what: what.into() });
    }
    if let Some(row) = values.iter().position(|v| !v.is_finite()) {
        return Err(DensityError::NonFinite {
            what: what.into(),
            row,
            column,
            value: values[row],
        });
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    Ok(v)
}

/// The first Wasserstein distance between the empirical distributions of `a` and `b`, as
/// `scipy.stats.wasserstein_distance(a, b)`.
///
/// # Errors
/// [`DensityError::Empty`] for an empty sample; [`DensityError::NonFinite`] for a NaN or an
/// infinity (row = its index, column 0 for `a`, 1 for `b`).
///
/// ```
/// use density::wasserstein_1d;
/// // scipy.stats.wasserstein_distance([0, 1, 3], [5, 6, 8]) = 5.0
/// assert!((wasserstein_1d(&[0.0, 1.0, 3.0], &[5.0, 6.0, 8.0])? - 5.0).abs() < 1e-12);
/// // scipy.stats.wasserstein_distance([3.4, 3.9, 7.5, 7.8], [4.5, 1.4]) = 2.7
/// assert!((wasserstein_1d(&[3.4, 3.9, 7.5, 7.8], &[4.5, 1.4])? - 2.7).abs() < 1e-12);
/// # Ok::<(), density::DensityError>(())
/// ```
pub fn wasserstein_1d(a: &[f64], b: &[f64]) -> Result<f64> {
    let a = sorted(a, "first Wasserstein sample", 0)?;
    let b = sorted(b, "second Wasserstein sample", 1)?;
    Ok(sorted_w1(&a, &b))
}

/// The per-column samples of a set, sorted once so that many distances reuse them.
#[derive(Clone, Debug, PartialEq)]
pub struct SortedColumns {
    columns: Vec<Vec<f64>>,
}

impl SortedColumns {
    /// Sorts each column of `set` (rows = samples).
    ///
    /// # Errors
    /// As [`wasserstein_1d`], for an empty set or a non-finite value (column = its column).
    pub fn new(set: ndarray::ArrayView2<'_, f64>) -> Result<Self> {
        let columns = set
            .columns()
            .into_iter()
            .enumerate()
            .map(|(c, col)| sorted(&col.to_vec(), "sample set", c))
            .collect::<Result<_>>()?;
        Ok(Self { columns })
    }

    /// The number of columns.
    pub fn ncols(&self) -> usize {
        self.columns.len()
    }

    /// W₁ between column `c` of `self` and of `other`; `None` when either has no column `c`.
    pub fn distance(&self, other: &Self, c: usize) -> Option<f64> {
        Some(sorted_w1(self.columns.get(c)?, other.columns.get(c)?))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    // The first and third are the examples of scipy's `wasserstein_distance` documentation;
    // the last is worked by hand (area 2/3 · 0.5 + 1/3 · 0.5).
    #[test]
    fn matches_scipy() {
        let cases: [(&[f64], &[f64], f64); 4] = [
            (&[0.0, 1.0, 3.0], &[5.0, 6.0, 8.0], 5.0),
            (&[0.0, 1.0], &[0.0, 1.0], 0.0),
            (&[3.4, 3.9, 7.5, 7.8], &[4.5, 1.4], 2.7),
            (&[1.0, 1.0, 2.0], &[1.5], 0.5 * 2.0 / 3.0 + 0.5 / 3.0),
        ];
        for (a, b, want) in cases {
            let got = wasserstein_1d(a, b).unwrap();
            assert!((got - want).abs() < 1e-12, "{a:?} {b:?}: {got} vs {want}");
            assert!((wasserstein_1d(b, a).unwrap() - want).abs() < 1e-12);
        }
    }

    #[test]
    fn a_shift_is_its_size_whatever_the_sample_size() {
        for n in [10usize, 1_000, 100_000] {
            let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.618_034).fract()).collect();
            let b: Vec<f64> = a.iter().map(|x| x + 0.25).collect();
            assert!(
                (wasserstein_1d(&a, &b).unwrap() - 0.25).abs() < 1e-9,
                "n = {n}"
            );
        }
    }

    #[test]
    fn bad_samples_are_refused() {
        assert!(matches!(
            wasserstein_1d(&[], &[1.0]),
            Err(DensityError::Empty { .. })
        ));
        assert!(matches!(
            wasserstein_1d(&[1.0], &[2.0, f64::NAN]),
            Err(DensityError::NonFinite {
                row: 1,
                column: 1,
                ..
            })
        ));
    }
}
