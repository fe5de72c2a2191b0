//! The θ search of a partition: the θ range whose parameters most reliably produce the
//! partition's effect. The paper clusters θ by probability with gradient-boosted trees
//! (§IV-B2: "θ probability clustering was performed using xgboost with 100 trees and α = 1"),
//! and keeps, for each skill pair, only the θ that maximizes the intersection (Theorem 2).

use ndarray::Axis;
use pamdp_core::{Partition, SkillData, ThetaRange};
use serde::{Deserialize, Serialize};

use crate::pipeline::Error;

/// The θ range chosen for a partition's operators.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThetaChoice {
    /// The range, inside the partition's.
    pub range: ThetaRange,
    /// The sampled curve it was chosen from: (θ, probability) per grid point; empty when there
    /// was nothing to search (an unparameterized skill, or one outcome only).
    pub curve: Vec<(Vec<f64>, f64)>,
    /// The probability of the partition's main effect when θ is drawn uniformly from the range.
    pub probability: f64,
}

/// Chooses the θ range an operator carries, inside its partition's range.
pub trait ThetaSearch: Send + Sync {
    /// Chooses the range for `partition`, whose sample indices point into `data`.
    ///
    /// # Errors
    /// Implementation-specific.
    fn search(&self, data: &SkillData, partition: &Partition) -> Result<ThetaChoice, Error>;
}

/// The paper's θ probability clustering: a gradient-boosted classifier of θ ↦ "the partition's
/// most likely outcome happens", trained on the partition's samples, sampled on a grid of spacing
/// `delta`, and thresholded; the best-scoring range above the threshold is kept.
#[derive(Clone, Debug)]
pub struct BoostedThetaSearch {
    /// The booster's settings (100 trees, α = 1).
    pub boost: intersect::BoostParams,
    /// Grid spacing Δ of the sampled curve.
    pub delta: f64,
}

impl Default for BoostedThetaSearch {
    fn default() -> Self {
        Self {
            boost: intersect::BoostParams {
                threshold: 0.5,
                ..Default::default()
            },
            delta: 0.005,
        }
    }
}

impl ThetaSearch for BoostedThetaSearch {
    fn search(&self, data: &SkillData, partition: &Partition) -> Result<ThetaChoice, Error> {
        let range = partition.theta_range.clone();
        let main = partition
            .outcomes
            .iter()
            .enumerate()
            .max_by(|a, b| {
                a.1.probability
                    .get()
                    .total_cmp(&b.1.probability.get())
                    .then(b.0.cmp(&a.0))
            })
            .map(|(i, _)| i);
        let Some(main) = main else {
            return Ok(ThetaChoice {
                range,
                curve: Vec::new(),
                probability: 0.0,
            });
        };
        let p_main = partition.outcomes[main].probability.get();
        if range.dim() == 0 || range.volume() <= 0.0 {
            return Ok(ThetaChoice {
                range,
                curve: Vec::new(),
                probability: p_main,
            });
        }
        let mut label = vec![false; data.len()];
        for &i in &partition.outcomes[main].samples {
            label[i] = true;
        }
        let labels: Vec<bool> = partition.samples.iter().map(|&i| label[i]).collect();
        if labels.iter().all(|&l| l) || !labels.iter().any(|&l| l) {
            // One class only: the whole range behaves alike.
            return Ok(ThetaChoice {
                range,
                curve: Vec::new(),
                probability: p_main,
            });
        }
        let theta = data.theta.select(Axis(0), &partition.samples);
        let delta = self
            .delta
            .min(range.upper()[0] - range.lower()[0])
            .max(1e-9);
        let (model, ranges) =
            intersect::boosted_ranges(theta.view(), &labels, &range, delta, &self.boost)
                .map_err(|e| Error::Model(format!("θ search: {e}")))?;
        let curve = model
            .curve(&range, delta)
            .map_err(|e| Error::Model(format!("θ search: {e}")))?;
        let points: Vec<(Vec<f64>, f64)> = curve
            .points()
            .outer_iter()
            .zip(curve.values())
            .map(|(t, &v)| (t.to_vec(), v))
            .collect();
        match ranges
            .into_iter()
            .max_by(|a, b| (a.mean * a.points as f64).total_cmp(&(b.mean * b.points as f64)))
        {
            Some(best) => Ok(ThetaChoice {
                range: best.range,
                curve: points,
                probability: best.mean,
            }),
            None => Ok(ThetaChoice {
                range,
                curve: points,
                probability: p_main,
            }),
        }
    }
}
