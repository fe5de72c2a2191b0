//! Stage 3 of `learn`, effects and symbols (§IV-A2): each outcome's next states on each factor
//! it changes, and the episodes' start states, are grounding sets of distributional symbols,
//! and alike sets merge into one symbol. The factors are the variables that change together.
//!
//! This file wires the stage: the sets are gathered from the partitions and the data, and the
//! cuts' sides and acceptances read, by `density::sets`; what keeps two sets apart (initiation
//! cells, a cut's sides) and the merging itself are `density::symbols`'s.

use density::sets::{GroundingSets, acceptance, cut_sides, grounding_sets};
use pamdp_core::{Dataset, PreconditionModel, SymbolId, ThetaRange};

use super::cuts::CutPartitions;
use super::model::StartSituation;
use super::partition::Setup;
use crate::pipeline::factors::{Factor, factors};
use crate::pipeline::symbols::{
    GroundingSet, Source, SymbolGrounding, apart_across_cuts, build_symbols, set_cells,
};
use crate::pipeline::{Error, Pipeline};

/// The symbols and what they were built from.
pub(crate) struct Effects {
    pub(crate) factors: Vec<Factor>,
    /// The row of each episode's first state.
    pub(crate) starts: Vec<usize>,
    /// The grounding sets: the start clusters per factor, then every outcome's next states on
    /// each factor it changes.
    pub(crate) sets: Vec<GroundingSet>,
    /// Per grounding set, the episodes (indices into `starts`) of a start set; empty for an
    /// effect's.
    pub(crate) start_members: Vec<Vec<usize>>,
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
    let GroundingSets {
        sets,
        start_members,
    } = grounding_sets(
        data,
        &pairs,
        &factors,
        &starts,
        setup.start_clusterer(),
        &parts.cells,
        unit,
    )?;
    let cell_of = set_cells(&parts.cells, &factors, &sets);
    let _s = tracing::info_span!("effects", sets = sets.len()).entered();
    let ranges: Vec<ThetaRange> = (0..parts.len())
        .map(|i| parts.part(i).theta_range.clone())
        .collect();
    let sides = cut_sides(&cut.cut_by, &ranges, &sets);
    let preconditions: Vec<&dyn PreconditionModel> =
        cut.preconditions.iter().map(|m| m.as_ref()).collect();
    let accepted = acceptance(&pairs, &preconditions, &sets, &sides);
    let min_gain = cut.min_gain;
    let apart = |a: usize, b: usize| {
        cell_of[a].apart(&cell_of[b], unit) || apart_across_cuts(&sides, &accepted, min_gain, a, b)
    };
    let (groundings, of_set) = build_symbols(
        &sets,
        factors.len(),
        setup.merger(),
        pipe.min_partition_samples,
        &apart,
    )?;
    Ok(Effects {
        factors,
        starts,
        sets,
        start_members,
        groundings,
        of_set,
    })
}

/// The situations the episodes start in: per episode, the symbol of each factor holding its
/// first state (the symbol of the start cluster it fell in, or, for a start DBSCAN called
/// noise, the nearest symbol), counted and ordered most common first (ties by symbols).
pub(super) fn start_situations(data: &Dataset, effects: &Effects) -> Vec<StartSituation> {
    let Effects {
        factors,
        starts,
        sets,
        start_members: members_of,
        groundings,
        of_set,
    } = effects;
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
