//! What `learn` gives: the [`Learned`] model and what it reports, and its assembly from the
//! stages' results.

use pamdp_core::{Partition, SymbolId, SymbolicModel, ThetaRange};
use serde::{Deserialize, Serialize};

use super::cuts::CutPartitions;
use super::effects::{Effects, start_situations};
use super::operator_stage::Operators;
use super::partition::Setup;
use crate::pipeline::factors::Factor;
use crate::pipeline::symbols::{SymbolGrounding, in_units, model_symbols};
use crate::pipeline::theta::ThetaChoice;
use crate::pipeline::{Pipeline, StageTimes};

/// A partition with where it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnedPartition {
    /// The partition (sample indices into its skill's [`pamdp_core::SkillData`]).
    pub partition: Partition,
    /// The θ range its operators carry after the θ search (inside the partition's range).
    pub theta_range: ThetaRange,
    /// The θ search's curve over the partition's range: (θ, P(main outcome | θ)) per grid
    /// point; empty for an unparameterized skill.
    pub theta_curve: Vec<(Vec<f64>, f64)>,
    /// The probability the θ search reports for the chosen range.
    pub range_probability: f64,
    /// The intersection searches that cut the partition this one came from (empty when none
    /// did): for each, the next partition (`next`, its first piece's index in
    /// [`Learned::partitions`]), the θ range after which it can run, and the acceptances.
    #[serde(default)]
    pub cut_by: Vec<intersect::PairCut>,
    /// K̂ and Δ of the θ search's curve (see [`ThetaChoice::lipschitz`]), or, for a piece the
    /// skill intersection cut whose θ search found nothing to search, of its Inter(θ) curve
    /// ([`PairCut::lipschitz`](intersect::PairCut::lipschitz)); `None`
    /// when nothing was searched.
    #[serde(default)]
    pub theta_lipschitz: Option<(f64, f64)>,
}

/// Lemma 1's bound on one step of a plan: how far below the best the θ choice of its
/// operator's partition may be.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepBound {
    /// The θ dimension d.
    pub dim: usize,
    /// K̂ and Δ of the partition's θ curve; `None` when no θ was searched (an unparameterized
    /// skill, or a range whose every θ behaves alike), and then the bound is 0.
    pub lipschitz: Option<(f64, f64)>,
    /// `√d·K·Δ/2`.
    pub bound: f64,
}

/// Theorem 3's bound for a plan: the sum over its steps of Lemma 1's bound, `Σ √d·K_i·Δ_i/2`
/// (`n·√d·K·Δ/2` when every step shares K and Δ), on how far the plan's success may lie below
/// that of the skill-optimal plan (Definition 4) for the θ choices made on the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanBound {
    /// Per step.
    pub steps: Vec<StepBound>,
    /// The sum, capped at 1 (a probability cannot be further off).
    pub total: f64,
}

impl Learned {
    /// The index that reads a state's symbols ([`SymbolIndex`](crate::pipeline::symbols::SymbolIndex)
    /// over `factors` and `groundings`), built on the first call and kept: at 10⁶ catapult
    /// shots a model's factors hold about 270,000 samples each, and building the index costs
    /// more than the plan it serves. It reflects `factors` and `groundings` as they were at the
    /// first call; a clone builds its own, so change a clone, not a model already asked.
    pub fn symbol_index(&self) -> &crate::pipeline::symbols::SymbolIndex {
        self.index.get_or_build(&self.factors, &self.groundings)
    }

    /// Equation 2 from the data's images: `plan`'s open-loop success predicted by carrying
    /// states from `starts` through it ([`crate::pipeline::images`]). Without `starts`, the
    /// data's episode start states whose symbols are `problem.start`. `None` when the model
    /// keeps no images (a file written before they were kept) or no start state is known.
    pub fn image_open_loop(
        &self,
        problem: &pamdp_core::Problem,
        plan: &pamdp_core::Plan,
        starts: Option<&[pamdp_core::State]>,
        params: &crate::pipeline::images::ImageParams,
    ) -> Option<crate::pipeline::images::ImagePrediction> {
        self.image_open_loop_to(problem, plan, starts, None, params)
    }

    /// [`Learned::image_open_loop`], with the final states judged by the goal's predicates
    /// (`goal`, when given) rather than by `problem.goal`'s symbols: what a run in the world is
    /// judged by, and what a goal the model's symbols cannot say needs
    /// ([`crate::pipeline::reach`]).
    pub fn image_open_loop_to(
        &self,
        problem: &pamdp_core::Problem,
        plan: &pamdp_core::Plan,
        starts: Option<&[pamdp_core::State]>,
        goal: Option<&[crate::pipeline::Predicate]>,
        params: &crate::pipeline::images::ImageParams,
    ) -> Option<crate::pipeline::images::ImagePrediction> {
        let images = self.images.as_ref()?;
        let kept;
        let starts = match starts {
            Some(s) => s,
            None => {
                kept = images.start_states_in(self.symbol_index(), &problem.start);
                &kept
            }
        };
        // The goal's predicates, each read on the state's values.
        let holds;
        let test = match goal {
            Some(g) => {
                holds = |s: &[f64]| density::goal::all_hold(g, &self.state_space, s);
                crate::pipeline::images::GoalTest::State(&holds)
            }
            None => crate::pipeline::images::GoalTest::Literals(&problem.goal),
        };
        images.open_loop(
            &self.model,
            (self.symbol_index(), &self.groundings),
            starts,
            plan,
            test,
            params,
        )
    }

    /// Theorem 3's bound for `plan`, from the θ curves of its operators' partitions.
    pub fn plan_bound(&self, plan: &pamdp_core::Plan) -> PlanBound {
        let steps: Vec<StepBound> = plan
            .steps
            .iter()
            .map(|step| {
                let lipschitz = self
                    .model
                    .operator(&step.operator)
                    .and_then(|o| o.partitions.first())
                    .and_then(|&p| self.partitions.get(p as usize))
                    .and_then(|p| p.theta_lipschitz);
                let dim = step.theta_range.dim();
                let bound = lipschitz
                    .and_then(|(k, delta)| intersect::lemma1_bound(dim.max(1), k, delta).ok())
                    .unwrap_or(0.0);
                StepBound {
                    dim,
                    lipschitz,
                    bound,
                }
            })
            .collect();
        let total = steps.iter().map(|s| s.bound).sum::<f64>().min(1.0);
        PlanBound { steps, total }
    }
}

/// Everything learned from a dataset: the symbolic model and what grounds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Learned {
    /// The symbolic model (symbols and operators).
    pub model: SymbolicModel,
    /// The state space the symbols ground in.
    pub state_space: pamdp_core::StateSpace,
    /// The skills.
    pub skills: Vec<pamdp_core::Skill>,
    /// The factors symbols are defined over.
    pub factors: Vec<Factor>,
    /// The grounding samples of each symbol, indexed by [`SymbolId`].
    pub groundings: Vec<SymbolGrounding>,
    /// The partitions, in the order operators refer to them.
    pub partitions: Vec<LearnedPartition>,
    /// The symbols of the data's most common start situation: what a plan starts from when
    /// no start is given. Never the union of several situations, whose symbols may exclude
    /// each other.
    pub start_symbols: Vec<SymbolId>,
    /// Every start situation of the data's episodes (the symbols of each episode's first
    /// state), most common first; [`Learned::start_symbols`] is the first.
    #[serde(default)]
    pub start_situations: Vec<StartSituation>,
    /// What the data could not support and was left out, in the order found.
    #[serde(default)]
    pub warnings: Vec<LearnWarning>,
    /// The clustering scale of each state variable, in its own units, when it was chosen
    /// from the data ([`crate::pipeline::AutoScale`]); `None` when the settings gave it.
    #[serde(default)]
    pub resolution: Option<Vec<f64>>,
    /// The data's tries, kept to predict a plan's open-loop success from the images
    /// ([`Learned::image_open_loop`]); `None` in model files written before they were kept.
    #[serde(default)]
    pub images: Option<crate::pipeline::images::Images>,
    /// Wall-clock seconds per stage.
    pub stage_seconds: StageTimes,
    /// Lemma 1's ε the model was learned with ([`crate::pipeline::Pipeline::theta_epsilon`]); the goal
    /// operators a plan adds search their θ boxes with it too. 0.01 in model files written
    /// before it was kept (the default then and now).
    #[serde(default = "default_theta_epsilon")]
    pub theta_epsilon: f64,
    /// The index of `groundings` over `factors`, built on first use ([`Learned::symbol_index`])
    /// and not saved.
    #[serde(skip)]
    index: crate::pipeline::symbols::IndexCache,
}

/// One situation the data's episodes start in.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StartSituation {
    /// Its symbols, one per factor, ascending.
    pub symbols: Vec<SymbolId>,
    /// How many episodes start in it.
    pub episodes: usize,
}

/// Something the data could not support, so the model leaves it out. `parasym learn` prints
/// each, and `model.txt` lists them: nothing is dropped silently.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum LearnWarning {
    /// A skill never ran (every row of it has `executed = false`, or it has no rows).
    SkillNeverRan {
        /// The skill's name.
        skill: String,
        /// Its rows in the data.
        rows: usize,
    },
    /// A skill ran, but its data could not be partitioned (too few executions, every effect
    /// DBSCAN noise), so it is left out.
    SkillLeftOut {
        /// The skill's name.
        skill: String,
        /// How often it ran.
        executed: usize,
        /// The partitioner's reason.
        reason: String,
    },
    /// Executions of a skill whose effect DBSCAN called noise: they belong to no partition.
    EffectNoise {
        /// The skill's name.
        skill: String,
        /// Executions left out as noise.
        samples: usize,
        /// How often it ran.
        executed: usize,
    },
    /// Partitions with fewer samples than `min_partition_samples`, left out of the model.
    SmallPartitions {
        /// The skill's name.
        skill: String,
        /// How many partitions were left out.
        partitions: usize,
        /// Their samples in all.
        samples: usize,
        /// The smallest partition kept.
        min_samples: usize,
    },
    /// A skill ran but changed nothing (every partition's outcome leaves the state as it was),
    /// so no operator needs it.
    NoEffect {
        /// The skill's name.
        skill: String,
    },
    /// Every partition of a skill was left out, so no operator uses it.
    NoPartitionLeft {
        /// The skill's name.
        skill: String,
    },
    /// Partitions of a skill whose outcomes change a symbol but that have no operator: no
    /// combination of the symbols they started in satisfies their precondition with at least
    /// `min_probability` (the symbols are coarser than the region where the skill can run), or
    /// the data's tries vetoed those that do.
    NoOperator {
        /// The skill's name.
        skill: String,
        /// The partitions, by index.
        partitions: Vec<usize>,
        /// Their samples in all.
        samples: usize,
        /// The highest precondition probability of a symbol combination tried for any of them,
        /// `None` when none was tried.
        best: Option<f64>,
        /// That combination's symbols (empty when none was tried, or when their precondition
        /// reads no factor).
        symbols: Vec<String>,
        /// The operator building's `min_probability`.
        min_probability: f64,
        /// Combinations the classifier accepted that the data's tries vetoed, over all of them.
        vetoed: usize,
    },
}

impl std::fmt::Display for LearnWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::SkillNeverRan { skill, rows } => write!(
                f,
                "skill `{skill}` never ran ({rows} row(s), none executed): left out of the model"
            ),
            Self::SkillLeftOut {
                skill,
                executed,
                reason,
            } => write!(
                f,
                "skill `{skill}` ran {executed} time(s) but is left out of the model: {reason}"
            ),
            Self::EffectNoise {
                skill,
                samples,
                executed,
            } => write!(
                f,
                "skill `{skill}`: {samples} of {executed} execution(s) have effects that DBSCAN \
                 calls noise (a smaller min-samples or a larger ε keeps rarer effects)"
            ),
            Self::SmallPartitions {
                skill,
                partitions,
                samples,
                min_samples,
            } => write!(
                f,
                "skill `{skill}`: {partitions} partition(s) with {samples} sample(s) in all are \
                 smaller than min-partition-samples = {min_samples}: left out"
            ),
            Self::NoEffect { skill } => {
                write!(
                    f,
                    "skill `{skill}` changed nothing, so no operator needs it"
                )
            }
            Self::NoPartitionLeft { skill } => {
                write!(
                    f,
                    "skill `{skill}`: no partition is left, so no operator uses it"
                )
            }
            Self::NoOperator {
                skill,
                partitions,
                samples,
                best,
                symbols,
                min_probability,
                vetoed,
            } => {
                let list: Vec<String> = partitions.iter().map(ToString::to_string).collect();
                write!(
                    f,
                    "skill `{skill}`: no operator for {} partition(s) with {samples} sample(s) \
                     (partition {}): ",
                    partitions.len(),
                    list.join(", ")
                )?;
                no_operator_why(f, *best, symbols, *min_probability, *vetoed)
            }
        }
    }
}

/// Why a [`LearnWarning::NoOperator`]'s partitions got no operator.
fn no_operator_why(
    f: &mut std::fmt::Formatter<'_>,
    best: Option<f64>,
    symbols: &[String],
    min_probability: f64,
    vetoed: usize,
) -> std::fmt::Result {
    let at = if symbols.is_empty() {
        "at the episodes' mean start state".to_string()
    } else {
        symbols.join(" and ")
    };
    match best {
        None => write!(f, "no symbol combination they started in was found"),
        Some(best) if best < min_probability => write!(
            f,
            "no symbol combination they started in satisfies their precondition with \
             probability {min_probability} or more (the best, {at}, with {best:.3}), so the \
             symbols are coarser than where the skill can run"
        ),
        Some(_) if vetoed > 0 => write!(
            f,
            "the data's tries vetoed the {vetoed} symbol combination(s) their precondition \
             accepts (the skill seldom had these outcomes there)"
        ),
        Some(_) => write!(
            f,
            "in the symbol combinations their precondition accepts, none of their outcomes \
             has a positive probability"
        ),
    }
}

/// The stages' results as one [`Learned`]: the start situations, the symbols in the
/// variables' own units, each partition with its θ search and cuts, and the images of the data
/// in its own units.
pub(super) fn assemble(
    pipe: &Pipeline,
    setup: Setup<'_>,
    cut: &CutPartitions,
    effects: Effects,
    searched: Vec<ThetaChoice>,
    operators: Operators,
    stage_seconds: StageTimes,
) -> Learned {
    let Operators {
        operators,
        warnings: unbuilt,
    } = operators;
    // The images keep tries in every operator's range, however narrow
    // (`density::images::TRIES_PER_RANGE`).
    let operator_ranges: Vec<_> = operators
        .iter()
        .map(|o| (o.skill, o.theta_range.clone()))
        .collect();
    let data = setup.data();
    let start_situations = start_situations(data, &effects);
    let Effects {
        factors,
        mut groundings,
        ..
    } = effects;
    // Everything after this speaks the variables' own units.
    if let Some(resolution) = setup.resolution() {
        in_units(&mut groundings, &factors, resolution);
    }
    let symbols = model_symbols(&groundings, &factors, data.state_space());
    let start_symbols = start_situations
        .first()
        .map(|s| s.symbols.clone())
        .unwrap_or_default();
    let model = SymbolicModel {
        name: pipe.name.clone(),
        skills: data.skills().iter().map(|s| s.name.clone()).collect(),
        symbols,
        operators,
    };
    let partitions = (0..cut.parts.len())
        .zip(searched)
        .map(|(i, searched)| LearnedPartition {
            partition: cut.parts.part(i).clone(),
            theta_range: searched.range,
            theta_curve: searched.curve,
            range_probability: searched.probability,
            cut_by: cut.cut_by[i].clone(),
            // A piece cut by the intersection took its range from the Inter(θ) search, whose
            // K and Δ bound it; otherwise the θ search's curve does.
            theta_lipschitz: searched
                .lipschitz
                .or_else(|| cut.cut_by[i].iter().find_map(|c| c.lipschitz)),
        })
        .collect();
    Learned {
        model,
        state_space: data.state_space().clone(),
        skills: data.skills().to_vec(),
        factors,
        groundings,
        partitions,
        start_symbols,
        start_situations,
        warnings: cut.parts.warnings.iter().cloned().chain(unbuilt).collect(),
        images: Some(crate::pipeline::images::Images::from_dataset_for(
            setup.original,
            setup.resolution(),
            &operator_ranges,
            pipe.seed,
        )),
        resolution: setup.auto.map(|a| a.resolution().to_vec()),
        stage_seconds,
        theta_epsilon: pipe.theta_epsilon,
        index: Default::default(),
    }
}

fn default_theta_epsilon() -> f64 {
    intersect::RegionParams::default().epsilon
}

#[cfg(test)]
mod tests {
    use super::LearnWarning;

    #[test]
    fn a_skill_without_operators_says_why() {
        let w = |best: Option<f64>, symbols: &[&str], vetoed: usize| {
            LearnWarning::NoOperator {
                skill: "Grasp".into(),
                partitions: vec![14, 15],
                samples: 147,
                best,
                symbols: symbols.iter().map(ToString::to_string).collect(),
                min_probability: 0.25,
                vetoed,
            }
            .to_string()
        };
        assert_eq!(
            w(Some(0.123), &["symbol_0", "symbol_3"], 0),
            "skill `Grasp`: no operator for 2 partition(s) with 147 sample(s) (partition 14, \
             15): no symbol combination they started in satisfies their precondition with \
             probability 0.25 or more (the best, symbol_0 and symbol_3, with 0.123), so the \
             symbols are coarser than where the skill can run"
        );
        assert!(w(Some(0.9), &["symbol_0"], 2).ends_with(
            "the data's tries vetoed the 2 symbol combination(s) their precondition \
                 accepts (the skill seldom had these outcomes there)"
        ));
        assert!(w(None, &[], 0).ends_with("no symbol combination they started in was found"));
        // A precondition that reads no factor is estimated at the mean start state.
        assert!(
            w(Some(0.1), &[], 0)
                .contains("(the best, at the episodes' mean start state, with 0.100)")
        );
        assert!(
            w(Some(0.5), &["symbol_1"], 0)
                .ends_with("none of their outcomes has a positive probability")
        );
    }
}
