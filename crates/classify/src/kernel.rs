//! The RBF kernel K(x, z) = exp(−γ‖x − z‖²), sources of rows of the SMO matrix
//! Q_ij = y_i y_j K(x_i, x_j), and the least-recently-used row cache the solver reads them from.

use std::sync::OnceLock;

/// K(a, b) = exp(−γ‖a − b‖²).
#[inline]
pub fn rbf(a: &[f64], b: &[f64], gamma: f64) -> f64 {
    let mut d2 = 0.0;
    for (u, v) in a.iter().zip(b) {
        let t = u - v;
        d2 += t * t;
    }
    (-gamma * d2).exp()
}

/// Something that can compute a full row i of Q for an SMO problem of `len()` variables.
pub(crate) trait QRows: Sync {
    /// Number of variables l.
    fn len(&self) -> usize;
    /// Writes Q_ij for j in 0..l into `out`.
    fn fill_row(&self, i: usize, out: &mut [f64]);
}

/// Q rows computed from the data (row-major, `dim` columns) with the RBF kernel.
pub(crate) struct RbfRows<'a> {
    pub(crate) x: &'a [f64],
    pub(crate) dim: usize,
    pub(crate) y: &'a [f64],
    pub(crate) gamma: f64,
}

impl QRows for RbfRows<'_> {
    fn len(&self) -> usize {
        self.y.len()
    }

    fn fill_row(&self, i: usize, out: &mut [f64]) {
        let d = self.dim;
        let xi = &self.x[i * d..(i + 1) * d];
        let yi = self.y[i];
        for (j, (o, xj)) in out.iter_mut().zip(self.x.chunks_exact(d)).enumerate() {
            *o = yi * self.y[j] * rbf(xi, xj, self.gamma);
        }
    }
}

/// The kernel matrix over a superset of points (stored in f32, as LIBSVM stores Q), read
/// through an index map: row i of a subproblem is K[idx[i], idx[·]].
///
/// Rows are computed when first asked for, once, and then shared by every fit that reads the
/// matrix, on any thread. SMO touches few rows — the working pairs, nearly all of them support
/// vectors: the 5-fold Platt fit of the 2,000-point benchmark reads 646 of the 2,000 rows across
/// its six fits — so most of the n² exponentials are never needed. A row's values do not depend
/// on which fit or thread computes it.
#[derive(Debug)]
pub(crate) struct GramMatrix<'a> {
    x: &'a [f64],
    dim: usize,
    gamma: f64,
    rows: Vec<OnceLock<Box<[f32]>>>,
}

impl<'a> GramMatrix<'a> {
    /// K over all rows of `x` (row-major, `dim` columns), no row computed yet.
    pub(crate) fn new(x: &'a [f64], dim: usize, gamma: f64) -> Self {
        let n = x.len() / dim.max(1);
        Self {
            x,
            dim,
            gamma,
            rows: (0..n).map(|_| OnceLock::new()).collect(),
        }
    }

    /// Row i: K(x_i, x_j) for every j.
    #[inline]
    pub(crate) fn row(&self, i: usize) -> &[f32] {
        self.rows[i].get_or_init(|| {
            let d = self.dim;
            let xi = &self.x[i * d..(i + 1) * d];
            self.x
                .chunks_exact(d.max(1))
                .map(|xj| rbf(xi, xj, self.gamma) as f32)
                .collect()
        })
    }
}

/// Q rows gathered from a [`GramMatrix`].
pub(crate) struct GatherRows<'a> {
    pub(crate) gram: &'a GramMatrix<'a>,
    pub(crate) idx: &'a [usize],
    pub(crate) y: &'a [f64],
}

impl QRows for GatherRows<'_> {
    fn len(&self) -> usize {
        self.y.len()
    }

    fn fill_row(&self, i: usize, out: &mut [f64]) {
        let row = self.gram.row(self.idx[i]);
        let yi = self.y[i];
        for ((o, &j), &yj) in out.iter_mut().zip(self.idx).zip(self.y) {
            *o = yi * yj * f64::from(row[j]);
        }
    }
}

/// A least-recently-used cache of Q rows within a memory budget (LIBSVM's kernel cache).
pub(crate) struct RowCache<'a, S: QRows> {
    src: &'a S,
    rows: Vec<Option<Box<[f64]>>>,
    stamp: Vec<u64>,
    clock: u64,
    loaded: usize,
    capacity: usize,
}

impl<'a, S: QRows> RowCache<'a, S> {
    /// A cache holding at most `budget_bytes` of rows (and at least two rows).
    pub(crate) fn new(src: &'a S, budget_bytes: usize) -> Self {
        let l = src.len();
        let row_bytes = l.max(1) * size_of::<f64>();
        let capacity = (budget_bytes / row_bytes).clamp(2, l.max(2));
        Self {
            src,
            rows: (0..l).map(|_| None).collect(),
            stamp: vec![0; l],
            clock: 0,
            loaded: 0,
            capacity,
        }
    }

    /// Makes row i resident, never evicting row `keep`.
    fn load(&mut self, i: usize, keep: usize) {
        self.clock += 1;
        self.stamp[i] = self.clock;
        if self.rows[i].is_some() {
            return;
        }
        let mut buf = if self.loaded >= self.capacity {
            let victim = (0..self.rows.len())
                .filter(|&t| t != keep && t != i && self.rows[t].is_some())
                .min_by_key(|&t| self.stamp[t]);
            match victim.and_then(|v| self.rows[v].take()) {
                Some(b) => b,
                None => vec![0.0; self.src.len()].into_boxed_slice(),
            }
        } else {
            self.loaded += 1;
            vec![0.0; self.src.len()].into_boxed_slice()
        };
        self.src.fill_row(i, &mut buf);
        self.rows[i] = Some(buf);
    }

    /// Row i of Q.
    pub(crate) fn row(&mut self, i: usize) -> &[f64] {
        self.load(i, i);
        self.rows[i].as_deref().unwrap_or(&[])
    }

    /// Rows i and j of Q at once.
    pub(crate) fn rows2(&mut self, i: usize, j: usize) -> (&[f64], &[f64]) {
        self.load(i, j);
        self.load(j, i);
        (
            self.rows[i].as_deref().unwrap_or(&[]),
            self.rows[j].as_deref().unwrap_or(&[]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    /// Each row, computed on first use by whichever thread asks, holds K(x_i, x_j) in f32.
    #[test]
    fn lazy_gram_rows_are_the_kernel() {
        let x: Vec<f64> = (0..90).map(|k| ((k * 37) % 17) as f64 * 0.1).collect();
        let (dim, gamma) = (3, 0.7);
        let gram = GramMatrix::new(&x, dim, gamma);
        let order: Vec<usize> = (0..30).rev().chain(0..30).collect();
        let rows: Vec<Vec<f32>> = order.par_iter().map(|&i| gram.row(i).to_vec()).collect();
        for (&i, row) in order.iter().zip(&rows) {
            assert_eq!(row.len(), 30);
            for (j, &v) in row.iter().enumerate() {
                let want = rbf(
                    &x[i * dim..(i + 1) * dim],
                    &x[j * dim..(j + 1) * dim],
                    gamma,
                );
                assert_eq!(v, want as f32);
            }
            assert_eq!(row[i], 1.0);
        }
        let (ys, idx) = ([1.0, -1.0, 1.0], [4, 9, 20]);
        let q = GatherRows {
            gram: &gram,
            idx: &idx,
            y: &ys,
        };
        let mut out = [0.0; 3];
        q.fill_row(1, &mut out);
        assert_eq!(out[0], -f64::from(gram.row(9)[4]));
        assert_eq!(out[1], 1.0);
        assert_eq!(out[2], -f64::from(gram.row(9)[20]));
    }
}
