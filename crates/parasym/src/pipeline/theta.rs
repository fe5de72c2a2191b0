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
    /// K̂, the largest slope of the sampled curve (`intersect::estimate_lipschitz`), and the
    /// grid spacing Δ it was sampled at; `None` when nothing was searched. With them Lemma 1
    /// bounds how far the curve's best grid point may lie below its true maximum,
    /// `√d·K·Δ/2`.
    #[serde(default)]
    pub lipschitz: Option<(f64, f64)>,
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
    /// Narrow the chosen range, per θ dimension, to the span of the θ values inside it at
    /// which the main outcome was observed. Between the last θ where the effect was seen and
    /// the first where it was not, the data do not say which way the skill goes; a cut placed
    /// half-way (the partitioner's) or at a tree split claims more than was seen. On dense data
    /// (the catapult's 10,000 shots) this moves the ends by a fraction of a sample gap; on
    /// sparse data (the coffee task's 40 trials) it keeps the range inside the true window.
    /// Default `true`.
    pub trim_to_samples: bool,
}

impl Default for BoostedThetaSearch {
    fn default() -> Self {
        Self {
            boost: intersect::BoostParams {
                threshold: 0.5,
                ..Default::default()
            },
            delta: 0.005,
            trim_to_samples: true,
        }
    }
}

impl ThetaSearch for BoostedThetaSearch {
    fn search(&self, data: &SkillData, partition: &Partition) -> Result<ThetaChoice, Error> {
        let mut choice = self.choose(data, partition)?;
        if self.trim_to_samples
            && let Some(trimmed) = trim_to_samples(data, partition, &choice.range)?
        {
            choice.range = trimmed;
        }
        Ok(choice)
    }
}

/// The partition's most likely outcome (ties to the first).
fn main_outcome(partition: &Partition) -> Option<usize> {
    partition
        .outcomes
        .iter()
        .enumerate()
        .max_by(|a, b| {
            a.1.probability
                .get()
                .total_cmp(&b.1.probability.get())
                .then(b.0.cmp(&a.0))
        })
        .map(|(i, _)| i)
}

/// The bounding box of the θ values inside `range` of the main outcome's samples, or `None`
/// when there is nothing to narrow (no θ, no main outcome, no such sample).
fn trim_to_samples(
    data: &SkillData,
    partition: &Partition,
    range: &ThetaRange,
) -> Result<Option<ThetaRange>, Error> {
    let d = range.dim();
    let Some(main) = main_outcome(partition) else {
        return Ok(None);
    };
    if d == 0 {
        return Ok(None);
    }
    let mut lower = vec![f64::INFINITY; d];
    let mut upper = vec![f64::NEG_INFINITY; d];
    let mut any = false;
    for &i in &partition.outcomes[main].samples {
        let theta = data.theta.row(i);
        let inside = theta
            .iter()
            .zip(range.lower().iter().zip(range.upper()))
            .all(|(&t, (&lo, &hi))| lo <= t && t <= hi);
        if !inside {
            continue;
        }
        any = true;
        for (k, &t) in theta.iter().enumerate() {
            lower[k] = lower[k].min(t);
            upper[k] = upper[k].max(t);
        }
    }
    if !any {
        return Ok(None);
    }
    ThetaRange::new(lower, upper)
        .map(Some)
        .map_err(|e| Error::Model(format!("θ search: {e}")))
}

impl BoostedThetaSearch {
    fn choose(&self, data: &SkillData, partition: &Partition) -> Result<ThetaChoice, Error> {
        let range = partition.theta_range.clone();
        let main = main_outcome(partition);
        let Some(main) = main else {
            return Ok(ThetaChoice {
                range,
                curve: Vec::new(),
                probability: 0.0,
                lipschitz: None,
            });
        };
        let p_main = partition.outcomes[main].probability.get();
        if range.dim() == 0 || range.volume() <= 0.0 {
            return Ok(ThetaChoice {
                range,
                curve: Vec::new(),
                probability: p_main,
                lipschitz: None,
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
                lipschitz: None,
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
        let lipschitz = intersect::estimate_lipschitz(&curve, 1, 0, 0)
            .ok()
            .map(|e| (e.k, delta));
        match ranges
            .into_iter()
            .max_by(|a, b| (a.mean * a.points as f64).total_cmp(&(b.mean * b.points as f64)))
        {
            Some(best) => Ok(ThetaChoice {
                range: best.range,
                curve: points,
                probability: best.mean,
                lipschitz,
            }),
            None => Ok(ThetaChoice {
                range,
                curve: points,
                probability: p_main,
                lipschitz,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use ndarray::{Array1, Array2};
    use pamdp_core::{PartitionOutcome, Probability, SkillId};

    use super::*;

    /// One skill with θ ∈ [0, 10]: the main outcome at θ = 3.0, 4.0, 5.5, the other at 2.0 and
    /// 7.0; the partition's range is [2.5, 6.5] (cuts half-way between samples).
    fn fixture() -> (SkillData, Partition) {
        let theta = [3.0, 2.0, 4.0, 7.0, 5.5];
        let n = theta.len();
        let data = SkillData {
            skill: SkillId(0),
            rows: (0..n).collect(),
            episode: (0..n as u64).collect(),
            theta: Array2::from_shape_vec((n, 1), theta.to_vec()).unwrap(),
            before: Array2::zeros((n, 1)),
            after: Array2::from_shape_vec((n, 1), vec![1.0, 0.0, 1.0, 0.0, 1.0]).unwrap(),
            reward: Array1::zeros(n),
            executed: vec![true; n],
        };
        let partition = Partition {
            skill: SkillId(0),
            theta_range: ThetaRange::interval(2.5, 6.5).unwrap(),
            samples: vec![0, 2, 4],
            outcomes: vec![PartitionOutcome {
                samples: vec![0, 2, 4],
                mask: vec![0],
                probability: Probability::new(1.0).unwrap(),
            }],
        };
        (data, partition)
    }

    #[test]
    fn trimming_narrows_a_one_outcome_range_to_its_samples() {
        let (data, partition) = fixture();
        let search = BoostedThetaSearch::default();
        let choice = search.search(&data, &partition).unwrap();
        assert_eq!(choice.range, ThetaRange::interval(3.0, 5.5).unwrap());
        assert_eq!(choice.probability, 1.0);
        let untrimmed = BoostedThetaSearch {
            trim_to_samples: false,
            ..BoostedThetaSearch::default()
        };
        assert_eq!(
            untrimmed.search(&data, &partition).unwrap().range,
            partition.theta_range
        );
    }

    #[test]
    fn trimming_ignores_main_outcome_samples_outside_the_range() {
        let (data, partition) = fixture();
        let inner = ThetaRange::interval(3.5, 6.0).unwrap();
        let trimmed = trim_to_samples(&data, &partition, &inner).unwrap();
        assert_eq!(trimmed, Some(ThetaRange::interval(4.0, 5.5).unwrap()));
        // No main-outcome sample inside: nothing to narrow.
        let empty = ThetaRange::interval(6.0, 6.4).unwrap();
        assert_eq!(trim_to_samples(&data, &partition, &empty).unwrap(), None);
    }
}
