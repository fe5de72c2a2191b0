//! Hyperparameters, with their defaults and validation.

use serde::{Deserialize, Serialize};

use crate::{DensityError, Result};

/// `count` values spaced evenly on a log scale from 10^`lo` to 10^`hi` (NumPy's `logspace`).
pub fn logspace(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    match count {
        0 => Vec::new(),
        1 => vec![10f64.powf(lo)],
        _ => (0..count)
            .map(|i| 10f64.powf(lo + (hi - lo) * i as f64 / (count - 1) as f64))
            .collect(),
    }
}

/// `count` bandwidths h_k = 2^{−k/2}, k = count−1, …, 0, ascending and ending at 1.
pub fn root_two_grid(count: usize) -> Vec<f64> {
    (0..count)
        .map(|k| 2f64.powf(-((count - 1 - k) as f64) / 2.0))
        .collect()
}

/// Hyperparameters of a plain Gaussian KDE ([`crate::Kde`]).
///
/// The paper (§IV-A2) models effects with kernel density estimators and gives no bandwidth; the
/// JAIR authors' implementation picks it by cross-validated held-out log-likelihood over a grid,
/// which is what this does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KdeParams {
    /// The bandwidth grid searched by cross-validation, in standardized units (so 1.0 is one
    /// standard deviation of each variable). Default: 20 values with ratio √2, from
    /// 2^−9.5 ≈ 0.0014 to 1 ([`root_two_grid`]). Any grid works; where two bandwidths differ
    /// by √2 the search computes the smaller one's kernel terms by squaring the larger one's,
    /// which is why the default has that ratio.
    pub bandwidths: Vec<f64>,
    /// Folds of the k-fold cross-validation. Default 3. With fewer samples than folds (but at
    /// least 2), leave-one-out is used instead.
    pub folds: usize,
    /// Shuffle the samples (seeded) before cutting folds. Default `true`, since collected data is
    /// often ordered (by θ, by episode). `false` gives scikit-learn's `KFold` folds: contiguous
    /// blocks, the first `n % folds` one sample larger.
    pub shuffle: bool,
    /// Standardize each variable (see [`crate::Standardizer`]). Default `true`.
    pub standardize: bool,
    /// The smallest standard deviation used for a variable, in its original units; a constant
    /// variable gets this. Default 10⁻³.
    pub min_scale: f64,
    /// Upper bound on the absolute error in a log-density caused by skipping far kernel terms
    /// (see [`crate::kernel`]); 0 sums every term. Default 10⁻¹².
    pub tolerance: f64,
}

impl Default for KdeParams {
    fn default() -> Self {
        Self {
            bandwidths: root_two_grid(20),
            folds: 3,
            shuffle: true,
            standardize: true,
            min_scale: 1e-3,
            tolerance: 1e-12,
        }
    }
}

pub(crate) fn check_bandwidths(name: &str, hs: &[f64]) -> Result<()> {
    if hs.is_empty() {
        return Err(DensityError::invalid(
            name,
            "[]",
            "the grid needs a bandwidth",
        ));
    }
    if let Some(h) = hs.iter().find(|h| !(h.is_finite() && **h > 0.0)) {
        return Err(DensityError::invalid(
            name,
            h,
            "bandwidths must be finite and positive",
        ));
    }
    Ok(())
}

pub(crate) fn check_common(folds: usize, min_scale: f64, tolerance: f64) -> Result<()> {
    if folds < 2 {
        return Err(DensityError::invalid("folds", folds, "needs at least 2"));
    }
    if !(min_scale.is_finite() && min_scale > 0.0) {
        return Err(DensityError::invalid(
            "min_scale",
            min_scale,
            "must be finite and positive",
        ));
    }
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(DensityError::invalid(
            "tolerance",
            tolerance,
            "must be finite and non-negative",
        ));
    }
    Ok(())
}

impl KdeParams {
    /// Validates every field.
    ///
    /// # Errors
    /// [`DensityError::InvalidParameter`] naming the first bad field.
    pub fn check(&self) -> Result<()> {
        check_bandwidths("bandwidths", &self.bandwidths)?;
        check_common(self.folds, self.min_scale, self.tolerance)
    }
}

/// Hyperparameters of a conditional KDE p(s′ | θ) ([`crate::ConditionalKde`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConditionalKdeParams {
    /// Grid for the θ bandwidth h_θ, standardized units. Default: 10 values log-spaced over
    /// [0.01, 1].
    pub theta_bandwidths: Vec<f64>,
    /// Grid for the s′ bandwidth h_s, standardized units. Default: 10 values log-spaced over
    /// [0.01, 1].
    pub effect_bandwidths: Vec<f64>,
    /// Folds of the cross-validation (every (h_θ, h_s) pair is scored). Default 3; leave-one-out
    /// with fewer samples.
    pub folds: usize,
    /// Shuffle before cutting folds. Default `true`.
    pub shuffle: bool,
    /// Smallest standard deviation of a variable (θ or s′), original units. Default 10⁻³.
    pub min_scale: f64,
    /// Upper bound on the absolute error in a cross-validated log-density from skipping far
    /// kernel terms (see [`crate::kernel`]); 0 sums every term. Default 10⁻¹². Evaluating a
    /// fitted model always sums every term.
    pub tolerance: f64,
}

impl Default for ConditionalKdeParams {
    fn default() -> Self {
        Self {
            theta_bandwidths: logspace(-2.0, 0.0, 10),
            effect_bandwidths: logspace(-2.0, 0.0, 10),
            folds: 3,
            shuffle: true,
            min_scale: 1e-3,
            tolerance: 1e-12,
        }
    }
}

impl ConditionalKdeParams {
    /// Validates every field.
    ///
    /// # Errors
    /// [`DensityError::InvalidParameter`] naming the first bad field.
    pub fn check(&self) -> Result<()> {
        check_bandwidths("theta_bandwidths", &self.theta_bandwidths)?;
        check_bandwidths("effect_bandwidths", &self.effect_bandwidths)?;
        check_common(self.folds, self.min_scale, self.tolerance)
    }
}

/// Hyperparameters of KS-test symbol merging ([`crate::merge_groups`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MergeParams {
    /// Family-wise significance level α; each of the d per-dimension tests of a pair is run at
    /// α / d (Bonferroni). Default 0.05.
    pub alpha: f64,
    /// How p-values are computed. Default [`crate::KsMethod::Auto`].
    pub method: crate::KsMethod,
    /// Largest KS statistic D that does not count as a difference: a variable whose D is at
    /// most this does not tell two sets apart, however small its p-value. With thousands of
    /// samples the test finds significant the small shifts of an effect that drifts with θ
    /// (where a fallen wall lands), and every θ range gets its own symbol; a floor on D, an
    /// effect size, merges them. On the catapult's 10,000 shots 0.5 gives 38 symbols and 1,069
    /// operators instead of 52 and 1,958, with the same measured success (`docs/density.md`).
    /// Default 0: the paper's test, significance alone.
    #[serde(default)]
    pub min_statistic: f64,
}

impl Default for MergeParams {
    fn default() -> Self {
        Self {
            alpha: 0.05,
            method: crate::KsMethod::Auto,
            min_statistic: 0.0,
        }
    }
}

impl MergeParams {
    /// Validates every field.
    ///
    /// # Errors
    /// [`DensityError::InvalidParameter`] when α is not in (0, 1) or `min_statistic` not in
    /// [0, 1].
    pub fn check(&self) -> Result<()> {
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return Err(DensityError::invalid(
                "alpha",
                self.alpha,
                "must be in (0, 1)",
            ));
        }
        if !(0.0..=1.0).contains(&self.min_statistic) {
            return Err(DensityError::invalid(
                "min_statistic",
                self.min_statistic,
                "must be in [0, 1] (a KS statistic)",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn logspace_matches_numpy() {
        // np.logspace(-2, 0, 3) = [0.01, 0.1, 1.0]
        let v = logspace(-2.0, 0.0, 3);
        assert!((v[0] - 0.01).abs() < 1e-15 && (v[1] - 0.1).abs() < 1e-15 && v[2] == 1.0);
        assert!(logspace(0.0, 1.0, 0).is_empty());
        let g = root_two_grid(3);
        assert!((g[0] - 0.5).abs() < 1e-15 && (g[1] - 0.5f64.sqrt()).abs() < 1e-15 && g[2] == 1.0);
        assert_eq!(logspace(0.0, 1.0, 1), vec![1.0]);
    }

    #[test]
    fn defaults_pass_and_bad_values_are_refused() {
        assert!(KdeParams::default().check().is_ok());
        assert!(ConditionalKdeParams::default().check().is_ok());
        assert!(MergeParams::default().check().is_ok());
        let bad = |p: KdeParams, field: &str| match p.check() {
            Err(DensityError::InvalidParameter { name, .. }) => assert_eq!(name, field),
            other => panic!("{field}: {other:?}"),
        };
        bad(
            KdeParams {
                bandwidths: vec![],
                ..Default::default()
            },
            "bandwidths",
        );
        bad(
            KdeParams {
                bandwidths: vec![0.1, -1.0],
                ..Default::default()
            },
            "bandwidths",
        );
        bad(
            KdeParams {
                bandwidths: vec![f64::NAN],
                ..Default::default()
            },
            "bandwidths",
        );
        bad(
            KdeParams {
                folds: 1,
                ..Default::default()
            },
            "folds",
        );
        bad(
            KdeParams {
                min_scale: 0.0,
                ..Default::default()
            },
            "min_scale",
        );
        bad(
            KdeParams {
                tolerance: -1.0,
                ..Default::default()
            },
            "tolerance",
        );
        let c = ConditionalKdeParams {
            effect_bandwidths: vec![0.0],
            ..Default::default()
        };
        assert!(matches!(
            c.check(),
            Err(DensityError::InvalidParameter { name, .. }) if name == "effect_bandwidths"
        ));
        let c = ConditionalKdeParams {
            theta_bandwidths: vec![],
            ..Default::default()
        };
        assert!(matches!(
            c.check(),
            Err(DensityError::InvalidParameter { name, .. }) if name == "theta_bandwidths"
        ));
        for alpha in [0.0, 1.0, f64::NAN] {
            let m = MergeParams {
                alpha,
                ..Default::default()
            };
            assert!(matches!(
                m.check(),
                Err(DensityError::InvalidParameter { .. })
            ));
        }
    }
}
