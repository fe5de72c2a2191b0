//! A partition's precondition from a skill's data (§IV-A step 2): the positives, the negatives,
//! their subsampling, and the check that the fitted model accepts where the partition runs and
//! little else, with refits until it does.
//!
//! The precondition of a partition is a classifier of the start states where it ran against
//! those where the skill did something else or could not run ([`fit_partition`]); any
//! [`PreconditionLearner`] fits it ([`crate::SvmPreconditionLearner`] by default). When the
//! learner caps its rows per class, the negatives are drawn by group ([`fair_shares`]) so that a
//! small sibling partition is not subsampled away. The fitted model is then checked against
//! [`CHECK_FACTOR`] times as many negatives as it was trained on, each weighted by how many it
//! stands for: when more than `min_count` of them are accepted and under [`MIN_PRECISION`] of
//! the accepted states are the partition's own, it is refitted with the accepted negatives
//! among its training rows (hard negatives), or with the variable that tells them apart kept,
//! whichever decides better, at most [`MAX_REFITS`] times.
//!
//! # Example
//!
//! A skill runs from x < 0 into one partition and from x > 0 into another; each partition's
//! precondition accepts its own side:
//!
//! ```
//! use classify::partition_fit::fit_partition;
//! use classify::{SvmLearnerParams, SvmPreconditionLearner};
//! use ndarray::{Array1, Array2, array};
//! use pamdp_core::{Partition, PartitionOutcome, Probability, SkillData, SkillId, ThetaRange};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let n = 80;
//! let before = Array2::from_shape_fn((n, 2), |(i, j)| {
//!     if j == 0 { (i as f64 - 39.5) / 40.0 } else { ((i * 7) % 11) as f64 / 11.0 }
//! });
//! let data = SkillData {
//!     skill: SkillId(0),
//!     rows: (0..n).collect(),
//!     episode: vec![0; n],
//!     theta: Array2::zeros((n, 1)),
//!     after: before.clone(),
//!     before,
//!     reward: Array1::zeros(n),
//!     executed: vec![true; n],
//!     noise: Vec::new(),
//! };
//! let side = |samples: Vec<usize>| Partition {
//!     skill: SkillId(0),
//!     theta_range: ThetaRange::interval(0.0, 1.0).unwrap(),
//!     samples: samples.clone(),
//!     outcomes: vec![PartitionOutcome { samples, mask: vec![0], probability: Probability::ONE }],
//! };
//! let parts = [side((0..40).collect()), side((40..80).collect())];
//! let learner = SvmPreconditionLearner::new(SvmLearnerParams::default())?;
//! let left = fit_partition(&learner, &data, &parts, 0, 3, 7)?;
//! assert!(left.variables().contains(&0));
//! assert!(left.probability(array![-0.8, 0.5].view()) > 0.5);
//! assert!(left.probability(array![0.8, 0.5].view()) < 0.5);
//! # Ok(()) }
//! ```

use ndarray::{Array2, Axis};
use pamdp_core::{DistinctRows, Partition, PreconditionLearner, PreconditionModel, SkillData};

/// Positives: the partition's start states. Negatives: start states of the skill's samples whose
/// θ lies in the partition's θ range but that belong to another partition (the precondition does
/// not depend on θ, §III, so within the range the start state alone decides), and start states
/// where the skill could not run.
///
/// When the learner uses at most so many rows per class
/// ([`pamdp_core::PreconditionLearner::max_rows_per_class`]), the negatives are chosen by
/// [`fair_shares`] over their groups (each sibling partition, the executions in no partition,
/// the states where the skill could not run) rather than uniformly: a sibling that differs from
/// this partition in one variable only (the Treasure Game's key pickup, 39 samples, beside 3,354
/// plain moves left from the same column on another floor, among 16,000 states where the move
/// could not run) would otherwise be subsampled away, feature selection would drop the variable
/// that tells them apart, and the operator would fire where the sibling's outcome happens.
///
/// The model is then checked (§III asks I_o to hold exactly where o runs) and refitted at most
/// [`MAX_REFITS`] times, see the module docs. `min_count` is the fewest accepted negatives that
/// count against a model (the pipeline's least partition size); `seed` decides every draw.
///
/// # Errors
/// The learner's errors, as it reports them.
///
/// # Panics
/// Never for `p < partitions.len()`; `p` out of range panics as an index does.
pub fn fit_partition(
    learner: &dyn PreconditionLearner,
    data: &SkillData,
    partitions: &[Partition],
    p: usize,
    min_count: usize,
    seed: u64,
) -> pamdp_core::Result<Box<dyn PreconditionModel>> {
    let part = &partitions[p];
    // The group of each sample: 0 could not run, 1 ran in no partition, 2 + q partition q.
    let mut group = vec![1usize; data.len()];
    for (q, other) in partitions.iter().enumerate() {
        for &i in &other.samples {
            group[i] = 2 + q;
        }
    }
    for (i, g) in group.iter_mut().enumerate() {
        if !data.executed[i] {
            *g = 0;
        }
    }
    let negatives: Vec<usize> = (0..data.len())
        .filter(|&i| {
            group[i] != 2 + p
                && (!data.executed[i] || part.theta_range.contains_row(data.theta.row(i)))
        })
        .collect();
    let budget = learner.max_rows_per_class();
    let groups: Vec<usize> = negatives.iter().map(|&i| group[i]).collect();
    let chosen: Vec<usize> = match budget {
        Some(max) if negatives.len() > max => {
            fair_shares(&groups, max, pamdp_core::rng::task_seed(seed, 7))
        }
        _ => (0..negatives.len()).collect(),
    };
    // The negatives the check reads: all of them, or a fair share of CHECK_FACTOR times the
    // training budget, each weighted by its group's size over its group's share, so that the
    // check's counts estimate those over every negative.
    let check: Vec<usize> = match budget.map(|b| b.saturating_mul(CHECK_FACTOR)) {
        Some(max) if negatives.len() > max => {
            fair_shares(&groups, max, pamdp_core::rng::task_seed(seed, 13))
        }
        _ => (0..negatives.len()).collect(),
    };
    let weights: Vec<f64> = {
        let mut size: std::collections::BTreeMap<usize, (usize, usize)> = Default::default();
        for &g in &groups {
            size.entry(g).or_default().0 += 1;
        }
        for &k in &check {
            size.entry(groups[k]).or_default().1 += 1;
        }
        check
            .iter()
            .map(|&k| {
                let (all, taken) = size[&groups[k]];
                all as f64 / taken as f64
            })
            .collect()
    };
    let pos = data.before.select(Axis(0), &part.samples);
    // The negatives' start states, copied only for the rows a fit or the check reads (a skill
    // of 10⁶ tries has about as many negatives per partition).
    let neg_rows_of = |of: &[usize]| -> Array2<f64> {
        let rows: Vec<usize> = of.iter().map(|&k| negatives[k]).collect();
        data.before.select(Axis(0), &rows)
    };
    let check_neg: Array2<f64> = neg_rows_of(&check);
    let (pos_rows, neg_rows) = (
        DistinctRows::new(pos.view()),
        DistinctRows::new(check_neg.view()),
    );
    // `exactly`: the variables are `keep` and nothing else (a refit on an earlier fit's rows,
    // whose selection would only repeat that fit's).
    let fit = |keep: Vec<usize>, chosen: Vec<usize>, exactly: bool| {
        let neg = neg_rows_of(&chosen);
        let model = if exactly {
            learner.learn_on(pos.view(), neg.view(), &keep, seed)
        } else if keep.is_empty() {
            learner.learn(pos.view(), neg.view(), seed)
        } else {
            learner.learn_keeping(pos.view(), neg.view(), &keep, seed)
        }?;
        let acceptance = Acceptance::of(model.as_ref(), &pos_rows, &neg_rows, &weights);
        Ok::<_, pamdp_core::Error>(Fit {
            model,
            acceptance,
            keep,
            chosen,
        })
    };
    let mut current = fit(Vec::new(), chosen, false)?;
    // The check (§III asks I_o to hold exactly where o runs): over the check's share of the
    // negatives (far more than the training subsample), weighted, the states the model
    // accepts; while too many are not the partition's own,
    // refit with them among the negatives (hard negatives), or with the variable that tells
    // them apart kept, whichever decides better.
    for _ in 0..MAX_REFITS {
        let now = &current.acceptance;
        if now.decides(min_count) {
            break;
        }
        let mut best: Option<Fit<'_>> = None;
        let hard =
            now.with_hard_negatives(&check, &current.chosen, budget.unwrap_or(usize::MAX), seed);
        if hard != current.chosen {
            best = Some(fit(current.keep.clone(), hard, false)?);
        }
        let read = current.model.variables();
        if let Some(v) = now.deciding_variable(read, pos.view(), check_neg.view()) {
            // The same rows as the current fit: its selection chose within `read`.
            let mut more = read.to_vec();
            more.push(v);
            more.sort_unstable();
            more.dedup();
            let candidate = fit(more, current.chosen.clone(), true)?;
            if best
                .as_ref()
                .is_none_or(|b| candidate.acceptance.precision() > b.acceptance.precision())
            {
                best = Some(candidate);
            }
        }
        match best {
            Some(b) if b.acceptance.precision() > current.acceptance.precision() => {
                tracing::debug!(
                    before = current.acceptance.precision(),
                    after = b.acceptance.precision(),
                    variables = ?b.model.variables(),
                    "precondition refitted"
                );
                current = b;
            }
            _ => break,
        }
    }
    Ok(current.model)
}

/// One fit of a precondition in [`fit_partition`]: the model, what it accepts, the
/// variables it had to keep and the negatives it was trained on.
struct Fit<'w> {
    model: Box<dyn PreconditionModel>,
    acceptance: Acceptance<'w>,
    keep: Vec<usize>,
    chosen: Vec<usize>,
}

/// The check of [`fit_partition`] reads at most this many times the learner's training
/// budget of negatives (a fair share of each group, weighted).
pub const CHECK_FACTOR: usize = 8;

/// At most this many refits of one precondition by the check of [`fit_partition`].
pub const MAX_REFITS: usize = 4;

/// Below this share of accepted states that are the partition's own, a precondition does not
/// decide, unless it accepts fewer negatives than the least count: otherwise the operator would
/// fire, in a plan, where the skill does something else or nothing.
pub const MIN_PRECISION: f64 = 0.9;

/// Whether `model` accepts each row of `rows` (probability at least ½), read once per distinct
/// row.
fn accepted(rows: &DistinctRows, model: &dyn PreconditionModel) -> Vec<bool> {
    let p = model.probabilities(rows.distinct());
    rows.spread(&p.iter().map(|&q| q >= 0.5).collect::<Vec<bool>>())
}

/// Which states a precondition model accepts (probability at least ½): the partition's own
/// start states and the negatives.
struct Acceptance<'w> {
    /// Accepted positives.
    true_pos: usize,
    /// Whether each negative the check reads is accepted.
    false_pos: Vec<bool>,
    /// How many negatives each of them stands for.
    weight: &'w [f64],
}

impl<'w> Acceptance<'w> {
    fn of(
        model: &dyn PreconditionModel,
        pos: &DistinctRows,
        neg: &DistinctRows,
        weight: &'w [f64],
    ) -> Self {
        Self {
            true_pos: accepted(pos, model).into_iter().filter(|&a| a).count(),
            false_pos: accepted(neg, model),
            weight,
        }
    }

    /// `chosen` (indices of negatives) with the accepted negatives among them (the check's
    /// rows are the negatives `check` names): up to half of `budget` accepted ones (drawn by a
    /// generator seeded with `seed` when there are more), the rest of the budget filled from
    /// `chosen`'s own at random; in ascending order.
    fn with_hard_negatives(
        &self,
        check: &[usize],
        chosen: &[usize],
        budget: usize,
        seed: u64,
    ) -> Vec<usize> {
        use rand::seq::SliceRandom;
        let mut hard: Vec<usize> = (0..self.false_pos.len())
            .filter(|&i| self.false_pos[i])
            .map(|i| check[i])
            .collect();
        let mut r = pamdp_core::rng::rng(pamdp_core::rng::task_seed(seed, 11));
        hard.shuffle(&mut r);
        hard.truncate(budget / 2);
        let mut out: std::collections::BTreeSet<usize> = hard.into_iter().collect();
        let mut rest = chosen.to_vec();
        rest.shuffle(&mut r);
        for i in rest {
            if out.len() >= budget {
                break;
            }
            out.insert(i);
        }
        out.into_iter().collect()
    }

    /// The accepted negatives, weighted: an estimate of how many of all the negatives the
    /// model accepts.
    fn false_positives(&self) -> f64 {
        self.false_pos
            .iter()
            .zip(self.weight)
            .filter(|(a, _)| **a)
            .map(|(_, w)| w)
            .sum()
    }

    /// The share of accepted states that are the partition's own.
    fn precision(&self) -> f64 {
        let (tp, fp) = (self.true_pos as f64, self.false_positives());
        if tp + fp == 0.0 {
            return 0.0;
        }
        tp / (tp + fp)
    }

    /// A precondition decides when fewer than `min_count` negatives are accepted, or when at
    /// least [`MIN_PRECISION`] of the accepted states are the partition's own. Otherwise the
    /// operator would fire, in a plan, in situations where the skill does something else or
    /// nothing (a Treasure Game `interact` whose precondition read the row and a handle but
    /// not the column: predicted 1.000, measured 0.00).
    fn decides(&self, min_count: usize) -> bool {
        self.false_positives() < min_count.max(1) as f64 || self.precision() >= MIN_PRECISION
    }

    /// The variable the model does not read on which most accepted negatives lie outside the
    /// range of the partition's own start states (their 1st to 99th percentile), when that is
    /// at least half of them: the variable that tells the two apart.
    fn deciding_variable(
        &self,
        read: &[usize],
        pos: ndarray::ArrayView2<'_, f64>,
        neg: ndarray::ArrayView2<'_, f64>,
    ) -> Option<usize> {
        let accepted: Vec<usize> = (0..neg.nrows()).filter(|&i| self.false_pos[i]).collect();
        let mut best: Option<(usize, usize)> = None;
        for v in (0..pos.ncols()).filter(|v| !read.contains(v)) {
            let mut col: Vec<f64> = pos.column(v).to_vec();
            col.sort_by(f64::total_cmp);
            let n = col.len();
            let (lo, hi) = (col[n / 100], col[(n - 1) - n / 100]);
            let outside = accepted
                .iter()
                .filter(|&&i| !(lo..=hi).contains(&neg[[i, v]]))
                .count();
            if best.is_none_or(|(_, b)| outside > b) {
                best = Some((v, outside));
            }
        }
        best.filter(|&(_, outside)| 2 * outside >= accepted.len())
            .map(|(v, _)| v)
    }
}

/// At most `budget` of the items `0..groups.len()`, `groups[k]` naming item k's group: every
/// group gets an equal share, a group smaller than its share gives all its items and the rest
/// goes to the others (water filling), and within a group the items are drawn without
/// replacement by a generator seeded with `seed`. The chosen items come back in ascending
/// order, so the result depends on the seed only, never on the thread count.
pub fn fair_shares(groups: &[usize], budget: usize, seed: u64) -> Vec<usize> {
    use rand::seq::SliceRandom;
    let mut members: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for (k, &g) in groups.iter().enumerate() {
        members.entry(g).or_default().push(k);
    }
    let mut sizes: Vec<(usize, usize)> = members.iter().map(|(&g, m)| (m.len(), g)).collect();
    sizes.sort_unstable();
    let mut share = std::collections::BTreeMap::new();
    let mut left = budget;
    for (n, (size, g)) in sizes.iter().enumerate() {
        let take = (*size).min(left / (sizes.len() - n));
        share.insert(*g, take);
        left -= take;
    }
    let mut rng = pamdp_core::rng::rng(seed);
    let mut chosen = Vec::with_capacity(budget);
    for (g, mut m) in members {
        m.shuffle(&mut rng);
        m.truncate(share[&g]);
        chosen.extend(m);
    }
    chosen.sort_unstable();
    chosen
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use ndarray::array;

    /// Reads variable 0 only: accepts x₀ < 0.5.
    #[derive(Debug)]
    struct Below;
    impl PreconditionModel for Below {
        fn variables(&self) -> &[usize] {
            &[0]
        }
        fn probability(&self, s: ndarray::ArrayView1<'_, f64>) -> f64 {
            if s[0] < 0.5 { 0.9 } else { 0.1 }
        }
    }

    #[test]
    fn the_check_counts_weighted_negatives_and_names_the_deciding_variable() {
        // Positives: x₀ < 0.5 and x₁ in [0, 1]. Negatives: two with x₀ < 0.5 but x₁ = 5
        // (accepted, the sibling the model cannot see), one with x₀ = 0.9 (refused).
        let pos = array![[0.1, 0.0], [0.2, 0.5], [0.3, 1.0], [0.1, 0.2]];
        let neg = array![[0.2, 5.0], [0.3, 5.0], [0.9, 0.5]];
        let weight = [3.0, 3.0, 1.0];
        let a = Acceptance::of(
            &Below,
            &DistinctRows::new(pos.view()),
            &DistinctRows::new(neg.view()),
            &weight,
        );
        assert_eq!(a.true_pos, 4);
        assert_eq!(a.false_pos, vec![true, true, false]);
        // Each accepted negative stands for 3: 6 of them against 4 positives.
        assert_eq!(a.false_positives(), 6.0);
        assert_eq!(a.precision(), 0.4);
        assert!(!a.decides(3));
        assert!(a.decides(7), "fewer accepted than the least count");
        // Both accepted negatives lie outside the positives' range of x₁.
        assert_eq!(a.deciding_variable(&[0], pos.view(), neg.view()), Some(1));
        assert_eq!(a.deciding_variable(&[0, 1], pos.view(), neg.view()), None);
        // Hard negatives: the accepted ones (named through `check`) come first, the rest of
        // the budget from `chosen`.
        let hard = a.with_hard_negatives(&[10, 11, 12], &[0, 1, 2, 3], 4, 5);
        assert_eq!(hard.len(), 4);
        assert!(hard.contains(&10) && hard.contains(&11), "{hard:?}");
    }

    #[test]
    fn a_small_group_gives_all_and_the_rest_is_shared_equally() {
        // Groups of 1,000, 39 and 5,000 items, 500 to choose: 39 + 230 + 231.
        let groups: Vec<usize> = (0..6039)
            .map(|k| match k {
                0..1000 => 0,
                1000..1039 => 1,
                _ => 2,
            })
            .collect();
        let chosen = fair_shares(&groups, 500, 7);
        assert_eq!(chosen.len(), 500);
        assert!(
            chosen.windows(2).all(|w| w[0] < w[1]),
            "ascending, no repeats"
        );
        let count = |g: usize| chosen.iter().filter(|&&k| groups[k] == g).count();
        assert_eq!(count(1), 39);
        assert_eq!(count(0) + count(2), 461);
        assert!(count(0).abs_diff(count(2)) <= 1);
        assert_eq!(fair_shares(&groups, 500, 7), chosen, "the seed decides");
    }

    #[test]
    fn a_budget_above_the_total_takes_everything() {
        let groups = [3, 3, 1, 2, 2, 2];
        assert_eq!(fair_shares(&groups, 10, 1), vec![0, 1, 2, 3, 4, 5]);
        assert!(fair_shares(&groups, 0, 1).is_empty());
    }
}
