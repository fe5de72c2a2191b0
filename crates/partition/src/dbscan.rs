//! DBSCAN (Ester, Kriegel, Sander & Xu 1996) with radius queries on our own static kd-tree.
//!
//! The labels equal scikit-learn's `DBSCAN(eps, min_samples).fit(X).labels_` exactly, cluster
//! numbers included: neighbourhoods are the points at squared Euclidean distance ≤ ε² (the point
//! itself included, `Σ (aᵢ − bᵢ)²` summed in index order as scikit-learn's `rdist`), a point is
//! core when its neighbourhood holds at least `min_samples` points, and clusters are numbered
//! and claim border points as scikit-learn's `dbscan_inner` does: scan the points in index
//! order, start a new cluster at each unlabelled core point, and label every point reached. A
//! border point within ε of core points of two clusters therefore goes to the cluster found
//! first, the one whose lowest-index core point comes first.
//!
//! Three facts keep the work far below listing every neighbourhood (6.35 M neighbour pairs on
//! the 10,000-point benchmark):
//!
//! - core detection needs only to know whether a neighbourhood reaches `min_samples`. Each
//!   test stops as soon as the answer is known either way (`min_samples` points in, or so many
//!   out that the rest cannot make it up), and adds whole kd-tree nodes lying inside the ε-ball
//!   by their size, or lying beyond it by theirs ([`KdTree`]);
//! - points close together have nearly the same neighbourhood, so the tests are made for
//!   whole nodes at once (a dual-tree count): a node within ε of every point of a query node
//!   counts for all of them, and a query node is decided core, or not, without looking at its
//!   points when it can be. The halves of a query node are tested in parallel with rayon,
//!   each independent of the other, so the result does not depend on the thread count. This
//!   is what keeps a large `min_samples` cheap: on the catapult's 10⁶ start states in 9-D with
//!   min 10,000 the core test took 40–52 s point by point and takes 6–7 s so;
//! - a cluster's search labels a point when it first reaches it and expands only core points,
//!   and a point once labelled never changes (a core point reached from a cluster is in that
//!   cluster's connected component; a border point keeps the first cluster that reached it).
//!   So each expansion asks only for the *unlabelled* points within ε, and the search skips
//!   every kd-tree node whose points are all labelled. Labelling a point when it is found
//!   rather than when it is popped (as scikit-learn does) changes the order of the search but
//!   not its result: each cluster is the set of points density-reachable from its first core
//!   point that no earlier cluster labelled. A node of core points all within ε of each other
//!   is in one cluster, and is expanded once as a whole: the unlabelled points within ε of
//!   some point of it (33–44 s → 1.6–1.9 s for the search on the same data).
//!
//! The search is sequential (cluster numbers depend on the order); on the benchmark it takes
//! about as long as the core counts on 2 threads.
//!
//! Why not the `kdtree` crate, used here before: its queries cannot take a node lying inside
//! the ε-ball whole, stop a count at `min_samples` or skip labelled points, so they listed
//! all 6.35 M neighbour pairs of the benchmark, about as slowly as scanning every pair (its box
//! query 0.82 s, its ball query 1.5 s, brute force 1.2 s, single-threaded). With it the whole
//! fit took 0.56 s against scikit-learn's 0.50 s in the same run; with [`KdTree`] it takes
//! 0.043 s against 0.40 s (2 threads; `docs/partition.md` has the table).

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use crate::kd_tree::{CoreFlags, KdTree, Unlabelled};
use crate::{DbscanParams, PartitionError, Result};

/// DBSCAN with validated parameters; build it with [`DbscanParams::check`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dbscan {
    params: DbscanParams,
}

impl pamdp_core::Clusterer for Dbscan {
    /// [`Dbscan::fit`]'s labels.
    fn clusters(&self, rows: ArrayView2<'_, f64>) -> pamdp_core::Result<Vec<Option<usize>>> {
        Ok(self.fit(rows)?.labels().to_vec())
    }
}

impl pamdp_core::StartClusterer for Dbscan {
    /// [`Dbscan::fit`]'s clusters ([`Clustering::clusters`]), noise left out.
    fn clusters(&self, rows: ArrayView2<'_, f64>) -> pamdp_core::Result<Vec<Vec<usize>>> {
        Ok(self.fit(rows)?.clusters())
    }

    /// ε.
    fn radius(&self) -> f64 {
        self.params.eps
    }
}

/// The result of a DBSCAN fit.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Clustering {
    labels: Vec<Option<usize>>,
    core: Vec<bool>,
    n_clusters: usize,
}

/// Points per kd-tree leaf: on the 10k × 6-D benchmark 16 and 32 were equally fast, 8 slowed
/// the core counts and 64 the cluster search.
const LEAF_SIZE: usize = 16;

impl Dbscan {
    pub(crate) fn from_checked(params: DbscanParams) -> Self {
        Self { params }
    }

    /// The parameters.
    pub fn params(&self) -> DbscanParams {
        self.params
    }

    /// Clusters the rows of `data`.
    ///
    /// Fewer rows than `min_samples` is not an error: no point can be core, and every point is
    /// noise (as in scikit-learn). A variable that is constant adds nothing to any distance, so
    /// the result is that of the data without it.
    ///
    /// # Errors
    /// [`PartitionError::Empty`] for no rows, [`PartitionError::NoVariables`] for no columns,
    /// [`PartitionError::NonFinite`] naming the first NaN or infinite entry.
    pub fn fit(&self, data: ArrayView2<'_, f64>) -> Result<Clustering> {
        self.fit_inner(data, None)
    }

    /// [`Dbscan::fit`], told which rows are already known to be core: `known_core[i]` may be
    /// `true` only when row `i` is core in this DBSCAN of some subset of `data`'s rows (a
    /// neighbourhood only grows with the points around it, so such a row is core in `data`
    /// too). Their core tests are skipped; the result is [`Dbscan::fit`]'s.
    ///
    /// Option partitioning clusters the start states of two effect clusters together, and the
    /// rows core in either cluster alone need no test in the union.
    ///
    /// # Errors
    /// As [`Dbscan::fit`], and [`PartitionError::DimensionMismatch`] when `known_core` does not
    /// have one flag per row.
    pub fn fit_known_core(
        &self,
        data: ArrayView2<'_, f64>,
        known_core: &[bool],
    ) -> Result<Clustering> {
        if known_core.len() != data.nrows() {
            return Err(PartitionError::DimensionMismatch {
                what: "known_core".into(),
                expected: data.nrows(),
                got: known_core.len(),
            });
        }
        self.fit_inner(data, Some(known_core))
    }

    fn fit_inner(
        &self,
        data: ArrayView2<'_, f64>,
        known_core: Option<&[bool]>,
    ) -> Result<Clustering> {
        let _span =
            tracing::debug_span!("dbscan", rows = data.nrows(), cols = data.ncols()).entered();
        check_data("data", data)?;
        let tree = KdTree::build(data, LEAF_SIZE);
        let eps = self.params.eps;
        let r2 = eps * eps;
        let min = self.params.min_samples;
        // The known flags by tree position.
        let known: Option<Vec<bool>> =
            known_core.map(|k| (0..tree.len()).map(|t| k[tree.row_of(t)]).collect());
        // Core flags by tree position; each test is independent of the others.
        let flags = {
            let _span = tracing::debug_span!("core points").entered();
            tree.core_flags(r2, min, known.as_deref())
        };
        let (label_at, n_clusters) = {
            let _span = tracing::debug_span!("clusters").entered();
            grow_clusters(&tree, &flags, r2)
        };
        let core = flags.core;
        let (labels, core) = (0..tree.len())
            .map(|i| {
                let t = tree.position_of(i);
                (label_at[t], core[t])
            })
            .unzip();
        Ok(Clustering {
            labels,
            core,
            n_clusters,
        })
    }
}

/// The clusters of scikit-learn's `dbscan_inner`: from each unlabelled core point, in row order,
/// a search that labels every unlabelled point within ε of a core point it reaches. Labels and
/// core flags are by tree position; returns the labels and the number of clusters.
///
/// A core point in one of `flags.groups` (nodes of core points all within ε of each other, so
/// all in one cluster) is searched from as its whole group, once: the points within ε of some
/// point of the group are those the searches from each would find.
fn grow_clusters(tree: &KdTree, flags: &CoreFlags, r2: f64) -> (Vec<Option<usize>>, usize) {
    const NO_GROUP: usize = usize::MAX;
    let core = &flags.core;
    let mut group_of = vec![NO_GROUP; tree.len()];
    for (g, &node) in flags.groups.iter().enumerate() {
        group_of[tree.positions(node)].fill(g);
    }
    let mut searched = vec![false; flags.groups.len()];
    let mut labels: Vec<Option<usize>> = vec![None; tree.len()];
    let mut open = Unlabelled::new(tree);
    let (mut stack, mut found) = (Vec::new(), Vec::new());
    let mut label = 0;
    for row in 0..tree.len() {
        let start = tree.position_of(row);
        if !core[start] || !open.is_open(start) {
            continue;
        }
        labels[start] = Some(label);
        open.close(start);
        stack.push(start);
        while let Some(t) = stack.pop() {
            found.clear();
            match group_of[t] {
                NO_GROUP => open.open_within(t, r2, &mut found),
                g if searched[g] => continue,
                g => {
                    searched[g] = true;
                    open.open_near_group(flags.groups[g], r2, &mut found);
                }
            }
            for &u in &found {
                labels[u] = Some(label);
                open.close(u);
                if core[u] {
                    stack.push(u);
                }
            }
        }
        label += 1;
    }
    debug_assert!((0..tree.len()).all(|t| labels[t].is_some() != open.is_open(t)));
    (labels, label)
}

/// Refuses an empty, zero-width or non-finite matrix.
pub(crate) fn check_data(what: &str, data: ArrayView2<'_, f64>) -> Result<()> {
    if data.nrows() == 0 {
        return Err(PartitionError::Empty { what: what.into() });
    }
    if data.ncols() == 0 {
        return Err(PartitionError::NoVariables { what: what.into() });
    }
    check_finite(what, data)
}

/// Refuses a matrix with a NaN or infinite entry, naming the first.
pub(crate) fn check_finite(what: &str, data: ArrayView2<'_, f64>) -> Result<()> {
    for ((row, column), &value) in data.indexed_iter() {
        if !value.is_finite() {
            return Err(PartitionError::NonFinite {
                what: what.into(),
                row,
                column,
                value,
            });
        }
    }
    Ok(())
}

impl Clustering {
    /// The cluster of each row (`None` for noise); clusters are numbered 0, 1, … in the order
    /// scikit-learn numbers them.
    pub fn labels(&self) -> &[Option<usize>] {
        &self.labels
    }

    /// The labels in scikit-learn's convention: −1 for noise.
    pub fn sklearn_labels(&self) -> Vec<i64> {
        self.labels
            .iter()
            .map(|l| l.map_or(-1, |c| c as i64))
            .collect()
    }

    /// Whether each row is a core point.
    pub fn core(&self) -> &[bool] {
        &self.core
    }

    /// The number of clusters (noise not counted).
    pub fn n_clusters(&self) -> usize {
        self.n_clusters
    }

    /// The number of rows clustered.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Whether no rows were clustered (never, for a successful fit).
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// The rows of each cluster, in row order, indexed by cluster.
    pub fn clusters(&self) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new(); self.n_clusters];
        for (i, l) in self.labels.iter().enumerate() {
            if let Some(c) = l {
                out[*c].push(i);
            }
        }
        out
    }

    /// The noise rows, in row order.
    pub fn noise(&self) -> Vec<usize> {
        (0..self.labels.len())
            .filter(|&i| self.labels[i].is_none())
            .collect()
    }

    /// Whether every row is noise.
    pub fn all_noise(&self) -> bool {
        self.n_clusters == 0
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use ndarray::{Array2, array};

    fn fit(data: &Array2<f64>, eps: f64, min_samples: usize) -> Result<Clustering> {
        DbscanParams { eps, min_samples }.check()?.fit(data.view())
    }

    #[test]
    fn hand_computed_line() {
        // 0, 0.1, 0.2 are within 0.15 of each other pairwise-adjacent; 0.2 has 2 neighbours
        // (0.1 and itself) so with min 3 only 0.1 is core; 5.0 is alone.
        let data = array![[0.0], [0.1], [0.2], [5.0]];
        let c = fit(&data, 0.15, 3).unwrap();
        assert_eq!(c.core(), &[false, true, false, false]);
        assert_eq!(c.labels(), &[Some(0), Some(0), Some(0), None]);
        assert_eq!(c.n_clusters(), 1);
        assert_eq!(c.noise(), vec![3]);
        // As pamdp-core's Clusterer: the same labels; bad data is an error.
        let d = DbscanParams {
            eps: 0.15,
            min_samples: 3,
        }
        .check()
        .unwrap();
        let clusterer: &dyn pamdp_core::Clusterer = &d;
        assert_eq!(clusterer.clusters(data.view()).unwrap(), c.labels());
        assert!(clusterer.clusters(array![[f64::NAN]].view()).is_err());
    }

    #[test]
    fn radius_is_inclusive() {
        // Distance exactly ε counts as a neighbour (scikit-learn compares ≤).
        let data = array![[0.0], [0.5]];
        let c = fit(&data, 0.5, 2).unwrap();
        assert_eq!(c.labels(), &[Some(0), Some(0)]);
    }

    #[test]
    fn border_point_goes_to_the_first_cluster() {
        // Two tight groups at 0 and 2, a border point at 1.0 within ε = 1.05 of one core point of
        // each group but itself with only 3 neighbours. Row order decides: the group whose first
        // core point comes first in row order claims it.
        let mut rows = vec![vec![1.0]];
        for k in 0..4 {
            rows.push(vec![2.0 + 0.01 * k as f64]);
        }
        for k in 0..4 {
            rows.push(vec![-0.01 * k as f64]);
        }
        let data = Array2::from_shape_vec((9, 1), rows.concat()).unwrap();
        let c = fit(&data, 1.005, 4).unwrap();
        assert!(!c.core()[0]);
        // The group at 2 holds rows 1..5, whose core points come before those at 0.
        assert_eq!(c.labels()[0], Some(0));
        assert_eq!(c.labels()[1], Some(0));
        assert_eq!(c.labels()[5], Some(1));
    }

    #[test]
    fn fewer_rows_than_min_samples_is_all_noise() {
        let data = array![[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]];
        let c = fit(&data, 1.0, 4).unwrap();
        assert!(c.all_noise());
        assert_eq!(c.sklearn_labels(), vec![-1, -1, -1]);
        assert!(c.core().iter().all(|&b| !b));
    }

    #[test]
    fn many_equal_rows_are_one_cluster() {
        // 3,000 copies of the canonical start and 10 scattered points: duplicates count toward
        // min_samples one by one, as in scikit-learn.
        let mut data = Array2::zeros((3010, 2));
        for i in 0..10 {
            data[[3000 + i, 0]] = 10.0 + i as f64;
        }
        let c = fit(&data, 0.5, 3000).unwrap();
        assert_eq!(c.n_clusters(), 1);
        assert!(c.core()[..3000].iter().all(|&b| b));
        assert_eq!(c.noise(), (3000..3010).collect::<Vec<_>>());
        assert!(fit(&data, 0.5, 3001).unwrap().all_noise());
    }

    #[test]
    fn constant_column_changes_nothing() {
        let data = array![[0.0], [0.1], [0.2], [3.0], [3.1], [3.15], [9.0]];
        let mut wide = Array2::from_elem((7, 2), 4.25);
        wide.column_mut(0).assign(&data.column(0));
        let a = fit(&data, 0.15, 2).unwrap();
        let b = fit(&wide, 0.15, 2).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.n_clusters(), 2);
    }

    #[test]
    fn bad_input_is_refused() {
        let empty = Array2::<f64>::zeros((0, 2));
        assert!(matches!(
            fit(&empty, 1.0, 2),
            Err(PartitionError::Empty { .. })
        ));
        let narrow = Array2::<f64>::zeros((3, 0));
        assert!(matches!(
            fit(&narrow, 1.0, 2),
            Err(PartitionError::NoVariables { .. })
        ));
        let nan = array![[0.0, 1.0], [f64::NAN, 2.0]];
        assert!(matches!(
            fit(&nan, 1.0, 2),
            Err(PartitionError::NonFinite {
                row: 1,
                column: 0,
                ..
            })
        ));
        let inf = array![[0.0, f64::INFINITY]];
        assert!(matches!(
            fit(&inf, 1.0, 2),
            Err(PartitionError::NonFinite {
                row: 0,
                column: 1,
                ..
            })
        ));
    }

    #[test]
    fn bad_params_are_refused() {
        for eps in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = DbscanParams {
                eps,
                min_samples: 5,
            }
            .check()
            .unwrap_err();
            assert!(
                matches!(e, PartitionError::InvalidParameter { ref name, .. } if name == "eps")
            );
        }
        let e = DbscanParams {
            eps: 0.3,
            min_samples: 0,
        }
        .check()
        .unwrap_err();
        assert!(
            matches!(e, PartitionError::InvalidParameter { ref name, .. } if name == "min_samples")
        );
        assert!(DbscanParams::catapult().check().is_ok());
        assert_eq!(
            DbscanParams::default(),
            DbscanParams {
                eps: 0.32,
                min_samples: 100
            }
        );
        assert_eq!(
            DbscanParams::coffee(),
            DbscanParams {
                eps: 0.9,
                min_samples: 5
            }
        );
    }
}
