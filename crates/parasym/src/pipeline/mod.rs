//! The learning pipeline of the paper, stage by stage: partition the skills, learn
//! preconditions (conditional symbols) and effects (distributional symbols), merge symbols,
//! search θ, and build probabilistic operators; then plan for a goal and run the plan back as
//! skills with θ ranges.
//!
//! Each stage is a trait object that a user can replace: [`Partitioner`],
//! [`PreconditionLearner`], [`ThetaCutter`], [`StartClusterer`], [`SymbolMerger`],
//! [`ThetaSearch`], [`OperatorBuilder`] and [`Planner`]. The defaults are the paper's:
//! θ-range partitioning with DBSCAN (`partition`), RBF SVMs with Platt probabilities
//! (`classify`), the intersection cuts on the partitions' own tries (`intersect`'s
//! [`CutSearch`](intersect::CutSearch)), start states clustered by DBSCAN
//! ([`partition::Dbscan`]), one symbol per situation at the clustering scale
//! ([`SituationMerger`]; the paper's KS test is [`KsMerger`]), the gradient-boosted θ probability
//! clustering (`intersect`), every symbol combination tried against the precondition
//! ([`operators::CombinationBuilder`]) and exact maximum-probability planning (`planner`).

pub mod execute;
mod learn;
pub mod preset;
pub mod reach;
pub mod subgoal;
pub mod theta;

use pamdp_core::{
    Dataset, OperatorBuilder, Partitioner, Plan, Planner, PreconditionLearner, Problem,
    StartClusterer, SymbolId, ThetaCutter,
};
use serde::{Deserialize, Serialize};

pub use self::learn::{
    LearnWarning, Learned, LearnedPartition, PlanBound, StartSituation, StepBound,
};
pub use self::operators::OperatorParams;
pub use self::preset::{Overrides, Preset};
pub use self::symbols::SymbolGrounding;
pub use self::theta::{BoostedThetaSearch, ThetaChoice, ThetaSearch};
pub use density::goal::{self, Comparison, GoalFraction, Predicate};
pub use density::{KsMerger, SituationMerger};
pub use density::{factors, images, operators, symbols};
pub use intersect::cuts::{CutParams, Cuts};
pub use pamdp_core::SymbolMerger;
pub use partition::CutMethod;

/// What can go wrong while learning or using a symbolic model.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A pipeline setting is out of its domain.
    #[error("invalid pipeline setting: {0}")]
    Params(String),
    /// A goal could not be read or mapped to symbols.
    #[error("goal: {0}")]
    Goal(String),
    /// The learned model is inconsistent or too large to build.
    #[error("model: {0}")]
    Model(String),
    /// A stage failed.
    #[error(transparent)]
    Core(#[from] pamdp_core::Error),
    /// A stage failed in a crate it called (`partition`, `classify`, `density`, `intersect`, or
    /// a user's stage implementation): `source` is that crate's error, kept whole so that a
    /// caller can match on it ([`std::error::Error::source`]) or print the chain.
    #[error("{stage}: {context}")]
    StageFailed {
        /// The stage that failed.
        stage: Stage,
        /// What it was doing (which skill, partition or search).
        context: String,
        /// The error of the crate it called.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
}

/// Building symbols fails as it did as a stage of `learn`: the merger's error as itself, a
/// merger that loses or repeats a set as [`Error::Model`], and samples that cannot be pooled as
/// the effects stage's failure.
impl From<density::SymbolError> for Error {
    fn from(e: density::SymbolError) -> Self {
        match e {
            density::SymbolError::Merger(e) => Self::Core(e),
            density::SymbolError::Pooling(e) => {
                Self::stage_failed(Stage::Effects, "pooling a symbol's samples", e)
            }
            e @ (density::SymbolError::SetRepeated { .. } | density::SymbolError::SetLost) => {
                Self::Model(e.to_string())
            }
            density::SymbolError::StartClusters {
                factor,
                variables,
                source,
            } => Self::stage_failed(
                Stage::Effects,
                format!("clustering the start states on factor {factor} ({variables} variables)"),
                source,
            ),
            e => Self::stage_failed(Stage::Effects, "building symbols", e),
        }
    }
}

/// A goal that cannot be read or mapped to symbols is [`Error::Goal`], with the same message.
impl From<goal::GoalError> for Error {
    fn from(e: goal::GoalError) -> Self {
        Self::Goal(e.0)
    }
}

/// Building operators fails as it did as a stage of `learn`: a setting out of its domain as
/// [`Error::Params`], with the same message.
impl From<density::OperatorError> for Error {
    fn from(e: density::OperatorError) -> Self {
        match e {
            density::OperatorError::Params(m) => Self::Params(m),
            e => Self::stage_failed(Stage::Operators, "building operators", e),
        }
    }
}

impl Error {
    /// [`Error::StageFailed`]: `stage` failed while doing `context` with `source`.
    pub fn stage_failed(
        stage: Stage,
        context: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Self::StageFailed {
            stage,
            context: context.into(),
            source: Box::new(source),
        }
    }

    /// The message with every source after it, joined by `: ` (a source whose text the
    /// message already holds is left out): what a command line or a binding prints
    /// ([`crate::error_report`]).
    pub fn chain(&self) -> String {
        crate::error_report(self)
    }
}

/// The stages `learn` runs, in order: §IV-A's partition (1), preconditions (2), the skill
/// intersection of §III (2b), effects and symbols (3), the θ search (4) and operators (5).
/// Each is timed ([`StageTimes`]) and reported to the progress callback by its
/// [`name`](Stage::name).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Option partitioning and θ-range partitioning of every skill.
    Partition,
    /// A precondition classifier per partition.
    Preconditions,
    /// Partitions cut where the next partition's precondition, or their own outcome, changes
    /// with θ (the cuts of `learn/cuts.rs`, from `intersect`'s pair and outcome cuts). Named
    /// `intersection` in reports and serialized forms.
    #[serde(rename = "intersection")]
    ThetaCuts,
    /// Effect sets grounded and merged into symbols.
    Effects,
    /// Per partition, the θ range its operators carry.
    ThetaSearch,
    /// Operators grounded in the symbols.
    Operators,
}

impl Stage {
    /// Every stage, in the order `learn` runs them.
    pub const ALL: [Self; 6] = [
        Self::Partition,
        Self::Preconditions,
        Self::ThetaCuts,
        Self::Effects,
        Self::ThetaSearch,
        Self::Operators,
    ];

    /// The name in reports, progress and tracing spans: `partition`, `preconditions`,
    /// `intersection`, `effects`, `theta_search` or `operators`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Partition => "partition",
            Self::Preconditions => "preconditions",
            Self::ThetaCuts => "intersection",
            Self::Effects => "effects",
            Self::ThetaSearch => "theta_search",
            Self::Operators => "operators",
        }
    }
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Wall-clock seconds per stage, in the order the stages ran (each written as its name).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimes(pub Vec<(Stage, f64)>);

impl StageTimes {
    /// The seconds of all stages.
    pub fn total(&self) -> f64 {
        self.0.iter().map(|(_, s)| s).sum()
    }
}

/// The clustering scale chosen from the data, for datasets of one's own: each state variable's
/// resolution comes from the gaps between its values ([`partition::resolution()`]: half the
/// narrowest gap between two situations the variable takes), the data is clustered in those
/// units with DBSCAN ε = 1 and `min_samples`, and grounding sets are one symbol when their
/// distributions lie within half a resolution on every variable ([`SituationMerger`]). So
/// the settings do not depend on the variables' units, and rare effects (a few dozen samples)
/// keep their own partitions. [`crate::pipeline::Learned::resolution`] records the scale
/// chosen, and `model.txt` prints it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AutoScale {
    /// DBSCAN `min_samples` of effects and start states, and the fewest values on each side
    /// of a gap between situations.
    pub min_samples: usize,
    /// The gap rule's other settings.
    pub rule: partition::ResolutionParams,
    /// Merge symbols with the pipeline's own [`Pipeline::merger`], on grounding sets in the
    /// scale's units (each variable divided by its resolution), instead of a
    /// [`SituationMerger`] at the unit scale. [`PipelineBuilder::merger`] after
    /// [`PipelineBuilder::auto_scale`] sets it: the paper's KS test ([`KsMerger`]), which no
    /// per-variable scale changes, then merges the symbols. Default `false`.
    #[serde(default)]
    pub own_merger: bool,
    /// How Θ is cut into ranges before option partitioning ([`CutMethod`]):
    /// where the dominant effect cluster changes (the default) or at the ranges regression
    /// clustering finds (`docs/guide.md`, "Choosing settings", says when that helps).
    #[serde(default = "effect_clusters")]
    pub cut: CutMethod,
}

fn effect_clusters() -> CutMethod {
    CutMethod::EffectClusters
}

impl AutoScale {
    /// Checks the settings once, giving the rule `learn` reads ([`Pipeline::auto_scale`]).
    ///
    /// # Errors
    /// [`Error::Params`] for a `min_samples` of 0 or bad rule settings
    /// ([`partition::ResolutionParams::check`]).
    pub fn check(self) -> Result<ScaleRule, Error> {
        if self.min_samples == 0 {
            return Err(Error::Params(
                "auto scale: min_samples must be at least 1".into(),
            ));
        }
        self.rule
            .check()
            .map_err(|e| Error::Params(format!("auto scale: {e}")))?;
        Ok(ScaleRule(self))
    }
}

/// [`AutoScale`] settings that [`AutoScale::check`] accepted: the only way to put a scale rule
/// on a [`Pipeline`], so `learn` never sees unchecked ones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaleRule(AutoScale);

impl ScaleRule {
    /// The checked settings.
    pub fn settings(&self) -> &AutoScale {
        &self.0
    }

    /// DBSCAN `min_samples` of effects and start states, and the fewest values on each side
    /// of a gap ([`AutoScale::min_samples`], at least 1).
    pub fn min_samples(&self) -> usize {
        self.0.min_samples
    }

    /// Whether symbols merge with the pipeline's own merger ([`AutoScale::own_merger`]).
    pub fn own_merger(&self) -> bool {
        self.0.own_merger
    }

    /// How Θ is cut before option partitioning ([`AutoScale::cut`]).
    pub fn cut(&self) -> CutMethod {
        self.0.cut
    }
}

impl Default for AutoScale {
    fn default() -> Self {
        Self {
            min_samples: 5,
            rule: partition::ResolutionParams::default(),
            own_merger: false,
            cut: effect_clusters(),
        }
    }
}

/// The pipeline's symbol merger at resolution ε ([`SituationMerger::chained`]): sets within ε/2
/// in W₁ are one symbol, and so are sets a dense chain of samples joins, the chain found by
/// DBSCAN at radius ε/2 with the partitions' `min_samples`.
///
/// # Errors
/// [`Error::Params`] unless ε is finite and positive and `min_samples` at least 1.
pub fn situation_merger(resolution: f64, min_samples: usize) -> Result<SituationMerger, Error> {
    if min_samples == 0 {
        return Err(Error::Params(
            "symbol chain min_samples = 0: a neighbourhood holds at least its point".into(),
        ));
    }
    let chain = partition::DbscanParams {
        eps: resolution / 2.0,
        min_samples,
    }
    .check()
    .map_err(|e| Error::Params(format!("symbol chain: {e}")))?;
    SituationMerger::chained(resolution, chain).map_err(|e| Error::Params(e.to_string()))
}

/// Called as learning proceeds: the stage (or sub-task) and how far it got. Called from worker
/// threads; a binary draws it (the `parasym` command with indicatif), a library draws nothing.
pub type ProgressFn = dyn Fn(&str, pamdp_core::Progress) + Send + Sync;

/// The typed pipeline: one value per stage, run in the paper's order by [`Pipeline::learn`].
pub struct Pipeline {
    /// The domain's name in PPDDL.
    pub name: String,
    /// Cuts each skill's data into subgoal partitions.
    pub partitioner: Box<dyn Partitioner>,
    /// Learns a precondition classifier per partition.
    pub precondition: Box<dyn PreconditionLearner>,
    /// Merges grounding sets into symbols.
    pub merger: Box<dyn SymbolMerger>,
    /// Chooses each partition's θ range.
    pub theta_search: Box<dyn ThetaSearch>,
    /// The built-in θ cut stage, the skill intersection's cuts (§III), with the settings
    /// [`PipelineBuilder::intersection`] gave, checked once ([`CutParams::check`]); it runs
    /// unless [`Pipeline::cutter`] is set.
    pub intersection: intersect::CutSearch,
    /// A θ cut stage of one's own ([`PipelineBuilder::cutter`]); `None` runs `intersect`'s
    /// cuts with [`Pipeline::intersection`].
    pub cutter: Option<Box<dyn ThetaCutter>>,
    /// The built-in operator building (§IV-A3), with the settings [`PipelineBuilder::operators`]
    /// gave, checked once ([`OperatorParams::check`]); it runs unless
    /// [`Pipeline::operator_builder`] is set.
    pub operators: operators::CombinationBuilder,
    /// An operator stage of one's own ([`PipelineBuilder::operator_builder`]); `None` runs
    /// `density`'s with [`Pipeline::operators`].
    pub operator_builder: Option<Box<dyn OperatorBuilder>>,
    /// Plans.
    pub planner: Box<dyn Planner>,
    /// A symbol satisfies a goal predicate when this share of its samples does.
    pub goal_fraction: GoalFraction,
    /// Partitions with fewer samples are left out of the model (their samples still count as
    /// negatives of the other partitions' preconditions): a handful of samples can neither be
    /// told apart from other effects by the KS test nor ground a classifier.
    pub min_partition_samples: usize,
    /// Start states are clustered per factor with this DBSCAN before they become grounding
    /// sets, so that data whose episodes start in different situations (the coffee task's
    /// trials, each from a situation an operator set up) gets one start symbol per situation
    /// rather than one mixture of all. Noise points are left out; a factor whose start states
    /// are all noise keeps them as one set. Default the paper's catapult setting (ε = 0.32,
    /// min 100), under which the catapult's start states, all walls standing, form one cluster.
    /// The DBSCAN is built from the settings
    /// [`PipelineBuilder::start_clusters`] gave, checked once
    /// ([`partition::DbscanParams::check`]); it runs unless [`Pipeline::start_clusterer`] is set.
    pub start_clusters: partition::Dbscan,
    /// A start clustering of one's own ([`PipelineBuilder::start_clusterer`]); `None` runs
    /// DBSCAN with [`Pipeline::start_clusters`] (or at the scale chosen from the data).
    pub start_clusterer: Option<Box<dyn StartClusterer>>,
    /// When set, the clustering scale is chosen per variable from the data, and it replaces
    /// the DBSCAN settings of the partitioner, the start clustering and the symbol merger (see
    /// [`AutoScale`], checked: [`AutoScale::check`]).
    pub auto_scale: Option<ScaleRule>,
    /// Where each skill's initiation set ends on each variable, outcomes whose next states
    /// straddle the bound are split and their symbols kept apart
    /// ([`partition::cells`]): the spot where a skill can run, inside a continuous spread of
    /// another skill's effect, becomes a symbol. `None` keeps every outcome whole. The rule
    /// has the settings [`PipelineBuilder::initiation_cells`] gave, checked once
    /// ([`partition::CellParams::check`]); default [`partition::CellParams::default`].
    pub initiation_cells: Option<partition::CellRule>,
    /// When set (and [`Pipeline::initiation_cells`] is), the operators that set up each skill
    /// whose initiation set the data bounds are added to the model ([`subgoal`]: Inter(o_i, θ,
    /// o_j, Z) over θ of any dimension, with its θ box on Lemma 1's grid). Default
    /// [`reach::ReachParams::default`].
    pub subgoal_operators: Option<reach::ReachParams>,
    /// Lemma 1's ε (§III): every θ search samples its curve on a grid fine enough that the
    /// grid's maximum lies within ε of the curve's (the built-in θ-range search, the boxes of
    /// two or more θ dimensions, the goal and subgoal operators), so a plan of n steps lies
    /// within n·ε of the best θ on its curves (Theorem 3, [`Learned::plan_bound`]). Default
    /// 0.01; set with [`PipelineBuilder::theta_epsilon`].
    pub theta_epsilon: f64,
    /// Base seed of every stochastic stage.
    pub seed: u64,
    /// Progress reports, if wanted.
    pub progress: Option<Box<ProgressFn>>,
}

impl std::fmt::Debug for Pipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pipeline")
            .field("name", &self.name)
            .field("operators", &self.operators)
            .field("goal_fraction", &self.goal_fraction)
            .field("min_partition_samples", &self.min_partition_samples)
            .field("start_clusters", &self.start_clusters)
            .field("start_clusterer", &self.start_clusterer)
            .field("own_cutter", &self.cutter.is_some())
            .field("own_operator_builder", &self.operator_builder.is_some())
            .field("auto_scale", &self.auto_scale)
            .field("initiation_cells", &self.initiation_cells)
            .field("subgoal_operators", &self.subgoal_operators)
            .field("theta_epsilon", &self.theta_epsilon)
            .field("seed", &self.seed)
            .finish_non_exhaustive()
    }
}

/// Builds a [`Pipeline`], starting from the paper's settings.
pub struct PipelineBuilder {
    pipe: Pipeline,
    /// The settings of the built-in stages, checked by [`PipelineBuilder::build`].
    settings: Settings,
    /// The stages set after [`PipelineBuilder::auto_scale`] that the scale would replace:
    /// [`PipelineBuilder::build`] refuses them.
    after_scale: Vec<&'static str>,
    /// The widest grid spacing of the built-in θ search ([`BoostedThetaSearch::delta`]).
    theta_delta: f64,
    /// Whether [`PipelineBuilder::theta_search`] replaced the built-in θ search.
    own_theta_search: bool,
    /// Whether [`PipelineBuilder::theta_epsilon`] was called.
    epsilon_set: bool,
}

/// The settings of the built-in stages as given, before [`PipelineBuilder::build`] checks them
/// and builds the stages ([`Pipeline::intersection`], [`Pipeline::operators`],
/// [`Pipeline::start_clusters`], [`Pipeline::initiation_cells`]).
#[derive(Clone, Debug, PartialEq)]
struct Settings {
    intersection: CutParams,
    operators: OperatorParams,
    start_clusters: partition::DbscanParams,
    initiation_cells: Option<partition::CellParams>,
}

impl std::fmt::Debug for PipelineBuilder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.pipe.fmt(f)
    }
}

impl Pipeline {
    /// A builder with the paper's catapult settings (DBSCAN ε = 0.32, min 100; SVMs chosen by
    /// grid search after stability selection; symbols merged at the same ε
    /// ([`SituationMerger`]); 100-tree θ probability clustering;
    /// operators under 0.25 dropped).
    ///
    /// # Errors
    /// [`Error::Params`] if a default fails its own check (it does not).
    pub fn builder() -> Result<PipelineBuilder, Error> {
        let partitioner = partition::PartitionParams::catapult()
            .check()
            .map_err(|e| Error::Params(format!("partition: {e}")))?;
        let precondition =
            classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::default())
                .map_err(|e| Error::Params(format!("classify: {e}")))?;
        Ok(PipelineBuilder {
            pipe: Pipeline {
                name: "parasym".into(),
                partitioner: Box::new(partitioner),
                precondition: Box::new(precondition),
                merger: Box::new(situation_merger(
                    partition::DbscanParams::catapult().eps,
                    partition::DbscanParams::catapult().min_samples,
                )?),
                theta_search: Box::new(BoostedThetaSearch::default()),
                intersection: CutParams::default()
                    .check()
                    .map_err(|e| Error::Params(e.to_string()))?,
                cutter: None,
                operators: OperatorParams::default().check()?,
                operator_builder: None,
                planner: Box::new(planner::SymbolicPlanner::default()),
                goal_fraction: GoalFraction::DEFAULT,
                min_partition_samples: 20,
                start_clusters: partition::DbscanParams::catapult()
                    .check()
                    .map_err(|e| Error::Params(format!("start_clusters: {e}")))?,
                start_clusterer: None,
                auto_scale: None,
                initiation_cells: Some(
                    partition::CellParams::default()
                        .check()
                        .map_err(|e| Error::Params(format!("initiation_cells: {e}")))?,
                ),
                subgoal_operators: Some(reach::ReachParams::default()),
                theta_epsilon: intersect::RegionParams::default().epsilon,
                seed: 0,
                progress: None,
            },
            settings: Settings {
                intersection: CutParams::default(),
                operators: OperatorParams::default(),
                start_clusters: partition::DbscanParams::catapult(),
                initiation_cells: Some(partition::CellParams::default()),
            },
            after_scale: Vec::new(),
            theta_delta: BoostedThetaSearch::default().delta,
            own_theta_search: false,
            epsilon_set: false,
        })
    }

    /// The same pipeline, reporting progress to `f` (see [`PipelineBuilder::progress`]).
    pub fn with_progress(
        mut self,
        f: impl Fn(&str, pamdp_core::Progress) + Send + Sync + 'static,
    ) -> Self {
        self.progress = Some(Box::new(f));
        self
    }

    fn report(&self, stage: &str, done: usize, total: usize) {
        if let Some(f) = &self.progress {
            f(stage, pamdp_core::Progress { done, total });
        }
    }

    /// Learns a symbolic model from a dataset: the paper's stages in order.
    ///
    /// # Errors
    /// The first stage that fails, naming the skill or partition.
    pub fn learn(&self, data: &Dataset) -> Result<Learned, Error> {
        let _span = tracing::info_span!("learn", transitions = data.len()).entered();
        learn::learn(self, data)
    }

    /// Plans for a conjunction of goal predicates from the given start symbols (the data's
    /// start symbols when `start` is `None`).
    ///
    /// # Errors
    /// [`Error::Goal`] for a goal no symbol satisfies or an unknown variable; the planner's
    /// errors (a goal that cannot be reached).
    pub fn plan(
        &self,
        learned: &Learned,
        goal: &[Predicate],
        start: Option<&[SymbolId]>,
    ) -> Result<(Problem, Plan), Error> {
        let literals = goal::goal_literals(
            goal,
            &learned.state_space,
            &learned.factors,
            &learned.groundings,
            self.goal_fraction,
        )?;
        let problem = Problem {
            name: format!("{}-problem", self.name),
            start: start.map_or_else(|| learned.start_symbols.clone(), <[SymbolId]>::to_vec),
            goal: literals,
        };
        let plan = self.planner.plan(&learned.model, &problem)?;
        Ok((problem, plan))
    }
}

impl Pipeline {
    /// Plans for a conjunction of goal predicates as [`Pipeline::plan`] does, and, where the
    /// learned symbols cannot say the goal or no plan reaches it, for the goal as the last
    /// precondition of the plan: the model extended with operators that reach it from the
    /// data's tries ([`reach::reach_goal`], default [`reach::ReachParams`]). The result says
    /// which model the plan is over.
    ///
    /// # Errors
    /// [`Pipeline::plan`]'s error when the extended model does not help either (no situation
    /// reaches the goal often enough, or no plan reaches its operators' preconditions).
    pub fn plan_goal(
        &self,
        learned: &Learned,
        goal: &[Predicate],
        start: Option<&[SymbolId]>,
    ) -> Result<GoalPlan, Error> {
        let first = match self.plan(learned, goal, start) {
            Ok((problem, plan)) => {
                return Ok(GoalPlan {
                    problem,
                    plan,
                    reach: None,
                });
            }
            Err(e) => e,
        };
        let params = reach::ReachParams::default().with_epsilon(learned.theta_epsilon);
        let Ok(Some(reach)) = reach::reach_goal(learned, goal, &params) else {
            return Err(first);
        };
        let problem = Problem {
            name: format!("{}-problem", self.name),
            start: start.map_or_else(|| learned.start_symbols.clone(), <[SymbolId]>::to_vec),
            goal: reach.goal.clone(),
        };
        match self.planner.plan(&reach.learned.model, &problem) {
            Ok(plan) => Ok(GoalPlan {
                problem,
                plan,
                reach: Some(reach),
            }),
            Err(_) => Err(first),
        }
    }
}

/// A plan from [`Pipeline::plan_goal`], with the model it is over.
#[derive(Clone, Debug, PartialEq)]
pub struct GoalPlan {
    /// The planning problem (its goal over the goal symbol when `reach` is set).
    pub problem: Problem,
    /// The plan.
    pub plan: Plan,
    /// The model extended for the goal, when the learned symbols could not say it or reach
    /// it ([`reach::GoalModel`]); `None` when the plan is over the learned model itself.
    pub reach: Option<reach::GoalModel>,
}

impl GoalPlan {
    /// The model the plan is over: the extended one, or `learned`.
    pub fn model<'a>(&'a self, learned: &'a Learned) -> &'a Learned {
        self.reach.as_ref().map_or(learned, |r| &r.learned)
    }
}

impl PipelineBuilder {
    /// Switches to the paper's make-coffee settings (§IV-B2): DBSCAN ε = 0.9 and min 5 for
    /// the partitions and the start states; preconditions on the 4 variables with the largest
    /// ANOVA F; partitions of 5 samples and more kept (the task has a few dozen trials per
    /// skill); the θ curve sampled every 0.25 (its parameters are angles in degrees). The name
    /// becomes `coffee`.
    ///
    /// # Errors
    /// [`Error::Params`] if a preset fails its own check (it does not).
    pub fn coffee(self) -> Result<Self, Error> {
        let partitioner = partition::PartitionParams::coffee()
            .check()
            .map_err(|e| Error::Params(format!("partition: {e}")))?;
        let precondition =
            classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::coffee())
                .map_err(|e| Error::Params(format!("classify: {e}")))?;
        Ok(self
            .name("coffee")
            .partitioner(partitioner)
            .precondition(precondition)
            .theta_delta(0.25)
            .min_partition_samples(5)
            .merger(situation_merger(
                partition::DbscanParams::coffee().eps,
                partition::DbscanParams::coffee().min_samples,
            )?)
            .start_clusters(partition::DbscanParams::coffee()))
    }

    /// Clusters with one DBSCAN setting everywhere: the partitioner's effects and start states
    /// (a [`partition::PartitionParams::with_option`] partitioner that also needs
    /// `min_samples`, at most 100, samples per θ range), the start states' symbols
    /// ([`Pipeline::start_clusters`]) and the resolution at which grounding sets are one symbol
    /// ([`SituationMerger`]). For a dataset of your own, this and the precondition
    /// learner are usually the only settings to choose.
    ///
    /// # Errors
    /// [`Error::Params`] for an ε that is not finite and positive or a `min_samples` of 0.
    pub fn dbscan(self, p: partition::DbscanParams) -> Result<Self, Error> {
        let option = partition::OptionParams {
            effect: p,
            start: p,
            ..partition::OptionParams::catapult()
        };
        let partitioner = partition::PartitionParams {
            min_range_samples: p.min_samples.min(100),
            ..partition::PartitionParams::with_option(option)
        }
        .check()
        .map_err(|e| Error::Params(format!("partition: {e}")))?;
        Ok(self
            .partitioner(partitioner)
            .merger(situation_merger(p.eps, p.min_samples)?)
            .start_clusters(p))
    }

    /// The domain's name in PPDDL.
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.pipe.name = name.into();
        self
    }

    /// Replaces the partitioner. After [`PipelineBuilder::auto_scale`], whose scale replaces
    /// the partitioner, [`PipelineBuilder::build`] refuses it: set one of the two.
    pub fn partitioner(mut self, p: impl Partitioner + 'static) -> Self {
        self.pipe.partitioner = Box::new(p);
        if self.pipe.auto_scale.is_some() {
            self.after_scale.push("partitioner");
        }
        self
    }

    /// Replaces the precondition learner.
    pub fn precondition(mut self, p: impl PreconditionLearner + 'static) -> Self {
        self.pipe.precondition = Box::new(p);
        self
    }

    /// Replaces the symbol merger. After [`PipelineBuilder::auto_scale`] the scale keeps this
    /// merger ([`AutoScale::own_merger`]), which then reads grounding sets in the scale's
    /// units; before it, the scale replaces it.
    pub fn merger(mut self, m: impl SymbolMerger + 'static) -> Self {
        self.pipe.merger = Box::new(m);
        if let Some(a) = &mut self.pipe.auto_scale {
            a.0.own_merger = true;
        }
        self
    }

    /// Replaces the settings of the built-in intersection and outcome cuts (checked by
    /// [`PipelineBuilder::build`] and when learning); they reach nothing when
    /// [`PipelineBuilder::cutter`] set a cut stage of one's own.
    pub fn intersection(mut self, params: CutParams) -> Self {
        self.settings.intersection = params;
        self
    }

    /// Replaces the θ cut stage (§III) with one's own ([`Pipeline::cutter`]). No preset
    /// replaces it: [`PipelineBuilder::auto`], [`PipelineBuilder::coffee`],
    /// [`PipelineBuilder::dbscan`] and [`Preset::builder`] set only the built-in cuts' settings
    /// ([`Pipeline::intersection`]), and [`PipelineBuilder::theta_epsilon`] reaches only those.
    pub fn cutter(mut self, c: impl ThetaCutter + 'static) -> Self {
        self.pipe.cutter = Some(Box::new(c));
        self
    }

    /// Replaces operator building (§IV-A3) with one's own ([`Pipeline::operator_builder`]). No
    /// preset replaces it; [`PipelineBuilder::operators`] sets only the built-in stage's
    /// settings.
    pub fn operator_builder(mut self, b: impl OperatorBuilder + 'static) -> Self {
        self.pipe.operator_builder = Some(Box::new(b));
        self
    }

    /// Replaces the start clustering with one's own ([`Pipeline::start_clusterer`]). No preset
    /// replaces it: [`PipelineBuilder::coffee`], [`PipelineBuilder::dbscan`],
    /// [`PipelineBuilder::start_clusters`] and [`Preset::builder`] set only the built-in
    /// DBSCAN's settings, and with a scale chosen from the data
    /// ([`PipelineBuilder::auto_scale`], set before or after it) it is kept and reads the start
    /// states in the scale's units.
    pub fn start_clusterer(mut self, c: impl StartClusterer + 'static) -> Self {
        self.pipe.start_clusterer = Some(Box::new(c));
        self
    }

    /// Replaces the θ search (then [`PipelineBuilder::theta_epsilon`] is refused: a search of
    /// one's own keeps its own grid).
    pub fn theta_search(mut self, t: impl ThetaSearch + 'static) -> Self {
        self.pipe.theta_search = Box::new(t);
        self.own_theta_search = true;
        self
    }

    /// The built-in θ search's widest grid spacing (default 0.005, in θ's units).
    fn theta_delta(mut self, delta: f64) -> Self {
        self.theta_delta = delta;
        self
    }

    /// Sets Lemma 1's ε ([`Pipeline::theta_epsilon`], default 0.01) for the built-in θ search,
    /// the boxes ([`CutParams::epsilon`]) and the goal and subgoal operators: a smaller ε
    /// samples every θ curve more finely, so each step's Theorem 3 bound is at most ε.
    /// Checked by [`PipelineBuilder::build`]: ε must lie in (0, 1].
    pub fn theta_epsilon(mut self, epsilon: f64) -> Self {
        self.pipe.theta_epsilon = epsilon;
        self.epsilon_set = true;
        self
    }

    /// Replaces the planner.
    pub fn planner(mut self, p: impl Planner + 'static) -> Self {
        self.pipe.planner = Box::new(p);
        self
    }

    /// Sets the built-in operator building's settings (they reach nothing when
    /// [`PipelineBuilder::operator_builder`] set a stage of one's own).
    pub fn operators(mut self, o: OperatorParams) -> Self {
        self.settings.operators = o;
        self
    }

    /// Sets the smallest partition kept in the model.
    pub fn min_partition_samples(mut self, n: usize) -> Self {
        self.pipe.min_partition_samples = n;
        self
    }

    /// Reports progress to `f`: after each of the five stages (`partition`, `preconditions`,
    /// `effects`, `theta_search`, `operators`, with `done` of 5) and after each partition's
    /// precondition (`preconditions (partitions)`, with `done` of the partition count).
    pub fn progress(
        mut self,
        f: impl Fn(&str, pamdp_core::Progress) + Send + Sync + 'static,
    ) -> Self {
        self.pipe.progress = Some(Box::new(f));
        self
    }

    /// Sets the DBSCAN that clusters start states (see [`Pipeline::start_clusters`]). After
    /// [`PipelineBuilder::auto_scale`], whose scale replaces it, [`PipelineBuilder::build`]
    /// refuses it: set one of the two.
    pub fn start_clusters(mut self, p: partition::DbscanParams) -> Self {
        self.settings.start_clusters = p;
        if self.pipe.auto_scale.is_some() {
            self.after_scale.push("start_clusters");
        }
        self
    }

    /// The settings for a dataset of one's own, `parasym learn`'s default: the clustering scale
    /// chosen from the data with DBSCAN min 5 ([`AutoScale`]), preconditions on the variables
    /// the JAIR authors' drop-one/add-one wrapper keeps ([`classify::Selection::Wrapper`]) by
    /// an 8 × 8 × 3 SVM grid search ([`classify::SvmLearnerParams::auto`]), and partitions of 3
    /// samples or more kept (a goal reached ten times in the data still gets its own).
    ///
    /// # Errors
    /// [`Error::Params`] if a preset fails its own check (it does not).
    pub fn auto(self) -> Result<Self, Error> {
        let precondition = classify::SvmPreconditionLearner::new(classify::SvmLearnerParams {
            selection: classify::Selection::Wrapper(classify::WrapperParams::default()),
            ..classify::SvmLearnerParams::default()
        })
        .map_err(|e| Error::Params(format!("classify: {e}")))?;
        Ok(self
            .auto_scale(AutoScale::default())?
            .precondition(precondition)
            .min_partition_samples(3))
    }

    /// Chooses the clustering scale from the data (see [`AutoScale`]), replacing the DBSCAN
    /// settings of the partitioner, the start states and the symbol merger set before it. Set
    /// after it, a partitioner or start clustering is refused by [`PipelineBuilder::build`]
    /// (the scale would silently replace it), and a merger is kept
    /// ([`AutoScale::own_merger`]).
    ///
    /// # Errors
    /// [`Error::Params`] for a `min_samples` of 0 or bad rule settings.
    pub fn auto_scale(mut self, a: AutoScale) -> Result<Self, Error> {
        self.pipe.auto_scale = Some(a.check()?);
        self.after_scale.clear();
        Ok(self)
    }

    /// Sets the initiation cells' rule ([`Pipeline::initiation_cells`]); `None` keeps every
    /// outcome whole.
    pub fn initiation_cells(mut self, cells: Option<partition::CellParams>) -> Self {
        self.settings.initiation_cells = cells;
        self
    }

    /// Sets the subgoal operators' settings ([`Pipeline::subgoal_operators`]); `None` adds
    /// none.
    pub fn subgoal_operators(mut self, params: Option<reach::ReachParams>) -> Self {
        self.pipe.subgoal_operators = params;
        self
    }

    /// Sets the share of a symbol's samples that must satisfy a goal predicate
    /// ([`Pipeline::goal_fraction`]; checked when made, [`GoalFraction::new`]).
    pub fn goal_fraction(mut self, share: GoalFraction) -> Self {
        self.pipe.goal_fraction = share;
        self
    }

    /// Sets the base seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.pipe.seed = seed;
        self
    }

    /// The pipeline, with its settings checked once and the built-in stages built from them.
    ///
    /// # Errors
    /// [`Error::Params`] for bad operator, cut or start clustering settings,
    /// or for a partitioner or start clustering set after [`PipelineBuilder::auto_scale`].
    pub fn build(mut self) -> Result<Pipeline, Error> {
        if let Some(stage) = self.after_scale.first() {
            return Err(Error::Params(format!(
                "`{stage}` was set after `auto_scale`, whose scale chosen from the data replaces \
                 it; set one of the two (or set `auto_scale` last)"
            )));
        }
        self.with_theta_epsilon()?;
        let Self {
            mut pipe, settings, ..
        } = self;
        pipe.operators = settings.operators.check()?;
        pipe.intersection =
            (settings.intersection.check()).map_err(|e| Error::Params(e.to_string()))?;
        pipe.initiation_cells = (settings.initiation_cells.map(|c| c.check()))
            .transpose()
            .map_err(|e| Error::Params(format!("initiation_cells: {e}")))?;
        pipe.start_clusters = (settings.start_clusters.check())
            .map_err(|e| Error::Params(format!("start_clusters: {e}")))?;
        if let Some(reach) = &pipe.subgoal_operators {
            reach.check()?;
        }
        Ok(pipe)
    }

    /// Lemma 1's ε checked and given to the stages it reaches: the built-in θ search (made
    /// here, with its grid spacing), and, when it was set, the boxes and the subgoal operators.
    fn with_theta_epsilon(&mut self) -> Result<(), Error> {
        let pipe = &mut self.pipe;
        let eps = pipe.theta_epsilon;
        if !(eps > 0.0 && eps <= 1.0) {
            return Err(Error::Params(format!(
                "theta_epsilon = {eps} is not in (0, 1]"
            )));
        }
        if self.epsilon_set {
            if self.own_theta_search {
                return Err(Error::Params(
                    "theta_epsilon reaches the built-in θ search only, and `theta_search` \
                     replaced it; set the grid of your own search instead"
                        .into(),
                ));
            }
            self.settings.intersection.epsilon = eps;
            if let Some(r) = &mut pipe.subgoal_operators {
                r.region.epsilon = eps;
            }
        }
        if !self.own_theta_search {
            pipe.theta_search = Box::new(BoostedThetaSearch {
                delta: self.theta_delta,
                lemma1: intersect::RegionParams {
                    epsilon: eps,
                    ..intersect::RegionParams::default()
                },
                ..BoostedThetaSearch::default()
            });
        }
        Ok(())
    }
}
