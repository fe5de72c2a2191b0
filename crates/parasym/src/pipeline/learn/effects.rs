//! Stage 3 of `learn`, effects and symbols (§IV-A2): each outcome's next states on each factor
//! it changes, and the episodes' start states, are grounding sets of distributional symbols,
//! and alike sets merge into one symbol. The factors are the variables that change together.
//!
//! This file wires the stage: the sets are gathered from the partitions and the data, and the
//! cuts' sides and acceptances read, by `density::sets`; what keeps two sets apart (initiation
//! cells, a cut's sides) and the merging itself are `density::symbols`'s.

use density::sets::{GroundingSets, acceptance, cut_sides, grounding_sets};
use pamdp_core::{Dataset, PreconditionModel, ThetaRange};

use super::cuts::CutPartitions;
use super::model::StartSituation;
use super::partition::Setup;
use crate::pipeline::factors::{Factor, factors};
use crate::pipeline::symbols::{SymbolGrounding, apart_across_cuts, build_symbols, set_cells};
use crate::pipeline::{Error, Pipeline};

/// The symbols and what they were built from.
pub(crate) struct Effects {
    pub(crate) factors: Vec<Factor>,
    /// The row of each episode's first state.
    pub(crate) starts: Vec<usize>,
    /// The grounding sets (the start clusters per factor, then every outcome's next states on
    /// each factor it changes) and the episodes of each start set.
    pub(crate) sets: GroundingSets,
    /// The symbols.
    pub(crate) groundings: Vec<SymbolGrounding>,
    /// Per grounding set, its symbol.
    pub(crate) of_set: Vec<usize>,
}

/// Stage 3: the factors of the partitions' effect masks, the grounding sets, and the symbols
/// the setup's merger makes of them. Two sets in different initiation cells of their factor
/// ([`set_cells`]) stay two symbols, and so do two effect sets on opposite sides of one
/// intersection cut that the cut's next precondition tells apart ([`cut_sides`],
/// [`acceptance`], [`apart_across_cuts`]).
pub(super) fn symbols(
    pipe: &Pipeline,
    setup: &Setup<'_>,
    cut: &CutPartitions,
) -> Result<Effects, Error> {
    let data = setup.data();
    let parts = &cut.parts;
    let masks: Vec<Vec<usize>> = (0..parts.len())
        .flat_map(|i| parts.part(i).outcomes.iter().map(|o| o.mask.clone()))
        .collect();
    let factors = factors(data.state_space().dim(), &masks);
    let starts = data.episode_starts();
    let unit = setup.cluster_unit();
    let pairs = parts.pairs();
    let grounding = grounding_sets(
        data,
        &pairs,
        &factors,
        &starts,
        setup.start_clusterer(),
        &parts.cells,
        unit,
    )?;
    let sets = &grounding.sets;
    let cell_of = set_cells(&parts.cells, &factors, sets);
    let _s = tracing::info_span!("effects", sets = sets.len()).entered();
    let ranges: Vec<ThetaRange> = (0..parts.len())
        .map(|i| parts.part(i).theta_range.clone())
        .collect();
    let sides = cut_sides(&cut.cut_by, &ranges, sets);
    let preconditions: Vec<&dyn PreconditionModel> =
        cut.preconditions.iter().map(|m| m.as_ref()).collect();
    let accepted = acceptance(&pairs, &preconditions, sets, &sides);
    let min_gain = cut.min_gain;
    let apart = |a: usize, b: usize| {
        cell_of[a].apart(&cell_of[b], unit) || apart_across_cuts(&sides, &accepted, min_gain, a, b)
    };
    let (groundings, of_set) = build_symbols(
        sets,
        factors.len(),
        setup.merger(),
        pipe.min_partition_samples,
        &apart,
    )?;
    Ok(Effects {
        factors,
        starts,
        sets: grounding,
        groundings,
        of_set,
    })
}

/// The situations the episodes start in ([`density::sets::start_situations`]), most common
/// first.
pub(super) fn start_situations(data: &Dataset, effects: &Effects) -> Vec<StartSituation> {
    density::sets::start_situations(
        data,
        &effects.starts,
        &effects.factors,
        &effects.sets,
        &effects.groundings,
        &effects.of_set,
    )
    .into_iter()
    .map(|(symbols, episodes)| StartSituation { symbols, episodes })
    .collect()
}
