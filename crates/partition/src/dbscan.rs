//! DBSCAN (Ester, Kriegel, Sander & Xu 1996) with radius queries on a kd-tree.
//!
//! Neighbourhoods come from box queries on a kd-tree of the `kdtree` crate (run-time
//! dimensions), filtered by the exact distance, in parallel with rayon.
//!
//! The labels equal scikit-learn's `DBSCAN(eps, min_samples).fit(X).labels_` exactly, cluster
//! numbers included: neighbourhoods are the points at squared Euclidean distance ≤ ε² (the point
//! itself included), a point is core when its neighbourhood holds at least `min_samples` points,
//! and clusters are grown by the same depth-first search as scikit-learn's `dbscan_inner`: scan
//! the points in index order, start a new cluster at each unlabelled core point, and label every
//! point reached. A border point within ε of core points of two clusters therefore goes to the
//! cluster found first, the one whose lowest-index core point comes first.

use std::collections::HashMap;

use kdtree::KdTree;
use ndarray::ArrayView2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{DbscanParams, PartitionError, Result};

/// DBSCAN with validated parameters; build it with [`DbscanParams::check`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dbscan {
    params: DbscanParams,
}

/// The result of a DBSCAN fit.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Clustering {
    labels: Vec<Option<usize>>,
    core: Vec<bool>,
    n_clusters: usize,
}

/// Leaf size of the kd-tree (the crate's default is 16); 64 was fastest on the 10k × 6-D
/// benchmark.
const LEAF_CAPACITY: usize = 64;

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
        let _span =
            tracing::debug_span!("dbscan", rows = data.nrows(), cols = data.ncols()).entered();
        check_data("data", data)?;
        // Equal rows have equal neighbourhoods, so they share core status and label; clustering
        // each distinct row once, weighted by its count, gives scikit-learn's result exactly
        // (distinct rows keep the order of their first occurrence) and keeps the kd-tree from
        // piling equal points, which it cannot split, into one leaf.
        let (rows, weights, of_row) = distinct_rows(data);
        let neighbourhoods = self.neighbourhoods(data.ncols(), &rows, &weights)?;
        let distinct = grow_clusters(&neighbourhoods);
        Ok(Clustering {
            labels: of_row.iter().map(|&u| distinct.labels[u]).collect(),
            core: of_row.iter().map(|&u| distinct.core[u]).collect(),
            n_clusters: distinct.n_clusters,
        })
    }

    /// The ε-neighbourhood of every distinct row, as indices in the kd-tree's (deterministic)
    /// order. A row whose neighbourhood weighs less than `min_samples` is not core and is never
    /// expanded, so only that is kept.
    fn neighbourhoods(
        &self,
        dim: usize,
        rows: &[Vec<f64>],
        weights: &[usize],
    ) -> Result<Vec<Neighbourhood>> {
        let mut tree: KdTree<f64, usize, &[f64]> = KdTree::with_capacity(dim, LEAF_CAPACITY);
        for (i, row) in rows.iter().enumerate() {
            tree.add(row.as_slice(), i)
                .map_err(|e| PartitionError::Unsupported(format!("kd-tree: {e}")))?;
        }
        let eps = self.params.eps;
        let r2 = eps * eps;
        let min = self.params.min_samples;
        // Each query is independent, so the result does not depend on the thread count.
        rows.par_iter()
            .map(|row| {
                // The kd-tree's box query walks the tree with a plain stack; its ball query
                // keeps two binary heaps and was 2× slower here. The box is widened past any
                // rounding of q ± ε, and the exact test Σd² ≤ ε² decides.
                let widen = |x: f64| eps * (1.0 + 1e-9) + 4.0 * f64::EPSILON * x.abs();
                let lo: Vec<f64> = row.iter().map(|&x| x - widen(x)).collect();
                let hi: Vec<f64> = row.iter().map(|&x| x + widen(x)).collect();
                let boxed = tree
                    .bounding_box(&lo, &hi)
                    .map_err(|e| PartitionError::Unsupported(format!("kd-tree: {e}")))?;
                let idx: Vec<usize> = boxed
                    .into_iter()
                    .copied()
                    .filter(|&j| squared_euclidean(row, &rows[j]) <= r2)
                    .collect();
                if idx.iter().map(|&j| weights[j]).sum::<usize>() < min {
                    return Ok(Neighbourhood::Small);
                }
                Ok(Neighbourhood::Core(idx))
            })
            .collect()
    }
}

enum Neighbourhood {
    /// Fewer than `min_samples` points: not a core point.
    Small,
    /// A core point's neighbours. Their order does not change the labels: each search labels
    /// every point density-reachable from its seed that no earlier search labelled.
    Core(Vec<usize>),
}

/// The distinct rows in order of first occurrence, how often each occurs, and the distinct row
/// of every row. Rows are equal when their values are (−0 equals +0).
fn distinct_rows(data: ArrayView2<'_, f64>) -> (Vec<Vec<f64>>, Vec<usize>, Vec<usize>) {
    let mut index: HashMap<Vec<u64>, usize> = HashMap::with_capacity(data.nrows());
    let (mut rows, mut weights) = (Vec::new(), Vec::new());
    let of_row = data
        .outer_iter()
        .map(|r| {
            let key: Vec<u64> = r.iter().map(|&x| (x + 0.0).to_bits()).collect();
            *index.entry(key).or_insert_with(|| {
                rows.push(r.to_vec());
                weights.push(0);
                rows.len() - 1
            })
        })
        .collect::<Vec<usize>>();
    for &u in &of_row {
        weights[u] += 1;
    }
    (rows, weights, of_row)
}

/// Σ (aᵢ − bᵢ)², summed in index order as scikit-learn's Euclidean `rdist` does.
fn squared_euclidean(a: &[f64], b: &[f64]) -> f64 {
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
        let d = x - y;
        s += d * d;
    }
    s
}

/// scikit-learn's `dbscan_inner`: depth-first search from each unlabelled core point in index
/// order; non-core points are labelled when first reached and never expanded.
fn grow_clusters(neighbourhoods: &[Neighbourhood]) -> Clustering {
    let n = neighbourhoods.len();
    let core: Vec<bool> = neighbourhoods
        .iter()
        .map(|nb| matches!(nb, Neighbourhood::Core(_)))
        .collect();
    let mut labels: Vec<Option<usize>> = vec![None; n];
    let mut stack: Vec<usize> = Vec::new();
    let mut label = 0;
    for start in 0..n {
        if labels[start].is_some() || !core[start] {
            continue;
        }
        let mut i = start;
        loop {
            if labels[i].is_none() {
                labels[i] = Some(label);
                if let Neighbourhood::Core(nb) = &neighbourhoods[i] {
                    stack.extend(nb.iter().copied().filter(|&v| labels[v].is_none()));
                }
            }
            match stack.pop() {
                Some(next) => i = next,
                None => break,
            }
        }
        label += 1;
    }
    Clustering {
        labels,
        core,
        n_clusters: label,
    }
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
