//! The θ-range partitioner: pamdp-core's [`Partitioner`] for parameterized skills.
//!
//! For a skill with one parameter θ:
//! 1. cluster the effects of all executed samples ([`OptionPartitioner::effect_clusters`]);
//! 2. cut Θ into ranges: with [`CutMethod::EffectClusters`], cluster the start states, and
//!    within each start cluster sort the samples by θ, smooth their effect labels by majority
//!    in a window, absorb short runs, and cut between runs of different effects; with
//!    [`CutMethod::Regression`], cut where [`RegressionClustering`] does. Cuts from all start
//!    clusters are pooled, cuts closer than `min_width` merged, and ranges with too few samples
//!    joined to a neighbour;
//! 3. in each range, split and merge the effect clusters restricted to the range
//!    ([`OptionPartitioner::split_and_merge`]), so that each partition's outcomes share one
//!    region of start states;
//! 4. test the strong parameterized subgoal property (Definition 5) of every outcome with the
//!    partial F-test of [`subgoal_test`](crate::subgoal_test).
//!
//! Samples whose effect is DBSCAN noise belong to no partition, so a partition's `samples` are
//! the union of its outcomes' samples; the pipeline takes a partition's start states as the
//! positive examples of its precondition and its outcomes' next states as its effects.
//!
//! For θ of m ≥ 2 dimensions (Θ_o ⊂ ℝ^m), step 2 cuts Θ into axis-aligned boxes instead: the
//! leaves of a classification tree of the effect labels on θ ([`crate::boxes`]), its
//! thresholds pooled over the tree of all samples and those of each start cluster; steps 3–4
//! run on each box as on a range, and the test regresses the effect on all m θ columns.
//! [`CutMethod::Regression`] cuts one θ, so with m ≥ 2 the tree's boxes are used whichever
//! method is set.
//!
//! An unparameterized skill is option-partitioned directly, with the empty θ range.
//! Everything is deterministic; ranges are processed in parallel and collected in order, so the
//! result does not depend on the thread count.

use ndarray::Axis;
use pamdp_core::{Partition, Partitioner, SkillData, ThetaRange};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{
    CutMethod, EffectCluster, OptionPartitioner, PartitionError, PartitionParams,
    RegressionClustering, Result, SubgoalTest, check_skill_data, regression::subgoal_test_rows_all,
};

/// A partition with the test of the subgoal property for each of its outcomes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThetaPartition {
    /// The partition: θ range, samples, outcomes (indices into the partitioned [`SkillData`]).
    pub partition: Partition,
    /// For each outcome, in order, the partial F-test of start-state dependence of its effect
    /// given θ; `None` for an outcome that changes nothing or an unparameterized skill.
    pub tests: Vec<Option<SubgoalTest>>,
}

/// The θ-range partitioner with validated parameters; build it with
/// [`PartitionParams::check`].
#[derive(Clone, Debug, PartialEq)]
pub struct ThetaPartitioner {
    params: PartitionParams,
    option: OptionPartitioner,
    regression: RegressionClustering,
    bounds: Option<ThetaRange>,
}

impl ThetaPartitioner {
    pub(crate) fn from_checked(
        params: PartitionParams,
        option: OptionPartitioner,
        regression: RegressionClustering,
    ) -> Self {
        Self {
            params,
            option,
            regression,
            bounds: None,
        }
    }

    /// Makes the outer ranges (or, for θ of m ≥ 2 dimensions, the outer faces of the boxes)
    /// reach the skill's Θ_o (without it they end at the smallest and largest θ sampled, per
    /// dimension).
    pub fn with_theta_bounds(mut self, bounds: ThetaRange) -> Self {
        self.bounds = Some(bounds);
        self
    }

    /// The parameters.
    pub fn params(&self) -> &PartitionParams {
        &self.params
    }

    /// Partitions the executed rows of `data` (rows with `executed == false` are ignored), with
    /// the subgoal test of each outcome. Steps 1–4 of the module docs.
    ///
    /// # Errors
    /// [`PartitionError::DimensionMismatch`] / [`PartitionError::NonFinite`] for malformed data,
    /// [`PartitionError::Empty`] when no row was executed, [`PartitionError::TooFewSamples`]
    /// for fewer executed rows than the effect DBSCAN's `min_samples`,
    /// [`PartitionError::AllNoise`] when every effect is noise.
    pub fn partition_detailed(&self, data: &SkillData) -> Result<Vec<ThetaPartition>> {
        let _span =
            tracing::info_span!("partition", skill = %data.skill, rows = data.len()).entered();
        check_skill_data(data)?;
        let executed: Vec<usize> = (0..data.len()).filter(|&i| data.executed[i]).collect();
        if executed.is_empty() {
            return Err(PartitionError::Empty {
                what: format!("executed samples of {}", data.skill),
            });
        }
        let effect = self.option.effect_dbscan().params();
        if executed.len() < effect.min_samples {
            return Err(PartitionError::TooFewSamples {
                what: format!("executed samples of {}", data.skill),
                got: executed.len(),
                need: effect.min_samples,
            });
        }
        let clusters = self.option.effect_clusters(data, &executed)?;
        if clusters.is_empty() {
            return Err(PartitionError::AllNoise {
                what: format!("effects of {}", data.skill),
                samples: executed.len(),
                eps: effect.eps,
                min_samples: effect.min_samples,
            });
        }
        match data.theta.ncols() {
            0 => self.unparameterized(data, clusters),
            1 => self.parameterized(data, &executed, clusters),
            _ => self.boxed(data, &executed, clusters),
        }
    }

    fn unparameterized(
        &self,
        data: &SkillData,
        clusters: Vec<EffectCluster>,
    ) -> Result<Vec<ThetaPartition>> {
        let parts = self.option.split_and_merge(data, clusters)?;
        Ok(parts
            .into_iter()
            .map(|p| ThetaPartition {
                tests: vec![None; p.outcomes.len()],
                partition: Partition {
                    skill: data.skill,
                    theta_range: ThetaRange::empty(),
                    samples: p.samples,
                    outcomes: p.outcomes,
                },
            })
            .collect())
    }

    fn parameterized(
        &self,
        data: &SkillData,
        executed: &[usize],
        clusters: Vec<EffectCluster>,
    ) -> Result<Vec<ThetaPartition>> {
        let theta = data.theta.column(0);
        let cuts = match self.params.cut {
            CutMethod::EffectClusters => self.effect_cuts(data, executed, &clusters)?,
            CutMethod::Regression => self.regression_cuts(data, executed, &clusters)?,
        };
        let (lo, hi) = self.outer_bounds(executed.iter().map(|&i| theta[i]));
        let cuts = merge_close(cuts, self.params.min_width, lo, hi);
        let thetas: Vec<f64> = executed.iter().map(|&i| theta[i]).collect();
        let cuts = join_small_ranges(cuts, &thetas, self.params.min_range_samples);
        let mut edges = vec![lo];
        edges.extend(&cuts);
        edges.push(hi);
        let ranges: Vec<(f64, f64)> = edges.windows(2).map(|w| (w[0], w[1])).collect();
        let theta = data.theta.column(0);
        let per_range: Vec<Vec<ThetaPartition>> = ranges
            .par_iter()
            .enumerate()
            .map(|(k, &(a, b))| {
                self.partition_cell(
                    data,
                    &clusters,
                    |i| range_index(&cuts, theta[i]) == k,
                    || ThetaRange::interval(a, b),
                )
            })
            .collect::<Result<_>>()?;
        Ok(per_range.into_iter().flatten().collect())
    }

    /// Steps 2–4 for θ of m ≥ 2 dimensions: Θ is cut into axis-aligned boxes (the leaves of
    /// [`crate::boxes`]' classification tree of effect-cluster labels on θ), and each box is
    /// option-partitioned and tested as a range is in one dimension.
    ///
    /// A tree is grown on all executed samples and, when the start states form several
    /// clusters, one per start cluster (as the one-dimensional cuts are found per start
    /// cluster); their thresholds are pooled per dimension and those closer than `min_width`
    /// or [`crate::boxes::MIN_WIDTH_SHARE`] of the dimension's span merged at their mean. One more tree on all executed samples may then split only at the
    /// pooled thresholds; its leaves, each with at least `min_range_samples` samples, are the
    /// boxes. The outer boxes reach Θ_o's bounds when
    /// [`ThetaPartitioner::with_theta_bounds`] gave them. [`CutMethod::Regression`] cuts one θ
    /// only, so with m ≥ 2 the tree's cuts are used whichever method is set.
    fn boxed(
        &self,
        data: &SkillData,
        executed: &[usize],
        clusters: Vec<EffectCluster>,
    ) -> Result<Vec<ThetaPartition>> {
        let d = data.theta.ncols();
        let noise = clusters.len();
        let mut effect = vec![noise; data.len()];
        for (c, cluster) in clusters.iter().enumerate() {
            for &i in &cluster.samples {
                effect[i] = c;
            }
        }
        let mut groups = self.start_groups(data, executed)?;
        if groups.len() > 1 {
            // The tree of all samples, beside those of each start cluster: a boundary that
            // every start cluster shares shows best with all their samples together.
            groups.insert(0, executed.to_vec());
        }
        let theta = data.theta.view();
        let min_leaf = self.params.min_range_samples;
        let per_group: Vec<Vec<Vec<f64>>> = groups
            .par_iter()
            .map(|g| crate::boxes::thresholds(theta, &effect, g, min_leaf))
            .collect();
        let (lower, upper): (Vec<f64>, Vec<f64>) = (0..d)
            .map(|k| self.outer_bounds_of(k, executed.iter().map(|&i| theta[[i, k]])))
            .unzip();
        let allowed: Vec<Vec<f64>> = (0..d)
            .map(|k| {
                let pooled: Vec<f64> = per_group.iter().flat_map(|g| g[k].clone()).collect();
                let width = self
                    .params
                    .min_width
                    .max(crate::boxes::MIN_WIDTH_SHARE * (upper[k] - lower[k]));
                merge_close(pooled, width, lower[k], upper[k])
            })
            .collect();
        let leaves =
            crate::boxes::boxes(theta, &effect, executed, &allowed, min_leaf, (lower, upper));
        let mut leaf_of = vec![usize::MAX; data.len()];
        for (k, leaf) in leaves.iter().enumerate() {
            for &i in &leaf.samples {
                leaf_of[i] = k;
            }
        }
        tracing::debug!(boxes = leaves.len(), "θ boxes");
        let per_box: Vec<Vec<ThetaPartition>> = leaves
            .par_iter()
            .enumerate()
            .map(|(k, leaf)| {
                self.partition_cell(
                    data,
                    &clusters,
                    |i| leaf_of[i] == k,
                    || ThetaRange::new(leaf.lower.clone(), leaf.upper.clone()),
                )
            })
            .collect::<Result<_>>()?;
        Ok(per_box.into_iter().flatten().collect())
    }

    /// Steps 3–4 in one range or box (the samples `inside` it, its bounds from `range`): the
    /// effect clusters restricted to it, split and merged, each outcome tested.
    fn partition_cell(
        &self,
        data: &SkillData,
        clusters: &[EffectCluster],
        inside: impl Fn(usize) -> bool,
        range: impl FnOnce() -> pamdp_core::Result<ThetaRange>,
    ) -> Result<Vec<ThetaPartition>> {
        let pieces: Vec<EffectCluster> = clusters
            .iter()
            .map(|c| EffectCluster {
                samples: c.samples.iter().copied().filter(|&i| inside(i)).collect(),
                mask: c.mask.clone(),
                origin: c.origin,
            })
            .filter(|c| !c.samples.is_empty())
            .collect();
        if pieces.is_empty() {
            return Ok(Vec::new());
        }
        let range = range()?;
        let parts = self.option.split_and_merge(data, pieces)?;
        Ok(parts
            .into_iter()
            .map(|p| ThetaPartition {
                tests: p
                    .outcomes
                    .iter()
                    .map(|o| self.outcome_test(data, &o.samples, &o.mask))
                    .collect(),
                partition: Partition {
                    skill: data.skill,
                    theta_range: range.clone(),
                    samples: p.samples,
                    outcomes: p.outcomes,
                },
            })
            .collect())
    }

    /// The partial F-test of one outcome's effect on its mask (None for an empty mask).
    fn outcome_test(
        &self,
        data: &SkillData,
        samples: &[usize],
        mask: &[usize],
    ) -> Option<SubgoalTest> {
        if mask.is_empty() {
            return None;
        }
        Some(subgoal_test_rows_all(
            data.theta.view(),
            data.before.view(),
            data.after.view(),
            mask,
            samples,
            self.params.regression.alpha,
        ))
    }

    fn outer_bounds(&self, theta: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
        let min = theta.clone().fold(f64::INFINITY, f64::min);
        let max = theta.fold(f64::NEG_INFINITY, f64::max);
        match &self.bounds {
            Some(b) if b.dim() == 1 => (b.lower()[0].min(min), b.upper()[0].max(max)),
            _ => (min, max),
        }
    }

    /// The outer bounds of θ dimension `k` of an m-dimensional skill: the sampled span, widened
    /// to Θ_o's bounds when they were given for m dimensions.
    fn outer_bounds_of(&self, k: usize, theta: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
        let min = theta.clone().fold(f64::INFINITY, f64::min);
        let max = theta.fold(f64::NEG_INFINITY, f64::max);
        match &self.bounds {
            Some(b) if b.dim() > k => (b.lower()[k].min(min), b.upper()[k].max(max)),
            _ => (min, max),
        }
    }

    /// The executed samples grouped by start-state cluster (DBSCAN of the start states; start
    /// noise in no group), or all of them in one group when there is no cluster.
    fn start_groups(&self, data: &SkillData, executed: &[usize]) -> Result<Vec<Vec<usize>>> {
        let starts = data.before.select(Axis(0), executed);
        let start_clusters = self.option.start_dbscan().fit(starts.view())?;
        let mut groups: Vec<Vec<usize>> = start_clusters
            .clusters()
            .into_iter()
            .map(|g| g.into_iter().map(|k| executed[k]).collect())
            .collect();
        if groups.is_empty() {
            groups.push(executed.to_vec());
        }
        Ok(groups)
    }

    /// Cuts where the dominant effect changes along θ, pooled over start-state clusters.
    fn effect_cuts(
        &self,
        data: &SkillData,
        executed: &[usize],
        clusters: &[EffectCluster],
    ) -> Result<Vec<f64>> {
        let mut label: Vec<Option<usize>> = vec![None; data.len()];
        for (c, cluster) in clusters.iter().enumerate() {
            for &i in &cluster.samples {
                label[i] = Some(c);
            }
        }
        let groups = self.start_groups(data, executed)?;
        let theta = data.theta.column(0);
        let mut cuts = Vec::new();
        for mut group in groups {
            group.sort_by(|&a, &b| theta[a].total_cmp(&theta[b]).then(a.cmp(&b)));
            let labels: Vec<Option<usize>> = group.iter().map(|&i| label[i]).collect();
            let smoothed = smooth(&labels, self.params.smoothing);
            for boundary in run_boundaries(&smoothed, self.params.min_run) {
                cuts.push(0.5 * (theta[group[boundary - 1]] + theta[group[boundary]]));
            }
        }
        cuts.sort_by(f64::total_cmp);
        Ok(cuts)
    }

    /// Cuts at the range boundaries of regression clustering of the changed variables on θ.
    fn regression_cuts(
        &self,
        data: &SkillData,
        executed: &[usize],
        clusters: &[EffectCluster],
    ) -> Result<Vec<f64>> {
        let mut changed: Vec<usize> = clusters
            .iter()
            .flat_map(|c| c.mask.iter().copied())
            .collect();
        changed.sort_unstable();
        changed.dedup();
        if changed.is_empty() || executed.len() < self.params.regression.min_segment {
            return Ok(Vec::new());
        }
        let theta = data.theta.column(0).select(Axis(0), executed);
        let start = data.before.select(Axis(0), executed);
        let effect = data
            .after
            .select(Axis(0), executed)
            .select(Axis(1), &changed);
        let segments = self
            .regression
            .fit(theta.view(), start.view(), effect.view())?;
        Ok(segments.iter().skip(1).map(|s| s.lower).collect())
    }
}

impl Partitioner for ThetaPartitioner {
    fn partition(&self, data: &SkillData) -> pamdp_core::Result<Vec<Partition>> {
        Ok(self
            .partition_detailed(data)?
            .into_iter()
            .map(|p| p.partition)
            .collect())
    }
}

/// The range holding θ: ranges are [c_{k−1}, c_k), the last one closed.
/// Removes `cuts` (sorted θ values) until every range between them holds at least
/// `min_samples` of `theta`, joining the smallest range (the first of equals) to its smaller
/// neighbour each time (the left one on a tie). Used by the θ-range partitioner and by
/// anything else that cuts a θ interval into pieces that must each be big enough.
pub fn join_small_ranges(mut cuts: Vec<f64>, theta: &[f64], min_samples: usize) -> Vec<f64> {
    loop {
        let mut counts = vec![0usize; cuts.len() + 1];
        for &t in theta {
            counts[range_index(&cuts, t)] += 1;
        }
        let Some((k, &c)) = counts.iter().enumerate().min_by_key(|&(k, &c)| (c, k)) else {
            return cuts;
        };
        if cuts.is_empty() || c >= min_samples {
            return cuts;
        }
        let left = (k > 0).then(|| counts[k - 1]);
        let right = counts.get(k + 1).copied();
        let remove = match (left, right) {
            (Some(l), Some(r)) if r < l => k,
            (Some(_), _) => k - 1,
            (None, _) => k,
        };
        cuts.remove(remove);
    }
}

fn range_index(cuts: &[f64], theta: f64) -> usize {
    cuts.partition_point(|&c| c <= theta)
}

/// Majority label in the window [i − h, i + h]; ties keep the sample's own label when it is
/// among the tied, else the smallest label.
fn smooth(labels: &[Option<usize>], h: usize) -> Vec<Option<usize>> {
    let n = labels.len();
    (0..n)
        .map(|i| {
            let window = &labels[i.saturating_sub(h)..(i + h + 1).min(n)];
            let mut counts: std::collections::BTreeMap<Option<usize>, usize> = Default::default();
            for &l in window {
                *counts.entry(l).or_default() += 1;
            }
            let top = counts.values().copied().max().unwrap_or(0);
            if counts.get(&labels[i]) == Some(&top) {
                labels[i]
            } else {
                counts
                    .into_iter()
                    .find(|&(_, c)| c == top)
                    .map_or(labels[i], |(l, _)| l)
            }
        })
        .collect()
}

/// Positions where one run of equal labels ends and another begins, after runs shorter than
/// `min_run` have been absorbed (the shortest first, into its longer neighbour).
fn run_boundaries(labels: &[Option<usize>], min_run: usize) -> Vec<usize> {
    let mut runs: Vec<(Option<usize>, usize)> = Vec::new();
    for &l in labels {
        match runs.last_mut() {
            Some((last, len)) if *last == l => *len += 1,
            _ => runs.push((l, 1)),
        }
    }
    while runs.len() > 1 {
        let Some((k, _)) = runs
            .iter()
            .enumerate()
            .filter(|(_, r)| r.1 < min_run)
            .min_by_key(|&(k, r)| (r.1, k))
        else {
            break;
        };
        let left = (k > 0).then(|| runs[k - 1].1);
        let right = runs.get(k + 1).map(|r| r.1);
        let into = match (left, right) {
            (Some(l), Some(r)) if r > l => k + 1,
            (Some(_), _) => k - 1,
            (None, _) => k + 1,
        };
        runs[into].1 += runs[k].1;
        runs.remove(k);
        // Neighbours with the same label are one run.
        let mut merged: Vec<(Option<usize>, usize)> = Vec::with_capacity(runs.len());
        for r in runs {
            match merged.last_mut() {
                Some(last) if last.0 == r.0 => last.1 += r.1,
                _ => merged.push(r),
            }
        }
        runs = merged;
    }
    let mut boundaries = Vec::new();
    let mut pos = 0;
    for r in &runs[..runs.len().saturating_sub(1)] {
        pos += r.1;
        boundaries.push(pos);
    }
    boundaries
}

/// Sorted cuts strictly inside (lo, hi), with cuts closer than `min_width` to the first of
/// their group replaced by the group's mean.
fn merge_close(mut cuts: Vec<f64>, min_width: f64, lo: f64, hi: f64) -> Vec<f64> {
    cuts.retain(|&c| c > lo && c < hi);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut out: Vec<f64> = Vec::new();
    let mut group: Vec<f64> = Vec::new();
    for c in cuts {
        if let Some(&first) = group.first()
            && c - first >= min_width
        {
            out.push(group.iter().sum::<f64>() / group.len() as f64);
            group.clear();
        }
        group.push(c);
    }
    if !group.is_empty() {
        out.push(group.iter().sum::<f64>() / group.len() as f64);
    }
    out
}
