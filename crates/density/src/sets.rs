//! The grounding sets of a model's symbols (§IV-A2), gathered from the partitions and the data:
//! per factor, the episodes' start states clustered into start situations (a
//! [`StartClusterer`]) and split by initiation cell ([`by_cell`]), then every partition
//! outcome's next states on each factor it changes ([`grounding_sets`]). What keeps two sets of
//! one factor apart across an intersection cut is read here too: the side of each cut a set's
//! partition lies on ([`cut_sides`]) and how the cut's next precondition accepts the set's next
//! states ([`acceptance`]); [`apart_across_cuts`](crate::symbols::apart_across_cuts) decides.

use std::collections::BTreeMap;

use ndarray::Axis;
use pamdp_core::{
    Dataset, PairCut, Partition, PreconditionModel, SkillData, StartClusterer, SymbolId, ThetaRange,
};

use crate::SymbolError;
use crate::factors::{Factor, factor_of};
use crate::symbols::{GroundingSet, Source, SymbolGrounding, SymbolIndex, by_cell};

/// The grounding sets of a model, and which episodes each start set holds.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundingSets {
    /// The start clusters per factor, then every outcome's next states on each factor it
    /// changes.
    pub sets: Vec<GroundingSet>,
    /// Per set, the episodes (indices into the `starts` given) of a start set; empty for an
    /// effect's.
    pub start_members: Vec<Vec<usize>>,
}

/// The grounding sets: per factor, the start states (the rows `starts` of `data`, each
/// episode's first) cut into `clusterer`'s clusters (noise left out; all of them when all are
/// noise), each split by initiation cell ([`by_cell`], spreads wider than `unit`), then every
/// outcome of every partition of `parts` (its skill's data and the partition, in the model's
/// order) on each factor it changes.
///
/// # Errors
/// [`SymbolError::StartClusters`] when the clusterer fails on a factor.
pub fn grounding_sets(
    data: &Dataset,
    parts: &[(&SkillData, &Partition)],
    factors: &[Factor],
    starts: &[usize],
    clusterer: &dyn StartClusterer,
    cells: &partition::Cells,
    unit: f64,
) -> Result<GroundingSets, SymbolError> {
    let mut out = GroundingSets {
        sets: Vec::new(),
        start_members: Vec::new(),
    };
    for (f, factor) in factors.iter().enumerate() {
        let rows = data
            .before()
            .select(Axis(0), starts)
            .select(Axis(1), &factor.variables);
        if rows.nrows() == 0 {
            continue;
        }
        let mut clusters =
            clusterer
                .clusters(rows.view())
                .map_err(|source| SymbolError::StartClusters {
                    factor: f,
                    variables: factor.variables.len(),
                    source,
                })?;
        if clusters.is_empty() {
            clusters = vec![(0..rows.nrows()).collect()];
        }
        for members in by_cell(cells, &factor.variables, &rows, clusters, unit) {
            out.sets.push(GroundingSet {
                factor: f,
                samples: rows.select(Axis(0), &members),
                source: Source::Start,
            });
            out.start_members.push(members);
        }
    }
    for (i, (data, part)) in parts.iter().enumerate() {
        for (o, outcome) in part.outcomes.iter().enumerate() {
            let mut fs: Vec<usize> = outcome
                .mask
                .iter()
                .filter_map(|&v| factor_of(factors, v))
                .collect();
            fs.sort_unstable();
            fs.dedup();
            for f in fs {
                let rows = data
                    .after
                    .select(Axis(0), &outcome.samples)
                    .select(Axis(1), &factors[f].variables);
                if rows.nrows() > 0 {
                    out.start_members.push(Vec::new());
                    out.sets.push(GroundingSet {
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
    Ok(out)
}

/// For each grounding set, which side of each intersection cut its partition lies on: per next
/// partition o_j that cut a partition (`cut_by[i]`, the cuts behind partition `i`, whose θ
/// range is `ranges[i]`), `true` when the set's partition is the piece after which o_j can run,
/// `false` when it is a piece after which o_j cannot; start sets and partitions no cut made
/// have no side. Two sets on opposite sides of one o_j's cut whose next states o_j's
/// precondition accepts differently are not one symbol
/// ([`apart_across_cuts`](crate::symbols::apart_across_cuts)).
pub fn cut_sides(
    cut_by: &[Vec<PairCut>],
    ranges: &[ThetaRange],
    sets: &[GroundingSet],
) -> Vec<BTreeMap<usize, bool>> {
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

/// The mean acceptance of each cut's o_j (`preconditions[next]`) over each set's outcome (its
/// next states in `parts`), for the sets a cut gives a side (`sides`, [`cut_sides`]); computed
/// once per outcome and o_j, though an outcome has a set on each factor it changes.
pub fn acceptance(
    parts: &[(&SkillData, &Partition)],
    preconditions: &[&dyn PreconditionModel],
    sets: &[GroundingSet],
    sides: &[BTreeMap<usize, bool>],
) -> Vec<BTreeMap<usize, f64>> {
    let mut mean_acceptance: BTreeMap<(usize, usize, usize), f64> = Default::default();
    sets.iter()
        .zip(sides)
        .map(|(set, side)| match set.source {
            Source::Effect { partition, outcome } => side
                .keys()
                .map(|&next| {
                    let mean = *mean_acceptance
                        .entry((partition, outcome, next))
                        .or_insert_with(|| {
                            let (data, part) = parts[partition];
                            let rows = &part.outcomes[outcome].samples;
                            let after = data.after.select(Axis(0), rows);
                            let pre = preconditions[next].probabilities(after.view());
                            pre.iter().sum::<f64>() / pre.len().max(1) as f64
                        });
                    (next, mean)
                })
                .collect(),
            Source::Start => Default::default(),
        })
        .collect()
}

/// The situations the episodes start in: per episode (its first state the row `starts[j]` of
/// `data`), the symbol of each factor holding its first state (the symbol `of_set` gives the
/// start set of `sets` it fell in, or, for a start state the clustering called noise, the
/// nearest of `symbols`), counted; each situation (its symbols, ascending) with its number of
/// episodes, most common first (ties by symbols).
pub fn start_situations(
    data: &Dataset,
    starts: &[usize],
    factors: &[Factor],
    sets: &GroundingSets,
    symbols: &[SymbolGrounding],
    of_set: &[usize],
) -> Vec<(Vec<SymbolId>, usize)> {
    let mut symbol = vec![vec![None; factors.len()]; starts.len()];
    for (i, members) in sets.start_members.iter().enumerate() {
        if sets.sets[i].source == Source::Start {
            for &j in members {
                symbol[j][sets.sets[i].factor] = Some(of_set[i]);
            }
        }
    }
    let index = SymbolIndex::new(factors, symbols);
    let mut counts: BTreeMap<Vec<SymbolId>, usize> = Default::default();
    for (j, &row) in starts.iter().enumerate() {
        let state = data.before().row(row).to_vec();
        let mut symbols: Vec<SymbolId> = (0..factors.len())
            .filter_map(|f| symbol[j][f].or_else(|| index.nearest(f, &state)))
            .map(|s| SymbolId(s as u32))
            .collect();
        symbols.sort();
        *counts.entry(symbols).or_default() += 1;
    }
    let mut out: Vec<(Vec<SymbolId>, usize)> = counts.into_iter().collect();
    out.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    out
}
