//! The learning stages, in the paper's order (`Pipeline::learn`).

use ndarray::{Array2, Axis};
use pamdp_core::{
    Dataset, Partition, PreconditionModel, SkillData, SkillId, SymbolId, SymbolKind, SymbolicModel,
    ThetaRange,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::pipeline::factors::{Factor, factor_of, factors};
use crate::pipeline::operators::{OutcomeSymbols, PartitionInput, build_operators};
use crate::pipeline::symbols::{GroundingSet, Source, SymbolGrounding, build_symbols};
use crate::pipeline::theta::ThetaChoice;
use crate::pipeline::{Error, Pipeline, StageTimes};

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
    /// The symbols true in the start states of the data's episodes.
    pub start_symbols: Vec<SymbolId>,
    /// Wall-clock seconds per stage.
    pub stage_seconds: StageTimes,
}

struct SkillPartitions {
    data: SkillData,
    partitions: Vec<Partition>,
}

/// The number of stages `learn` reports.
const STAGES: usize = 5;

pub(crate) fn learn(
    pipe: &Pipeline,
    data: &Dataset,
) -> Result<(Learned, Vec<Box<dyn PreconditionModel>>), Error> {
    let mut times = StageTimes::default();
    let timed = |name: &'static str, times: &mut StageTimes, start: std::time::Instant| {
        times
            .0
            .push((name.to_string(), start.elapsed().as_secs_f64()));
        pipe.report(name, times.0.len(), STAGES);
    };
    if data.is_empty() {
        return Err(Error::Core(pamdp_core::Error::Empty("the dataset".into())));
    }

    // 1. Partition each skill into θ ranges × effect clusters (§II-B, Definitions 5–6).
    let t = std::time::Instant::now();
    let per_skill = {
        let _s = tracing::info_span!("partition").entered();
        partition_skills(pipe, data)?
    };
    timed("partition", &mut times, t);

    // 2. Preconditions: a classifier per partition (conditional symbols).
    let t = std::time::Instant::now();
    let flat: Vec<(usize, usize)> = per_skill
        .iter()
        .enumerate()
        .flat_map(|(k, sp)| (0..sp.partitions.len()).map(move |p| (k, p)))
        .collect();
    let preconditions: Vec<Box<dyn PreconditionModel>> = {
        let _s = tracing::info_span!("preconditions", partitions = flat.len()).entered();
        let done = std::sync::atomic::AtomicUsize::new(0);
        flat.par_iter()
            .enumerate()
            .map(|(i, &(k, p))| {
                let model = learn_precondition(pipe, &per_skill[k], p, i);
                let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                pipe.report("preconditions (partitions)", n, flat.len());
                model
            })
            .collect::<Result<_, _>>()?
    };
    timed("preconditions", &mut times, t);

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
    let start_clusters = pipe
        .start_clusters
        .check()
        .map_err(|e| Error::Params(format!("start_clusters: {e}")))?;
    let sets = grounding_sets(data, &per_skill, &flat, &factors, &start_clusters)?;
    let (groundings, of_set) = {
        let _s = tracing::info_span!("effects", sets = sets.len()).entered();
        build_symbols(
            &sets,
            factors.len(),
            pipe.merger.as_ref(),
            pipe.min_partition_samples,
        )?
    };
    timed("effects", &mut times, t);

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
    timed("theta_search", &mut times, t);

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
    let inputs: Vec<PartitionInput<'_>> = flat
        .iter()
        .enumerate()
        .map(|(i, &(k, p))| {
            let sp = &per_skill[k];
            let part = &sp.partitions[p];
            let starts = sp.data.before.select(Axis(0), &part.samples);
            PartitionInput {
                index: i,
                skill: sp.data.skill,
                theta_range: searched[i].range.clone(),
                precondition: preconditions[i].as_ref(),
                reference_state: starts
                    .mean_axis(Axis(0))
                    .map(|m| m.to_vec())
                    .unwrap_or_default(),
                start_states: starts
                    .slice(ndarray::s![..starts.nrows().min(64), ..])
                    .to_owned(),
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
    timed("operators", &mut times, t);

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
    let mut start_symbols: Vec<SymbolId> = sets
        .iter()
        .enumerate()
        .filter(|(_, s)| s.source == Source::Start)
        .map(|(i, _)| SymbolId(of_set[i] as u32))
        .collect();
    start_symbols.sort();
    start_symbols.dedup();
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
        stage_seconds: times,
    };
    Ok((learned, preconditions))
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}

fn partition_skills(pipe: &Pipeline, data: &Dataset) -> Result<Vec<SkillPartitions>, Error> {
    (0..data.skills().len())
        .into_par_iter()
        .map(|k| {
            let id = SkillId(k as u32);
            let sd = data.skill_data(id)?;
            let name = &data.skills()[k].name;
            if !sd.executed.iter().any(|&e| e) {
                return Err(Error::Model(format!(
                    "skill `{name}` never ran in the data, so nothing can be learned of it"
                )));
            }
            let mut partitions = pipe
                .partitioner
                .partition(&sd)
                .map_err(|e| Error::Model(format!("partitioning skill `{name}`: {e}")))?;
            partitions.retain(|p| {
                p.samples.len() >= pipe.min_partition_samples
                    && p.outcomes.iter().any(|o| !o.mask.is_empty())
            });
            Ok(SkillPartitions {
                data: sd,
                partitions,
            })
        })
        .collect()
}

/// Positives: the partition's start states. Negatives: start states of the skill's samples whose
/// θ lies in the partition's θ range but that belong to another partition (the precondition does
/// not depend on θ, §III, so within the range the start state alone decides), and start states
/// where the skill could not run.
fn learn_precondition(
    pipe: &Pipeline,
    sp: &SkillPartitions,
    p: usize,
    index: usize,
) -> Result<Box<dyn PreconditionModel>, Error> {
    let part = &sp.partitions[p];
    let mut in_part = vec![false; sp.data.len()];
    for &i in &part.samples {
        in_part[i] = true;
    }
    let negatives: Vec<usize> = (0..sp.data.len())
        .filter(|&i| {
            !in_part[i]
                && (!sp.data.executed[i]
                    || part.theta_range.contains(&sp.data.theta.row(i).to_vec()))
        })
        .collect();
    let pos = sp.data.before.select(Axis(0), &part.samples);
    let neg: Array2<f64> = sp.data.before.select(Axis(0), &negatives);
    pipe.precondition
        .learn(
            pos.view(),
            neg.view(),
            pamdp_core::rng::task_seed(pipe.seed, 1_000_000 + index as u64),
        )
        .map_err(|e| Error::Model(format!("precondition of partition {index}: {e}")))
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
) -> Result<Vec<GroundingSet>, Error> {
    let mut sets = Vec::new();
    let starts: Vec<usize> = (0..data.len()).filter(|&i| data.steps()[i] == 0).collect();
    for (f, factor) in factors.iter().enumerate() {
        let rows = data
            .before()
            .select(Axis(0), &starts)
            .select(Axis(1), &factor.variables);
        if rows.nrows() == 0 {
            continue;
        }
        let clustering = start_clusters.fit(rows.view()).map_err(|e| {
            Error::Model(format!(
                "clustering the start states on factor {f} ({} variables): {e}",
                factor.variables.len()
            ))
        })?;
        let clusters = clustering.clusters();
        if clusters.is_empty() {
            sets.push(GroundingSet {
                factor: f,
                samples: rows,
                source: Source::Start,
            });
            continue;
        }
        for members in clusters {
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
    Ok(sets)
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
