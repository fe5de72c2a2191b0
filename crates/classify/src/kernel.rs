//! The RBF kernel K(x, z) = exp(−γ‖x − z‖²), sources of rows of the SMO matrix
//! Q_ij = y_i y_j K(x_i, x_j), and the least-recently-used row cache the solver reads them from.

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

/// A precomputed kernel matrix over a superset of points (stored in f32, as LIBSVM stores Q),
/// read through an index map: row i of the subproblem is K[idx[i], idx[·]].
#[derive(Debug)]
pub(crate) struct GramMatrix {
    pub(crate) n: usize,
    pub(crate) k: Vec<f32>,
}

impl GramMatrix {
    /// K over all rows of `x` (row-major, `dim` columns); computed in parallel.
    pub(crate) fn new(x: &[f64], dim: usize, gamma: f64) -> Self {
        use rayon::prelude::*;
        let n = x.len() / dim.max(1);
        let mut k = vec![0f32; n * n];
        k.par_chunks_mut(n.max(1)).enumerate().for_each(|(i, row)| {
            let xi = &x[i * dim..(i + 1) * dim];
            for (j, o) in row.iter_mut().enumerate() {
                *o = rbf(xi, &x[j * dim..(j + 1) * dim], gamma) as f32;
            }
        });
        Self { n, k }
    }

    #[inline]
    pub(crate) fn get(&self, i: usize, j: usize) -> f64 {
        f64::from(self.k[i * self.n + j])
    }
}

/// Q rows gathered from a [`GramMatrix`].
pub(crate) struct GatherRows<'a> {
    pub(crate) gram: &'a GramMatrix,
    pub(crate) idx: &'a [usize],
    pub(crate) y: &'a [f64],
}

impl QRows for GatherRows<'_> {
    fn len(&self) -> usize {
        self.y.len()
    }

    fn fill_row(&self, i: usize, out: &mut [f64]) {
        let n = self.gram.n;
        let base = self.idx[i] * n;
        let row = &self.gram.k[base..base + n];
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
