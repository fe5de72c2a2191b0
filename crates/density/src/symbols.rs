//! Symbols from grounding sets: each partition outcome's next states on a factor, and the start
//! states on a factor, are candidate distributional symbols (§II-B); sets the pipeline's
//! [`pamdp_core::SymbolMerger`] groups become one symbol (§IV-A2: "If they are not
//! [significantly different], their grounding sets are merged into a single symbol"). The
//! default merger groups the sets that lie in one situation at the clustering scale
//! ([`SituationMerger`](crate::SituationMerger)); the paper's two-sample KS test is
//! [`KsMerger`](crate::KsMerger).
//!
//! A state reads as the symbol of each factor with a grounding sample nearest it
//! ([`SymbolIndex`]); that is how an operator's precondition, a goal and a particle carried
//! through the data's images ([`crate::images`]) are read in symbols.
//!
//! Sets the merger groups can still be kept apart ([`build_symbols`]'s `apart`): two sets of one
//! factor in different initiation cells of a variable on which they spread wider than the
//! clustering scale ([`set_cells`], [`SetCells::apart`]; start sets are split by cell when they
//! are made, [`by_cell`]), and two effect sets on opposite sides of one intersection cut whose
//! next precondition accepts them differently ([`apart_across_cuts`]).

use ndarray::{Array2, ArrayView2, Axis};
use rayon::prelude::*;

use crate::SymbolError;
use pamdp_core::grounding::Factor;

pub use pamdp_core::grounding::{Source, SymbolGrounding};

/// Samples of the variables of one factor, from one source.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundingSet {
    /// The factor's index.
    pub factor: usize,
    /// One row per sample, one column per variable of the factor.
    pub samples: Array2<f64>,
    /// Where the samples came from.
    pub source: Source,
}

/// The samples per symbol a try's start state is read against when operators are counted
/// ([`SymbolGrounding::thinned`]); a plan carried through the images reads every sample.
pub const THIN_SAMPLES: usize = 64;

pub use pamdp_core::SymbolMerger;

/// Builds the symbols: per factor, in factor order, merge that factor's sets and make one symbol
/// per group, groups ordered by their first set. Returns the symbols and, for each input set, the
/// symbol it went into.
///
/// Sets with fewer than `min_samples` samples take no part in the tests: a test on a handful of
/// samples finds no difference from anything, so such a set would join every group and chain
/// distinct distributions into one. Each joins instead the group of its factor whose mean is
/// nearest (in units of the factor's pooled standard deviation); only when a factor has no
/// larger set are its small sets merged among themselves. A small set never joins a group
/// holding a set it is apart from; with no other group left, it starts one.
///
/// Sets that `apart(a, b)` says a precondition tells apart (indices into `sets`) are never one
/// symbol, whatever the merger says: a group of the merger is split by complete linkage, each
/// set joining the first part none of whose members it is apart from. The learner's `apart`
/// holds for the effects of two pieces of partitions on opposite sides of one intersection cut
/// (a next skill can run after the one and not after the other, as measured on the data; see
/// `intersect::cuts`); `&|_, _| false` trusts the merger.
///
/// # Errors
/// [`SymbolError::Merger`] with the merger's error; [`SymbolError::SetRepeated`] or
/// [`SymbolError::SetLost`] if it repeats or loses a set; [`SymbolError::Pooling`] if a
/// group's sets do not have the same number of variables.
pub fn build_symbols(
    sets: &[GroundingSet],
    n_factors: usize,
    merger: &dyn SymbolMerger,
    min_samples: usize,
    apart: &(dyn Fn(usize, usize) -> bool + Sync),
) -> Result<(Vec<SymbolGrounding>, Vec<usize>), SymbolError> {
    let mut symbols = Vec::new();
    let mut of_set = vec![usize::MAX; sets.len()];
    for f in 0..n_factors {
        let members: Vec<usize> = (0..sets.len()).filter(|&i| sets[i].factor == f).collect();
        if members.is_empty() {
            continue;
        }
        let (large, small): (Vec<usize>, Vec<usize>) = members
            .iter()
            .partition(|&&i| sets[i].samples.nrows() >= min_samples);
        let tested = if large.is_empty() {
            members.clone()
        } else {
            large
        };
        let mut group_sets: Vec<Vec<usize>> = merged_groups(sets, &tested, merger)?
            .into_iter()
            .flat_map(|g| split_apart(g, apart))
            .collect();
        group_sets.sort();
        if tested.len() < members.len() {
            join_nearest(sets, &members, &small, &mut group_sets, apart);
        }
        for mut g in group_sets {
            g.sort_unstable();
            let parts = views(sets, &g);
            let samples = ndarray::concatenate(Axis(0), &parts).map_err(SymbolError::Pooling)?;
            for &i in &g {
                of_set[i] = symbols.len();
            }
            symbols.push(SymbolGrounding {
                factor: f,
                samples,
                sources: g.iter().map(|&i| sets[i].source).collect(),
            });
        }
    }
    Ok((symbols, of_set))
}

/// The merger's groups of the sets `tested` (indices into `sets`), each sorted, in order of
/// their first set.
///
/// # Errors
/// As [`build_symbols`], but for pooling.
fn merged_groups(
    sets: &[GroundingSet],
    tested: &[usize],
    merger: &dyn SymbolMerger,
) -> Result<Vec<Vec<usize>>, SymbolError> {
    let mut groups = merger.groups(&views(sets, tested))?;
    for g in &mut groups {
        g.sort_unstable();
    }
    groups.sort();
    let mut seen = vec![false; tested.len()];
    let mut out = Vec::with_capacity(groups.len());
    for g in groups {
        let mut ids = Vec::with_capacity(g.len());
        for j in g {
            if j >= tested.len() || std::mem::replace(&mut seen[j], true) {
                return Err(SymbolError::SetRepeated { set: j });
            }
            ids.push(tested[j]);
        }
        out.push(ids);
    }
    if seen.iter().any(|s| !s) {
        return Err(SymbolError::SetLost);
    }
    Ok(out)
}

/// A group split by complete linkage on `apart`: each set joins the first part none of whose
/// members it is apart from.
fn split_apart(
    group: Vec<usize>,
    apart: &(dyn Fn(usize, usize) -> bool + Sync),
) -> Vec<Vec<usize>> {
    let mut parts: Vec<Vec<usize>> = Vec::new();
    for i in group {
        match parts
            .iter_mut()
            .find(|part| part.iter().all(|&j| !apart(i, j)))
        {
            Some(part) => part.push(i),
            None => parts.push(vec![i]),
        }
    }
    parts
}

/// Each of the `small` sets joins the group whose mean is nearest its own (in units of the
/// pooled standard deviation of the factor's sets `members`) among the groups holding no set
/// it is apart from; with none left, it starts a group.
fn join_nearest(
    sets: &[GroundingSet],
    members: &[usize],
    small: &[usize],
    group_sets: &mut Vec<Vec<usize>>,
    apart: &(dyn Fn(usize, usize) -> bool + Sync),
) {
    let scale = pooled_moments(&views(sets, members)).1;
    let mut means: Vec<Vec<f64>> = group_sets
        .iter()
        .map(|g| pooled_moments(&views(sets, g)).0)
        .collect();
    for &i in small {
        let m = pooled_moments(&views(sets, &[i])).0;
        let nearest = (0..group_sets.len())
            .filter(|&k| group_sets[k].iter().all(|&j| !apart(i, j)))
            .map(|k| {
                let d: f64 = m
                    .iter()
                    .zip(&means[k])
                    .zip(&scale)
                    .map(|((a, b), s)| ((a - b) / s).powi(2))
                    .sum();
                (k, d)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
            .map(|(k, _)| k);
        match nearest {
            Some(k) => group_sets[k].push(i),
            None => {
                group_sets.push(vec![i]);
                means.push(m);
            }
        }
    }
}

/// Per-column mean and pooled standard deviation (floored at 10⁻⁶) of the rows of several
/// matrices with the same columns. Each column is summed on its own, its values in row order.
fn pooled_moments(parts: &[ArrayView2<'_, f64>]) -> (Vec<f64>, Vec<f64>) {
    let cols = parts.first().map_or(0, |p| p.ncols());
    let n = parts.iter().map(|p| p.nrows()).sum::<usize>().max(1) as f64;
    // Adds f(x) over column `c` of every part, in order.
    let sum = |c: usize, f: &dyn Fn(f64) -> f64| {
        let mut total = 0.0;
        for p in parts {
            let column = p.column(c);
            match column.as_slice() {
                Some(xs) => xs.iter().for_each(|&x| total += f(x)),
                None => column.iter().for_each(|&x| total += f(x)),
            }
        }
        total
    };
    let mean: Vec<f64> = (0..cols).map(|c| sum(c, &|x| x) / n).collect();
    let scale = (0..cols)
        .map(|c| {
            let m = mean[c];
            let ss = sum(c, &|x| (x - m).powi(2));
            (ss / n).sqrt().max(1e-6)
        })
        .collect();
    (mean, scale)
}

fn views<'a>(sets: &'a [GroundingSet], ids: &[usize]) -> Vec<ArrayView2<'a, f64>> {
    ids.iter().map(|&i| sets[i].samples.view()).collect()
}

/// A grounding set's place among the initiation cells ([`partition::Cells`]): per variable of
/// its factor that has a bound, the cell most of its samples lie in (of equally many, the
/// lowest) and the range of its values there ([`set_cells`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SetCells(Vec<(usize, f64, f64)>);

impl SetCells {
    /// Whether two sets of one factor lie in different cells of a variable on which, taken
    /// together, they spread wider than `unit` (the clustering scale): a bound inside what the
    /// clustering calls one situation does not part its sets.
    pub fn apart(&self, other: &SetCells, unit: f64) -> bool {
        self.0
            .iter()
            .zip(&other.0)
            .any(|(&(ca, la, ha), &(cb, lb, hb))| ca != cb && ha.max(hb) - la.min(lb) > unit)
    }
}

/// Each set's [`SetCells`]. A refined outcome's set lies wholly in one cell; a start set is
/// split by cell when it is made ([`by_cell`]).
pub fn set_cells(
    cells: &partition::Cells,
    factors: &[Factor],
    sets: &[GroundingSet],
) -> Vec<SetCells> {
    sets.iter()
        .map(|set| {
            let vars = &factors[set.factor].variables;
            SetCells(
                (0..vars.len())
                    .filter(|&c| !cells.thresholds(vars[c]).is_empty())
                    .map(|c| {
                        let column = set.samples.column(c);
                        let mut counts: std::collections::BTreeMap<usize, usize> =
                            Default::default();
                        for &x in column {
                            *counts.entry(cells.cell(vars[c], x)).or_default() += 1;
                        }
                        let cell = counts
                            .into_iter()
                            .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
                            .map_or(0, |(k, _)| k);
                        let (lo, hi) = partition::cells::value_range(column.iter().copied());
                        (cell, lo, hi)
                    })
                    .collect(),
            )
        })
        .collect()
}

/// Whether sets `a` and `b` are apart across an intersection cut: per set, `sides` holds the
/// side (per next partition o_j that cut its partition) it lies on and `accepted` o_j's mean
/// acceptance over its samples; the two are apart when they lie on opposite sides of one o_j's
/// cut and o_j's precondition tells them apart (its mean acceptance over them differs by
/// `min_gain`). The same outcome on both sides of a cut, accepted alike, is one situation (the
/// cut came from the sides' different mixes of outcomes).
pub fn apart_across_cuts(
    sides: &[std::collections::BTreeMap<usize, bool>],
    accepted: &[std::collections::BTreeMap<usize, f64>],
    min_gain: f64,
    a: usize,
    b: usize,
) -> bool {
    sides[a].iter().any(|(next, side)| {
        sides[b].get(next).is_some_and(|other| other != side)
            && (accepted[a][next] - accepted[b][next]).abs() >= min_gain
    })
}

/// `clusters` (row indices into `rows`, a factor's values) each split by the initiation cell of
/// its rows on the factor's `variables` that have a bound and on which the cluster spreads
/// wider than `unit`, parts in order of their first row: the start sets of one factor.
pub fn by_cell(
    cells: &partition::Cells,
    variables: &[usize],
    rows: &Array2<f64>,
    clusters: Vec<Vec<usize>>,
    unit: f64,
) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    for members in clusters {
        let cut: Vec<usize> = (0..variables.len())
            .filter(|&c| {
                !cells.thresholds(variables[c]).is_empty()
                    && partition::cells::spread(members.iter().map(|&r| rows[[r, c]])) > unit
            })
            .collect();
        if cut.is_empty() {
            out.push(members);
            continue;
        }
        let key = |r: usize| -> Vec<usize> {
            cut.iter()
                .map(|&c| cells.cell(variables[c], rows[[r, c]]))
                .collect()
        };
        let mut parts: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
        for r in members {
            let k = key(r);
            match parts.iter_mut().find(|(pk, _)| *pk == k) {
                Some((_, m)) => m.push(r),
                None => parts.push((k, vec![r])),
            }
        }
        out.extend(parts.into_iter().map(|(_, m)| m));
    }
    out
}

/// The groundings' samples back in the variables' own units: each variable times its
/// resolution.
pub fn in_units(groundings: &mut [SymbolGrounding], factors: &[Factor], resolution: &[f64]) {
    for g in groundings {
        for (mut col, &v) in g
            .samples
            .columns_mut()
            .into_iter()
            .zip(&factors[g.factor].variables)
        {
            col.mapv_inplace(|x| x * resolution[v]);
        }
    }
}

/// Words for a symbol over `factor`: each variable's mean ± standard deviation, named as in
/// `space`, and its number of samples.
pub fn describe(g: &SymbolGrounding, factor: &Factor, space: &pamdp_core::StateSpace) -> String {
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

/// Whether at least `min_fraction` of `g`'s grounding samples pass `test` (each sample read as
/// the factor's values, one per variable): how a goal region named at planning time is said in
/// the symbols, a symbol satisfying a goal predicate when that share of its samples does. The
/// count stops as soon as the answer is known; `false` for a grounding without samples.
pub fn share_at_least(
    g: &SymbolGrounding,
    min_fraction: f64,
    test: impl Fn(&[f64]) -> bool,
) -> bool {
    let samples = &g.samples;
    let n = samples.nrows();
    let need = min_fraction * n as f64;
    n > 0
        && match samples.as_slice() {
            Some(rows) if samples.ncols() > 0 => {
                reaches(rows.chunks_exact(samples.ncols()).map(&test), n, need)
            }
            _ => reaches(samples.outer_iter().map(|r| test(&r.to_vec())), n, need),
        }
}

/// Whether at least `need` of the `n` flags of `oks` are true, as `count as f64 >= need`: the
/// count stops as soon as it reaches `need`, or as soon as the flags left cannot bring it there.
fn reaches(oks: impl Iterator<Item = bool>, n: usize, need: f64) -> bool {
    let mut ok = 0usize;
    for (i, holds) in oks.enumerate() {
        if holds {
            ok += 1;
            if ok as f64 >= need {
                return true;
            }
        } else if ((ok + n.saturating_sub(i + 1)) as f64) < need {
            return false;
        }
    }
    ok as f64 >= need
}

/// The model's distributional symbols, one per grounding in order: `symbol_{i}` over its
/// factor's variables, described in words ([`describe`]).
pub fn model_symbols(
    groundings: &[SymbolGrounding],
    factors: &[Factor],
    space: &pamdp_core::StateSpace,
) -> Vec<pamdp_core::Symbol> {
    groundings
        .iter()
        .enumerate()
        .map(|(i, g)| pamdp_core::Symbol {
            id: pamdp_core::SymbolId(i as u32),
            name: format!("symbol_{i}"),
            kind: pamdp_core::SymbolKind::Distributional,
            variables: factors[g.factor].variables.clone(),
            description: describe(g, &factors[g.factor], space),
        })
        .collect()
}

/// Finds, for a state, the symbol of each factor that describes it: the one with a grounding
/// sample nearest to the state's values on the factor, distances in units of the factor's pooled
/// standard deviation (so metres and radians weigh alike); of symbols equally near, the lowest.
///
/// [`SymbolIndex::new`] puts each factor's samples into a search structure, so a query looks at
/// a few samples instead of every one: a factor of one variable keeps its distinct values sorted
/// (a binary search, then a walk outwards while the distance does not grow), a factor of more a
/// kd-tree ([`partition::kd_tree::KdTree::nearest_scaled`]). A model learned from 10⁶ catapult
/// shots holds about 270,000 samples per factor, and reading the symbols of its 1,000 kept
/// start states took 9 s by testing every sample. Both structures give exactly the answer of
/// testing every sample in the same arithmetic, ties included. [`SymbolIndex::unindexed`] tests
/// every sample, for a caller asking about one state.
#[derive(Clone, Debug)]
pub struct SymbolIndex {
    factors: Vec<FactorIndex>,
}

/// One factor's symbols and how its nearest sample is found.
#[derive(Clone, Debug)]
struct FactorIndex {
    /// The factor's variables.
    vars: Vec<usize>,
    /// Its lowest symbol, the one a state with a missing value reads as; `None` without
    /// symbols.
    first: Option<usize>,
    /// The scale of each variable.
    scale: Vec<f64>,
    /// How its nearest sample is found.
    search: Search,
}

/// How a factor's nearest sample is found. Each variant holds the samples in the form it
/// searches; all give the answer of [`Search::Every`].
#[derive(Clone, Debug)]
enum Search {
    /// Every sample is tested: the samples, symbol by symbol in ascending order, one row each,
    /// and the symbol of each row.
    Every(Array2<f64>, Vec<usize>),
    /// One variable: the distinct values, ascending, each with the lowest symbol holding it.
    Sorted(SortedValues),
    /// Several: a kd-tree over the samples, and the symbol of each of its rows.
    Tree(partition::kd_tree::KdTree, Vec<usize>),
}

impl Search {
    /// A search over `points` (their symbols `owner`) at `scale`: the sorted values or a
    /// kd-tree when `indexed`, there are more than a leaf's worth of samples and samples and
    /// scales are finite (scales positive, as the kd-tree's query needs), else testing every
    /// one.
    fn new(points: Array2<f64>, owner: Vec<usize>, scale: &[f64], indexed: bool) -> Self {
        if !indexed
            || points.nrows() <= LEAF_SIZE
            || points.iter().any(|x| !x.is_finite())
            || scale.iter().any(|s| !(s.is_finite() && *s > 0.0))
        {
            return Self::Every(points, owner);
        }
        match partition::kd_tree::KdTree::new(points.view(), LEAF_SIZE) {
            Ok(tree) => Self::Tree(tree, owner),
            Err(_) => Self::Every(points, owner),
        }
    }

    /// For a factor of one variable, the sorted values straight from the groundings' first
    /// columns (`parts`, of the symbols `ids`), the search [`Search::new`] would make of them:
    /// when `indexed`, there are more than a leaf's worth of samples, and samples and scale are
    /// finite (the scale positive). `None` otherwise.
    fn sorted(
        ids: &[usize],
        parts: &[ArrayView2<'_, f64>],
        dim: usize,
        scale: &[f64],
        indexed: bool,
    ) -> Option<Self> {
        let rows: usize = parts.iter().map(|p| p.nrows()).sum();
        let usable = indexed
            && dim == 1
            && rows > LEAF_SIZE
            && parts
                .iter()
                .all(|p| p.ncols() >= 1 && p.column(0).iter().all(|x| x.is_finite()))
            && scale.iter().all(|s| s.is_finite() && *s > 0.0);
        usable.then(|| {
            Self::Sorted(SortedValues::new(distinct_values(
                ids.iter().zip(parts).map(|(&id, p)| (id, p.column(0))),
            )))
        })
    }

    /// The symbol nearest `q` (finite, one value per variable), ties to the lowest symbol;
    /// `None` without samples.
    fn nearest(&self, q: &[f64], scale: &[f64]) -> Option<usize> {
        match self {
            Self::Every(points, owner) => {
                let mut best = (None, f64::INFINITY);
                for (row, &s) in points.outer_iter().zip(owner) {
                    let d = row
                        .iter()
                        .zip(q)
                        .zip(scale)
                        .map(|((x, y), sc)| ((x - y) / sc).powi(2))
                        .sum::<f64>();
                    // Rows come symbol by symbol in ascending order: the first at a distance
                    // wins.
                    if d < best.1 {
                        best = (Some(s), d);
                    }
                }
                best.0
            }
            Self::Tree(tree, owner) => {
                let (row, _) = tree.nearest_scaled(q, scale).ok()?;
                owner.get(row).copied()
            }
            Self::Sorted(sorted) => {
                let (x, sc) = (*q.first()?, *scale.first()?);
                let distance = |v: f64| ((v - x) / sc).powi(2);
                // The distance only grows away from `x` on either side (rounding is monotone),
                // so each side is walked until it passes the best; equal distances on the way
                // are ties, settled by the lower symbol.
                let (values, symbols) = (&sorted.values, &sorted.symbols);
                let start = sorted.first_not_below(x);
                let mut best = (f64::INFINITY, usize::MAX);
                let mut offer = |i: usize| {
                    let (v, s) = (values[i], symbols[i]);
                    let d = distance(v);
                    if d > best.0 {
                        return false;
                    }
                    if d < best.0 || s < best.1 {
                        best = (d, s);
                    }
                    true
                };
                for i in start..values.len() {
                    if !offer(i) {
                        break;
                    }
                }
                for i in (0..start).rev() {
                    if !offer(i) {
                        break;
                    }
                }
                (best.1 != usize::MAX).then_some(best.1)
            }
        }
    }
}

/// Points per kd-tree leaf.
const LEAF_SIZE: usize = 16;

/// A one-variable factor's distinct values, ascending, and the lowest symbol holding each, with
/// every [`FENCE_STRIDE`]-th value kept apart: a search looks through the few fence values, in
/// cache, and then one stretch of values, instead of binary-searching a few megabytes.
#[derive(Clone, Debug)]
struct SortedValues {
    values: Vec<f64>,
    symbols: Vec<usize>,
    fence: Vec<f64>,
}

/// Values per stretch between two fence values of [`SortedValues`].
const FENCE_STRIDE: usize = 64;

impl SortedValues {
    fn new(pairs: Vec<(f64, usize)>) -> Self {
        let (values, symbols): (Vec<f64>, Vec<usize>) = pairs.into_iter().unzip();
        let fence = values.iter().step_by(FENCE_STRIDE).copied().collect();
        Self {
            values,
            symbols,
            fence,
        }
    }

    /// The first position whose value is not below `x` (`values.partition_point(|v| v < x)`).
    fn first_not_below(&self, x: f64) -> usize {
        // Stretch j - 1 holds a value below `x` at its start; stretch j starts at one that is
        // not.
        let j = self.fence.partition_point(|&v| v < x);
        let lo = if j == 0 {
            0
        } else {
            (j - 1) * FENCE_STRIDE + 1
        };
        let hi = (j * FENCE_STRIDE).min(self.values.len());
        lo + self.values[lo..hi.max(lo)].partition_point(|&v| v < x)
    }
}

/// The bits of `x` as a number that orders as [`f64::total_cmp`] orders the values: a negative
/// value's bits all flipped, a positive value's sign bit set.
fn total_order_key(x: f64) -> u64 {
    let bits = x.to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | 1 << 63
    }
}

/// The value whose [`total_order_key`] is `key`.
fn from_total_order_key(key: u64) -> f64 {
    f64::from_bits(if key >> 63 == 1 {
        key & !(1 << 63)
    } else {
        !key
    })
}

/// The distinct values of `runs` (each a symbol and values it holds), ascending in
/// [`f64::total_cmp`]'s order, each with the lowest of the symbols holding it.
///
/// Each run is sorted and deduplicated on its own (plain numbers, [`total_order_key`]) and the
/// runs merged, which costs a fraction of sorting (value, symbol) pairs. More than
/// [`MERGED_RUNS`] runs are sorted as pairs.
fn distinct_values<'a>(
    runs: impl Iterator<Item = (usize, ndarray::ArrayView1<'a, f64>)>,
) -> Vec<(f64, usize)> {
    let runs: Vec<(usize, ndarray::ArrayView1<'a, f64>)> = runs.collect();
    let mut out: Vec<(f64, usize)> = Vec::new();
    // A value met again keeps the lowest symbol.
    let mut push = |key: u64, s: usize| match out.last_mut() {
        Some(last) if total_order_key(last.0) == key => last.1 = last.1.min(s),
        _ => out.push((from_total_order_key(key), s)),
    };
    if runs.len() > MERGED_RUNS {
        let mut pairs: Vec<(u64, usize)> = runs
            .iter()
            .flat_map(|(s, values)| values.iter().map(|&x| (total_order_key(x), *s)))
            .collect();
        pairs.sort_unstable();
        pairs.into_iter().for_each(|(key, s)| push(key, s));
        return out;
    }
    let runs: Vec<(usize, Vec<u64>)> = runs
        .iter()
        .map(|(s, values)| {
            let mut keys: Vec<u64> = values.iter().map(|&x| total_order_key(x)).collect();
            keys.sort_unstable();
            keys.dedup();
            (*s, keys)
        })
        .collect();
    let mut at = vec![0usize; runs.len()];
    loop {
        // The run with the smallest next key, the lowest symbol among equal keys.
        let next = (0..runs.len())
            .filter_map(|r| runs[r].1.get(at[r]).map(|&key| (key, runs[r].0, r)))
            .min();
        let Some((key, s, r)) = next else { break };
        push(key, s);
        at[r] += 1;
    }
    out
}

/// The most runs of one symbol's values [`distinct_values`] merges.
const MERGED_RUNS: usize = 16;

impl SymbolIndex {
    /// The index of `symbols` over `factors`, with a search structure per factor (built in
    /// parallel, one factor a task).
    pub fn new(factors: &[Factor], symbols: &[SymbolGrounding]) -> Self {
        Self::build(factors, symbols, true)
    }

    /// The index of `symbols` over `factors` without search structures: each query tests every
    /// sample, cheaper than building them when only a few states are asked about.
    pub fn unindexed(factors: &[Factor], symbols: &[SymbolGrounding]) -> Self {
        Self::build(factors, symbols, false)
    }

    fn build(factors: &[Factor], symbols: &[SymbolGrounding], indexed: bool) -> Self {
        let factors = factors
            .par_iter()
            .enumerate()
            .map(|(f, factor)| {
                let ids: Vec<usize> = (0..symbols.len())
                    .filter(|&s| symbols[s].factor == f)
                    .collect();
                let parts: Vec<ArrayView2<'_, f64>> =
                    ids.iter().map(|&i| symbols[i].samples.view()).collect();
                let scale = pooled_moments(&parts).1;
                let dim = factor.variables.len();
                if let Some(search) = Search::sorted(&ids, &parts, dim, &scale, indexed) {
                    return FactorIndex {
                        vars: factor.variables.clone(),
                        first: ids.first().copied(),
                        search,
                        scale,
                    };
                }
                let rows: usize = parts.iter().map(|p| p.nrows()).sum();
                let mut flat = Vec::with_capacity(rows * dim);
                let mut owner = Vec::with_capacity(rows);
                for (&id, part) in ids.iter().zip(&parts) {
                    match part.as_slice() {
                        Some(rows) if part.ncols() == dim => flat.extend_from_slice(rows),
                        _ => {
                            for row in part.outer_iter() {
                                // A grounding narrower than its factor reads as missing values.
                                flat.extend(
                                    (0..dim).map(|c| row.get(c).copied().unwrap_or(f64::NAN)),
                                );
                            }
                        }
                    }
                    owner.extend(std::iter::repeat_n(id, part.nrows()));
                }
                let points = Array2::from_shape_vec((rows, dim), flat)
                    .unwrap_or_else(|_| Array2::zeros((0, dim)));
                FactorIndex {
                    vars: factor.variables.clone(),
                    first: ids.first().copied(),
                    search: Search::new(points, owner, &scale, indexed),
                    scale,
                }
            })
            .collect();
        Self { factors }
    }

    /// The symbol of factor `f` that describes `state` (a full state), if the factor has any.
    /// A state with a missing or non-finite value on the factor reads as its first symbol.
    pub fn nearest(&self, f: usize, state: &[f64]) -> Option<usize> {
        let fi = self.factors.get(f)?;
        let first = fi.first?;
        let value = |v: &usize| state.get(*v).copied().filter(|x| x.is_finite());
        // The query on the stack for a factor of a few variables.
        let mut few = [0.0; 4];
        let many: Vec<f64>;
        let q: Option<&[f64]> = if fi.vars.len() <= few.len() {
            fi.vars
                .iter()
                .zip(&mut few)
                .try_for_each(|(v, q)| value(v).map(|x| *q = x))
                .map(|()| &few[..fi.vars.len()])
        } else {
            many = fi.vars.iter().map_while(value).collect();
            (many.len() == fi.vars.len()).then_some(&many[..])
        };
        // No samples at all reads as the first symbol too, as every distance is then infinite.
        Some(
            q.and_then(|q| fi.search.nearest(q, &fi.scale))
                .unwrap_or(first),
        )
    }

    /// The symbols describing `state`, one per factor, in factor order.
    pub fn describe(&self, state: &[f64]) -> Vec<usize> {
        (0..self.factors.len())
            .filter_map(|f| self.nearest(f, state))
            .collect()
    }

    /// [`SymbolIndex::describe`] as symbol ids, in factor order.
    pub fn symbols(&self, state: &[f64]) -> Vec<pamdp_core::SymbolId> {
        self.describe(state)
            .into_iter()
            .map(|s| pamdp_core::SymbolId(s as u32))
            .collect()
    }
}

/// A [`SymbolIndex`] built on first use and then kept, for a value that owns the factors and
/// groundings it indexes (`parasym::pipeline::Learned`). It is a cache of what those determine, so it
/// never makes two values unequal; a clone starts empty, since a clone is often made to be
/// changed (a model extended with goal symbols).
#[derive(Default)]
pub struct IndexCache(std::sync::OnceLock<SymbolIndex>);

impl Clone for IndexCache {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl IndexCache {
    /// The index, built from `factors` and `symbols` on the first call.
    pub fn get_or_build(&self, factors: &[Factor], symbols: &[SymbolGrounding]) -> &SymbolIndex {
        self.0.get_or_init(|| SymbolIndex::new(factors, symbols))
    }
}

impl PartialEq for IndexCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for IndexCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IndexCache")
            .field("built", &self.0.get().is_some())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// Merges sets whose means lie within 0.5 of each other's (transitively, in order).
    struct ByMean;
    impl SymbolMerger for ByMean {
        fn groups(&self, sets: &[ArrayView2<'_, f64>]) -> pamdp_core::Result<Vec<Vec<usize>>> {
            let means: Vec<f64> = sets.iter().map(|s| s.mean().unwrap_or(0.0)).collect();
            let mut groups: Vec<Vec<usize>> = Vec::new();
            for (i, m) in means.iter().enumerate() {
                match groups.iter_mut().find(|g| (means[g[0]] - m).abs() < 0.5) {
                    Some(g) => g.push(i),
                    None => groups.push(vec![i]),
                }
            }
            Ok(groups)
        }
    }

    fn set(factor: usize, value: f64, rows: usize, source: Source) -> GroundingSet {
        GroundingSet {
            factor,
            samples: Array2::from_elem((rows, 1), value),
            source,
        }
    }

    /// Symbols over a 1-variable factor (variable 0) and a 2-variable one (variables 1 and 2),
    /// their samples drawn from a coarse grid so that equal samples and equal distances are
    /// common, several symbols sharing values.
    fn grid_symbols(seed: u64) -> (Vec<Factor>, Vec<SymbolGrounding>) {
        use rand::RngExt;
        let mut r = pamdp_core::rng::rng(seed);
        let factors = vec![
            Factor { variables: vec![0] },
            Factor {
                variables: vec![1, 2],
            },
        ];
        let symbols = (0..9)
            .map(|i| {
                let factor = i % 2;
                let rows = r.random_range(1..60);
                let width = factor + 1;
                let samples = Array2::from_shape_fn((rows, width), |_| {
                    f64::from(r.random_range(-8..9)) * 0.125
                });
                SymbolGrounding {
                    factor,
                    samples,
                    sources: Vec::new(),
                }
            })
            .collect();
        (factors, symbols)
    }

    /// Summing column by column gives the moments of summing row by row, bit for bit.
    /// Stopping the count early gives the answer of counting every flag.
    #[test]
    fn counting_stops_early_with_the_full_counts_answer() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for n in 0..40 {
            for _ in 0..20 {
                let flags: Vec<bool> = (0..n)
                    .map(|_| {
                        x ^= x << 13;
                        x ^= x >> 7;
                        x ^= x << 17;
                        !x.is_multiple_of(3)
                    })
                    .collect();
                let count = flags.iter().filter(|&&f| f).count();
                for fraction in [0.0, 0.1, 0.5, 0.9, 0.95, 1.0] {
                    let need = fraction * n as f64;
                    assert_eq!(
                        reaches(flags.iter().copied(), n, need),
                        count as f64 >= need,
                        "{flags:?} {fraction}"
                    );
                }
            }
        }
    }

    #[test]
    fn moments_by_column_are_those_by_row() {
        use rand::RngExt;
        let mut r = pamdp_core::rng::rng(9);
        for cols in 1..4 {
            let parts: Vec<Array2<f64>> = (0..4)
                .map(|_| {
                    let rows = r.random_range(0..50);
                    Array2::from_shape_fn((rows, cols), |_| r.random_range(-3.0..7.0))
                })
                .collect();
            // A part whose rows are not contiguous in memory.
            let wide = Array2::from_shape_fn((20, 2 * cols), |_| r.random_range(-1.0..1.0));
            let mut views: Vec<ArrayView2<'_, f64>> = parts.iter().map(|p| p.view()).collect();
            views.push(wide.slice(ndarray::s![.., ..;2]));
            let n = views.iter().map(|p| p.nrows()).sum::<usize>() as f64;
            let mut mean = vec![0.0; cols];
            for row in views.iter().flat_map(|p| p.outer_iter()) {
                for (m, x) in mean.iter_mut().zip(row.iter()) {
                    *m += x;
                }
            }
            mean.iter_mut().for_each(|m| *m /= n);
            let mut ss = vec![0.0; cols];
            for row in views.iter().flat_map(|p| p.outer_iter()) {
                for ((s, x), m) in ss.iter_mut().zip(row.iter()).zip(&mean) {
                    *s += (x - m).powi(2);
                }
            }
            let scale: Vec<f64> = ss.iter().map(|s| (s / n).sqrt().max(1e-6)).collect();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let (m, sc) = pooled_moments(&views);
            assert_eq!((bits(&m), bits(&sc)), (bits(&mean), bits(&scale)));
        }
    }

    /// The fenced search finds the position a binary search over every value finds.
    #[test]
    fn fenced_search_finds_the_first_value_not_below() {
        use rand::RngExt;
        let mut r = pamdp_core::rng::rng(3);
        for n in [0, 1, 2, 63, 64, 65, 128, 129, 1000] {
            let mut values: Vec<f64> = (0..n)
                .map(|_| f64::from(r.random_range(-50..50)) * 0.5)
                .collect();
            values.sort_by(f64::total_cmp);
            values.dedup();
            let sorted = SortedValues::new(values.iter().map(|&v| (v, 0)).collect());
            for x in (-60..60).map(|i| f64::from(i) * 0.25) {
                assert_eq!(
                    sorted.first_not_below(x),
                    values.partition_point(|&v| v < x),
                    "{n} values, x = {x}"
                );
            }
        }
    }

    /// The distinct values come in `f64::total_cmp`'s order (negative zero before zero,
    /// infinities at the ends), each with its lowest symbol, whether the symbols come in runs
    /// (merged) or interleaved (sorted as pairs), as sorting every (value, symbol) pair gives;
    /// the keys read back.
    #[test]
    fn distinct_values_are_those_of_sorting_every_pair() {
        use rand::RngExt;
        let mut r = pamdp_core::rng::rng(5);
        let special = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
            1.0,
            -1.0,
        ];
        for runs in [1, 3, 40] {
            let n = 3000;
            let values: Vec<f64> = (0..n)
                .map(|i| match i % 4 {
                    0 => special[r.random_range(0..special.len())],
                    1 => f64::from(r.random_range(-20..20)) * 0.25,
                    2 => r.random_range(-1e6..1e6),
                    _ => r.random_range(-1e-300..1e-300),
                })
                .collect();
            // Symbols in runs, ascending, or when there are many, repeated out of order.
            let owner: Vec<usize> = (0..n)
                .map(|i| {
                    if runs > MERGED_RUNS {
                        (i * 7) % runs
                    } else {
                        i * runs / n
                    }
                })
                .collect();
            let mut cuts: Vec<usize> = (1..n).filter(|&i| owner[i] != owner[i - 1]).collect();
            cuts.insert(0, 0);
            cuts.push(n);
            let got = distinct_values(
                cuts.windows(2)
                    .map(|w| (owner[w[0]], ndarray::ArrayView1::from(&values[w[0]..w[1]]))),
            );
            let mut want: Vec<(f64, usize)> = values.iter().copied().zip(owner).collect();
            want.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            want.dedup_by(|later, first| later.0.to_bits() == first.0.to_bits());
            let bits =
                |v: &[(f64, usize)]| v.iter().map(|&(x, s)| (x.to_bits(), s)).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "{runs} runs");
        }
        for x in special {
            assert_eq!(
                from_total_order_key(total_order_key(x)).to_bits(),
                x.to_bits()
            );
        }
    }

    #[test]
    fn the_indexed_symbols_are_those_of_testing_every_sample() {
        use rand::RngExt;
        for seed in 0..20 {
            let (factors, symbols) = grid_symbols(seed);
            let fast = SymbolIndex::new(&factors, &symbols);
            let slow = SymbolIndex::unindexed(&factors, &symbols);
            let mut r = pamdp_core::rng::rng(1000 + seed);
            for i in 0..400 {
                // On the grid (exact ties), between its points, and far outside it.
                let state: Vec<f64> = (0..3)
                    .map(|_| match i % 3 {
                        0 => f64::from(r.random_range(-8..9)) * 0.125,
                        1 => r.random_range(-1.2..1.2),
                        _ => r.random_range(-50.0..50.0),
                    })
                    .collect();
                assert_eq!(fast.describe(&state), slow.describe(&state), "seed {seed}");
            }
            // A missing or non-finite value reads as the factor's first symbol, both ways.
            for state in [
                vec![f64::NAN, 0.0, 0.0],
                vec![0.0, f64::INFINITY, 0.0],
                vec![0.0],
            ] {
                assert_eq!(fast.describe(&state), slow.describe(&state));
                assert_eq!(fast.nearest(0, &state), slow.nearest(0, &state));
            }
        }
        // Equal distances on both sides of a value go to the lower symbol.
        let factors = vec![Factor { variables: vec![0] }];
        let one = |v: &[f64]| SymbolGrounding {
            factor: 0,
            samples: Array2::from_shape_vec((v.len(), 1), v.to_vec()).unwrap(),
            sources: Vec::new(),
        };
        let symbols = vec![one(&[2.0; 20]), one(&[0.0; 20])];
        let index = SymbolIndex::new(&factors, &symbols);
        assert_eq!(index.nearest(0, &[1.0]), Some(0));
        assert_eq!(index.nearest(0, &[0.9]), Some(1));
        assert_eq!(index.nearest(0, &[1.1]), Some(0));
    }

    /// A factor of more variables than the query's stack buffer holds reads alike, missing
    /// values included.
    #[test]
    fn wide_factors_read_their_nearest_symbol() {
        let factors = vec![Factor {
            variables: (0..6).collect(),
        }];
        let at = |x: f64| SymbolGrounding {
            factor: 0,
            samples: Array2::from_shape_fn((30, 6), |(i, c)| x + 0.01 * (i + c) as f64),
            sources: Vec::new(),
        };
        let symbols = vec![at(0.0), at(5.0)];
        for index in [
            SymbolIndex::new(&factors, &symbols),
            SymbolIndex::unindexed(&factors, &symbols),
        ] {
            assert_eq!(index.nearest(0, &[4.9; 6]), Some(1));
            assert_eq!(index.nearest(0, &[0.2; 6]), Some(0));
            let mut missing = [4.9; 6];
            missing[5] = f64::NAN;
            assert_eq!(index.nearest(0, &missing), Some(0));
            assert_eq!(index.nearest(0, &[4.9; 5]), Some(0));
        }
    }

    #[test]
    fn alike_sets_of_one_factor_merge_and_factors_stay_apart() {
        let e = |p| Source::Effect {
            partition: p,
            outcome: 0,
        };
        let sets = vec![
            set(0, 1.0, 3, Source::Start),
            set(1, 1.0, 2, Source::Start),
            set(0, 1.2, 4, e(0)),
            set(0, 5.0, 2, e(1)),
        ];
        let (symbols, of_set) = build_symbols(&sets, 2, &ByMean, 1, &|_, _| false).unwrap();
        assert_eq!(symbols.len(), 3);
        assert_eq!(of_set, vec![0, 2, 0, 1]);
        assert_eq!(symbols[0].samples.nrows(), 7);
        assert_eq!(symbols[0].sources, vec![Source::Start, e(0)]);
        assert_eq!(symbols[2].factor, 1);
    }

    struct Lossy;
    impl SymbolMerger for Lossy {
        fn groups(&self, _: &[ArrayView2<'_, f64>]) -> pamdp_core::Result<Vec<Vec<usize>>> {
            Ok(vec![vec![0]])
        }
    }

    #[test]
    fn small_sets_join_the_nearest_symbol_instead_of_chaining() {
        let e = |p| Source::Effect {
            partition: p,
            outcome: 0,
        };
        // Two distinct large sets (means 0 and 10) and a two-sample set at 9: the merger would
        // match the small set with anything, but it joins the nearest symbol only.
        let sets = vec![
            set(0, 0.0, 30, Source::Start),
            set(0, 10.0, 30, e(0)),
            set(0, 9.0, 2, e(1)),
        ];
        let (symbols, of_set) = build_symbols(&sets, 1, &Everything, 20, &|_, _| false).unwrap();
        assert_eq!(
            symbols.len(),
            1,
            "the merger given merges the large sets too"
        );
        let (symbols, of_set2) = build_symbols(&sets, 1, &ByMean, 20, &|_, _| false).unwrap();
        assert_eq!(symbols.len(), 2);
        assert_eq!(of_set2, vec![0, 1, 1]);
        assert_eq!(of_set, vec![0, 0, 0]);
    }

    /// Merges every set into one group.
    struct Everything;
    impl SymbolMerger for Everything {
        fn groups(&self, sets: &[ArrayView2<'_, f64>]) -> pamdp_core::Result<Vec<Vec<usize>>> {
            Ok(vec![(0..sets.len()).collect()])
        }
    }

    #[test]
    fn a_merger_that_loses_a_set_is_an_error() {
        let sets = vec![set(0, 1.0, 3, Source::Start), set(0, 2.0, 3, Source::Start)];
        assert!(matches!(
            build_symbols(&sets, 1, &Lossy, 1, &|_, _| false),
            Err(SymbolError::SetLost)
        ));
    }

    /// The cache builds its index once, answers as a fresh index does, never makes two values
    /// unequal, and a clone starts empty.
    #[test]
    fn the_index_cache_builds_once_and_a_clone_builds_its_own() {
        let (factors, symbols) = grid_symbols(5);
        let cache = IndexCache::default();
        let first: *const SymbolIndex = cache.get_or_build(&factors, &symbols);
        let second: *const SymbolIndex = cache.get_or_build(&factors, &[]);
        assert!(std::ptr::eq(first, second));
        let fresh = SymbolIndex::new(&factors, &symbols);
        let state = [0.25, -0.5, 0.375];
        assert_eq!(
            cache.get_or_build(&factors, &symbols).symbols(&state),
            fresh.symbols(&state)
        );
        let copy = cache.clone();
        assert_eq!(format!("{copy:?}"), "IndexCache { built: false }");
        assert_eq!(format!("{cache:?}"), "IndexCache { built: true }");
        assert_eq!(copy, cache);
    }

    /// Two sets in different cells of a bounded variable are apart only when together they
    /// spread wider than the clustering scale; a set's cell is where most of its samples lie.
    #[test]
    fn sets_in_different_cells_are_apart_beyond_the_unit() {
        let cells = partition::Cells::from_thresholds(vec![vec![1.0]]);
        let factors = vec![Factor { variables: vec![0] }];
        let mut mixed = set(0, 0.5, 3, Source::Start);
        mixed.samples[[0, 0]] = 1.2;
        let sets = vec![
            mixed,
            set(0, 1.5, 2, Source::Start),
            set(0, 0.2, 2, Source::Start),
        ];
        let c = set_cells(&cells, &factors, &sets);
        assert_eq!(c[0], SetCells(vec![(0, 0.5, 1.2)]));
        assert!(c[0].apart(&c[1], 0.5));
        assert!(!c[0].apart(&c[1], 2.0));
        assert!(!c[0].apart(&c[2], 0.0), "one cell");
        // A variable with no bound gives no place.
        let unbounded = set_cells(&partition::Cells::none(1), &factors, &sets);
        assert!(!unbounded[0].apart(&unbounded[1], 0.0));
    }

    /// A start cluster is split by cell only where it spreads wider than the unit.
    #[test]
    fn start_clusters_split_by_cell_beyond_the_unit() {
        let cells = partition::Cells::from_thresholds(vec![vec![1.0]]);
        let rows = ndarray::array![[0.0], [2.0], [0.1], [2.1]];
        let all = vec![vec![0, 1, 2, 3]];
        assert_eq!(
            by_cell(&cells, &[0], &rows, all.clone(), 0.5),
            vec![vec![0, 2], vec![1, 3]]
        );
        assert_eq!(by_cell(&cells, &[0], &rows, all.clone(), 5.0), all);
    }

    /// Opposite sides of one cut part two sets only when the cut's precondition accepts them
    /// differently.
    #[test]
    fn sides_of_a_cut_part_sets_the_next_precondition_tells_apart() {
        use std::collections::BTreeMap;
        let sides = vec![
            BTreeMap::from([(7, true)]),
            BTreeMap::from([(7, false)]),
            BTreeMap::new(),
        ];
        let accepted = |b: f64| {
            vec![
                BTreeMap::from([(7, 0.9)]),
                BTreeMap::from([(7, b)]),
                BTreeMap::new(),
            ]
        };
        assert!(apart_across_cuts(&sides, &accepted(0.1), 0.2, 0, 1));
        assert!(!apart_across_cuts(&sides, &accepted(0.85), 0.2, 0, 1));
        assert!(!apart_across_cuts(&sides, &accepted(0.1), 0.2, 0, 2));
    }
}
