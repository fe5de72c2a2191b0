//! The θ search of a partition on the pipeline's path (the [`pamdp_core::ThetaSearch`] stage):
//! the θ range whose parameters most reliably produce the partition's effect. The paper
//! clusters θ by probability with gradient-boosted trees (§IV-B2: "θ probability clustering
//! was performed using xgboost with 100 trees and α = 1"), and keeps, for each skill pair,
//! only the θ that maximizes the intersection (Theorem 2).

use ndarray::Axis;
use pamdp_core::{Partition, SkillData, ThetaChoice, ThetaRange, ThetaSearch};

/// A failed θ search, with the error of this crate that caused it.
fn failed(e: impl std::error::Error + Send + Sync + 'static) -> pamdp_core::Error {
    pamdp_core::Error::failed("theta_search", "θ search", e)
}

/// The paper's θ probability clustering: a gradient-boosted classifier of θ ↦ "the partition's
/// most likely outcome happens", trained on the partition's samples, sampled on a grid of spacing
/// `delta`, and thresholded; the best-scoring range above the threshold is kept.
#[derive(Clone, Debug)]
pub struct BoostedThetaSearch {
    /// The booster's settings (100 trees, α = 1).
    pub boost: crate::BoostParams,
    /// The widest grid spacing Δ of the sampled curve (default 0.005, in θ's units); Lemma 1
    /// may ask for a finer one ([`BoostedThetaSearch::lemma1`]).
    pub delta: f64,
    /// Lemma 1's grid (§III): the booster's curve is a step function, whose largest slope is
    /// a jump over Δ whatever Δ is, so Theorem 3 would bound nothing with it. K̂ is read
    /// instead from the kernel estimate of the same P(main outcome | θ) ([`crate::lemma1_grid`]),
    /// and the curve is sampled at the Δ that bounds the grid maximum's error by
    /// [`RegionParams::epsilon`](crate::RegionParams::epsilon) (default 0.01 per step), when
    /// that is finer than `delta`. The choice reports that K̂ and Δ (per unit of the range's
    /// narrowest width), so a plan's Theorem 3 bound is at most its steps times ε.
    pub lemma1: crate::RegionParams,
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
            boost: crate::BoostParams {
                threshold: 0.5,
                ..Default::default()
            },
            delta: 0.005,
            lemma1: crate::RegionParams::default(),
            trim_to_samples: true,
        }
    }
}

impl ThetaSearch for BoostedThetaSearch {
    fn search(&self, data: &SkillData, partition: &Partition) -> pamdp_core::Result<ThetaChoice> {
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
) -> pamdp_core::Result<Option<ThetaRange>> {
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
    ThetaRange::new(lower, upper).map(Some).map_err(failed)
}

impl BoostedThetaSearch {
    fn choose(&self, data: &SkillData, partition: &Partition) -> pamdp_core::Result<ThetaChoice> {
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
        // Lemma 1 on the kernel estimate of the same curve: its K̂, and the Δ that bounds the
        // grid maximum's error by ε, in units of the range's narrowest width.
        let values: Vec<f64> = labels.iter().map(|&l| f64::from(u8::from(l))).collect();
        let lemma1 =
            crate::lemma1_grid(theta.view(), &values, &range, &self.lemma1).map_err(failed)?;
        let narrowest = widths(&range).into_iter().fold(f64::INFINITY, f64::min);
        let delta = grid_spacing(self.delta.min(lemma1.delta * narrowest), &range);
        let (model, ranges) =
            crate::boosted_ranges(theta.view(), &labels, &range, delta, &self.boost)
                .map_err(failed)?;
        let curve = model.curve(&range, delta).map_err(failed)?;
        let points: Vec<(Vec<f64>, f64)> = curve
            .points()
            .outer_iter()
            .zip(curve.values())
            .map(|(t, &v)| (t.to_vec(), v))
            .collect();
        let lipschitz = Some((lemma1.lipschitz, delta / narrowest));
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

/// The most grid points the θ search samples the booster on when θ has two or more
/// dimensions: a grid of spacing Δ has Π_k ⌈w_k / Δ⌉ points, so Δ = 0.005 on [0, 2]² would be
/// 160,000. With m ≥ 2 the spacing is widened until every dimension has at most
/// ⌊`MAX_GRID_POINTS`^{1/m}⌋ points (200 per dimension at m = 2, 34 at m = 3).
pub const MAX_GRID_POINTS: usize = 40_000;

/// The width of `range` in each dimension.
fn widths(range: &ThetaRange) -> Vec<f64> {
    range
        .lower()
        .iter()
        .zip(range.upper())
        .map(|(l, u)| u - l)
        .collect()
}

/// The grid spacing for a search over `range`: `delta`, no wider than the range; with two or
/// more θ dimensions, widened so the grid has at most [`MAX_GRID_POINTS`] points. One θ
/// dimension keeps `delta` (no wider than the range) as it is.
fn grid_spacing(delta: f64, range: &ThetaRange) -> f64 {
    let widths = widths(range);
    match widths[..] {
        [] => delta,
        [w] => delta.min(w).max(1e-9),
        _ => {
            let widest = widths.iter().copied().fold(0.0, f64::max);
            let per_dim = ((MAX_GRID_POINTS as f64).powf(1.0 / widths.len() as f64) + 1e-9)
                .floor()
                .max(1.0);
            // A hair wider than widest / per_dim, so ⌈w / Δ⌉ cannot round up past per_dim.
            delta
                .min(widest)
                .max(widest / per_dim * (1.0 + 1e-12))
                .max(1e-9)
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
            noise: Vec::new(),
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
    fn the_grid_is_capped_in_two_and_three_dimensions() {
        let one = ThetaRange::interval(0.0, 300.0).unwrap();
        assert_eq!(grid_spacing(0.005, &one), 0.005);
        let narrow = ThetaRange::interval(0.0, 0.001).unwrap();
        assert_eq!(grid_spacing(0.005, &narrow), 0.001);
        for (d, per_dim) in [(2, 200), (3, 34)] {
            let range = ThetaRange::new(vec![0.0; d], vec![2.0; d]).unwrap();
            let delta = grid_spacing(0.005, &range);
            let grid = range.grid(delta).unwrap();
            assert_eq!(grid.counts(), vec![per_dim; d].as_slice());
            assert!(grid.len() <= MAX_GRID_POINTS);
        }
        // A small box keeps the fine spacing.
        let small = ThetaRange::new(vec![0.0, 0.0], vec![0.5, 0.2]).unwrap();
        assert_eq!(grid_spacing(0.005, &small), 0.005);
    }

    #[test]
    fn the_search_picks_a_box_inside_a_two_dimensional_partition() {
        // θ on a 30 × 30 lattice of [0, 3)²; the main outcome (5/9 of the samples) inside
        // [0.5, 2.5) × [0.5, 3).
        let n = 30;
        let theta = Array2::from_shape_fn((n * n, 2), |(i, k)| {
            0.1 * if k == 0 { i / n } else { i % n } as f64 + 0.05
        });
        let inside: Vec<usize> = (0..n * n)
            .filter(|&i| (0.5..2.5).contains(&theta[[i, 0]]) && theta[[i, 1]] >= 0.5)
            .collect();
        let rows = n * n;
        let mut after = Array2::zeros((rows, 1));
        for &i in &inside {
            after[[i, 0]] = 1.0;
        }
        let data = SkillData {
            skill: SkillId(0),
            rows: (0..rows).collect(),
            episode: (0..rows as u64).collect(),
            theta,
            before: Array2::zeros((rows, 1)),
            after,
            reward: Array1::zeros(rows),
            executed: vec![true; rows],
            noise: Vec::new(),
        };
        let share = inside.len() as f64 / rows as f64;
        let outside: Vec<usize> = (0..rows).filter(|i| !inside.contains(i)).collect();
        let partition = Partition {
            skill: SkillId(0),
            theta_range: ThetaRange::new(vec![0.0, 0.0], vec![3.0, 3.0]).unwrap(),
            samples: (0..rows).collect(),
            outcomes: vec![
                PartitionOutcome {
                    samples: inside.clone(),
                    mask: vec![0],
                    probability: Probability::new(share).unwrap(),
                },
                PartitionOutcome {
                    samples: outside,
                    mask: vec![],
                    probability: Probability::new(1.0 - share).unwrap(),
                },
            ],
        };
        let choice = BoostedThetaSearch::default()
            .search(&data, &partition)
            .unwrap();
        assert!(partition.theta_range.contains_range(&choice.range));
        for (k, (lo, hi)) in [(0.5, 2.5), (0.5, 3.0)].into_iter().enumerate() {
            assert!(
                choice.range.lower()[k] >= lo && choice.range.upper()[k] <= hi,
                "{}",
                choice.range
            );
        }
        assert!(choice.range.volume() > 2.0, "{}", choice.range);
        assert!(choice.probability > 0.9, "{}", choice.probability);
        assert!(choice.curve.len() <= MAX_GRID_POINTS);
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
