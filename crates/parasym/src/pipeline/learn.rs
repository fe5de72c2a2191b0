//! The learning stages, in the paper's order (`Pipeline::learn`).

use ndarray::Axis;
use pamdp_core::{
    Dataset, Partition, Partitioner, PreconditionModel, SkillData, SkillId, SymbolId, SymbolKind,
    SymbolicModel, ThetaRange,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::pipeline::factors::{Factor, factor_of, factors};
use crate::pipeline::operators::{OutcomeSymbols, PartitionInput, Try, build_operators};
use crate::pipeline::symbols::{
    GroundingSet, Source, SymbolGrounding, THIN_SAMPLES, build_symbols,
};
use crate::pipeline::theta::ThetaChoice;
use crate::pipeline::{
    AutoScale, Error, Pipeline, SituationMerger, Stage, StageTimes, SymbolMerger,
};

/// A partition with where it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnedPartition {
    /// The partition (sample indices into its skill's [`SkillData`]).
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
                let mut want = problem.start.clone();
                want.sort_unstable();
                want.dedup();
                let index = self.symbol_index();
                kept = images
                    .start_states()
                    .into_iter()
                    .filter(|s| {
                        let mut have = index.symbols(s);
                        have.sort_unstable();
                        have == want
                    })
                    .collect::<Vec<_>>();
                &kept
            }
        };
        let test = match goal {
            Some(g) => crate::pipeline::images::GoalTest::Predicates(&self.state_space, g),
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
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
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
        }
    }
}

/// A skill's partitions, or `None` when the skill is left out, with what was left out.
type SkillOutcome = (Option<SkillPartitions>, Vec<LearnWarning>);

pub(super) struct SkillPartitions {
    pub(super) data: SkillData,
    pub(super) partitions: Vec<Partition>,
}

pub(crate) fn learn(
    pipe: &Pipeline,
    data: &Dataset,
) -> Result<(Learned, Vec<std::sync::Arc<dyn PreconditionModel>>), Error> {
    let mut times = StageTimes::default();
    let timed = |stage: Stage, times: &mut StageTimes, start: std::time::Instant| {
        times.0.push((stage, start.elapsed().as_secs_f64()));
        pipe.report(stage.name(), times.0.len(), Stage::ALL.len());
    };
    if data.is_empty() {
        return Err(Error::Core(pamdp_core::Error::Empty("the dataset".into())));
    }
    if let Some(why) = pamdp_core::audit::cannot_learn(data) {
        return Err(Error::Model(format!(
            "the dataset cannot give a model: {why}"
        )));
    }
    // 0. The clustering scale: as set, or chosen per variable from the data.
    let auto = pipe
        .auto_scale
        .as_ref()
        .map(|a| ScaleStages::from_data(a, data))
        .transpose()?;
    let start_clusters = match &auto {
        Some(a) => a.start,
        None => pipe
            .start_clusters
            .check()
            .map_err(|e| Error::Params(format!("start_clusters: {e}")))?,
    };
    // The data in its own units, for the images a plan's prediction is carried through.
    let original = data;
    let (data, partitioner, merger): (&Dataset, &dyn Partitioner, &dyn SymbolMerger) = match &auto {
        Some(a) => (&a.data, &a.partitioner, &a.merger),
        None => (data, pipe.partitioner.as_ref(), pipe.merger.as_ref()),
    };

    // 1. Partition each skill into θ ranges × effect clusters (§II-B, Definitions 5–6).
    let t = std::time::Instant::now();
    let (per_skill, warnings) = {
        let _s = tracing::info_span!("partition").entered();
        partition_skills(pipe, partitioner, auto.as_ref(), data)?
    };
    for w in &warnings {
        tracing::warn!("{w}");
    }
    if per_skill.is_empty() {
        return Err(no_partition(&warnings));
    }
    timed(Stage::Partition, &mut times, t);

    // 2. Preconditions: a classifier per partition (conditional symbols).
    let t = std::time::Instant::now();
    let flat: Vec<(usize, usize)> = per_skill
        .iter()
        .enumerate()
        .flat_map(|(k, sp)| (0..sp.partitions.len()).map(move |p| (k, p)))
        .collect();
    let preconditions: Vec<std::sync::Arc<dyn PreconditionModel>> = {
        let _s = tracing::info_span!("preconditions", partitions = flat.len()).entered();
        let done = std::sync::atomic::AtomicUsize::new(0);
        flat.par_iter()
            .enumerate()
            .map(|(i, &(k, p))| {
                let sp = &per_skill[k];
                let seed = pamdp_core::rng::task_seed(pipe.seed, 1_000_000 + i as u64);
                let model = classify::fit_partition(
                    pipe.precondition.as_ref(),
                    &sp.data,
                    &sp.partitions,
                    p,
                    pipe.min_partition_samples,
                    seed,
                )
                .map_err(|e| {
                    Error::stage_failed(Stage::Preconditions, format!("partition {i}"), e)
                });
                let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                pipe.report("preconditions (partitions)", n, flat.len());
                model
            })
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .map(std::sync::Arc::from)
            .collect()
    };
    timed(Stage::Preconditions, &mut times, t);

    // 2b. The skill intersection (§III, Definition 3): a partition whose image another
    //     partition's precondition accepts only for some θ is cut there.
    let t = std::time::Instant::now();
    let (per_skill, flat, preconditions, cut_by) = {
        let _s = tracing::info_span!("intersection").entered();
        crate::pipeline::cuts::intersection_cuts(pipe, per_skill, &flat, preconditions)?
    };
    timed(Stage::Intersection, &mut times, t);

    // 3. Effects: each outcome's next states on each factor it changes, and the start states,
    //    are grounding sets of distributional symbols; alike sets merge (§IV-A2).
    let t = std::time::Instant::now();
    let masks: Vec<Vec<usize>> = per_skill
        .iter()
        .flat_map(|sp| {
            sp.partitions
                .iter()
                .flat_map(|p| p.outcomes.iter().map(|o| o.mask.clone()))
        })
        .collect();
    let factors = factors(data.state_space().dim(), &masks);
    let starts = data.episode_starts();
    let (sets, start_members) =
        grounding_sets(data, &per_skill, &flat, &factors, &start_clusters, &starts)?;
    let (groundings, of_set) = {
        let _s = tracing::info_span!("effects", sets = sets.len()).entered();
        let ranges: Vec<ThetaRange> = flat
            .iter()
            .map(|&(k, p)| per_skill[k].partitions[p].theta_range.clone())
            .collect();
        let sides = cut_sides(&cut_by, &ranges, &sets);
        // The mean acceptance of each cut's o_j over each set's outcome (its next states), for
        // the sets a cut gives a side; once per outcome and o_j, though an outcome has a set
        // on each factor it changes.
        let mut mean_acceptance: std::collections::BTreeMap<(usize, usize, usize), f64> =
            Default::default();
        let accepted: Vec<std::collections::BTreeMap<usize, f64>> = sets
            .iter()
            .zip(&sides)
            .map(|(set, side)| match set.source {
                Source::Effect { partition, outcome } => side
                    .keys()
                    .map(|&next| {
                        let mean = *mean_acceptance
                            .entry((partition, outcome, next))
                            .or_insert_with(|| {
                                let (k, p) = flat[partition];
                                let rows = &per_skill[k].partitions[p].outcomes[outcome].samples;
                                let after = per_skill[k].data.after.select(Axis(0), rows);
                                let pre = preconditions[next].probabilities(after.view());
                                pre.iter().sum::<f64>() / pre.len().max(1) as f64
                            });
                        (next, mean)
                    })
                    .collect(),
                Source::Start => Default::default(),
            })
            .collect();
        // Two sets are apart when they lie on opposite sides of one o_j's cut and o_j's
        // precondition tells them apart: its mean acceptance over them differs by `min_gain`.
        // The same outcome on both sides of a cut, accepted alike, is one situation (the cut
        // came from the sides' different mixes of outcomes).
        let min_gain = pipe.intersection.min_gain;
        let apart = |a: usize, b: usize| {
            sides[a].iter().any(|(next, side)| {
                sides[b].get(next).is_some_and(|other| other != side)
                    && (accepted[a][next] - accepted[b][next]).abs() >= min_gain
            })
        };
        build_symbols(
            &sets,
            factors.len(),
            merger,
            pipe.min_partition_samples,
            &apart,
        )?
    };
    timed(Stage::Effects, &mut times, t);

    // 4. The θ search: per partition, the θ range where its effect is most likely (§III).
    let t = std::time::Instant::now();
    let searched: Vec<ThetaChoice> = {
        let _s = tracing::info_span!("theta_search").entered();
        flat.par_iter()
            .map(|&(k, p)| {
                pipe.theta_search
                    .search(&per_skill[k].data, &per_skill[k].partitions[p])
            })
            .collect::<Result<_, _>>()?
    };
    timed(Stage::ThetaSearch, &mut times, t);

    // 5. Operators (§IV-A3).
    let t = std::time::Instant::now();
    let mut set_of_outcome = std::collections::HashMap::new();
    for (i, s) in sets.iter().enumerate() {
        if let Source::Effect { partition, outcome } = s.source {
            set_of_outcome
                .entry((partition, outcome))
                .or_insert_with(Vec::new)
                .push(SymbolId(of_set[i] as u32));
        }
    }
    // A variable no factor holds is changed by no operator, so wherever a plan goes it keeps
    // the value it starts with: preconditions read it at the episodes' mean first state (not
    // at the partition's own start states, which would assume what the plan must achieve).
    let reference_state: Vec<f64> = data
        .before()
        .select(Axis(0), &starts)
        .mean_axis(Axis(0))
        .map(|m| m.to_vec())
        .unwrap_or_default();
    // Every try of every skill in symbols, so that each operator can be checked against what
    // the data saw in the combinations it is grounded in (OperatorParams::prior_tries). The
    // nearest-sample search runs on at most THIN_SAMPLES (64) samples of each symbol.
    let thinned: Vec<SymbolGrounding> =
        groundings.iter().map(|g| g.thinned(THIN_SAMPLES)).collect();
    let thin_index = crate::pipeline::symbols::SymbolIndex::new(&factors, &thinned);
    let tried_symbols: Vec<Vec<Vec<usize>>> = {
        // Many tries share a start state (every option that could not run at a decision
        // records the same one, for every skill), so each distinct state is described once.
        let befores: Vec<_> = per_skill.iter().map(|sp| sp.data.before.view()).collect();
        let all = ndarray::concatenate(Axis(0), &befores)
            .map_err(|e| Error::stage_failed(Stage::Operators, "pooling the start states", e))?;
        let rows = pamdp_core::DistinctRows::new(all.view());
        let described: Vec<Vec<usize>> = (0..rows.distinct().nrows())
            .into_par_iter()
            .map(|k| {
                let s = rows.distinct().row(k).to_vec();
                (0..factors.len())
                    .map(|f| thin_index.nearest(f, &s).unwrap_or(usize::MAX))
                    .collect()
            })
            .collect();
        let mut of_row = rows.of_row().iter();
        per_skill
            .iter()
            .map(|sp| {
                of_row
                    .by_ref()
                    .take(sp.data.len())
                    .map(|&k| described[k].clone())
                    .collect()
            })
            .collect()
    };
    let inputs: Vec<PartitionInput<'_>> = flat
        .iter()
        .enumerate()
        .map(|(i, &(k, p))| {
            let sp = &per_skill[k];
            let part = &sp.partitions[p];
            let mut outcome_of: Vec<Option<usize>> = vec![None; sp.data.len()];
            for (o, out) in part.outcomes.iter().enumerate() {
                for &j in &out.samples {
                    outcome_of[j] = Some(o);
                }
            }
            let tries: Vec<Try> = (0..sp.data.len())
                .filter_map(|j| {
                    let in_range = !sp.data.executed[j]
                        || searched[i].range.contains(&sp.data.theta.row(j).to_vec());
                    (in_range || outcome_of[j].is_some()).then_some(Try {
                        start: j,
                        outcome: outcome_of[j],
                        in_range,
                    })
                })
                .collect();
            let starts = sp.data.before.select(Axis(0), &part.samples);
            PartitionInput {
                index: i,
                skill: sp.data.skill,
                theta_range: searched[i].range.clone(),
                precondition: preconditions[i].as_ref(),
                reference_state: reference_state.clone(),
                start_states: starts
                    .slice(ndarray::s![..starts.nrows().min(64), ..])
                    .to_owned(),
                tried_symbols: &tried_symbols[k],
                tries,
                outcomes: part
                    .outcomes
                    .iter()
                    .enumerate()
                    .map(|(o, out)| OutcomeSymbols {
                        probability: out.probability.get(),
                        symbols: set_of_outcome.get(&(i, o)).cloned().unwrap_or_default(),
                        reward: mean(out.samples.iter().map(|&r| sp.data.reward[r])),
                    })
                    .collect(),
            }
        })
        .collect();
    let operators = {
        let _s = tracing::info_span!("operators").entered();
        build_operators(&inputs, &factors, &groundings, &pipe.operators, pipe.seed)?
    };
    timed(Stage::Operators, &mut times, t);

    let start_situations = start_situations(
        data,
        &starts,
        &factors,
        &groundings,
        &of_set,
        &start_members,
        &sets,
    );
    // Everything after this speaks the variables' own units.
    let mut groundings = groundings;
    if let Some(a) = &auto {
        for g in &mut groundings {
            for (mut col, &v) in g
                .samples
                .columns_mut()
                .into_iter()
                .zip(&factors[g.factor].variables)
            {
                col.mapv_inplace(|x| x * a.resolution[v]);
            }
        }
    }
    let symbols = groundings
        .iter()
        .enumerate()
        .map(|(i, g)| pamdp_core::Symbol {
            id: SymbolId(i as u32),
            name: format!("symbol_{i}"),
            kind: SymbolKind::Distributional,
            variables: factors[g.factor].variables.clone(),
            description: describe(g, &factors[g.factor], data.state_space()),
        })
        .collect();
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
    let partitions = flat
        .iter()
        .enumerate()
        .map(|(i, &(k, p))| LearnedPartition {
            partition: per_skill[k].partitions[p].clone(),
            theta_range: searched[i].range.clone(),
            theta_curve: searched[i].curve.clone(),
            range_probability: searched[i].probability,
            cut_by: cut_by[i].clone(),
            // A piece cut by the intersection took its range from the Inter(θ) search, whose
            // K and Δ bound it; otherwise the θ search's curve does.
            theta_lipschitz: searched[i]
                .lipschitz
                .or_else(|| cut_by[i].iter().find_map(|c| c.lipschitz)),
        })
        .collect();
    let learned = Learned {
        model,
        state_space: data.state_space().clone(),
        skills: data.skills().to_vec(),
        factors,
        groundings,
        partitions,
        start_symbols,
        start_situations,
        warnings,
        images: Some(crate::pipeline::images::Images::from_dataset(
            original,
            auto.as_ref().map(|a| a.resolution.as_slice()),
            pipe.seed,
        )),
        resolution: auto.map(|a| a.resolution),
        stage_seconds: times,
        index: Default::default(),
    };
    Ok((learned, preconditions))
}

/// For each grounding set, which side of each intersection cut its partition lies on: per next
/// partition o_j that cut a partition, +1 when the set's partition is the piece after which o_j
/// can run, −1 when it is a piece after which o_j cannot; start sets and partitions no cut made
/// have no side. Two sets on opposite sides of one o_j's cut whose next states o_j's
/// precondition accepts differently (mean acceptance apart by `min_gain`) are not one symbol;
/// see the effects stage of `learn`.
fn cut_sides(
    cut_by: &[Vec<intersect::PairCut>],
    ranges: &[ThetaRange],
    sets: &[GroundingSet],
) -> Vec<std::collections::BTreeMap<usize, bool>> {
    sets.iter()
        .map(|set| match set.source {
            Source::Effect { partition, .. } => cut_by[partition]
                .iter()
                // An outcome cut separates outcomes that differ anyway.
                .filter(|c| c.outcome.is_none())
                .map(|c| {
                    let r = &ranges[partition];
                    let inside = match &c.theta_box {
                        // A box piece lies beside its partition: the piece is inside, the
                        // partition (wider than the box) is not.
                        Some(b) => b.contains_range(r),
                        None => {
                            let mid = 0.5 * (r.lower()[0] + r.upper()[0]);
                            c.range.0 <= mid && mid <= c.range.1
                        }
                    };
                    (c.next, inside)
                })
                .collect(),
            Source::Start => Default::default(),
        })
        .collect()
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}

/// Partitions every skill that the data supports, in skill order; each skill it cannot
/// support (never ran, too few executions, every effect noise) is left out with a warning
/// instead of failing the whole model. A θ of any dimension is partitioned: one θ into
/// intervals, two or more into boxes (Definition 5's Θ_o ⊂ ℝ^m).
/// The error when no skill kept a partition: the dataset cannot give a model, and the
/// warnings say why for each skill.
fn no_partition(warnings: &[LearnWarning]) -> Error {
    let why: Vec<String> = warnings.iter().map(ToString::to_string).collect();
    Error::Model(format!(
        "the dataset cannot give a model: no skill has an effect seen often enough to learn ({})",
        pamdp_core::io::clip_to(&why.join("; "), 600)
    ))
}

fn partition_skills(
    pipe: &Pipeline,
    partitioner: &dyn Partitioner,
    auto: Option<&ScaleStages>,
    data: &Dataset,
) -> Result<(Vec<SkillPartitions>, Vec<LearnWarning>), Error> {
    let per: Vec<Result<SkillOutcome, Error>> = (0..data.skills().len())
        .into_par_iter()
        .map(|k| partition_skill(pipe, partitioner, auto, data, k))
        .collect();
    let mut kept = Vec::new();
    let mut warnings = Vec::new();
    for r in per {
        let (sp, w) = r?;
        kept.extend(sp);
        warnings.extend(w);
    }
    Ok((kept, warnings))
}

fn partition_skill(
    pipe: &Pipeline,
    partitioner: &dyn Partitioner,
    auto: Option<&ScaleStages>,
    data: &Dataset,
    k: usize,
) -> Result<SkillOutcome, Error> {
    let id = SkillId(k as u32);
    let sd = data.skill_data(id)?;
    let skill = data.skills()[k].name.clone();
    let executed = sd.executed.iter().filter(|&&e| e).count();
    if executed == 0 {
        let rows = sd.len();
        return Ok((None, vec![LearnWarning::SkillNeverRan { skill, rows }]));
    }
    // With a scale chosen from the data, a rarely run skill gets a smaller DBSCAN minimum.
    let rare = auto.and_then(|a| a.for_rare_skill(executed));
    let partitioner: &dyn Partitioner = match &rare {
        Some(p) => p,
        None => partitioner,
    };
    let mut partitions = match partitioner.partition(&sd) {
        Ok(p) => p,
        // What the data cannot support leaves the skill out; bad settings or bad data stay
        // errors.
        Err(
            e @ (pamdp_core::Error::Stage { .. }
            | pamdp_core::Error::Unsupported(_)
            | pamdp_core::Error::Empty(_)),
        ) => {
            let reason = e.to_string();
            return Ok((
                None,
                vec![LearnWarning::SkillLeftOut {
                    skill,
                    executed,
                    reason,
                }],
            ));
        }
        Err(e) => {
            return Err(Error::stage_failed(
                Stage::Partition,
                format!("skill `{skill}`"),
                e,
            ));
        }
    };
    let mut warnings = Vec::new();
    let count = |ps: &[Partition]| ps.iter().map(|p| p.samples.len()).sum::<usize>();
    let in_partitions = count(&partitions);
    if in_partitions < executed {
        warnings.push(LearnWarning::EffectNoise {
            skill: skill.clone(),
            samples: executed - in_partitions,
            executed,
        });
    }
    // A partition whose every outcome changes nothing needs no operator.
    partitions.retain(|p| p.outcomes.iter().any(|o| !o.mask.is_empty()));
    if partitions.is_empty() {
        warnings.push(LearnWarning::NoEffect { skill });
        return Ok((None, warnings));
    }
    let (before, before_samples) = (partitions.len(), count(&partitions));
    partitions.retain(|p| p.samples.len() >= pipe.min_partition_samples);
    if partitions.len() < before {
        warnings.push(LearnWarning::SmallPartitions {
            skill: skill.clone(),
            partitions: before - partitions.len(),
            samples: before_samples - count(&partitions),
            min_samples: pipe.min_partition_samples,
        });
    }
    if partitions.is_empty() {
        warnings.push(LearnWarning::NoPartitionLeft { skill });
        return Ok((None, warnings));
    }
    Ok((
        Some(SkillPartitions {
            data: sd,
            partitions,
        }),
        warnings,
    ))
}

/// The grounding sets: per factor, the start states (the first state of every episode) cut into
/// DBSCAN clusters (noise left out; all of them when all are noise), then every outcome's next
/// states on each factor it changes.
fn grounding_sets(
    data: &Dataset,
    per_skill: &[SkillPartitions],
    flat: &[(usize, usize)],
    factors: &[Factor],
    start_clusters: &partition::Dbscan,
    starts: &[usize],
) -> Result<(Vec<GroundingSet>, Vec<Vec<usize>>), Error> {
    let mut sets = Vec::new();
    let mut members_of = Vec::new();
    for (f, factor) in factors.iter().enumerate() {
        let rows = data
            .before()
            .select(Axis(0), starts)
            .select(Axis(1), &factor.variables);
        if rows.nrows() == 0 {
            continue;
        }
        let clustering = start_clusters.fit(rows.view()).map_err(|e| {
            Error::stage_failed(
                Stage::Effects,
                format!(
                    "clustering the start states on factor {f} ({} variables)",
                    factor.variables.len()
                ),
                e,
            )
        })?;
        let clusters = clustering.clusters();
        if clusters.is_empty() {
            members_of.push((0..rows.nrows()).collect());
            sets.push(GroundingSet {
                factor: f,
                samples: rows,
                source: Source::Start,
            });
            continue;
        }
        for members in clusters {
            members_of.push(members.clone());
            sets.push(GroundingSet {
                factor: f,
                samples: rows.select(Axis(0), &members),
                source: Source::Start,
            });
        }
    }
    for (i, &(k, p)) in flat.iter().enumerate() {
        let sp = &per_skill[k];
        for (o, out) in sp.partitions[p].outcomes.iter().enumerate() {
            let mut fs: Vec<usize> = out
                .mask
                .iter()
                .filter_map(|&v| factor_of(factors, v))
                .collect();
            fs.sort_unstable();
            fs.dedup();
            for f in fs {
                let rows = sp
                    .data
                    .after
                    .select(Axis(0), &out.samples)
                    .select(Axis(1), &factors[f].variables);
                if rows.nrows() > 0 {
                    members_of.push(Vec::new());
                    sets.push(GroundingSet {
                        factor: f,
                        samples: rows,
                        source: Source::Effect {
                            partition: i,
                            outcome: o,
                        },
                    });
                }
            }
        }
    }
    Ok((sets, members_of))
}

/// The stages that depend on the clustering scale, built for a scale chosen from the data:
/// the data in units of each variable's resolution, and DBSCAN (ε = 1) and symbol merging at
/// that unit.
struct ScaleStages {
    data: Dataset,
    partitioner: partition::ThetaPartitioner,
    /// The DBSCAN min samples the partitioner uses.
    min_samples: usize,
    merger: SituationMerger,
    start: partition::Dbscan,
    resolution: Vec<f64>,
}

impl ScaleStages {
    /// Each variable's resolution by [`partition::resolution()`] over its values in every next
    /// state of an execution and every episode's first state. A variable without situations
    /// (continuous, or constant) gets four times its range, so that it never splits a cluster
    /// (1 when it never varies).
    fn from_data(a: &AutoScale, data: &Dataset) -> Result<Self, Error> {
        let params = |e: partition::PartitionError| Error::Params(format!("auto scale: {e}"));
        let rule = partition::ResolutionParams {
            min_side: a.min_samples,
            ..a.rule
        };
        let executed: Vec<usize> = (0..data.len()).filter(|&i| data.executed()[i]).collect();
        let starts = data.episode_starts();
        let resolution = (0..data.state_space().dim())
            .map(|v| {
                let values: Vec<f64> = executed
                    .iter()
                    .map(|&i| data.after()[[i, v]])
                    .chain(starts.iter().map(|&i| data.before()[[i, v]]))
                    .collect();
                let r = partition::resolution(&values, &rule).map_err(params)?;
                let (lo, hi) = values
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                        (l.min(x), h.max(x))
                    });
                let range = hi - lo;
                Ok(r.unwrap_or(if range > 0.0 { 4.0 * range } else { 1.0 }))
            })
            .collect::<Result<Vec<f64>, Error>>()?;
        let inverse: Vec<f64> = resolution.iter().map(|r| 1.0 / r).collect();
        let unit = partition::DbscanParams {
            eps: 1.0,
            min_samples: a.min_samples,
        };
        let partitioner = Self::partitioner(a.min_samples).map_err(params)?;
        Ok(Self {
            data: data.with_scaled_states(&inverse)?,
            partitioner,
            min_samples: a.min_samples,
            merger: SituationMerger::chained(1.0, a.min_samples)?,
            start: unit.check().map_err(params)?,
            resolution,
        })
    }
}

impl ScaleStages {
    /// The partitioner at the unit scale with DBSCAN minimum `min_samples`.
    fn partitioner(
        min_samples: usize,
    ) -> Result<partition::ThetaPartitioner, partition::PartitionError> {
        let unit = partition::DbscanParams {
            eps: 1.0,
            min_samples,
        };
        partition::PartitionParams {
            smoothing: 2,
            min_run: min_samples.max(3),
            min_range_samples: min_samples,
            ..partition::PartitionParams::with_option(partition::OptionParams {
                effect: unit,
                start: unit,
                mask_tolerance: 1e-3,
                noise_sigmas: partition::params::DEFAULT_NOISE_SIGMAS,
            })
        }
        .check()
    }

    /// For a skill that ran `executed` times, fewer than ten times the DBSCAN minimum: a
    /// partitioner whose minimum is a tenth of its executions, at least [`RARE_MIN_SAMPLES`],
    /// so that an outcome seen in a tenth of a rarely run skill's executions is an effect, not
    /// noise (the last skill of a chain of four, run 16 times, reaches its goal in 4 of them).
    /// `None` for a skill that ran often enough.
    fn for_rare_skill(&self, executed: usize) -> Option<partition::ThetaPartitioner> {
        let min = executed.div_ceil(10).max(RARE_MIN_SAMPLES);
        (min < self.min_samples)
            .then(|| Self::partitioner(min).ok())
            .flatten()
    }
}

/// The least DBSCAN minimum [`ScaleStages::for_rare_skill`] goes down to.
const RARE_MIN_SAMPLES: usize = 3;

/// The situations the episodes start in: per episode, the symbol of each factor holding its
/// first state (the symbol of the start cluster it fell in, or, for a start DBSCAN called
/// noise, the nearest symbol), counted and ordered most common first (ties by symbols).
fn start_situations(
    data: &Dataset,
    starts: &[usize],
    factors: &[Factor],
    groundings: &[SymbolGrounding],
    of_set: &[usize],
    members_of: &[Vec<usize>],
    sets: &[GroundingSet],
) -> Vec<StartSituation> {
    let mut symbol = vec![vec![None; factors.len()]; starts.len()];
    for (i, members) in members_of.iter().enumerate() {
        if sets[i].source == Source::Start {
            for &j in members {
                symbol[j][sets[i].factor] = Some(of_set[i]);
            }
        }
    }
    let index = crate::pipeline::symbols::SymbolIndex::new(factors, groundings);
    let mut counts: std::collections::BTreeMap<Vec<SymbolId>, usize> = Default::default();
    for (j, &row) in starts.iter().enumerate() {
        let state = data.before().row(row).to_vec();
        let mut symbols: Vec<SymbolId> = (0..factors.len())
            .filter_map(|f| symbol[j][f].or_else(|| index.nearest(f, &state)))
            .map(|s| SymbolId(s as u32))
            .collect();
        symbols.sort();
        *counts.entry(symbols).or_default() += 1;
    }
    let mut out: Vec<StartSituation> = counts
        .into_iter()
        .map(|(symbols, episodes)| StartSituation { symbols, episodes })
        .collect();
    out.sort_by(|a, b| {
        b.episodes
            .cmp(&a.episodes)
            .then_with(|| a.symbols.cmp(&b.symbols))
    });
    out
}

/// Words for a symbol: each variable's mean ± standard deviation.
fn describe(g: &SymbolGrounding, factor: &Factor, space: &pamdp_core::StateSpace) -> String {
    let parts: Vec<String> = factor
        .variables
        .iter()
        .enumerate()
        .map(|(c, &v)| {
            let col = g.samples.column(c);
            let m = col.mean().unwrap_or(0.0);
            let sd = col.std(0.0);
            format!("{} ≈ {m:.3} ± {sd:.3}", space.names()[v])
        })
        .collect();
    format!("{} (from {} samples)", parts.join(", "), g.samples.nrows())
}
