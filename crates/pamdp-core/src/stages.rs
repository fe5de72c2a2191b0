//! The stage traits of the learning pipeline. The concept crates implement them; a user can put
//! their own type in any stage.
//!
//! ```text
//! Dataset ──Partitioner──▶ Partition ──PreconditionLearner──▶ PreconditionModel (conditional symbols)
//! grounding sets (each outcome's next states) ──SymbolMerger──▶ symbols (distributional)
//! Partition ──ThetaSearch──▶ ThetaChoice (the operators' θ range)
//! ImageModel + PreconditionModel ──intersect──▶ Inter(o_i, θ, o_j, Z)
//! SymbolicModel + Problem ──Planner──▶ Plan
//! ```
//!
//! Implementations: `partition::ThetaPartitioner` ([`Partitioner`]),
//! `classify::SvmPreconditionLearner` ([`PreconditionLearner`]), `density::KsMerger` (the
//! paper's [`SymbolMerger`]), `intersect::BoostedThetaSearch` ([`ThetaSearch`]) and
//! `planner`'s planners ([`Planner`]). [`EffectLearner`] and [`EffectModel`] (a density per
//! outcome, `density::KdeEffectLearner`) and [`ImageModel`] / [`StateDistribution`] (for
//! `intersect::Intersection`) are for use outside `parasym`'s `Pipeline`, whose stages do not
//! call them (`docs/architecture.md`).

use ndarray::{Array1, ArrayView1, ArrayView2};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{
    Plan, Probability, Problem, Result, SkillData, SkillId, State, SymbolicModel, ThetaRange,
};

/// One effect cluster of a partition: the samples with one outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartitionOutcome {
    /// Indices (into the [`SkillData`] that was partitioned) of the samples with this outcome.
    pub samples: Vec<usize>,
    /// The state variables this outcome changes (its effect mask).
    pub mask: Vec<usize>,
    /// The outcome's probability within the partition (its share of the samples).
    pub probability: Probability,
}

/// A partition of a skill: a θ range and a region of start states within which the (weak)
/// parameterized subgoal property (Definitions 5–6) holds, so its effect does not depend on the
/// start state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Partition {
    /// The skill partitioned.
    pub skill: SkillId,
    /// The θ range of this partition (the whole Θ_o for an unparameterized skill).
    pub theta_range: ThetaRange,
    /// Indices (into the partitioned [`SkillData`]) of all samples of this partition.
    pub samples: Vec<usize>,
    /// The effect clusters, with their probabilities.
    pub outcomes: Vec<PartitionOutcome>,
}

/// Cuts one skill's executed samples into partitions.
pub trait Partitioner: Send + Sync {
    /// Partitions `data`, whose rows are all executions of one skill that ran.
    ///
    /// # Errors
    /// Implementation-specific, as [`crate::Error::Stage`] or a more precise variant.
    fn partition(&self, data: &SkillData) -> Result<Vec<Partition>>;
}

/// A learned precondition: Pre(o, s) = P(s ∈ I_o), a conditional symbol.
pub trait PreconditionModel: Send + Sync + std::fmt::Debug {
    /// The state variables the model reads (after feature selection).
    fn variables(&self) -> &[usize];

    /// P(s ∈ I_o) for one full state s.
    fn probability(&self, state: ArrayView1<'_, f64>) -> f64;

    /// P(s ∈ I_o) for each row of `states` (the batch form: an implementation can evaluate
    /// many states at once; the default calls [`PreconditionModel::probability`] per row).
    fn probabilities(&self, states: ArrayView2<'_, f64>) -> Array1<f64> {
        states.outer_iter().map(|s| self.probability(s)).collect()
    }
}

/// Learns a precondition classifier from states where a partition ran and states where it did
/// not.
pub trait PreconditionLearner: Send + Sync {
    /// Fits a model; rows are full states.
    ///
    /// # Errors
    /// Implementation-specific.
    fn learn(
        &self,
        positives: ArrayView2<'_, f64>,
        negatives: ArrayView2<'_, f64>,
        seed: u64,
    ) -> Result<Box<dyn PreconditionModel>>;

    /// At most this many rows of each class are used by [`PreconditionLearner::learn`] (it
    /// subsamples larger sets), or `None` when it uses them all. A caller whose negatives
    /// come in groups of very different sizes can then choose which rows to give: the
    /// pipeline gives each group a fair share, so that a rare sibling partition is not
    /// subsampled away.
    fn max_rows_per_class(&self) -> Option<usize> {
        None
    }

    /// Fits a model as [`PreconditionLearner::learn`] does, but whose variables include every
    /// one of `keep` (state-variable indices): feature selection may add to them, never drop
    /// them. The pipeline calls it when a model fitted with free selection accepts many
    /// states where its partition did not run, all outside the partition's range on a
    /// variable the selection dropped. The default ignores `keep`, for learners without
    /// feature selection.
    ///
    /// # Errors
    /// Implementation-specific.
    fn learn_keeping(
        &self,
        positives: ArrayView2<'_, f64>,
        negatives: ArrayView2<'_, f64>,
        keep: &[usize],
        seed: u64,
    ) -> Result<Box<dyn PreconditionModel>> {
        let _ = keep;
        self.learn(positives, negatives, seed)
    }

    /// Fits a model as [`PreconditionLearner::learn`] does on exactly the state variables
    /// `variables`, without feature selection. The pipeline calls it to refit on the rows of an
    /// earlier fit with one variable more: the earlier fit's selection chose within
    /// `variables`, so selecting again on the same rows would repeat it. The default is
    /// [`PreconditionLearner::learn_keeping`] with `variables`, which gives the same model for
    /// any learner whose selection is a function of the rows and the seed.
    ///
    /// # Errors
    /// Implementation-specific.
    fn learn_on(
        &self,
        positives: ArrayView2<'_, f64>,
        negatives: ArrayView2<'_, f64>,
        variables: &[usize],
        seed: u64,
    ) -> Result<Box<dyn PreconditionModel>> {
        self.learn_keeping(positives, negatives, variables, seed)
    }
}

/// A learned effect distribution over some state variables, possibly conditioned on θ: the
/// effect Eff(o) of §II-B, or P(s′ | o, θ) of Definition 2.
pub trait EffectModel: Send + Sync + std::fmt::Debug {
    /// The state variables the distribution is over, in column order.
    fn variables(&self) -> &[usize];

    /// The dimension of θ it is conditioned on (0 for a plain distribution).
    fn theta_dim(&self) -> usize;

    /// log p(x | θ) for `x` over [`EffectModel::variables`]; `theta` is empty when
    /// `theta_dim() == 0`.
    fn log_density(&self, x: ArrayView1<'_, f64>, theta: &[f64]) -> f64;

    /// Draws x ~ p(· | θ) over [`EffectModel::variables`].
    fn sample(&self, theta: &[f64], rng: &mut dyn Rng) -> Vec<f64>;
}

/// Learns an effect distribution from next-state values.
pub trait EffectLearner: Send + Sync {
    /// Fits p(x | θ) to `next` (one row per sample, columns = `variables`) and, when given, the
    /// θ of each sample.
    ///
    /// # Errors
    /// Implementation-specific.
    fn learn(
        &self,
        next: ArrayView2<'_, f64>,
        theta: Option<ArrayView2<'_, f64>>,
        variables: &[usize],
        seed: u64,
    ) -> Result<Box<dyn EffectModel>>;
}

/// A start distribution Z over full states.
pub trait StateDistribution: Send + Sync {
    /// Draws s ~ Z.
    fn sample(&self, rng: &mut dyn Rng) -> State;
}

/// Image(Z, o, θ) of Definition 2 as a sampler: given a start state s and θ, draws s′.
pub trait ImageModel: Send + Sync {
    /// The dimension of θ.
    fn theta_dim(&self) -> usize;

    /// Draws s′ ~ P(s′ | s, o, θ) for a full start state s.
    fn sample_next(&self, state: &[f64], theta: &[f64], rng: &mut dyn Rng) -> State;

    /// Draws one s′ for each row of `states` (full start states), all with the same θ, in row
    /// order. A Monte-Carlo estimate of Inter(o_i, θ, o_j, Z) (Definition 3) draws all its
    /// samples of one θ at once through this method, so an implementation can compute what
    /// depends on θ only once (a conditional KDE's θ-kernel weights, for instance).
    ///
    /// The default calls [`ImageModel::sample_next`] row by row, so it returns the same draws
    /// from the same generator state; an override should keep to that where it can. The result
    /// has one state per row of `states`; callers check the lengths.
    fn sample_next_batch(
        &self,
        states: ArrayView2<'_, f64>,
        theta: &[f64],
        rng: &mut dyn Rng,
    ) -> Vec<State> {
        states
            .outer_iter()
            .map(|s| match s.as_slice() {
                Some(row) => self.sample_next(row, theta, rng),
                None => self.sample_next(&s.to_vec(), theta, rng),
            })
            .collect()
    }
}

/// Plans in a symbolic model.
pub trait Planner: Send + Sync {
    /// Finds a plan for `problem` that maximizes the probability of reaching its goal.
    ///
    /// # Errors
    /// Implementation-specific; a goal that cannot be reached is an error, not an empty plan.
    fn plan(&self, model: &SymbolicModel, problem: &Problem) -> Result<Plan>;
}

/// A clustering of rows by density (DBSCAN is one): each row's cluster, or `None` for a row
/// no cluster holds (noise). A symbol merger uses one to join grounding sets that a dense
/// chain of samples connects; `partition::Dbscan` implements it.
pub trait Clusterer: Send + Sync + std::fmt::Debug {
    /// The cluster of each row of `rows`, numbered from 0.
    ///
    /// # Errors
    /// Implementation-specific (non-finite values, say).
    fn clusters(&self, rows: ArrayView2<'_, f64>) -> Result<Vec<Option<usize>>>;
}

/// Decides which grounding sets over one factor describe the same distribution (§IV-A2: the
/// effect sets of different partitions that are one symbol).
pub trait SymbolMerger: Send + Sync {
    /// Groups `sets` (all over the same variables); each group becomes one symbol. Every index
    /// appears in exactly one group.
    ///
    /// # Errors
    /// Implementation-specific.
    fn groups(&self, sets: &[ArrayView2<'_, f64>]) -> Result<Vec<Vec<usize>>>;
}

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
    /// K̂, the largest slope of the sampled curve, and the grid spacing Δ it was sampled at;
    /// `None` when nothing was searched. With them Lemma 1 bounds how far the curve's best grid
    /// point may lie below its true maximum, `√d·K·Δ/2`.
    #[serde(default)]
    pub lipschitz: Option<(f64, f64)>,
}

/// Chooses the θ range an operator carries, inside its partition's range (§III–IV-B).
pub trait ThetaSearch: Send + Sync {
    /// Chooses the range for `partition`, whose sample indices point into `data`.
    ///
    /// # Errors
    /// Implementation-specific.
    fn search(&self, data: &SkillData, partition: &Partition) -> Result<ThetaChoice>;
}
