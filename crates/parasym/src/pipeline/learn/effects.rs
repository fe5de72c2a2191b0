//! Stage 3 of `learn`, effects and symbols (§IV-A2): each outcome's next states on each factor
//! it changes, and the episodes' start states, are grounding sets of distributional symbols,
//! and alike sets merge into one symbol. The factors are the variables that change together.
//!
//! This file wires the stage: it gathers the sets from the partitions and the data, and the
//! cuts' sides and acceptances. What keeps two sets apart (initiation cells, a cut's sides) and
//! the merging itself are `density::symbols`'s.

use ndarray::Axis;
use pamdp_core::{Dataset, SymbolId, ThetaRange};

use super::cuts::CutPartitions;
use super::model::StartSituation;
use super::partition::{Partitioned, Setup};
use crate::pipeline::factors::{Factor, factor_of, factors};
use crate::pipeline::symbols::{
    GroundingSet, Source, SymbolGrounding, apart_across_cuts, build_symbols, by_cell, set_cells,
};
use crate::pipeline::{Error, Pipeline, Stage};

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
/// [`apart_across_cuts`]).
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
    let (sets, start_members) = grounding_sets(data, parts, &factors, setup, &starts)?;
    let cell_of = set_cells(&parts.cells, &factors, &sets);
    let unit = setup.cluster_unit();
    let _s = tracing::info_span!("effects", sets = sets.len()).entered();
    let ranges: Vec<ThetaRange> = (0..parts.len())
        .map(|i| parts.part(i).theta_range.clone())
        .collect();
    let sides = cut_sides(&cut.cut_by, &ranges, &sets);
    let accepted = acceptance(cut, &sets, &sides);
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

/// The mean acceptance of each cut's o_j over each set's outcome (its next states), for the
/// sets a cut gives a side; computed once per outcome and o_j, though an outcome has a set on
/// each factor it changes.
fn acceptance(
    cut: &CutPartitions,
    sets: &[GroundingSet],
    sides: &[std::collections::BTreeMap<usize, bool>],
) -> Vec<std::collections::BTreeMap<usize, f64>> {
    let mut mean_acceptance: std::collections::BTreeMap<(usize, usize, usize), f64> =
        Default::default();
    sets.iter()
        .zip(sides)
        .map(|(set, side)| match set.source {
            Source::Effect { partition, outcome } => side
                .keys()
                .map(|&next| {
                    let mean = *mean_acceptance
                        .entry((partition, outcome, next))
                        .or_insert_with(|| {
                            let rows = &cut.parts.part(partition).outcomes[outcome].samples;
                            let after = cut.parts.data(partition).after.select(Axis(0), rows);
                            let pre = cut.preconditions[next].probabilities(after.view());
                            pre.iter().sum::<f64>() / pre.len().max(1) as f64
                        });
                    (next, mean)
                })
                .collect(),
            Source::Start => Default::default(),
        })
        .collect()
}

/// For each grounding set, which side of each intersection cut its partition lies on: per next
/// partition o_j that cut a partition, +1 when the set's partition is the piece after which o_j
/// can run, −1 when it is a piece after which o_j cannot; start sets and partitions no cut made
/// have no side. Two sets on opposite sides of one o_j's cut whose next states o_j's
/// precondition accepts differently (mean acceptance apart by `min_gain`) are not one symbol;
/// see [`symbols`].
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

/// The grounding sets: per factor, the start states (the first state of every episode) cut into
/// the setup's start clusters (noise left out; all of them when all are noise), each split by initiation
/// cell ([`by_cell`]), then every outcome's next states on each factor it changes.
fn grounding_sets(
    data: &Dataset,
    parts: &Partitioned,
    factors: &[Factor],
    setup: &Setup<'_>,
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
        let found = setup.start_clusterer().clusters(rows.view()).map_err(|e| {
            Error::stage_failed(
                Stage::Effects,
                format!(
                    "clustering the start states on factor {f} ({} variables)",
                    factor.variables.len()
                ),
                e,
            )
        })?;
        let mut clusters = found;
        if clusters.is_empty() {
            clusters = vec![(0..rows.nrows()).collect()];
        }
        let unit = setup.cluster_unit();
        for members in by_cell(&parts.cells, &factor.variables, &rows, clusters, unit) {
            members_of.push(members.clone());
            sets.push(GroundingSet {
                factor: f,
                samples: rows.select(Axis(0), &members),
                source: Source::Start,
            });
        }
    }
    for i in 0..parts.len() {
        let data = parts.data(i);
        for (o, out) in parts.part(i).outcomes.iter().enumerate() {
            let mut fs: Vec<usize> = out
                .mask
                .iter()
                .filter_map(|&v| factor_of(factors, v))
                .collect();
            fs.sort_unstable();
            fs.dedup();
            for f in fs {
                let rows = data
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
