//! Axis-aligned boxes of Θ ⊂ ℝ^m for skills with two or more θ dimensions.
//!
//! The paper's θ ranges are intervals [θ_l, θ_u] of one parameter (Definition 5:
//! Image(Z, o, θ) = Effect_{θl,θu}(o)); with m ≥ 2 parameters the natural range is a box
//! [θ_l, θ_u] ⊂ Θ_o, and the ranges of a skill should tile Θ_o so that every θ belongs to one.
//! The boxes here are the leaves of a deterministic classification tree on θ whose labels are
//! the effect-cluster index of each executed sample (DBSCAN noise is a label of its own):
//!
//! - a node is split at the (dimension, threshold) of largest Gini gain, thresholds half-way
//!   between consecutive distinct θ values, each child holding at least `min_leaf` samples;
//! - when no single threshold is significant, the best interval of one dimension (a slab
//!   between two thresholds against the rest) is tried, and taken as two cuts: a window in
//!   the middle of Θ sampled sparsely shows no significant single cut, its two edges together do;
//! - a node is not split when it is pure or when the split is not clearly better than chance:
//!   the statistic n·ΔGini / Gini(node) (for two labels, Pearson's χ² of the split's 2 × 2
//!   table) must reach [`MIN_SPLIT_STATISTIC`]; depth is capped at [`MAX_DEPTH`].
//!
//! `thresholds` grows such a tree on any set of samples and reports its thresholds per
//! dimension (the partitioner grows one on all samples and one per start-state cluster, and
//! pools their thresholds);
//! `boxes` grows one tree on all samples whose splits may only use given thresholds and
//! returns its leaves. The leaves of one tree, not the product grid of all thresholds, keep the
//! number of boxes small: a threshold needed in one part of Θ does not cut the rest of it.
//!
//! Everything is sequential with stable orders: ties between splits go to the lower dimension,
//! then the lower threshold; samples of equal θ are ordered by index; leaves are listed
//! depth-first, the side below a threshold first.

use ndarray::ArrayView2;

/// The smallest split statistic n·ΔGini / Gini(node) for which a node is split. For two labels
/// it is Pearson's χ² of the split (one degree of freedom), and 12 is its 1-in-2,000 tail for one
/// fixed threshold. The best of many candidate thresholds on labels that do not depend on θ
/// reaches it now and then; that costs an extra box whose two sides keep the same effects (two
/// partitions alike), while a higher bar misses the edges of a window sampled by a few dozen
/// executions, which costs the effect.
pub const MIN_SPLIT_STATISTIC: f64 = 12.0;

/// Thresholds of one dimension closer than this share of the dimension's span (or than
/// `min_width`, if wider) are one threshold when the trees' thresholds are pooled. Where an
/// effect's edge is blurred (θ executed with a little noise), the trees put several thresholds
/// within the blur, and each pair would make a sliver box of a few mixed samples.
pub const MIN_WIDTH_SHARE: f64 = 0.01;

/// The deepest a tree grows (2^12 leaves at most).
pub const MAX_DEPTH: usize = 12;

/// A box of Θ and the samples in it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Leaf {
    /// Lower corner.
    pub(crate) lower: Vec<f64>,
    /// Upper corner.
    pub(crate) upper: Vec<f64>,
    /// Indices (as given) of the samples in the box.
    pub(crate) samples: Vec<usize>,
}

/// The best split of a node: (dimension, threshold, and for an interval its upper threshold).
type Split = (usize, f64, Option<f64>);

/// The most edges an interval split is sought between, per dimension (the search is quadratic
/// in them); more label changes than this are thinned evenly.
const MAX_INTERVAL_EDGES: usize = 400;

/// One tree's inputs: θ of all samples (rows addressed by sample index) and a dense label per
/// sample index.
struct Tree<'a> {
    theta: ArrayView2<'a, f64>,
    labels: &'a [usize],
    classes: usize,
    min_leaf: usize,
    /// The thresholds a split may use, per dimension (sorted), or `None` for any half-way point.
    allowed: Option<&'a [Vec<f64>]>,
}

impl Tree<'_> {
    fn gini(&self, counts: &[usize], n: usize) -> f64 {
        if n == 0 {
            return 0.0;
        }
        let n = n as f64;
        1.0 - counts.iter().map(|&c| (c as f64 / n).powi(2)).sum::<f64>()
    }

    /// The best split of the samples `rows`, if one is significant: the best single threshold,
    /// or, when no single threshold is, the best interval of one dimension (two thresholds
    /// whose slab differs from the rest; a window in the middle of Θ often shows no
    /// significant single cut on few samples, its two edges together do).
    fn best_split(&self, rows: &[usize]) -> Option<Split> {
        let n = rows.len();
        if n < 2 * self.min_leaf {
            return None;
        }
        let mut total = vec![0usize; self.classes];
        for &i in rows {
            total[self.labels[i]] += 1;
        }
        let parent = self.gini(&total, n);
        if parent <= 0.0 {
            return None;
        }
        let gain_of = |inside: &[usize], n_in: usize| {
            let outside: Vec<usize> = total.iter().zip(inside).map(|(t, l)| t - l).collect();
            parent
                - (n_in as f64 / n as f64) * self.gini(inside, n_in)
                - ((n - n_in) as f64 / n as f64) * self.gini(&outside, n - n_in)
        };
        let mut single: Option<(usize, f64, f64)> = None;
        let mut interval: Option<(usize, f64, f64, f64)> = None;
        let mut sorted = rows.to_vec();
        for k in 0..self.theta.ncols() {
            let col = self.theta.column(k);
            sorted.sort_by(|&a, &b| col[a].total_cmp(&col[b]).then(a.cmp(&b)));
            // Candidate cuts (samples below, threshold, counts below, a change of label).
            let mut cands: Vec<(usize, f64, Vec<usize>, bool)> = Vec::new();
            // Each run of equal θ_k: its label when all its samples share one, else None.
            let mut block = vec![0usize; n];
            let mut block_label: Vec<Option<usize>> = Vec::new();
            for pos in 0..n {
                let l = self.labels[sorted[pos]];
                if pos > 0 && col[sorted[pos]] == col[sorted[pos - 1]] {
                    let last = block_label.len() - 1;
                    if block_label[last] != Some(l) {
                        block_label[last] = None;
                    }
                } else {
                    block_label.push(Some(l));
                }
                block[pos] = block_label.len() - 1;
            }
            let mut left = vec![0usize; self.classes];
            let mut allowed = self.allowed.map(|a| a[k].iter().peekable());
            for pos in 0..n - 1 {
                left[self.labels[sorted[pos]]] += 1;
                let (a, b) = (col[sorted[pos]], col[sorted[pos + 1]]);
                if a >= b {
                    continue;
                }
                let threshold = match allowed.as_mut() {
                    None => 0.5 * (a + b),
                    Some(it) => {
                        // The allowed threshold in (a, b], if any: samples below it go left.
                        while it.peek().is_some_and(|&&t| t <= a) {
                            it.next();
                        }
                        match it.peek() {
                            Some(&&t) if t <= b => t,
                            _ => continue,
                        }
                    }
                };
                // A cut between two runs of one same label cannot bound the best slab.
                let (lb, rb) = (block_label[block[pos]], block_label[block[pos + 1]]);
                let change = self.allowed.is_some() || lb.is_none() || lb != rb;
                cands.push((pos + 1, threshold, left.clone(), change));
            }
            for (nl, t, below, _) in &cands {
                if *nl < self.min_leaf || n - nl < self.min_leaf {
                    continue;
                }
                let gain = gain_of(below, *nl);
                if single.is_none_or(|(_, _, g)| gain > g) {
                    single = Some((k, *t, gain));
                }
            }
            // Intervals between changes of label only (the best slab has its edges at such
            // changes), thinned evenly to at most MAX_INTERVAL_EDGES edges.
            let edges: Vec<&(usize, f64, Vec<usize>, bool)> =
                cands.iter().filter(|c| c.3).collect();
            let step = edges.len().div_ceil(MAX_INTERVAL_EDGES).max(1);
            let edges: Vec<_> = edges.into_iter().step_by(step).collect();
            for (x, lo) in edges.iter().enumerate() {
                if lo.0 < self.min_leaf {
                    continue;
                }
                for hi in &edges[x + 1..] {
                    let n_in = hi.0 - lo.0;
                    if n_in < self.min_leaf || n - hi.0 < self.min_leaf {
                        continue;
                    }
                    let inside: Vec<usize> = hi.2.iter().zip(&lo.2).map(|(h, l)| h - l).collect();
                    let gain = gain_of(&inside, n_in);
                    if interval.is_none_or(|(_, _, _, g)| gain > g) {
                        interval = Some((k, lo.1, hi.1, gain));
                    }
                }
            }
        }
        let statistic = |gain: f64| n as f64 * gain / parent;
        if let Some((k, t, gain)) = single
            && statistic(gain) >= MIN_SPLIT_STATISTIC
        {
            return Some((k, t, None));
        }
        let (k, a, b, gain) = interval?;
        (statistic(gain) >= MIN_SPLIT_STATISTIC).then_some((k, a, Some(b)))
    }

    /// Grows the tree below a node, pushing its leaves depth-first; `forced` is the second
    /// cut of an interval whose first cut made this node.
    #[allow(clippy::too_many_arguments)]
    fn grow(
        &self,
        rows: Vec<usize>,
        lower: Vec<f64>,
        upper: Vec<f64>,
        depth: usize,
        forced: Option<(usize, f64)>,
        leaves: &mut Vec<Leaf>,
        cuts: &mut Vec<Vec<f64>>,
    ) {
        let split = match forced {
            Some((k, t)) => Some((k, t, None)),
            None if depth < MAX_DEPTH => self.best_split(&rows),
            None => None,
        };
        let Some((k, t, second)) = split else {
            leaves.push(Leaf {
                lower,
                upper,
                samples: rows,
            });
            return;
        };
        cuts[k].push(t);
        let (below, above): (Vec<usize>, Vec<usize>) =
            rows.into_iter().partition(|&i| self.theta[[i, k]] < t);
        let mut upper_below = upper.clone();
        upper_below[k] = t;
        let mut lower_above = lower.clone();
        lower_above[k] = t;
        self.grow(below, lower, upper_below, depth + 1, None, leaves, cuts);
        let then = second.map(|b| (k, b));
        self.grow(above, lower_above, upper, depth + 1, then, leaves, cuts);
    }
}

/// Dense labels 0..classes for the samples `rows` (others get 0, unused).
fn dense(labels: &[usize], rows: &[usize]) -> (Vec<usize>, usize) {
    let mut seen: Vec<usize> = rows.iter().map(|&i| labels[i]).collect();
    seen.sort_unstable();
    seen.dedup();
    let mut out = vec![0usize; labels.len()];
    for &i in rows {
        out[i] = seen.partition_point(|&l| l < labels[i]);
    }
    (out, seen.len().max(1))
}

/// The thresholds, per θ dimension and sorted, of the classification tree of `labels` (one per
/// sample index) on the samples `rows` of `theta`.
pub(crate) fn thresholds(
    theta: ArrayView2<'_, f64>,
    labels: &[usize],
    rows: &[usize],
    min_leaf: usize,
) -> Vec<Vec<f64>> {
    let d = theta.ncols();
    let (_, mut cuts) = grow(
        theta,
        labels,
        rows,
        None,
        min_leaf,
        (vec![0.0; d], vec![0.0; d]),
    );
    for c in &mut cuts {
        c.sort_by(f64::total_cmp);
        c.dedup();
    }
    cuts
}

/// The leaves of the classification tree of `labels` on the samples `rows`, splitting only at
/// the `allowed` thresholds (per dimension, sorted), inside the box [`lower`, `upper`]. The
/// leaves tile the box; every sample of `rows` is in exactly one.
pub(crate) fn boxes(
    theta: ArrayView2<'_, f64>,
    labels: &[usize],
    rows: &[usize],
    allowed: &[Vec<f64>],
    min_leaf: usize,
    (lower, upper): (Vec<f64>, Vec<f64>),
) -> Vec<Leaf> {
    grow(theta, labels, rows, Some(allowed), min_leaf, (lower, upper)).0
}

/// Grows the classification tree of `labels` on the samples `rows` inside [`lower`, `upper`],
/// splitting only at the `allowed` thresholds where given: its leaves, and the thresholds it
/// split at per θ dimension, in the order it split.
fn grow(
    theta: ArrayView2<'_, f64>,
    labels: &[usize],
    rows: &[usize],
    allowed: Option<&[Vec<f64>]>,
    min_leaf: usize,
    (lower, upper): (Vec<f64>, Vec<f64>),
) -> (Vec<Leaf>, Vec<Vec<f64>>) {
    let (labels, classes) = dense(labels, rows);
    let tree = Tree {
        theta,
        labels: &labels,
        classes,
        min_leaf: min_leaf.max(1),
        allowed,
    };
    let mut leaves = Vec::new();
    let mut cuts = vec![Vec::new(); theta.ncols()];
    tree.grow(rows.to_vec(), lower, upper, 0, None, &mut leaves, &mut cuts);
    (leaves, cuts)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use ndarray::Array2;

    use super::*;

    /// A 40 × 40 lattice on [0, 4)² labelled 1 inside [1, 2) × [2, 3), else 0.
    fn lattice() -> (Array2<f64>, Vec<usize>) {
        let n = 40;
        let theta = Array2::from_shape_fn((n * n, 2), |(i, k)| {
            let (a, b) = (i / n, i % n);
            0.1 * if k == 0 { a } else { b } as f64 + 0.05
        });
        let labels = (0..n * n)
            .map(|i| {
                let (x, y) = (theta[[i, 0]], theta[[i, 1]]);
                usize::from((1.0..2.0).contains(&x) && (2.0..3.0).contains(&y))
            })
            .collect();
        (theta, labels)
    }

    #[test]
    fn a_tree_finds_the_four_edges_of_a_window() {
        let (theta, labels) = lattice();
        let rows: Vec<usize> = (0..labels.len()).collect();
        let cuts = thresholds(theta.view(), &labels, &rows, 20);
        let close = |c: &[f64], t: f64| c.iter().any(|&x| (x - t).abs() < 1e-9);
        assert!(close(&cuts[0], 1.0) && close(&cuts[0], 2.0), "{cuts:?}");
        assert!(close(&cuts[1], 2.0) && close(&cuts[1], 3.0), "{cuts:?}");
        let leaves = boxes(
            theta.view(),
            &labels,
            &rows,
            &cuts,
            20,
            (vec![0.0, 0.0], vec![4.0, 4.0]),
        );
        let window: Vec<&Leaf> = leaves
            .iter()
            .filter(|l| l.samples.iter().all(|&i| labels[i] == 1))
            .collect();
        assert_eq!(window.len(), 1);
        assert_eq!(window[0].samples.len(), 100);
        for (got, want) in window[0]
            .lower
            .iter()
            .chain(&window[0].upper)
            .zip([1.0, 2.0, 2.0, 3.0])
        {
            assert!((got - want).abs() < 1e-9);
        }
        let total: usize = leaves.iter().map(|l| l.samples.len()).sum();
        assert_eq!(total, rows.len());
        assert!(leaves.len() <= 5, "{} leaves", leaves.len());
    }

    #[test]
    fn a_sparse_window_is_found_by_its_two_edges_together() {
        // 10 × 10 lattice on [0, 1)²; 9 samples inside [0.4, 0.7) × [0.3, 0.6). No single cut
        // is significant (the best, x < 0.4 against the rest, has statistic ≈ 6.6); the slab
        // 0.4 ≤ x < 0.7 against the rest has ≈ 23, then the window inside it is pure (30).
        let n = 10;
        let theta = Array2::from_shape_fn((n * n, 2), |(i, k)| {
            0.1 * if k == 0 { i / n } else { i % n } as f64 + 0.05
        });
        let labels: Vec<usize> = (0..n * n)
            .map(|i| {
                let (x, y) = (theta[[i, 0]], theta[[i, 1]]);
                usize::from((0.4..0.7).contains(&x) && (0.3..0.6).contains(&y))
            })
            .collect();
        let rows: Vec<usize> = (0..n * n).collect();
        let cuts = thresholds(theta.view(), &labels, &rows, 5);
        let leaves = boxes(
            theta.view(),
            &labels,
            &rows,
            &cuts,
            5,
            (vec![0.0, 0.0], vec![1.0, 1.0]),
        );
        let window: Vec<&Leaf> = leaves
            .iter()
            .filter(|l| l.samples.iter().all(|&i| labels[i] == 1))
            .collect();
        assert_eq!(window.len(), 1, "{leaves:?}");
        assert_eq!(window[0].samples.len(), 9);
        for (got, want) in window[0]
            .lower
            .iter()
            .chain(&window[0].upper)
            .zip([0.4, 0.3, 0.7, 0.6])
        {
            assert!((got - want).abs() < 1e-9, "{:?}", window[0]);
        }
    }

    #[test]
    fn labels_independent_of_theta_are_not_cut() {
        let (theta, _) = lattice();
        // Alternate labels along the index: no θ boundary separates them.
        let labels: Vec<usize> = (0..theta.nrows()).map(|i| (i * 7 + i / 3) % 2).collect();
        let rows: Vec<usize> = (0..labels.len()).collect();
        let cuts = thresholds(theta.view(), &labels, &rows, 20);
        assert!(cuts.iter().all(Vec::is_empty), "{cuts:?}");
    }
}
