//! Stratified k-fold splits, seeded.

use rand::seq::SliceRandom;

use crate::data::class_counts;
use crate::error::{ClassifyError, Result};

/// Assigns each sample a fold in 0..k so that every fold holds ⌊n_c/k⌋ or ⌈n_c/k⌉ samples of
/// each class c: the samples of each class are shuffled with a generator seeded by `seed` and
/// dealt round-robin (the negatives continue where the positives stopped, so fold sizes differ
/// by at most one).
///
/// # Errors
/// [`ClassifyError::InvalidParameter`] for k < 2; [`ClassifyError::TooFewSamples`] when a class
/// has fewer than k samples (some training split would then miss a class's held-out part).
pub fn stratified_folds(y: &[bool], k: usize, seed: u64) -> Result<Vec<usize>> {
    if k < 2 {
        return Err(ClassifyError::invalid("folds", k, "must be at least 2"));
    }
    let (np, nn) = class_counts(y);
    for (class, count) in [("positive", np), ("negative", nn)] {
        if count < k {
            return Err(ClassifyError::TooFewSamples {
                what: "stratified k-fold".into(),
                class,
                count,
                folds: k,
            });
        }
    }
    let mut rng = pamdp_core::rng::rng(seed);
    let mut fold = vec![0; y.len()];
    for (class, offset) in [(true, 0), (false, np % k)] {
        let mut idx: Vec<usize> = (0..y.len()).filter(|&i| y[i] == class).collect();
        idx.shuffle(&mut rng);
        for (pos, &i) in idx.iter().enumerate() {
            fold[i] = (pos + offset) % k;
        }
    }
    Ok(fold)
}

/// (training indices, held-out indices) of fold `f`.
pub(crate) fn split(fold: &[usize], f: usize) -> (Vec<usize>, Vec<usize>) {
    let (mut train, mut test) = (Vec::new(), Vec::new());
    for (i, &g) in fold.iter().enumerate() {
        if g == f { test.push(i) } else { train.push(i) }
    }
    (train, test)
}
