//! The stage traits of the learning pipeline. The concept crates implement them; a user can put
//! their own type in any stage.
//!
//! ```text
//! Dataset ──Partitioner──▶ Partition ──PreconditionLearner──▶ PreconditionModel (conditional symbols)
//! grounding sets (each outcome's next states) ──SymbolMerger──▶ symbols (distributional)
//! Partition + PreconditionModel ──ThetaCutter──▶ PairCut (the θ cuts, §III)
//! start states ──StartClusterer──▶ start situations (grounding sets of start symbols)
//! Partition ──ThetaSearch──▶ ThetaChoice (the operators' θ range)
//! PartitionInput + SymbolGrounding ──OperatorBuilder──▶ Operator (§IV-A3)
//! ImageModel + PreconditionModel ──intersect──▶ Inter(o_i, θ, o_j, Z)
//! SymbolicModel + Problem ──Planner──▶ Plan
//! ```
//!
//! Implementations: `partition::ThetaPartitioner` ([`Partitioner`]),
//! `classify::SvmPreconditionLearner` ([`PreconditionLearner`]), `density::KsMerger` (the paper's
//! [`SymbolMerger`]), `intersect::BoostedThetaSearch` ([`ThetaSearch`]),
//! `intersect::cuts::CutSearch` ([`ThetaCutter`]), `partition::Dbscan` ([`StartClusterer`],
//! [`Clusterer`]), `density::operators::CombinationBuilder` ([`OperatorBuilder`]) and `planner`'s
//! planners ([`Planner`]). [`ImageModel`] / [`StateDistribution`] (for
//! `intersect::Intersection`) are for use outside `parasym`'s `Pipeline`, whose stages do not call
//! them (`docs/architecture.md`).

use ndarray::{Array1, ArrayView1, ArrayView2};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::grounding::{Factor, SymbolGrounding};
use crate::{
    Operator, Plan, Probability, Problem, Result, SkillData, SkillId, State, SymbolId,
    SymbolicModel, ThetaRange,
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

/// A cut of a partition's θ range found by the skill intersection (§III): for a pair
/// (o_i, o_j), the range of o_i's θ after which o_j can run (Definition 3's Inter is high
/// there and low outside), or, for an outcome cut, the range where one of o_i's own outcomes is
/// likely. A [`ThetaCutter`] finds them; the pipeline cuts the partition into pieces at them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairCut {
    /// The index of o_j among the candidates given.
    pub next: usize,
    /// The range.
    pub range: (f64, f64),
    /// Mean acceptance of o_j over o_i's samples inside and outside the range.
    pub inside: f64,
    /// See `inside`.
    pub outside: f64,
    /// m̃, the curve's maximum.
    pub m_tilde: f64,
    /// Lemma 1's bound on |m̃ − m|, when K could be estimated.
    pub bound: Option<f64>,
    /// K̂ of the Inter(θ) curve and the grid spacing Δ it was sampled at, when K could be
    /// estimated: `bound` is `K·Δ/2` (one θ dimension).
    #[serde(default)]
    pub lipschitz: Option<(f64, f64)>,
    /// `Some(k)` for an outcome cut (`intersect::cuts::outcome_cuts`): the range is where this
    /// partition's outcome k is likely, `inside` and `outside` its shares there, and `next` is the
    /// partition itself.
    #[serde(default)]
    pub outcome: Option<usize>,
    /// For an outcome cut of a skill with two or more θ dimensions
    /// (`intersect::cuts::outcome_boxes`), the box; `range` then holds its bounds on the first
    /// dimension.
    #[serde(default)]
    pub theta_box: Option<ThetaRange>,
    /// Whether the box was found on the partition's searching half of the tries and judged on its
    /// judging half (`intersect::cuts::judges`): `inside` and `outside` are then the judging
    /// half's, and whatever is estimated of the box's piece afterwards (its operators' outcome
    /// probabilities) must count the judging half alone, since the searching half is pure by
    /// construction. A box (`intersect::cuts::pair_boxes`, `outcome_boxes`) of a partition with
    /// `intersect::cuts::SPLIT_SIDES` × `min_side` tries or more is, unless too few judging tries
    /// fell inside it to tell either way; then (and for smaller partitions) the box is searched and
    /// judged on all the tries, and this is `false`. One-dimensional cuts are never held out.
    #[serde(default)]
    pub held_out: bool,
}

/// Finds where each partition's θ range is to be cut (§III, Definition 3 and Theorem 2): a
/// θ-range partitioner cuts Θ where the *effect* changes, but which skill can run next depends
/// on where the image lands, so a partition whose effect is one over its range may still set up
/// a next skill o_j after only some of its θ. Each piece of a cut partition then carries the
/// range after which o_j can run. `intersect::cuts::CutSearch` (from `intersect::CutParams`)
/// is the paper's: Inter(o_i, θ, o_j) estimated on the partition's own tries.
pub trait ThetaCutter: Send + Sync {
    /// The cuts of every partition: partition `i` is `parts[i]` (its skill's data and the
    /// partition) with precondition `preconditions[i]`; a [`PairCut::next`] names a partition
    /// by its index here. A cut's pieces hold at least `min_side` samples each. One list per
    /// partition, empty where it is not cut.
    ///
    /// # Errors
    /// Implementation-specific.
    fn cuts(
        &self,
        parts: &[(&SkillData, &Partition)],
        preconditions: &[&dyn PreconditionModel],
        min_side: usize,
    ) -> Result<Vec<Vec<PairCut>>>;

    /// The least share an outcome cut's range must gain over what a split at its ends keeps
    /// of it before the range becomes a piece beside the partition (`partition::cut_pieces`).
    fn min_tolerance(&self) -> f64;

    /// The least difference in Inter a cut stands for: two effect sets on opposite sides of one
    /// cut whose next states o_j's precondition accepts this differently stay two symbols.
    fn min_gain(&self) -> f64;
}

/// Clusters the episodes' start states on one factor into start situations, each a grounding
/// set of a start symbol (§IV-A2; data whose episodes start in different situations, as the
/// coffee task's trials, gets one start symbol per situation rather than one mixture of all).
/// `partition::Dbscan` implements it.
pub trait StartClusterer: Send + Sync + std::fmt::Debug {
    /// The clusters of the rows of `rows` (start states on one factor's variables), each the
    /// indices of its rows in ascending order, clusters in the order they were found. Rows in no
    /// cluster are noise; when every row is noise the pipeline keeps them all as one set.
    ///
    /// # Errors
    /// Implementation-specific (non-finite values, say).
    fn clusters(&self, rows: ArrayView2<'_, f64>) -> Result<Vec<Vec<usize>>>;

    /// The distance below which two states are one situation (DBSCAN's ε), in the rows' units:
    /// a bound of an initiation set splits only spreads wider than it.
    fn radius(&self) -> f64;
}

/// One outcome of a partition, in symbols.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OutcomeSymbols {
    /// The outcome's share of the partition's samples.
    pub probability: f64,
    /// The symbol the outcome leaves true on each factor it changes.
    pub symbols: Vec<SymbolId>,
    /// The mean reward of its samples.
    pub reward: f64,
}

/// What operator building ([`OperatorBuilder`]) needs of one partition.
#[derive(Debug)]
pub struct PartitionInput<'a> {
    /// The partition's index (names the operators and seeds their estimates).
    pub index: usize,
    /// The skill.
    pub skill: SkillId,
    /// The θ range the operator will carry.
    pub theta_range: ThetaRange,
    /// Pre(o, s), the partition's precondition classifier.
    pub precondition: &'a dyn PreconditionModel,
    /// A full state whose values stand in for the variables no relevant factor covers (the
    /// episodes' mean first state: a variable no factor holds keeps its start value).
    pub reference_state: Vec<f64>,
    /// The outcomes.
    pub outcomes: Vec<OutcomeSymbols>,
    /// Start states of the partition (full states; a few dozen suffice): when `tries` is empty
    /// and the relevant factors have more than `max_combinations` symbol combinations, only
    /// the combinations these states show are tried.
    pub start_states: ndarray::Array2<f64>,
    /// The start states of the data's tries, in symbols: per try, the symbol of each factor
    /// that describes it (`usize::MAX` where none does). Shared by the partitions of a skill.
    pub tried_symbols: &'a [Vec<usize>],
    /// The data's tries of the skill that bear on this partition: its own samples, the tries
    /// with θ in the operator's range, and the tries where the skill could not run. Empty when
    /// not known; then the classifier alone decides, and gives the outcomes' probabilities.
    pub tries: Vec<Try>,
    /// θ of the skill's tries, one row per try start ([`Try::start`] indexes it), so that an
    /// operator's range can be narrowed to where its tries had the partition's outcomes
    /// ([`Try::ran`]). Zero rows when not known: then the range stays as given.
    pub thetas: ArrayView2<'a, f64>,
}

/// One try of a skill in the data, as operator building reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Try {
    /// Its start state: an index into [`PartitionInput::tried_symbols`].
    pub start: usize,
    /// The partition's outcome that followed (an index into [`PartitionInput::outcomes`]),
    /// or `None` when the try is not the partition's (another effect, noise, or the skill did
    /// not run).
    pub outcome: Option<usize>,
    /// Whether θ lay in the operator's range, or the skill did not run (where θ does not
    /// matter): the tries that say what the operator, run as the plan runs it, does.
    pub in_range: bool,
    /// Whether the skill ran (its θ then says something about the outcome).
    pub ran: bool,
}

impl Try {
    /// Whether the partition's outcome followed.
    pub fn own(&self) -> bool {
        self.outcome.is_some()
    }
}

/// The operators of every partition, and the partitions that got none though an outcome of
/// theirs changes a symbol.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BuiltOperators {
    /// The operators, in partition order, then combination order.
    pub operators: Vec<Operator>,
    /// The partitions whose outcomes matter (one adds a symbol) but that have no operator, in
    /// partition order, with why.
    pub unbuilt: Vec<Unbuilt>,
}

/// A partition whose outcomes matter but that has no operator: no combination of the symbols
/// it started in satisfies its precondition often enough (§II-B's p = ∫ Pre(o, s) Z(s) ds
/// below `min_probability`), or those that do were vetoed by the data's tries there
/// (`density::operators::OperatorParams::prior_tries`).
#[derive(Clone, Debug, PartialEq)]
pub struct Unbuilt {
    /// The partition's index.
    pub partition: usize,
    /// The highest precondition probability of a combination tried, `None` when none was.
    pub best: Option<f64>,
    /// That combination: one symbol per factor the precondition reads (empty when none was
    /// tried, or when the precondition reads no factor).
    pub symbols: Vec<SymbolId>,
    /// Combinations the classifier accepted (at least `min_probability`) that the data's tries
    /// vetoed.
    pub vetoed: usize,
}

/// Builds the probabilistic operators of §IV-A3 from each partition's precondition, θ range
/// and outcomes in symbols: a conditional symbol (the precondition classifier) is expressed
/// over the distributional symbols of the factors it reads. `density::operators`'
/// `CombinationBuilder` (from `density::operators::OperatorParams`) is the paper's.
pub trait OperatorBuilder: Send + Sync {
    /// The operators of every partition of `partitions`, over the symbols `symbols` (each
    /// defined on one of `factors`), and the partitions left without one; `seed` seeds the
    /// estimates.
    ///
    /// # Errors
    /// Implementation-specific.
    fn build(
        &self,
        partitions: &[PartitionInput<'_>],
        factors: &[Factor],
        symbols: &[SymbolGrounding],
        seed: u64,
    ) -> Result<BuiltOperators>;

    /// The least precondition probability an operator is kept with (the paper's 0.25), which a
    /// warning about a partition left without an operator quotes.
    fn min_probability(&self) -> f64;
}
