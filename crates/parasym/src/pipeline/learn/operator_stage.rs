//! Stages 4 and 5 of `learn`: the θ search per partition (§III), and the probabilistic
//! operators built from each partition's precondition, θ range and outcomes (§IV-A3).

use ndarray::Axis;
use pamdp_core::{Dataset, Operator, OutcomeSymbols, PartitionInput, SymbolId, Unbuilt};
use rayon::prelude::*;

use super::cuts::CutPartitions;
use super::effects::Effects;
use super::model::LearnWarning;
use super::partition::Setup;
use crate::pipeline::symbols::Source;
use crate::pipeline::theta::ThetaChoice;
use crate::pipeline::{Error, Pipeline, Stage};
use density::operators::{partition_tries, tried_symbols};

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
    for (i, s) in effects.sets.sets.iter().enumerate() {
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
    let befores: Vec<_> = (cut.parts.skills.iter())
        .map(|sp| sp.data.before.view())
        .collect();
    let tried_symbols = tried_symbols(&befores, &effects.factors, &effects.groundings)
        .map_err(|e| Error::stage_failed(Stage::Operators, "pooling the start states", e))?;
    let inputs: Vec<PartitionInput<'_>> = (0..cut.parts.len())
        .map(|i| {
            let (k, _) = cut.parts.place(i);
            let sp = &cut.parts.skills[k];
            let part = cut.parts.part(i);
            let starts = sp.data.before.select(Axis(0), &part.samples);
            // A piece whose θ box was found on half the tries is judged by the other half
            // ([`intersect::PairCut::held_out`], [`intersect::cuts::judges`]).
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
                tries: partition_tries(&sp.data, part, &searched[i].range, |j| {
                    !held_out || intersect::cuts::judges(j)
                }),
                thetas: sp.data.theta.view(),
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

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}
