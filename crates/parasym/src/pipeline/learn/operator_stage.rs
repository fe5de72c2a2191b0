//! Stages 4 and 5 of `learn`: the θ search per partition (§III), and the probabilistic
//! operators built from each partition's precondition, θ range and outcomes (§IV-A3).

use ndarray::Axis;
use pamdp_core::{Dataset, Operator, OutcomeSymbols, PartitionInput, SymbolId, Try, Unbuilt};
use rayon::prelude::*;

use super::cuts::CutPartitions;
use super::effects::Effects;
use super::model::LearnWarning;
use super::partition::{Setup, SkillPartitions};
use crate::pipeline::symbols::{Source, SymbolGrounding, SymbolIndex, THIN_SAMPLES};
use crate::pipeline::theta::ThetaChoice;
use crate::pipeline::{Error, Pipeline, Stage};

/// Stage 4: per partition, the θ range where its effect is most likely, by the pipeline's θ
/// search.
pub(super) fn theta_search(
    pipe: &Pipeline,
    cut: &CutPartitions,
) -> Result<Vec<ThetaChoice>, Error> {
    let _s = tracing::info_span!("theta_search").entered();
    let parts = &cut.parts;
    let found: Vec<ThetaChoice> = (0..parts.len())
        .into_par_iter()
        .map(|i| pipe.theta_search.search(parts.data(i), parts.part(i)))
        .collect::<Result<_, _>>()?;
    Ok(found)
}

/// The operators, and a warning per skill whose partitions that matter got none.
pub(crate) struct Operators {
    pub(crate) operators: Vec<Operator>,
    pub(crate) warnings: Vec<LearnWarning>,
}

/// Stage 5: the operators of every partition (the setup's [`pamdp_core::OperatorBuilder`]),
/// each checked against the data's tries of its skill in the symbol combinations it is
/// grounded in; a partition whose outcomes change a symbol but that gets no operator is named
/// in a [`LearnWarning::NoOperator`] of its skill, with why.
pub(super) fn operators(
    pipe: &Pipeline,
    setup: &Setup<'_>,
    cut: &CutPartitions,
    effects: &Effects,
    searched: &[ThetaChoice],
) -> Result<Operators, Error> {
    let data = setup.data();
    let mut set_of_outcome = std::collections::HashMap::new();
    for (i, s) in effects.sets.iter().enumerate() {
        if let Source::Effect { partition, outcome } = s.source {
            set_of_outcome
                .entry((partition, outcome))
                .or_insert_with(Vec::new)
                .push(SymbolId(effects.of_set[i] as u32));
        }
    }
    // A variable no factor holds is changed by no operator, so wherever a plan goes it keeps
    // the value it starts with: preconditions read it at the episodes' mean first state (not
    // at the partition's own start states, which would assume what the plan must achieve).
    let reference_state: Vec<f64> = data
        .before()
        .select(Axis(0), &effects.starts)
        .mean_axis(Axis(0))
        .map(|m| m.to_vec())
        .unwrap_or_default();
    let tried_symbols = tried_symbols(&cut.parts.skills, effects)?;
    let inputs: Vec<PartitionInput<'_>> = (0..cut.parts.len())
        .map(|i| {
            let (k, _) = cut.parts.place(i);
            let sp = &cut.parts.skills[k];
            let part = cut.parts.part(i);
            let starts = sp.data.before.select(Axis(0), &part.samples);
            // A piece whose θ box was found on half the tries is judged by the other half.
            let held_out = cut.cut_by[i]
                .iter()
                .any(|c| c.held_out && c.theta_box.as_ref() == Some(&part.theta_range));
            PartitionInput {
                index: i,
                skill: sp.data.skill,
                theta_range: searched[i].range.clone(),
                precondition: cut.preconditions[i].as_ref(),
                reference_state: reference_state.clone(),
                start_states: starts
                    .slice(ndarray::s![..starts.nrows().min(64), ..])
                    .to_owned(),
                tried_symbols: &tried_symbols[k],
                tries: tries(sp, part, &searched[i], held_out),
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
    let _s = tracing::info_span!("operators").entered();
    let builder = setup.operator_builder();
    let built = builder
        .build(&inputs, &effects.factors, &effects.groundings, pipe.seed)
        .map_err(|e| Error::stage_failed(Stage::Operators, "building operators", e))?;
    let warnings = unbuilt_warnings(data, cut, &built.unbuilt, builder.min_probability());
    Ok(Operators {
        operators: built.operators,
        warnings,
    })
}

/// One [`LearnWarning::NoOperator`] per skill with partitions left without an operator, in
/// skill order: its partitions, their samples, and the best combination over all of them.
fn unbuilt_warnings(
    data: &Dataset,
    cut: &CutPartitions,
    unbuilt: &[Unbuilt],
    min_probability: f64,
) -> Vec<LearnWarning> {
    let mut per_skill: std::collections::BTreeMap<usize, Vec<&Unbuilt>> = Default::default();
    for u in unbuilt {
        per_skill
            .entry(cut.parts.place(u.partition).0)
            .or_default()
            .push(u);
    }
    per_skill
        .into_iter()
        .map(|(k, list)| {
            // The per-skill lists are never empty; the first of equal bests is kept.
            let best = list
                .iter()
                .skip(1)
                .fold(list[0], |a, &b| if b.best > a.best { b } else { a });
            LearnWarning::NoOperator {
                skill: data.skills()[cut.parts.skills[k].data.skill.index()]
                    .name
                    .clone(),
                partitions: list.iter().map(|u| u.partition).collect(),
                samples: list
                    .iter()
                    .map(|u| cut.parts.part(u.partition).samples.len())
                    .sum(),
                best: best.best,
                symbols: best
                    .symbols
                    .iter()
                    .map(|s| format!("symbol_{}", s.0))
                    .collect(),
                min_probability,
                vetoed: list.iter().map(|u| u.vetoed).sum(),
            }
        })
        .collect()
}

/// The tries of a partition's skill that bear on it: those with θ in its searched range, those
/// where the skill could not run, and its own samples, each with its outcome in the partition.
/// For a piece whose θ box was found on the searching half of the tries (`held_out`,
/// [`intersect::PairCut::held_out`]), only the judging half's ([`intersect::cuts::judges`]).
fn tries(
    sp: &SkillPartitions,
    part: &pamdp_core::Partition,
    searched: &ThetaChoice,
    held_out: bool,
) -> Vec<Try> {
    let mut outcome_of: Vec<Option<usize>> = vec![None; sp.data.len()];
    for (o, out) in part.outcomes.iter().enumerate() {
        for &j in &out.samples {
            outcome_of[j] = Some(o);
        }
    }
    (0..sp.data.len())
        .filter(|&j| !held_out || intersect::cuts::judges(j))
        .filter_map(|j| {
            let in_range =
                !sp.data.executed[j] || searched.range.contains(&sp.data.theta.row(j).to_vec());
            (in_range || outcome_of[j].is_some()).then_some(Try {
                start: j,
                outcome: outcome_of[j],
                in_range,
            })
        })
        .collect()
}

/// Every try of every skill in symbols (per skill, per try, the symbol of each factor nearest
/// its start state), so that each operator can be checked against what the data saw in the
/// combinations it is grounded in (`OperatorParams::prior_tries`). The nearest-sample search
/// runs on at most [`THIN_SAMPLES`] samples of each symbol. Many tries share a start state
/// (every option that could not run at a decision records the same one, for every skill), so
/// each distinct state is described once.
fn tried_symbols(
    skills: &[SkillPartitions],
    effects: &Effects,
) -> Result<Vec<Vec<Vec<usize>>>, Error> {
    let thinned: Vec<SymbolGrounding> = effects
        .groundings
        .iter()
        .map(|g| g.thinned(THIN_SAMPLES))
        .collect();
    let thin_index = SymbolIndex::new(&effects.factors, &thinned);
    let befores: Vec<_> = skills.iter().map(|sp| sp.data.before.view()).collect();
    let all = ndarray::concatenate(Axis(0), &befores)
        .map_err(|e| Error::stage_failed(Stage::Operators, "pooling the start states", e))?;
    let rows = pamdp_core::DistinctRows::new(all.view());
    let described: Vec<Vec<usize>> = (0..rows.distinct().nrows())
        .into_par_iter()
        .map(|k| {
            let s = rows.distinct().row(k).to_vec();
            (0..effects.factors.len())
                .map(|f| thin_index.nearest(f, &s).unwrap_or(usize::MAX))
                .collect()
        })
        .collect();
    let mut of_row = rows.of_row().iter();
    Ok(skills
        .iter()
        .map(|sp| {
            of_row
                .by_ref()
                .take(sp.data.len())
                .map(|&k| described[k].clone())
                .collect()
        })
        .collect())
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}
