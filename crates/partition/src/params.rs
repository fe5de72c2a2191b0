//! Hyperparameters: plain `Params` structs with the paper's defaults, each validated once by
//! `check()` into the type the algorithm takes, so a bad value is refused before any work.

use serde::{Deserialize, Serialize};

use crate::{PartitionError, Result};

/// DBSCAN's two hyperparameters (Ester et al. 1996, as in scikit-learn).
///
/// The default is the paper's catapult setting (§IV-A2: ε = 0.32, min 100); [`DbscanParams::coffee`]
/// is its make-coffee setting (§IV-B2: ε = 0.9, min 5).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DbscanParams {
    /// The neighbourhood radius ε (Euclidean, on the raw values): points at distance ≤ ε are
    /// neighbours.
    pub eps: f64,
    /// The number of points, the point itself included, that an ε-neighbourhood must hold for
    /// the point to be a core point.
    pub min_samples: usize,
}

impl Default for DbscanParams {
    fn default() -> Self {
        Self::catapult()
    }
}

impl DbscanParams {
    /// The catapult domain's setting (paper §IV-A2): ε = 0.32, min_samples = 100.
    pub fn catapult() -> Self {
        Self {
            eps: 0.32,
            min_samples: 100,
        }
    }

    /// The make-coffee setting (paper §IV-B2): ε = 0.9, min_samples = 5.
    pub fn coffee() -> Self {
        Self {
            eps: 0.9,
            min_samples: 5,
        }
    }

    /// The JAIR authors' defaults for clustering effects and start states (skills-to-symbols:
    /// ε = 0.05, min_samples = 5).
    pub fn jair() -> Self {
        Self {
            eps: 0.05,
            min_samples: 5,
        }
    }

    /// Validates the parameters into a [`Dbscan`](crate::Dbscan) that can be fitted.
    ///
    /// # Errors
    /// [`PartitionError::InvalidParameter`] unless ε is finite and positive and
    /// `min_samples ≥ 1`.
    pub fn check(&self) -> Result<crate::Dbscan> {
        if !(self.eps.is_finite() && self.eps > 0.0) {
            return Err(PartitionError::invalid(
                "eps",
                self.eps,
                "the DBSCAN radius must be finite and positive",
            ));
        }
        if self.min_samples == 0 {
            return Err(PartitionError::invalid(
                "min_samples",
                self.min_samples,
                "must be at least 1 (it counts the point itself)",
            ));
        }
        Ok(crate::Dbscan::from_checked(*self))
    }
}

/// Hyperparameters of option partitioning (Konidaris, Kaelbling & Lozano-Pérez 2018, the JAIR
/// pipeline): DBSCAN over effects, DBSCAN over start states, and the threshold that decides
/// which variables an execution changed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptionParams {
    /// DBSCAN over next states restricted to the effect mask.
    pub effect: DbscanParams,
    /// DBSCAN over start states, to decide whether two clusters' start states overlap.
    pub start: DbscanParams,
    /// A variable is in a sample's effect mask when |s′ᵢ − sᵢ| exceeds this fraction of the
    /// variable's standard deviation over the skill's start and next states (so the setting
    /// does not depend on the variables' units), and also [`OptionParams::noise_sigmas`] times
    /// the variable's measurement noise.
    pub mask_tolerance: f64,
    /// A variable is in a sample's effect mask only when |s′ᵢ − sᵢ| also exceeds this many
    /// times its measurement noise σ ([`pamdp_core::SkillData::noise`], estimated from the data
    /// by [`pamdp_core::Dataset::change_noise`]). Default 6: a reading error of a normal
    /// sensor passes 6σ about twice in a billion readings. Data without sensor noise has σ = 0,
    /// and only `mask_tolerance` counts.
    #[serde(default = "default_noise_sigmas")]
    pub noise_sigmas: f64,
}

/// The default of [`OptionParams::noise_sigmas`].
pub const DEFAULT_NOISE_SIGMAS: f64 = 6.0;

fn default_noise_sigmas() -> f64 {
    DEFAULT_NOISE_SIGMAS
}

impl Default for OptionParams {
    fn default() -> Self {
        Self::catapult()
    }
}

impl OptionParams {
    /// The catapult setting: the paper's DBSCAN (ε = 0.32, min 100) for effects and start
    /// states, mask tolerance 10⁻³ of each variable's spread (about a millimetre or
    /// milliradian there).
    pub fn catapult() -> Self {
        Self {
            effect: DbscanParams::catapult(),
            start: DbscanParams::catapult(),
            mask_tolerance: 1e-3,
            noise_sigmas: DEFAULT_NOISE_SIGMAS,
        }
    }

    /// The make-coffee setting: the paper's DBSCAN (ε = 0.9, min 5), mask tolerance 10⁻³ of
    /// each variable's spread.
    pub fn coffee() -> Self {
        Self {
            effect: DbscanParams::coffee(),
            start: DbscanParams::coffee(),
            mask_tolerance: 1e-3,
            noise_sigmas: DEFAULT_NOISE_SIGMAS,
        }
    }

    /// The JAIR authors' defaults (ε = 0.05, min 5 for both clusterings), mask tolerance 10⁻⁶
    /// of each variable's spread.
    pub fn jair() -> Self {
        Self {
            effect: DbscanParams::jair(),
            start: DbscanParams::jair(),
            mask_tolerance: 1e-6,
            noise_sigmas: DEFAULT_NOISE_SIGMAS,
        }
    }

    /// Validates the parameters into an [`crate::OptionPartitioner`].
    ///
    /// # Errors
    /// As [`DbscanParams::check`] for either clustering; [`PartitionError::InvalidParameter`]
    /// unless `mask_tolerance` and `noise_sigmas` are finite and non-negative.
    pub fn check(&self) -> Result<crate::OptionPartitioner> {
        let effect = self.effect.check()?;
        let start = self.start.check()?;
        for (name, value) in [
            ("mask_tolerance", self.mask_tolerance),
            ("noise_sigmas", self.noise_sigmas),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PartitionError::invalid(
                    name,
                    value,
                    "must be finite and non-negative",
                ));
            }
        }
        Ok(crate::OptionPartitioner::from_checked(
            effect,
            start,
            self.mask_tolerance,
            self.noise_sigmas,
        ))
    }
}

/// Hyperparameters of regression clustering over θ ([`crate::RegressionClustering`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegressionParams {
    /// Candidate cuts lie between blocks of samples of equal count, sorted by θ; this many blocks
    /// at most (the search is quadratic in it).
    pub max_blocks: usize,
    /// The fewest samples a θ range may hold.
    pub min_segment: usize,
    /// A multiplier on the BIC penalty per range, ((3k + 1)/2)·ln n for k effect variables;
    /// larger values give fewer ranges.
    pub penalty: f64,
    /// Significance level of the partial F-test of start-state dependence (after Bonferroni
    /// correction over the effect variables).
    pub alpha: f64,
    /// A floor on each range's residual variance, relative to the variable's total variance, so
    /// that an exactly linear effect does not give −∞ log-likelihood.
    pub variance_floor: f64,
}

impl Default for RegressionParams {
    fn default() -> Self {
        Self {
            max_blocks: 200,
            min_segment: 30,
            penalty: 1.0,
            alpha: 0.01,
            variance_floor: 1e-9,
        }
    }
}

impl RegressionParams {
    /// Validates the parameters into a [`crate::RegressionClustering`].
    ///
    /// # Errors
    /// [`PartitionError::InvalidParameter`] naming the first bad field: `max_blocks ≥ 1`,
    /// `min_segment ≥ 4`, `penalty` finite and ≥ 0, `alpha` in (0, 1), `variance_floor` finite
    /// and > 0.
    pub fn check(&self) -> Result<crate::RegressionClustering> {
        if self.max_blocks == 0 {
            return Err(PartitionError::invalid(
                "max_blocks",
                0,
                "must be at least 1",
            ));
        }
        if self.min_segment < 4 {
            return Err(PartitionError::invalid(
                "min_segment",
                self.min_segment,
                "must be at least 4 so that each range can be tested",
            ));
        }
        if !(self.penalty.is_finite() && self.penalty >= 0.0) {
            return Err(PartitionError::invalid(
                "penalty",
                self.penalty,
                "must be finite and non-negative",
            ));
        }
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return Err(PartitionError::invalid(
                "alpha",
                self.alpha,
                "a significance level lies in (0, 1)",
            ));
        }
        if !(self.variance_floor.is_finite() && self.variance_floor > 0.0) {
            return Err(PartitionError::invalid(
                "variance_floor",
                self.variance_floor,
                "must be finite and positive",
            ));
        }
        Ok(crate::RegressionClustering::from_checked(*self))
    }
}

/// How a parameterized skill's Θ is cut into ranges before option partitioning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CutMethod {
    /// Cut where the dominant effect cluster changes along θ, within each cluster of start
    /// states (suits skills with discrete outcomes, like the catapult).
    EffectClusters,
    /// Cut at the ranges found by regression clustering of the changed variables on θ (suits
    /// skills whose effect varies smoothly with θ). Regression clustering cuts one θ; a skill
    /// with θ of two or more dimensions is cut into boxes by the classification tree of
    /// [`crate::boxes`], as with [`CutMethod::EffectClusters`].
    Regression,
}

/// Hyperparameters of the θ-range partitioner ([`crate::ThetaPartitioner`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartitionParams {
    /// Effect and start-state clustering (option partitioning within each range).
    pub option: OptionParams,
    /// How Θ is cut.
    pub cut: CutMethod,
    /// Half-width h of the window (2h + 1 samples along θ) in which effect labels are smoothed
    /// by majority before cutting.
    pub smoothing: usize,
    /// A run of one dominant effect shorter than this many samples is absorbed by its
    /// neighbours.
    pub min_run: usize,
    /// A θ range with fewer samples than this is merged into its smaller neighbour; with θ of
    /// two or more dimensions, the fewest samples a box of the tree may hold.
    pub min_range_samples: usize,
    /// Cuts closer than this (in θ units) are merged into one at their mean (per dimension for
    /// boxes).
    pub min_width: f64,
    /// Regression clustering, for [`CutMethod::Regression`] and for the per-outcome test.
    pub regression: RegressionParams,
}

impl Default for PartitionParams {
    fn default() -> Self {
        Self::catapult()
    }
}

impl PartitionParams {
    /// The catapult setting: [`OptionParams::catapult`], cuts by effect clusters; ranges hold
    /// at least 100 samples (the paper's `min_samples`) and cuts within 0.02 rad of each other
    /// (from different start clusters) are one cut.
    pub fn catapult() -> Self {
        Self {
            min_range_samples: 100,
            min_width: 0.02,
            ..Self::with_option(OptionParams::catapult())
        }
    }

    /// The make-coffee setting: [`OptionParams::coffee`], cuts by effect clusters, and
    /// thresholds scaled to its few dozen trials per skill.
    pub fn coffee() -> Self {
        Self {
            smoothing: 1,
            min_run: 3,
            min_range_samples: 5,
            ..Self::with_option(OptionParams::coffee())
        }
    }

    /// The setting for data in units of each variable's resolution ([`crate::resolution()`]),
    /// where one unit is half the narrowest gap between two situations: DBSCAN ε = 1 with
    /// `min_samples` for effects and start states, a change threshold of 10⁻³ units beyond
    /// [`DEFAULT_NOISE_SIGMAS`] times the sensor noise, and θ ranges that hold `min_samples`
    /// samples (runs of at least `max(min_samples, 3)` after smoothing over 2). A rare effect
    /// seen `min_samples` times keeps its own partition. `parasym`'s clustering scale chosen
    /// from the data partitions with it.
    pub fn unit_scale(min_samples: usize) -> Self {
        let unit = DbscanParams {
            eps: 1.0,
            min_samples,
        };
        Self {
            smoothing: 2,
            min_run: min_samples.max(3),
            min_range_samples: min_samples,
            ..Self::with_option(OptionParams {
                effect: unit,
                start: unit,
                mask_tolerance: 1e-3,
                noise_sigmas: DEFAULT_NOISE_SIGMAS,
            })
        }
    }

    /// Default cutting thresholds around the given option-partitioning parameters.
    pub fn with_option(option: OptionParams) -> Self {
        Self {
            option,
            cut: CutMethod::EffectClusters,
            smoothing: 5,
            min_run: 20,
            min_range_samples: 30,
            min_width: 0.0,
            regression: RegressionParams::default(),
        }
    }

    /// Validates the parameters into a [`crate::ThetaPartitioner`].
    ///
    /// # Errors
    /// As [`OptionParams::check`] and [`RegressionParams::check`];
    /// [`PartitionError::InvalidParameter`] for `min_run` or `min_range_samples` of 0 or a
    /// `min_width` that is negative or not finite.
    pub fn check(&self) -> Result<crate::ThetaPartitioner> {
        let option = self.option.check()?;
        let regression = self.regression.check()?;
        if self.min_run == 0 {
            return Err(PartitionError::invalid("min_run", 0, "must be at least 1"));
        }
        if self.min_range_samples == 0 {
            return Err(PartitionError::invalid(
                "min_range_samples",
                0,
                "must be at least 1",
            ));
        }
        if !(self.min_width.is_finite() && self.min_width >= 0.0) {
            return Err(PartitionError::invalid(
                "min_width",
                self.min_width,
                "must be finite and non-negative",
            ));
        }
        Ok(crate::ThetaPartitioner::from_checked(
            *self, option, regression,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_unit_scale_clusters_at_one_unit_and_keeps_small_ranges() {
        let p = PartitionParams::unit_scale(5);
        assert_eq!(p.option.effect.eps, 1.0);
        assert_eq!(p.option.start, p.option.effect);
        assert_eq!(p.option.effect.min_samples, 5);
        assert_eq!((p.smoothing, p.min_run, p.min_range_samples), (2, 5, 5));
        assert_eq!(p.option.noise_sigmas, DEFAULT_NOISE_SIGMAS);
        assert!(p.check().is_ok());
        // Runs never shorter than 3, whatever the minimum.
        assert_eq!(PartitionParams::unit_scale(1).min_run, 3);
        assert!(PartitionParams::unit_scale(0).check().is_err());
    }
}
