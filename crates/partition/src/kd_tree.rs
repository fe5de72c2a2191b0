//! A static kd-tree for exact ε-radius queries, built once over a fixed set of points.
//!
//! DBSCAN asks two things of its points: how many lie within ε of each (to find the core
//! points), and which not-yet-labelled points lie within ε of each core point (to grow the
//! clusters). This tree answers both without testing every candidate pair:
//!
//! - the points are copied in tree order into one contiguous row-major buffer, so a leaf's
//!   points are adjacent in memory;
//! - every node keeps the bounding box of its points; a node whose box is farther than ε from
//!   the query is skipped, and a node whose box lies wholly inside the ε-ball is taken whole
//!   (its size is added to a count without looking at its points);
//! - counts can stop once they reach a cap (DBSCAN's `min_samples`), visiting the child on the
//!   query's side of the split first;
//! - the distance to a single point is summed with an early exit once it passes ε².
//!
//! Nodes split at the median (by position, so equal values may fall on both sides) of the
//! dimension along which the node's box is widest; a node whose points are all equal is a leaf
//! whatever its size, and its box, a single point, is then wholly inside or wholly outside any
//! ball.
//!
//! # Exactness
//!
//! A point `p` is within ε of `q` when `Σ (qₖ − pₖ)² ≤ ε²`, computed in floating point with the
//! terms added in index order from 0 — the arithmetic of scikit-learn's Euclidean `rdist`, so
//! that points at distance ε up to rounding are decided as scikit-learn decides them. The box
//! tests never change that decision: for `lo ≤ p ≤ hi`, rounding is monotone, so
//! `fl(q − hi) ≤ fl(q − p) ≤ fl(q − lo)`, and squares and sums of non-negative terms are
//! monotone too. The box bounds are computed with the same operations in the same order, so the
//! computed maximum distance is ≥ the computed distance of every point in the box, and the
//! computed minimum ≤ it: taking a node whole, or skipping it, gives exactly the points the
//! per-point test would.
//!
//! # Example
//!
//! ```
//! use ndarray::array;
//! use partition::kd_tree::KdTree;
//!
//! # fn main() -> partition::Result<()> {
//! let points = array![[0.0, 0.0], [0.3, 0.4], [1.0, 1.0], [0.0, 0.5]];
//! let tree = KdTree::new(points.view(), 2)?;
//! // Distance exactly 0.5 counts (the test is ≤ ε²).
//! assert_eq!(tree.within(&[0.0, 0.0], 0.5)?, vec![0, 1, 3]);
//! assert_eq!(tree.count_within(&[0.0, 0.0], 0.5, usize::MAX)?, 3);
//! // A cap stops the count early.
//! assert_eq!(tree.count_within(&[0.0, 0.0], 0.5, 2)?, 2);
//! # Ok(()) }
//! ```

use ndarray::ArrayView2;

use crate::dbscan::check_data;
use crate::{PartitionError, Result};

/// No child, or no parent.
const NONE: usize = usize::MAX;

/// A static kd-tree over the rows of a matrix; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct KdTree {
    dim: usize,
    /// The points in tree order, row-major: the point at tree position `t` is
    /// `points[t * dim..(t + 1) * dim]`.
    points: Vec<f64>,
    /// The row of the input at each tree position.
    row_of: Vec<usize>,
    /// The tree position of each input row.
    position_of: Vec<usize>,
    /// Nodes in preorder; node 0 is the root.
    nodes: Vec<Node>,
    /// Each node's bounding box: `lo` then `hi`, `2 * dim` values per node.
    bounds: Vec<f64>,
    /// Each node's lowest input row, so that a nearest search skips a node that can only tie.
    min_row: Vec<usize>,
}

/// One node: the tree positions `start..end` it holds, and its children (`NONE` for a leaf).
#[derive(Clone, Copy, Debug)]
struct Node {
    start: usize,
    end: usize,
    left: usize,
    right: usize,
    parent: usize,
    /// The split: points of the right child have `x[split_dim] >= split_value`, those of the
    /// left `<=` it.
    split_dim: usize,
    split_value: f64,
}

impl Node {
    fn is_leaf(&self) -> bool {
        self.left == NONE
    }

    fn len(&self) -> usize {
        self.end - self.start
    }
}

/// The smallest and largest squared distance from a query to a box, or `None` as soon as the
/// smallest passes `r2`; see [Exactness](self#exactness) for why these bounds are safe.
#[inline]
fn box_distances(q: &[f64], lo: &[f64], hi: &[f64], r2: f64) -> Option<(f64, f64)> {
    let (mut near, mut far) = (0.0, 0.0);
    for ((&x, &l), &h) in q.iter().zip(lo).zip(hi) {
        let a = x - l; // ≥ 0 unless the query is below the box
        let b = x - h; // ≤ 0 unless the query is above the box
        let m = if a < 0.0 {
            a
        } else if b > 0.0 {
            b
        } else {
            0.0
        };
        near += m * m;
        if near > r2 {
            return None;
        }
        far += (a * a).max(b * b);
    }
    Some((near, far))
}

/// Whether `Σ (aₖ − bₖ)² ≤ r2`, summed in index order, stopping once the sum passes `r2` (the
/// terms are non-negative, so it cannot come back).
#[inline]
fn within_r2(a: &[f64], b: &[f64], r2: f64) -> bool {
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
        let d = x - y;
        s += d * d;
        if s > r2 {
            return false;
        }
    }
    true
}

/// The smallest scaled squared distance `Σ ((x − q)/s)²` from `q` to the box, summed in index
/// order, stopping once it passes `bound` (the sum is then returned as it stands, above
/// `bound`).
#[inline]
fn scaled_box_near(q: &[f64], scale: &[f64], lo: &[f64], hi: &[f64], bound: f64) -> f64 {
    let mut near = 0.0;
    for (((&x, &s), &l), &h) in q.iter().zip(scale).zip(lo).zip(hi) {
        let m = if x < l {
            l - x
        } else if x > h {
            h - x
        } else {
            continue;
        };
        near += (m / s).powi(2);
        if near > bound {
            break;
        }
    }
    near
}

/// `Σₖ ((pₖ − qₖ)/sₖ)²` summed in index order, or `None` once the sum passes `bound` (the terms
/// are non-negative, so it cannot come back).
#[inline]
fn scaled_within(p: &[f64], q: &[f64], scale: &[f64], bound: f64) -> Option<f64> {
    let mut d = 0.0;
    for ((&x, &y), &s) in p.iter().zip(q).zip(scale) {
        d += ((x - y) / s).powi(2);
        if d > bound {
            return None;
        }
    }
    Some(d)
}

impl KdTree {
    /// Builds the tree over the rows of `data`, with at most `leaf_size` points per leaf (but
    /// any number of equal points).
    ///
    /// # Errors
    /// [`PartitionError::InvalidParameter`] for `leaf_size` 0; [`PartitionError::Empty`],
    /// [`PartitionError::NoVariables`] and [`PartitionError::NonFinite`] for a matrix with no
    /// rows, no columns or a NaN or infinite entry.
    pub fn new(data: ArrayView2<'_, f64>, leaf_size: usize) -> Result<Self> {
        if leaf_size == 0 {
            return Err(PartitionError::invalid(
                "leaf_size",
                0,
                "a kd-tree leaf holds at least 1 point",
            ));
        }
        check_data("data", data)?;
        Ok(Self::build(data, leaf_size))
    }

    /// Builds the tree over checked data (non-empty, finite, at least one column).
    pub(crate) fn build(data: ArrayView2<'_, f64>, leaf_size: usize) -> Self {
        let (n, dim) = data.dim();
        let mut order: Vec<usize> = (0..n).collect();
        let mut tree = Self {
            dim,
            points: Vec::new(),
            row_of: Vec::new(),
            position_of: Vec::new(),
            nodes: Vec::with_capacity(2 * n.div_ceil(leaf_size)),
            bounds: Vec::with_capacity(4 * dim * n.div_ceil(leaf_size)),
            min_row: Vec::new(),
        };
        tree.split(data, &mut order, 0, n, NONE, leaf_size.max(1));
        tree.points = Vec::with_capacity(n * dim);
        for &i in &order {
            tree.points.extend(data.row(i).iter());
        }
        tree.position_of = vec![0; n];
        for (t, &i) in order.iter().enumerate() {
            tree.position_of[i] = t;
        }
        tree.min_row = tree
            .nodes
            .iter()
            .map(|n| order[n.start..n.end].iter().copied().min().unwrap_or(NONE))
            .collect();
        tree.row_of = order;
        tree
    }

    /// Adds the node holding `order[start..end]` and, below it, its subtree; returns its index.
    fn split(
        &mut self,
        data: ArrayView2<'_, f64>,
        order: &mut [usize],
        start: usize,
        end: usize,
        parent: usize,
        leaf_size: usize,
    ) -> usize {
        let dim = self.dim;
        let mut lo = vec![f64::INFINITY; dim];
        let mut hi = vec![f64::NEG_INFINITY; dim];
        for &i in &order[start..end] {
            for (k, &x) in data.row(i).iter().enumerate() {
                lo[k] = lo[k].min(x);
                hi[k] = hi[k].max(x);
            }
        }
        let (widest, extent) = (0..dim)
            .map(|k| (k, hi[k] - lo[k]))
            .fold((0, 0.0), |best, c| if c.1 > best.1 { c } else { best });
        let id = self.nodes.len();
        self.nodes.push(Node {
            start,
            end,
            left: NONE,
            right: NONE,
            parent,
            split_dim: widest,
            split_value: 0.0,
        });
        self.bounds.extend(&lo);
        self.bounds.extend(&hi);
        // All points equal (extent 0): nothing to split, and the box is a single point.
        if end - start <= leaf_size || extent <= 0.0 {
            return id;
        }
        let mid = start + (end - start) / 2;
        order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            data[[a, widest]].total_cmp(&data[[b, widest]])
        });
        self.nodes[id].split_value = data[[order[mid], widest]];
        let left = self.split(data, order, start, mid, id, leaf_size);
        let right = self.split(data, order, mid, end, id, leaf_size);
        self.nodes[id].left = left;
        self.nodes[id].right = right;
        id
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.row_of.len()
    }

    /// Whether the tree holds no points (never: construction refuses empty data).
    pub fn is_empty(&self) -> bool {
        self.row_of.is_empty()
    }

    /// The number of coordinates of each point.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The rows within `eps` of `query` (`Σ (qₖ − pₖ)² ≤ eps²`), in increasing order.
    ///
    /// # Errors
    /// [`PartitionError::DimensionMismatch`] when `query` has the wrong length,
    /// [`PartitionError::NonFinite`] for a NaN or infinite coordinate,
    /// [`PartitionError::InvalidParameter`] for a negative or non-finite `eps`.
    pub fn within(&self, query: &[f64], eps: f64) -> Result<Vec<usize>> {
        self.check_query(query, eps)?;
        let mut out = Vec::new();
        self.collect(0, query, eps * eps, &mut |t| out.push(self.row_of[t]));
        out.sort_unstable();
        Ok(out)
    }

    /// The number of points within `eps` of `query`, or `cap` if there are at least `cap`
    /// (the search stops there).
    ///
    /// # Errors
    /// As [`KdTree::within`].
    pub fn count_within(&self, query: &[f64], eps: f64, cap: usize) -> Result<usize> {
        self.check_query(query, eps)?;
        Ok(self.count(query, eps * eps, cap))
    }

    /// The row nearest `query` under the scaled squared distance
    /// `Σₖ ((pₖ − qₖ) / scaleₖ)²` (terms added in index order from 0), with that distance; of
    /// rows at the same distance, the lowest. The answer is exactly what testing every row in
    /// that arithmetic gives: a node is skipped only when the nearest corner of its box, in the
    /// same operations, is already farther than the best row found (see
    /// [Exactness](self#exactness): the bound is monotone in the same way).
    ///
    /// # Errors
    /// [`PartitionError::DimensionMismatch`] when `query` or `scale` has the wrong length,
    /// [`PartitionError::NonFinite`] for a NaN or infinite coordinate,
    /// [`PartitionError::InvalidParameter`] for a scale that is not finite and positive.
    pub fn nearest_scaled(&self, query: &[f64], scale: &[f64]) -> Result<(usize, f64)> {
        self.check_query(query, 0.0)?;
        if scale.len() != self.dim {
            return Err(PartitionError::DimensionMismatch {
                what: "kd-tree scale".into(),
                expected: self.dim,
                got: scale.len(),
            });
        }
        if let Some(&bad) = scale.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return Err(PartitionError::invalid(
                "scale",
                bad,
                "every scale must be finite and positive",
            ));
        }
        let mut best = (usize::MAX, f64::INFINITY);
        self.nearest_under(0, query, scale, &mut best);
        Ok(best)
    }

    /// Lowers `best` (row, distance) to the nearest point under `node`, nearer child first.
    fn nearest_under(&self, node: usize, q: &[f64], scale: &[f64], best: &mut (usize, f64)) {
        let n = self.nodes[node];
        let (lo, hi) = self.node_box(node);
        let near = scaled_box_near(q, scale, lo, hi, best.1);
        // Farther than the best, or at best as near with only higher rows: nothing to gain.
        if near > best.1 || (near == best.1 && self.min_row[node] >= best.0) {
            return;
        }
        if n.is_leaf() {
            // A leaf of equal points (its box a single point): its lowest row stands for all.
            if lo == hi {
                if let Some(d) = scaled_within(self.point(n.start), q, scale, best.1) {
                    let row = self.min_row[node];
                    if d < best.1 || row < best.0 {
                        *best = (row, d);
                    }
                }
                return;
            }
            for t in n.start..n.end {
                if let Some(d) = scaled_within(self.point(t), q, scale, best.1) {
                    // `d` is at most the best distance: nearer, or as near and a lower row.
                    let row = self.row_of[t];
                    if d < best.1 || row < best.0 {
                        *best = (row, d);
                    }
                }
            }
        } else {
            let (near, other) = if q[n.split_dim] < n.split_value {
                (n.left, n.right)
            } else {
                (n.right, n.left)
            };
            self.nearest_under(near, q, scale, best);
            self.nearest_under(other, q, scale, best);
        }
    }

    fn check_query(&self, query: &[f64], eps: f64) -> Result<()> {
        if query.len() != self.dim {
            return Err(PartitionError::DimensionMismatch {
                what: "kd-tree query".into(),
                expected: self.dim,
                got: query.len(),
            });
        }
        if let Some((column, &value)) = query.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(PartitionError::NonFinite {
                what: "query".into(),
                row: 0,
                column,
                value,
            });
        }
        if !(eps.is_finite() && eps >= 0.0) {
            return Err(PartitionError::invalid(
                "eps",
                eps,
                "the query radius must be finite and non-negative",
            ));
        }
        Ok(())
    }

    /// The point at tree position `t`.
    #[inline]
    pub(crate) fn point(&self, t: usize) -> &[f64] {
        &self.points[t * self.dim..(t + 1) * self.dim]
    }

    /// The input row at tree position `t`.
    #[cfg(test)]
    pub(crate) fn row_of(&self, t: usize) -> usize {
        self.row_of[t]
    }

    /// The tree position of input row `i`.
    pub(crate) fn position_of(&self, i: usize) -> usize {
        self.position_of[i]
    }

    #[inline]
    fn node_box(&self, node: usize) -> (&[f64], &[f64]) {
        let b = &self.bounds[2 * self.dim * node..2 * self.dim * (node + 1)];
        b.split_at(self.dim)
    }

    /// Calls `found` with the tree position of every point within `r2` (squared) of `q` under
    /// `node`.
    fn collect(&self, node: usize, q: &[f64], r2: f64, found: &mut impl FnMut(usize)) {
        let n = self.nodes[node];
        let (lo, hi) = self.node_box(node);
        let Some((_, far)) = box_distances(q, lo, hi, r2) else {
            return;
        };
        if far <= r2 {
            (n.start..n.end).for_each(&mut *found);
        } else if n.is_leaf() {
            for t in n.start..n.end {
                if within_r2(q, self.point(t), r2) {
                    found(t);
                }
            }
        } else {
            self.collect(n.left, q, r2, found);
            self.collect(n.right, q, r2, found);
        }
    }

    /// The number of points within `r2` (squared) of `q`, or `cap` once there are at least
    /// `cap`.
    pub(crate) fn count(&self, q: &[f64], r2: f64, cap: usize) -> usize {
        let mut count = 0;
        self.count_under(0, q, r2, cap, &mut count);
        count.min(cap)
    }

    /// Adds to `count` the points within `r2` of `q` under `node`, nearer child first; returns
    /// `true` once `count` has reached `cap`.
    fn count_under(&self, node: usize, q: &[f64], r2: f64, cap: usize, count: &mut usize) -> bool {
        if *count >= cap {
            return true;
        }
        let n = self.nodes[node];
        let (lo, hi) = self.node_box(node);
        let Some((_, far)) = box_distances(q, lo, hi, r2) else {
            return false;
        };
        if far <= r2 {
            *count += n.len();
        } else if n.is_leaf() {
            for t in n.start..n.end {
                if within_r2(q, self.point(t), r2) {
                    *count += 1;
                    if *count >= cap {
                        return true;
                    }
                }
            }
        } else {
            let (near, other) = if q[n.split_dim] < n.split_value {
                (n.left, n.right)
            } else {
                (n.right, n.left)
            };
            return self.count_under(near, q, r2, cap, count)
                || self.count_under(other, q, r2, cap, count);
        }
        *count >= cap
    }
}

/// Which points are still unlabelled, with the number of unlabelled points under every node so
/// that a search for unlabelled neighbours skips whole labelled subtrees.
#[derive(Debug)]
pub(crate) struct Unlabelled<'t> {
    tree: &'t KdTree,
    /// Per tree position.
    open: Vec<bool>,
    /// Per node.
    left_under: Vec<usize>,
    /// The leaf holding each tree position.
    leaf_of: Vec<usize>,
}

impl<'t> Unlabelled<'t> {
    /// Every point unlabelled.
    pub(crate) fn new(tree: &'t KdTree) -> Self {
        let mut leaf_of = vec![0; tree.len()];
        for (id, n) in tree.nodes.iter().enumerate() {
            if n.is_leaf() {
                leaf_of[n.start..n.end].fill(id);
            }
        }
        Self {
            tree,
            open: vec![true; tree.len()],
            left_under: tree.nodes.iter().map(Node::len).collect(),
            leaf_of,
        }
    }

    /// Whether the point at tree position `t` is unlabelled.
    pub(crate) fn is_open(&self, t: usize) -> bool {
        self.open[t]
    }

    /// Marks the point at tree position `t` labelled.
    pub(crate) fn close(&mut self, t: usize) {
        if !std::mem::replace(&mut self.open[t], false) {
            return;
        }
        let mut node = self.leaf_of[t];
        while node != NONE {
            self.left_under[node] -= 1;
            node = self.tree.nodes[node].parent;
        }
    }

    /// Appends to `out` the tree positions of the unlabelled points within `r2` (squared) of
    /// the point at tree position `t`.
    pub(crate) fn open_within(&self, t: usize, r2: f64, out: &mut Vec<usize>) {
        self.open_under(0, self.tree.point(t), r2, out);
    }

    fn open_under(&self, node: usize, q: &[f64], r2: f64, out: &mut Vec<usize>) {
        if self.left_under[node] == 0 {
            return;
        }
        let tree = self.tree;
        let n = tree.nodes[node];
        let (lo, hi) = tree.node_box(node);
        let Some((_, far)) = box_distances(q, lo, hi, r2) else {
            return;
        };
        if far <= r2 {
            out.extend((n.start..n.end).filter(|&t| self.open[t]));
        } else if n.is_leaf() {
            out.extend(
                (n.start..n.end).filter(|&t| self.open[t] && within_r2(q, tree.point(t), r2)),
            );
        } else {
            self.open_under(n.left, q, r2, out);
            self.open_under(n.right, q, r2, out);
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use ndarray::{Array2, array};
    use rand::RngExt;

    fn brute(data: &Array2<f64>, q: &[f64], eps: f64) -> Vec<usize> {
        let r2 = eps * eps;
        (0..data.nrows())
            .filter(|&i| {
                let mut s = 0.0;
                for (a, b) in q.iter().zip(data.row(i)) {
                    let d = a - b;
                    s += d * d;
                }
                s <= r2
            })
            .collect()
    }

    /// Random data in d = 1..8, drawn from a coarse grid (so ties at distance exactly ε and
    /// duplicate points occur) or uniformly.
    fn random_data(seed: u64, n: usize, d: usize, grid: bool) -> Array2<f64> {
        let mut r = pamdp_core::rng::rng(seed);
        Array2::from_shape_fn((n, d), |_| {
            if grid {
                r.random_range(0..6) as f64 * 0.25
            } else {
                r.random_range(-1.0..1.0)
            }
        })
    }

    #[test]
    fn neighbour_sets_equal_brute_force() {
        for d in 1..=8 {
            for (k, &grid) in [true, false].iter().enumerate() {
                let data = random_data(100 * d as u64 + k as u64, 300, d, grid);
                for leaf in [1, 4, 32] {
                    let tree = KdTree::new(data.view(), leaf).unwrap();
                    for eps in [0.0, 0.25, 0.5, 0.9] {
                        for i in (0..data.nrows()).step_by(7) {
                            let q = data.row(i).to_vec();
                            let want = brute(&data, &q, eps);
                            assert_eq!(tree.within(&q, eps).unwrap(), want, "d {d} leaf {leaf}");
                            let c = tree.count_within(&q, eps, usize::MAX).unwrap();
                            assert_eq!(c, want.len());
                            let cap = want.len().div_ceil(2).max(1);
                            assert_eq!(tree.count_within(&q, eps, cap).unwrap(), cap);
                        }
                    }
                }
            }
        }
    }

    /// The nearest row by testing every row, in the arithmetic `nearest_scaled` documents.
    fn brute_nearest(data: &Array2<f64>, q: &[f64], scale: &[f64]) -> (usize, f64) {
        let mut best = (usize::MAX, f64::INFINITY);
        for (i, row) in data.outer_iter().enumerate() {
            let d = row
                .iter()
                .zip(q)
                .zip(scale)
                .map(|((p, x), s)| ((p - x) / s).powi(2))
                .sum::<f64>();
            if d < best.1 {
                best = (i, d);
            }
        }
        best
    }

    #[test]
    fn the_nearest_row_equals_brute_force_ties_included() {
        for d in 1..=6 {
            for (k, &grid) in [true, false].iter().enumerate() {
                let data = random_data(300 + 10 * d as u64 + k as u64, 400, d, grid);
                let mut r = pamdp_core::rng::rng(d as u64);
                let scale: Vec<f64> = (0..d).map(|_| r.random_range(0.1..3.0)).collect();
                for leaf in [1, 4, 32] {
                    let tree = KdTree::new(data.view(), leaf).unwrap();
                    for i in 0..60 {
                        // Data points (distance 0, duplicates on the grid) and points between.
                        let q: Vec<f64> = if i % 2 == 0 {
                            data.row(i).to_vec()
                        } else {
                            (0..d).map(|_| r.random_range(-1.5..1.5)).collect()
                        };
                        let got = tree.nearest_scaled(&q, &scale).unwrap();
                        let want = brute_nearest(&data, &q, &scale);
                        assert_eq!(got.0, want.0, "d {d} leaf {leaf} grid {grid}");
                        assert_eq!(got.1.to_bits(), want.1.to_bits());
                    }
                }
            }
        }
    }

    #[test]
    fn a_nearest_query_names_its_bad_input() {
        let tree = KdTree::new(array![[0.0, 0.0], [1.0, 1.0]].view(), 1).unwrap();
        assert_eq!(tree.nearest_scaled(&[0.9, 0.8], &[1.0, 1.0]).unwrap().0, 1);
        assert!(matches!(
            tree.nearest_scaled(&[0.0], &[1.0, 1.0]),
            Err(PartitionError::DimensionMismatch {
                expected: 2,
                got: 1,
                ..
            })
        ));
        assert!(matches!(
            tree.nearest_scaled(&[0.0, 0.0], &[1.0]),
            Err(PartitionError::DimensionMismatch {
                expected: 2,
                got: 1,
                ..
            })
        ));
        assert!(matches!(
            tree.nearest_scaled(&[f64::NAN, 0.0], &[1.0, 1.0]),
            Err(PartitionError::NonFinite { column: 0, .. })
        ));
        for bad in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            let e = tree.nearest_scaled(&[0.0, 0.0], &[1.0, bad]).unwrap_err();
            assert!(e.to_string().contains("scale"), "{e}");
        }
    }

    #[test]
    fn boxes_hold_their_points_and_positions_are_a_permutation() {
        let data = random_data(7, 500, 3, false);
        let tree = KdTree::new(data.view(), 8).unwrap();
        let mut rows: Vec<usize> = (0..tree.len()).map(|t| tree.row_of(t)).collect();
        rows.sort_unstable();
        assert_eq!(rows, (0..500).collect::<Vec<_>>());
        for (id, n) in tree.nodes.iter().enumerate() {
            let (lo, hi) = tree.node_box(id);
            for t in n.start..n.end {
                assert_eq!(tree.position_of(tree.row_of(t)), t);
                let p = tree.point(t);
                assert_eq!(p, data.row(tree.row_of(t)).as_slice().unwrap());
                assert!((0..3).all(|k| lo[k] <= p[k] && p[k] <= hi[k]));
            }
            if n.is_leaf() {
                assert!(n.len() <= 8);
            } else {
                assert_eq!(tree.nodes[n.left].start, n.start);
                assert_eq!(tree.nodes[n.right].end, n.end);
                assert_eq!(tree.nodes[n.left].end, tree.nodes[n.right].start);
            }
        }
    }

    #[test]
    fn equal_points_make_one_leaf() {
        // 1,000 copies of one point and 3 others: a node of copies alone cannot be split, so
        // it is a leaf larger than the leaf size, and a query takes or skips it whole.
        let mut data = Array2::from_elem((1003, 2), 1.0);
        data.row_mut(1000).assign(&array![2.0, 1.0]);
        data.row_mut(1001).assign(&array![1.0, 3.0]);
        data.row_mut(1002).assign(&array![1.5, 1.0]);
        let tree = KdTree::new(data.view(), 4).unwrap();
        let leaves: Vec<Node> = tree.nodes.iter().copied().filter(Node::is_leaf).collect();
        for n in leaves.iter().filter(|n| n.len() > 4) {
            assert!((n.start..n.end).all(|t| tree.point(t) == [1.0, 1.0]));
        }
        // Splitting the copies down to 4 a leaf would take over 250 leaves.
        assert!(leaves.len() <= 12, "{} leaves", leaves.len());
        assert_eq!(
            tree.count_within(&[1.0, 1.0], 0.5, usize::MAX).unwrap(),
            1001
        );
        assert_eq!(tree.within(&[2.0, 1.0], 0.5).unwrap(), vec![1000, 1002]);
        assert_eq!(tree.within(&[2.0, 1.0], 1.0).unwrap().len(), 1002);
    }

    #[test]
    fn unlabelled_search_skips_labelled_points() {
        let data = random_data(3, 400, 2, true);
        let tree = KdTree::new(data.view(), 4).unwrap();
        let mut open = Unlabelled::new(&tree);
        for i in (0..400).step_by(3) {
            open.close(tree.position_of(i));
        }
        open.close(tree.position_of(0)); // closing twice changes nothing
        for i in (0..400).step_by(11) {
            let mut got = Vec::new();
            open.open_within(tree.position_of(i), 0.3 * 0.3, &mut got);
            let mut got: Vec<usize> = got.into_iter().map(|t| tree.row_of(t)).collect();
            got.sort_unstable();
            let want: Vec<usize> = brute(&data, data.row(i).as_slice().unwrap(), 0.3)
                .into_iter()
                .filter(|j| j % 3 != 0)
                .collect();
            assert_eq!(got, want);
        }
        assert_eq!(open.left_under[0], 400 - 134);
    }

    #[test]
    fn bad_input_is_refused() {
        let data = array![[0.0, 1.0], [2.0, 3.0]];
        assert!(matches!(
            KdTree::new(data.view(), 0),
            Err(PartitionError::InvalidParameter { ref name, .. }) if name == "leaf_size"
        ));
        assert!(matches!(
            KdTree::new(Array2::<f64>::zeros((0, 2)).view(), 4),
            Err(PartitionError::Empty { .. })
        ));
        assert!(matches!(
            KdTree::new(array![[0.0, f64::NAN]].view(), 4),
            Err(PartitionError::NonFinite { column: 1, .. })
        ));
        let tree = KdTree::new(data.view(), 4).unwrap();
        assert!(matches!(
            tree.within(&[0.0], 1.0),
            Err(PartitionError::DimensionMismatch {
                expected: 2,
                got: 1,
                ..
            })
        ));
        assert!(matches!(
            tree.count_within(&[0.0, f64::INFINITY], 1.0, 3),
            Err(PartitionError::NonFinite { column: 1, .. })
        ));
        for eps in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                tree.within(&[0.0, 0.0], eps),
                Err(PartitionError::InvalidParameter { ref name, .. }) if name == "eps"
            ));
        }
    }
}
