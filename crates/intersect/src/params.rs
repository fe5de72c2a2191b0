//! Hyperparameters of the θ search, validated by `check()` before any work.

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Hyperparameters of [`theta_grid_search`](crate::theta_grid_search).
///
/// The paper gives no numbers for the search itself; the defaults are chosen so that the
/// standard error of one Monte-Carlo estimate is at most `0.5/√1000 ≈ 0.016`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchParams {
    /// Grid spacing Δ (Lemma 1): the grid has `⌈w/Δ⌉` cell-centred points along a dimension of
    /// width `w`. Default 0.01. Use [`delta_for_error`](crate::delta_for_error) to pick it for
    /// a target error.
    pub delta: f64,
    /// Monte-Carlo samples per grid point (ignored by exact curves). Default 1000; at least 2.
    pub samples: usize,
    /// Base seed; grid point `i` uses `pamdp_core::rng::task_seed(seed, i)`. Default 0.
    pub seed: u64,
    /// Use the same random stream at every grid point (common random numbers): the noise of
    /// neighbouring estimates is then correlated, which smooths the curve and its slopes.
    /// Default `false` (independent streams per grid point).
    pub common_random_numbers: bool,
    /// The span, in grid steps, of the finite differences used to estimate K (1 = neighbours;
    /// larger spans average out Monte-Carlo noise at the cost of blunting sharp kinks).
    /// Default 1.
    pub slope_span: usize,
    /// Parametric-bootstrap replicates for the standard error of the estimated K (0 = none).
    /// Default 200.
    pub bootstrap: usize,
    /// Two-stage sampling: when set, every grid point first gets this many samples (a pilot),
    /// and only the points that could still be the maximum — those whose upper confidence
    /// bound `v + z·σ` reaches the best lower bound `max(v − z·σ)`, z = [`SearchParams::pilot_z`] —
    /// are re-estimated with the full [`SearchParams::samples`]. The others keep their pilot
    /// estimates (their sample counts in the curve say so). Must be at least 2 and below
    /// `samples`. Default `None` (every point gets `samples`).
    pub pilot_samples: Option<usize>,
    /// The z of the confidence bounds that pick the points to refine after the pilot. Default 3.
    pub pilot_z: f64,
    /// A known Lipschitz constant K of the intersection. When set, the bounds use it instead of
    /// the estimate from the sampled curve. Default `None`.
    pub lipschitz_constant: Option<f64>,
}

impl Default for SearchParams {
    fn default() -> Self {
        Self {
            delta: 0.01,
            samples: 1000,
            seed: 0,
            common_random_numbers: false,
            slope_span: 1,
            bootstrap: 200,
            pilot_samples: None,
            pilot_z: 3.0,
            lipschitz_constant: None,
        }
    }
}

impl SearchParams {
    /// Validates every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field: `delta` not finite and positive,
    /// `samples < 2`, `slope_span == 0`, `pilot_samples` outside `2..samples`, `pilot_z` not
    /// finite and positive, or a `lipschitz_constant` that is not finite and ≥ 0.
    pub fn check(&self) -> Result<()> {
        check_positive("delta", self.delta)?;
        if self.samples < 2 {
            return Err(Error::invalid_parameter(
                "samples",
                self.samples,
                "a standard error needs at least 2 Monte-Carlo samples",
            ));
        }
        if self.slope_span == 0 {
            return Err(Error::invalid_parameter(
                "slope_span",
                0,
                "a finite difference spans at least one grid step",
            ));
        }
        if let Some(pilot) = self.pilot_samples
            && !(2..self.samples).contains(&pilot)
        {
            return Err(Error::invalid_parameter(
                "pilot_samples",
                pilot,
                format!("must be at least 2 and below samples = {}", self.samples),
            ));
        }
        check_positive("pilot_z", self.pilot_z)?;
        if let Some(k) = self.lipschitz_constant
            && !(k.is_finite() && k >= 0.0)
        {
            return Err(Error::invalid_parameter(
                "lipschitz_constant",
                k,
                "K must be finite and non-negative",
            ));
        }
        Ok(())
    }
}

/// Hyperparameters of the gradient-boosted θ → "next skill can run" classifier
/// ([`BoostedClassifier`](crate::BoostedClassifier)), the paper's "θ probability clustering"
/// (§IV-B: xgboost with 100 trees and α = 1).
///
/// Defaults: the paper's 100 trees and L1 weight α = 1; the rest are xgboost's defaults
/// (learning rate 0.3, depth 6, L2 weight λ = 1, minimum child weight 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoostParams {
    /// Number of trees (boosting rounds). Default 100 (paper).
    pub trees: usize,
    /// Learning rate (shrinkage η). Default 0.3.
    pub learning_rate: f64,
    /// Maximum tree depth. Default 6.
    pub max_depth: usize,
    /// L1 regularization α of the leaf weights. Default 1 (paper).
    pub l1: f64,
    /// L2 regularization λ of the leaf weights. Default 1.
    pub l2: f64,
    /// Minimum sum of hessians in a leaf. Default 1.
    pub min_leaf_weight: f64,
    /// Histogram bins per θ dimension (2 to 65535). Default 256.
    pub bins: usize,
    /// Predicted probability at or above which a grid point belongs to a range. Default 0.5.
    pub threshold: f64,
    /// Seed of the booster (it draws nothing with the defaults, no row subsampling). Default 0.
    pub seed: u64,
}

impl Default for BoostParams {
    fn default() -> Self {
        Self {
            trees: 100,
            learning_rate: 0.3,
            max_depth: 6,
            l1: 1.0,
            l2: 1.0,
            min_leaf_weight: 1.0,
            bins: 256,
            threshold: 0.5,
            seed: 0,
        }
    }
}

impl BoostParams {
    /// Validates every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn check(&self) -> Result<()> {
        if self.trees == 0 {
            return Err(Error::invalid_parameter(
                "trees",
                0,
                "need at least one tree",
            ));
        }
        check_positive("learning_rate", self.learning_rate)?;
        if self.max_depth == 0 {
            return Err(Error::invalid_parameter(
                "max_depth",
                0,
                "a tree needs depth ≥ 1",
            ));
        }
        check_non_negative("l1", self.l1)?;
        check_non_negative("l2", self.l2)?;
        check_non_negative("min_leaf_weight", self.min_leaf_weight)?;
        if !(2..=usize::from(u16::MAX)).contains(&self.bins) {
            return Err(Error::invalid_parameter(
                "bins",
                self.bins,
                "must lie in 2..=65535",
            ));
        }
        if !(self.threshold > 0.0 && self.threshold < 1.0) {
            return Err(Error::invalid_parameter(
                "threshold",
                self.threshold,
                "must lie strictly between 0 and 1",
            ));
        }
        Ok(())
    }
}

pub(crate) fn check_positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid_parameter(
            name,
            v,
            "must be finite and positive",
        ))
    }
}

pub(crate) fn check_non_negative(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid_parameter(
            name,
            v,
            "must be finite and non-negative",
        ))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    fn refused(p: &SearchParams, field: &str) {
        match p.check() {
            Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, field),
            other => panic!("expected {field} to be refused, got {other:?}"),
        }
    }

    #[test]
    fn defaults_are_valid() {
        SearchParams::default().check().unwrap();
        BoostParams::default().check().unwrap();
        assert_eq!(BoostParams::default().trees, 100);
        assert_eq!(BoostParams::default().l1, 1.0);
    }

    #[test]
    fn bad_search_params_are_refused() {
        let d = SearchParams::default();
        for delta in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            refused(&SearchParams { delta, ..d.clone() }, "delta");
        }
        refused(
            &SearchParams {
                samples: 1,
                ..d.clone()
            },
            "samples",
        );
        refused(
            &SearchParams {
                slope_span: 0,
                ..d.clone()
            },
            "slope_span",
        );
        for k in [-1.0, f64::NAN, f64::INFINITY] {
            refused(
                &SearchParams {
                    lipschitz_constant: Some(k),
                    ..d.clone()
                },
                "lipschitz_constant",
            );
        }
    }

    #[test]
    fn bad_boost_params_are_refused() {
        let d = BoostParams::default();
        let cases: Vec<(BoostParams, &str)> = vec![
            (
                BoostParams {
                    trees: 0,
                    ..d.clone()
                },
                "trees",
            ),
            (
                BoostParams {
                    learning_rate: 0.0,
                    ..d.clone()
                },
                "learning_rate",
            ),
            (
                BoostParams {
                    max_depth: 0,
                    ..d.clone()
                },
                "max_depth",
            ),
            (
                BoostParams {
                    l1: -1.0,
                    ..d.clone()
                },
                "l1",
            ),
            (
                BoostParams {
                    l2: f64::NAN,
                    ..d.clone()
                },
                "l2",
            ),
            (
                BoostParams {
                    min_leaf_weight: -0.5,
                    ..d.clone()
                },
                "min_leaf_weight",
            ),
            (
                BoostParams {
                    bins: 1,
                    ..d.clone()
                },
                "bins",
            ),
            (
                BoostParams {
                    threshold: 1.0,
                    ..d.clone()
                },
                "threshold",
            ),
            (
                BoostParams {
                    threshold: 0.0,
                    ..d.clone()
                },
                "threshold",
            ),
        ];
        for (p, field) in cases {
            match p.check() {
                Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, field),
                other => panic!("expected {field} to be refused, got {other:?}"),
            }
        }
    }
}
