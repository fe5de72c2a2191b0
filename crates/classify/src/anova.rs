//! The univariate ANOVA F-test (scikit-learn's `f_classif`) and top-k selection by it, the
//! feature selection the paper uses for the coffee task (§IV-B: the four highest-scoring
//! features).

use ndarray::ArrayView2;

use crate::data::{check_training, class_counts};
use crate::error::{ClassifyError, Result};

/// The one-way ANOVA F statistic of each column for the two classes of `y`:
/// F = (SS_between / 1) / (SS_within / (n − 2)), computed with two passes (class means first).
///
/// A column that is constant (SS_between = SS_within = 0) gets F = 0 where scikit-learn returns
/// NaN: the documented fallback, so that it ranks last. A column that separates the classes
/// perfectly (SS_within = 0 < SS_between) gets F = +∞, as in scikit-learn.
///
/// # Errors
/// As [`crate::Svm::fit`] for bad data; [`ClassifyError::Empty`] for fewer than 3 rows (no
/// within-class degree of freedom).
pub fn f_classif(x: ArrayView2<'_, f64>, y: &[bool]) -> Result<Vec<f64>> {
    check_training(x, y, "ANOVA F-test data")?;
    let n = x.nrows();
    if n < 3 {
        return Err(ClassifyError::Empty(
            "ANOVA F-test data (needs at least 3 rows)".into(),
        ));
    }
    let (np, nn) = class_counts(y);
    let (np, nn) = (np as f64, nn as f64);
    let mut out = Vec::with_capacity(x.ncols());
    for col in x.columns() {
        let (mut sp, mut sn) = (0.0, 0.0);
        for (&v, &b) in col.iter().zip(y) {
            if b { sp += v } else { sn += v }
        }
        let (mp, mn) = (sp / np, sn / nn);
        let m = (sp + sn) / n as f64;
        let ssb = np * (mp - m) * (mp - m) + nn * (mn - m) * (mn - m);
        let ssw: f64 = col
            .iter()
            .zip(y)
            .map(|(&v, &b)| {
                let d = v - if b { mp } else { mn };
                d * d
            })
            .sum();
        let f = if ssw > 0.0 {
            ssb / (ssw / (n as f64 - 2.0))
        } else if ssb > 0.0 {
            f64::INFINITY
        } else {
            0.0
        };
        out.push(f);
    }
    Ok(out)
}

/// The `k` columns with the largest F (ties: the lower index), in ascending column order.
///
/// # Errors
/// As [`f_classif`]; [`ClassifyError::InvalidParameter`] for k = 0.
pub fn anova_top_k(x: ArrayView2<'_, f64>, y: &[bool], k: usize) -> Result<Vec<usize>> {
    if k == 0 {
        return Err(ClassifyError::invalid("anova k", k, "must be at least 1"));
    }
    let f = f_classif(x, y)?;
    let mut order: Vec<usize> = (0..f.len()).collect();
    order.sort_by(|&a, &b| f[b].total_cmp(&f[a]).then(a.cmp(&b)));
    order.truncate(k);
    order.sort_unstable();
    Ok(order)
}
