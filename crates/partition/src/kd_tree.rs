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
//!   query's side of the split first; DBSCAN's core test also stops once so many points lie
//!   beyond ε that the rest cannot reach the cap, and is made for whole nodes of queries at
//!   once where their bounding boxes decide it (a dual-tree count, `KdTree::core_flags`);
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

/// The smallest and largest squared distance between a point of box `a` and a point of box
/// `b`, or `None` as soon as the smallest passes `r2`. Safe as [`box_distances`] is: for `p` in
/// `a` and `q` in `b`, `fl(q − p)` lies between `fl(b.lo − a.hi)` and `fl(b.hi − a.lo)`
/// (rounding is monotone), so the computed bounds hold the computed distance of every pair.
#[inline]
fn box_box_distances(a: (&[f64], &[f64]), b: (&[f64], &[f64]), r2: f64) -> Option<(f64, f64)> {
    let (mut near, mut far) = (0.0, 0.0);
    for (((&al, &ah), &bl), &bh) in a.0.iter().zip(a.1).zip(b.0).zip(b.1) {
        let gap = if bl > ah {
            bl - ah
        } else if al > bh {
            al - bh
        } else {
            0.0
        };
        near += gap * gap;
        if near > r2 {
            return None;
        }
        // Both differences cannot be negative: their sum is the two widths.
        let span = (bh - al).max(ah - bl);
        far += span * span;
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
    ///
    /// The points are copied once into the tree's buffer in row order, and each split
    /// reorders its node's rows of that buffer in place: every pass over a node's points
    /// (its bounding box, the keys of its median split) then reads memory in sequence, where
    /// reading the rows through an index array missed the cache at every point (on 10⁶ rows in
    /// 9-D, 4.9 s of a 13 s DBSCAN fit). Each split orders its rows as `select_nth_unstable` on
    /// the index array did, so the tree is the same.
    pub(crate) fn build(data: ArrayView2<'_, f64>, leaf_size: usize) -> Self {
        let (n, dim) = data.dim();
        let mut order: Vec<usize> = (0..n).collect();
        let mut points = Vec::with_capacity(n * dim);
        for row in data.rows() {
            points.extend(row.iter());
        }
        let mut tree = Self {
            dim,
            points,
            row_of: Vec::new(),
            position_of: Vec::new(),
            nodes: Vec::with_capacity(2 * n.div_ceil(leaf_size)),
            bounds: Vec::with_capacity(4 * dim * n.div_ceil(leaf_size)),
            min_row: Vec::new(),
        };
        let mut scratch = Scratch::default();
        tree.split(&mut order, 0, n, NONE, leaf_size.max(1), &mut scratch);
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

    /// Adds the node holding tree positions `start..end` (rows `order[start..end]`, whose
    /// points are `points[start * dim..end * dim]`) and, below it, its subtree; returns its
    /// index.
    fn split(
        &mut self,
        order: &mut [usize],
        start: usize,
        end: usize,
        parent: usize,
        leaf_size: usize,
        scratch: &mut Scratch,
    ) -> usize {
        let dim = self.dim;
        let mut lo = vec![f64::INFINITY; dim];
        let mut hi = vec![f64::NEG_INFINITY; dim];
        for p in self.points[start * dim..end * dim].chunks_exact(dim) {
            for (k, &x) in p.iter().enumerate() {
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
        // The median split on (key, position) pairs in the node's current order: the same
        // comparisons on the same keys as on the index array, so the same permutation.
        let keys = &mut scratch.keys;
        keys.clear();
        keys.extend((start..end).map(|t| (self.points[t * dim + widest], t)));
        keys.select_nth_unstable_by(mid - start, |a, b| a.0.total_cmp(&b.0));
        self.nodes[id].split_value = keys[mid - start].0;
        scratch.points.clear();
        scratch.rows.clear();
        for &(_, t) in keys.iter() {
            scratch
                .points
                .extend_from_slice(&self.points[t * dim..(t + 1) * dim]);
            scratch.rows.push(order[t]);
        }
        self.points[start * dim..end * dim].copy_from_slice(&scratch.points);
        order[start..end].copy_from_slice(&scratch.rows);
        let left = self.split(order, start, mid, id, leaf_size, scratch);
        let right = self.split(order, mid, end, id, leaf_size, scratch);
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
    pub(crate) fn row_of(&self, t: usize) -> usize {
        self.row_of[t]
    }

    /// The tree position of input row `i`.
    pub(crate) fn position_of(&self, i: usize) -> usize {
        self.position_of[i]
    }

    /// The tree positions under `node`.
    pub(crate) fn positions(&self, node: usize) -> std::ops::Range<usize> {
        let n = self.nodes[node];
        n.start..n.end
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
        // The core test's walk, with no stop for points out.
        let mut tally = Tally {
            inside: 0,
            outside: 0,
            need: cap,
            spare: usize::MAX,
        };
        self.tally_under(0, q, r2, &mut tally);
        tally.inside.min(cap)
    }
}

/// Buffers one build reuses for every split: the median keys, and a node's points and rows in
/// their new order.
#[derive(Default)]
struct Scratch {
    keys: Vec<(f64, usize)>,
    points: Vec<f64>,
    rows: Vec<usize>,
}

/// A running count for [`KdTree::count`], [`KdTree::reaches`] and [`KdTree::core_flags`]: the
/// points found within the radius and outside it, against the number needed and the number that
/// may lie outside before `need` is out of reach.
#[derive(Clone, Copy, Debug)]
struct Tally {
    inside: usize,
    outside: usize,
    need: usize,
    spare: usize,
}

impl Tally {
    /// Whether the answer is known: `need` points are in, or more than `spare` are out.
    fn decided(&self) -> bool {
        self.inside >= self.need || self.outside > self.spare
    }
}

impl KdTree {
    /// Whether at least `min` points lie within `r2` (squared) of `q`: DBSCAN's core test.
    ///
    /// The search stops as soon as the answer is known either way: once `min` points are in,
    /// or once more than `len − min` are out, so that the rest cannot make up `min`. The second
    /// stop is what keeps a `min` near the number of points cheap (a pair of effect clusters
    /// whose start states hold barely more than DBSCAN's minimum): nodes farther than ε are
    /// counted out whole, as nodes inside the ball are counted in whole. Fewer points than
    /// `min` is `false` at once.
    pub(crate) fn reaches(&self, q: &[f64], r2: f64, min: usize) -> bool {
        if min == 0 {
            return true;
        }
        let Some(spare) = self.len().checked_sub(min) else {
            return false;
        };
        let mut tally = Tally {
            inside: 0,
            outside: 0,
            need: min,
            spare,
        };
        self.tally_under(0, q, r2, &mut tally);
        tally.inside >= min
    }

    /// Adds the points under `node` to `tally`, nearer child first; returns `true` once the
    /// answer is known.
    fn tally_under(&self, node: usize, q: &[f64], r2: f64, tally: &mut Tally) -> bool {
        let n = self.nodes[node];
        let (lo, hi) = self.node_box(node);
        match box_distances(q, lo, hi, r2) {
            None => tally.outside += n.len(),
            Some((_, far)) if far <= r2 => tally.inside += n.len(),
            Some(_) if n.is_leaf() => {
                for t in n.start..n.end {
                    if within_r2(q, self.point(t), r2) {
                        tally.inside += 1;
                    } else {
                        tally.outside += 1;
                    }
                    if tally.decided() {
                        return true;
                    }
                }
            }
            Some(_) => {
                let (near, other) = if q[n.split_dim] < n.split_value {
                    (n.left, n.right)
                } else {
                    (n.right, n.left)
                };
                return self.tally_under(near, q, r2, tally)
                    || self.tally_under(other, q, r2, tally);
            }
        }
        tally.decided()
    }
}

/// DBSCAN's core flags by tree position, and the nodes found wholly core whose points all lie
/// within ε of each other ([`KdTree::core_flags`]).
#[derive(Debug)]
pub(crate) struct CoreFlags {
    /// Per tree position.
    pub(crate) core: Vec<bool>,
    /// Nodes, in preorder, whose points are all core and pairwise within ε: one cluster's,
    /// whose search can expand them as one.
    pub(crate) groups: Vec<usize>,
}

/// Points known to be core, by tree position, with the number flagged before each position.
struct Known<'a> {
    flags: &'a [bool],
    before: Vec<usize>,
}

impl Known<'_> {
    /// Whether every point at tree positions `start..end` is flagged.
    fn all(&self, start: usize, end: usize) -> bool {
        self.before[end] - self.before[start] == end - start
    }
}

impl KdTree {
    /// The squared diameter bound of a node's box, `Σ fl(hiₖ − loₖ)²`: no two of its points
    /// are farther apart in the per-point arithmetic (rounding is monotone).
    fn diameter2(&self, node: usize) -> f64 {
        let (lo, hi) = self.node_box(node);
        lo.iter().zip(hi).map(|(l, h)| (h - l) * (h - l)).sum()
    }

    /// Whether each point has at least `min` points within `r2` (squared), itself included:
    /// the flags [`KdTree::reaches`] gives point by point, decided for whole nodes where it can.
    ///
    /// A dual-tree count (Gray & Moore 2001): the tree is walked as queries and as references
    /// at once. A query node carries the number of points already known within ε of all of its
    /// points (in), the number known farther than ε from all of them (out), and the reference
    /// nodes still undecided for it. Each undecided reference is tested against the whole query
    /// box: within ε of every point of it, it counts in; farther than ε from all, out; else it
    /// stays undecided, split into its halves when it is larger than the query's halves. Once
    /// `min` are in, every point of the query node is core; once more than `len − min` are
    /// out, none is; otherwise its halves go on with what is left. A leaf's points finish one by
    /// one against the references left. The bounds are safe in the per-point arithmetic
    /// ([`box_box_distances`]), so the flags are exactly the per-point ones; a reference
    /// counted once for a large query node is not looked at again for any of its points, which
    /// in dense data (an ε-ball holding many times `min`) decides most points in a few tests.
    ///
    /// `known`, by tree position, flags points already known to be core (core in a DBSCAN of a
    /// subset of these points with the same ε and `min`: a neighbourhood only grows with the
    /// points around it). Their tests are skipped, and a query node of known points only is
    /// decided at once.
    pub(crate) fn core_flags(&self, r2: f64, min: usize, known: Option<&[bool]>) -> CoreFlags {
        let n = self.len();
        if min == 0 || min > n {
            return CoreFlags {
                core: vec![min == 0; n],
                groups: Vec::new(),
            };
        }
        let start = Tally {
            inside: 0,
            outside: 0,
            need: min,
            spare: n - min,
        };
        let known = known.map(|flags| {
            let mut before = Vec::with_capacity(n + 1);
            before.push(0);
            for &k in flags {
                before.push(before[before.len() - 1] + usize::from(k));
            }
            Known { flags, before }
        });
        let (core, groups) = self.core_under(0, vec![0], start, r2, known.as_ref());
        CoreFlags { core, groups }
    }

    /// The core flags of the points under the query node `node` (in tree order) and the groups
    /// under it, given `refs`, the reference nodes still undecided for its parent, and the
    /// parent's `tally`; see [`KdTree::core_flags`].
    fn core_under(
        &self,
        node: usize,
        refs: Vec<usize>,
        mut tally: Tally,
        r2: f64,
        known: Option<&Known<'_>>,
    ) -> (Vec<bool>, Vec<usize>) {
        let n = self.nodes[node];
        if known.is_some_and(|k| k.all(n.start, n.end)) {
            let mut groups = Vec::new();
            self.groups_under(node, r2, &mut groups);
            return (vec![true; n.len()], groups);
        }
        let q = self.node_box(node);
        let mut open = Vec::with_capacity(refs.len());
        let mut pending = refs;
        while let Some(r) = pending.pop() {
            let m = self.nodes[r];
            match box_box_distances(q, self.node_box(r), r2) {
                None => tally.outside += m.len(),
                Some((_, far)) if far <= r2 => tally.inside += m.len(),
                // A reference larger than the query's halves is split now, so that its
                // halves are decided for this query as a whole where they can be.
                Some(_) if !m.is_leaf() && m.len() > n.len() / 2 => {
                    pending.extend([m.left, m.right]);
                }
                Some(_) => open.push(r),
            }
            if tally.decided() {
                break;
            }
        }
        if tally.inside >= tally.need {
            let mut groups = Vec::new();
            self.groups_under(node, r2, &mut groups);
            return (vec![true; n.len()], groups);
        }
        if tally.outside > tally.spare {
            return (vec![false; n.len()], Vec::new());
        }
        if n.is_leaf() {
            // Nearest references first, so that a point well inside a cluster reaches `min`
            // after its nearest few.
            let centre: Vec<f64> =
                q.0.iter()
                    .zip(q.1)
                    .map(|(l, h)| l + (h - l) / 2.0)
                    .collect();
            let mut keyed: Vec<(f64, usize)> = open
                .iter()
                .map(|&r| {
                    let (lo, hi) = self.node_box(r);
                    (
                        box_distances(&centre, lo, hi, f64::INFINITY)
                            .map_or(f64::INFINITY, |d| d.0),
                        r,
                    )
                })
                .collect();
            keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            let open: Vec<usize> = keyed.into_iter().map(|(_, r)| r).collect();
            let core = (n.start..n.end)
                .map(|t| {
                    if known.is_some_and(|k| k.flags[t]) {
                        return true;
                    }
                    let p = self.point(t);
                    let mut own = tally;
                    for &r in &open {
                        if self.tally_under(r, p, r2, &mut own) {
                            break;
                        }
                    }
                    own.inside >= own.need
                })
                .collect();
            return (core, Vec::new());
        }
        let right_refs = open.clone();
        let ((mut core, mut groups), (right_core, right_groups)) = rayon::join(
            || self.core_under(n.left, open, tally, r2, known),
            || self.core_under(n.right, right_refs, tally, r2, known),
        );
        core.extend(right_core);
        groups.extend(right_groups);
        (core, groups)
    }

    /// The highest nodes under `node` whose points all lie within `r2` of each other, in
    /// preorder.
    fn groups_under(&self, node: usize, r2: f64, out: &mut Vec<usize>) {
        let n = self.nodes[node];
        if self.diameter2(node) <= r2 {
            out.push(node);
        } else if !n.is_leaf() {
            self.groups_under(n.left, r2, out);
            self.groups_under(n.right, r2, out);
        }
    }

    /// Whether some point under `node` lies within `r2` of `q`.
    fn any_within_under(&self, node: usize, q: &[f64], r2: f64) -> bool {
        let mut tally = Tally {
            inside: 0,
            outside: 0,
            need: 1,
            spare: self.nodes[node].len() - 1,
        };
        self.tally_under(node, q, r2, &mut tally);
        tally.inside >= 1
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
            self.all_open_under(node, out);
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

impl Unlabelled<'_> {
    /// Appends to `out` the tree positions of the unlabelled points within `r2` (squared) of
    /// some point under the node `group`: what searching from each of its points would find,
    /// in one walk of the tree.
    pub(crate) fn open_near_group(&self, group: usize, r2: f64, out: &mut Vec<usize>) {
        self.open_near_group_under(0, group, r2, out);
    }

    fn open_near_group_under(&self, node: usize, group: usize, r2: f64, out: &mut Vec<usize>) {
        if self.left_under[node] == 0 {
            return;
        }
        let tree = self.tree;
        let n = tree.nodes[node];
        let g = tree.node_box(group);
        let Some((_, far)) = box_box_distances(g, tree.node_box(node), r2) else {
            return;
        };
        if far <= r2 {
            self.all_open_under(node, out);
        } else if n.is_leaf() {
            out.extend((n.start..n.end).filter(|&t| {
                self.open[t]
                    && match box_distances(tree.point(t), g.0, g.1, r2) {
                        None => false,
                        Some((_, far)) if far <= r2 => true,
                        Some(_) => tree.any_within_under(group, tree.point(t), r2),
                    }
            }));
        } else {
            self.open_near_group_under(n.left, group, r2, out);
            self.open_near_group_under(n.right, group, r2, out);
        }
    }

    /// Appends every unlabelled point under `node`, in tree order, descending only into
    /// subtrees that still hold one: a large node inside the ball with a few unlabelled points
    /// costs those points' paths, not a scan of the whole node.
    fn all_open_under(&self, node: usize, out: &mut Vec<usize>) {
        if self.left_under[node] == 0 {
            return;
        }
        let n = self.tree.nodes[node];
        if n.is_leaf() || self.left_under[node] == n.len() {
            out.extend((n.start..n.end).filter(|&t| self.open[t]));
        } else {
            self.all_open_under(n.left, out);
            self.all_open_under(n.right, out);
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
                            // The core test, with both of its stops, at every minimum.
                            let r2 = eps * eps;
                            for min in (0..=data.nrows() + 1).step_by(13) {
                                assert_eq!(
                                    tree.reaches(&q, r2, min),
                                    want.len() >= min,
                                    "d {d} leaf {leaf} eps {eps} min {min}"
                                );
                            }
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
    fn group_core_flags_equal_the_per_point_test() {
        use rand_distr::{Distribution, Normal};
        let mut r = pamdp_core::rng::rng(9);
        let tight = Normal::new(0.0, 0.03).unwrap();
        // Two tight blobs, a line through them and uniform noise, in 3-D.
        let mut rows = Vec::new();
        for i in 0..2400 {
            let c = match i % 4 {
                0 => 0.0,
                1 => 1.0,
                2 => r.random_range(0.0..1.0),
                _ => f64::NAN,
            };
            if c.is_nan() {
                rows.extend((0..3).map(|_| r.random_range(-1.0..2.0)));
            } else {
                rows.extend((0..3).map(|_| c + tight.sample(&mut r)));
            }
        }
        let data = Array2::from_shape_vec((2400, 3), rows).unwrap();
        let tree = KdTree::new(data.view(), 16).unwrap();
        let mut grouped = 0;
        for eps in [0.1, 0.3, 0.8] {
            let r2: f64 = eps * eps;
            for min in [1, 20, 300, 599, 1500, 2400, 2401] {
                let flags = tree.core_flags(r2, min, None);
                let want: Vec<bool> = (0..tree.len())
                    .map(|t| tree.count(tree.point(t), r2, usize::MAX) >= min)
                    .collect();
                assert_eq!(flags.core, want, "eps {eps} min {min}");
                for &g in &flags.groups {
                    assert!(tree.diameter2(g) <= r2);
                    assert!(tree.positions(g).all(|t| flags.core[t]));
                    grouped += tree.positions(g).len();
                }
            }
        }
        assert!(
            grouped > 10_000,
            "the group test decided only {grouped} points"
        );
        // The group search finds what the searches from each of its points find.
        let flags = tree.core_flags(0.09, 20, None);
        let mut open = Unlabelled::new(&tree);
        for t in (0..tree.len()).step_by(5) {
            open.close(t);
        }
        for &g in flags.groups.iter().step_by(7) {
            let mut got = Vec::new();
            open.open_near_group(g, 0.09, &mut got);
            got.sort_unstable();
            let mut want: Vec<usize> = Vec::new();
            for t in tree.positions(g) {
                open.open_within(t, 0.09, &mut want);
            }
            want.sort_unstable();
            want.dedup();
            assert_eq!(got, want);
        }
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
        // At 0.9 whole nodes inside the ball hold labelled and unlabelled points alike.
        for eps in [0.3, 0.9] {
            for i in (0..400).step_by(11) {
                let mut got = Vec::new();
                open.open_within(tree.position_of(i), eps * eps, &mut got);
                let mut got: Vec<usize> = got.into_iter().map(|t| tree.row_of(t)).collect();
                got.sort_unstable();
                let want: Vec<usize> = brute(&data, data.row(i).as_slice().unwrap(), eps)
                    .into_iter()
                    .filter(|j| j % 3 != 0)
                    .collect();
                assert_eq!(got, want, "eps {eps}");
            }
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
