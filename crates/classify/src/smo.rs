//! Sequential minimal optimisation for the C-SVC dual, as LIBSVM solves it.
//!
//! min_α ½ αᵀQα − eᵀα subject to yᵀα = 0 and 0 ≤ α_i ≤ C_i, with Q_ij = y_i y_j K(x_i, x_j)
//! and C_i = C·w₊ or C·w₋ by class, with LIBSVM's shrinking heuristic (bounded variables that cannot join a
//! violating pair soon leave the active set every min(l, 1000) iterations; their gradients are
//! rebuilt from Ḡ before the final check). Working pairs are chosen by the second-order rule of
//! Fan, Chen & Lin (2005, "Working set selection using second order information for training
//! support vector machines", JMLR 6): i maximises −y_i∇_i f over the upper set, j minimises the
//! guaranteed decrease −(G_max − y_j∇_j f)²/a_ij over the lower set. The pair update, the clipping
//! to the box and the bias ρ follow LIBSVM's `Solver::Solve` and `calculate_rho`.

use crate::kernel::{QRows, RowCache};

/// LIBSVM's τ: the curvature used when a_ij ≤ 0.
const TAU: f64 = 1e-12;

/// What the solver returns.
#[derive(Debug, Clone)]
pub(crate) struct SmoSolution {
    /// The dual variables α.
    pub(crate) alpha: Vec<f64>,
    /// The bias: f(x) = Σ α_i y_i K(x_i, x) − ρ.
    pub(crate) rho: f64,
    /// Iterations taken.
    pub(crate) iterations: usize,
    /// Whether the stopping rule was met (false: the iteration cap was hit first).
    pub(crate) converged: bool,
    /// The gradient ∇f = Qα − e at α, for every variable (the shrunk ones rebuilt), so that a
    /// solve with larger bounds can start from this one ([`WarmStart`]).
    pub(crate) grad: Vec<f64>,
}

/// A feasible starting point for [`solve`]: a previous solution's α and its gradient Qα − e.
///
/// A solution for bounds C_i stays feasible for bounds C'_i ≥ C_i (yᵀα = 0 and
/// 0 ≤ α_i ≤ C_i ≤ C'_i), so a grid that walks C upwards can seed each solve with the last one
/// (α seeding, DeCoste & Wagstaff 2000, "Alpha seeding for support vector machines", KDD).
/// The solver then stops at the same tolerance on the maximal violating pair as a cold start:
/// both are ε-optimal solutions of the same dual, equal up to that tolerance, not to the bit.
pub(crate) struct WarmStart<'a> {
    /// α of the previous solution.
    pub(crate) alpha: &'a [f64],
    /// Its gradient Qα − e.
    pub(crate) grad: &'a [f64],
}

/// Independent running maxima in the working-set scans.
const LANES: usize = 4;

/// A running maximum under LIBSVM's `if v >= best` rule: the last of equal values wins, and
/// NaN never does.
#[derive(Clone, Copy)]
struct Best {
    value: f64,
    index: usize,
}

impl Best {
    fn new() -> Self {
        Self {
            value: f64::NEG_INFINITY,
            index: usize::MAX,
        }
    }

    #[inline]
    fn offer(&mut self, v: f64, t: usize) {
        let better = v >= self.value;
        self.value = if better { v } else { self.value };
        self.index = if better { t } else { self.index };
    }

    /// The best over lanes that each saw an ascending subsequence of the variables: the
    /// largest value, and among equal values the highest index — the one a single scan in
    /// index order would have kept.
    fn merge(lanes: &[Self]) -> Self {
        let mut best = Self::new();
        for l in lanes.iter().filter(|l| l.index != usize::MAX) {
            if best.index == usize::MAX
                || l.value > best.value
                || (l.value == best.value && l.index > best.index)
            {
                best = *l;
            }
        }
        best
    }
}

/// What the second scan of the working-set selection needs of the chosen i.
struct Pair<'q> {
    gmax: f64,
    /// Q_ii + 1.
    diag: f64,
    /// 2 y_i.
    twice_yi: f64,
    /// Row i of Q.
    qi: &'q [f64],
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Bound {
    Lower,
    Upper,
    Free,
}

struct State<'y> {
    y: &'y [f64],
    alpha: Vec<f64>,
    grad: Vec<f64>,
    bound: Vec<Bound>,
    /// Membership of LIBSVM's I_up: y_t = +1 below C_t, or y_t = −1 above 0 (α_t can move
    /// so that y_tα_t grows).
    up: Vec<bool>,
    /// Membership of I_low: y_t = +1 above 0, or y_t = −1 below C_t.
    low: Vec<bool>,
    c: Vec<f64>,
    /// The variables not shrunk away (LIBSVM's active set), ascending.
    active: Vec<usize>,
    /// Ḡ_i = Σ_{j at upper bound} C_j Q_ij, for reconstructing shrunk gradients.
    g_bar: Vec<f64>,
    /// Whether the active set was already restored once near convergence.
    unshrunk: bool,
}

// The loops index several parallel arrays (α, ∇f, bounds, y) at once.
#[allow(clippy::needless_range_loop)]
impl State<'_> {
    fn update_bound(&mut self, i: usize) {
        let b = if self.alpha[i] >= self.c[i] {
            Bound::Upper
        } else if self.alpha[i] <= 0.0 {
            Bound::Lower
        } else {
            Bound::Free
        };
        self.bound[i] = b;
        let positive = self.y[i] > 0.0;
        self.up[i] = if positive {
            b != Bound::Upper
        } else {
            b != Bound::Lower
        };
        self.low[i] = if positive {
            b != Bound::Lower
        } else {
            b != Bound::Upper
        };
    }

    /// Second-order working-set selection (WSS 2 of Fan, Chen & Lin; LIBSVM's
    /// `select_working_set`). `None` when the maximal violation is below `eps`.
    ///
    /// LIBSVM's two loops branch on y_t and on the bound of each variable; here the branches
    /// are folded into arithmetic with the same values and the same ties. With y_t = ±1,
    /// −y_t∇_t is exactly −∇_t or ∇_t, and for j in the lower set y_j∇_j is ∇_j or −∇_j, so
    /// G_max + y_j∇_j is LIBSVM's G_max + ∇_j or G_max − ∇_j, and
    /// (Q_ii + 1) − y_j·(2y_i·Q_ij) is its Q_ii + 1 ∓ 2y_iQ_ij, to the bit. A variable outside
    /// a set gets NaN, which loses every comparison, as the skipped variable does in LIBSVM.
    /// Each scan keeps [`LANES`] running best values over interleaved variables (a single one
    /// makes every step wait for the previous comparison) and then takes the best lane;
    /// LIBSVM's `>=` and `<=` let the last of equal values win, and so does [`Best`].
    fn select<S: QRows>(&self, cache: &mut RowCache<'_, S>, eps: f64) -> Option<(usize, usize)> {
        let active = &self.active[..];
        let chunks = active.chunks_exact(LANES);
        let rest = chunks.remainder();
        let mut up = [Best::new(); LANES];
        for c in chunks {
            for lane in 0..LANES {
                up[lane].offer(self.up_value(c[lane]), c[lane]);
            }
        }
        for (lane, &t) in rest.iter().enumerate() {
            up[lane].offer(self.up_value(t), t);
        }
        let Best {
            value: gmax,
            index: i,
        } = Best::merge(&up);
        if i == usize::MAX {
            return None;
        }
        let qi = cache.row(i);
        // a_ij = Q_ii + Q_jj − 2 y_i Q_ij, with Q_jj = K(x_j, x_j) = 1 for the RBF kernel.
        let pair = Pair {
            gmax,
            diag: qi[i] + 1.0,
            twice_yi: 2.0 * self.y[i],
            qi,
        };
        let mut gmax2 = [f64::NEG_INFINITY; LANES];
        // The objective −(G_max + y_j∇_j)²/a_ij is negated, so that "least objective, last of
        // equals" is a `Best`.
        let mut low = [Best::new(); LANES];
        let chunks = active.chunks_exact(LANES);
        for c in chunks {
            for lane in 0..LANES {
                let (w, gain) = self.low_terms(c[lane], &pair);
                gmax2[lane] = if w >= gmax2[lane] { w } else { gmax2[lane] };
                low[lane].offer(gain, c[lane]);
            }
        }
        for (lane, &j) in rest.iter().enumerate() {
            let (w, gain) = self.low_terms(j, &pair);
            gmax2[lane] = if w >= gmax2[lane] { w } else { gmax2[lane] };
            low[lane].offer(gain, j);
        }
        let gmax2 = gmax2.into_iter().fold(f64::NEG_INFINITY, f64::max);
        let j = Best::merge(&low).index;
        if gmax + gmax2 < eps || j == usize::MAX {
            return None;
        }
        Some((i, j))
    }

    /// −y_t∇_t for t in I_up, NaN outside it.
    #[inline(always)]
    fn up_value(&self, t: usize) -> f64 {
        if self.up[t] {
            -self.y[t] * self.grad[t]
        } else {
            f64::NAN
        }
    }

    /// For j in I_low, y_j∇_j and the gain (G_max + y_j∇_j)²/a_ij when G_max + y_j∇_j > 0;
    /// NaN for what does not apply.
    #[inline(always)]
    fn low_terms(&self, j: usize, p: &Pair<'_>) -> (f64, f64) {
        let w = self.y[j] * self.grad[j];
        let low = self.low[j];
        let grad_diff = p.gmax + w;
        let quad = p.diag - self.y[j] * (p.twice_yi * p.qi[j]);
        let den = if quad > 0.0 { quad } else { TAU };
        let gain = if low && grad_diff > 0.0 {
            (grad_diff * grad_diff) / den
        } else {
            f64::NAN
        };
        (if low { w } else { f64::NAN }, gain)
    }

    /// Recomputes the gradient of the shrunk variables from Ḡ and the free variables, and makes
    /// every variable active again (LIBSVM's `reconstruct_gradient`).
    fn unshrink<S: QRows>(&mut self, cache: &mut RowCache<'_, S>) {
        let l = self.y.len();
        if self.active.len() == l {
            return;
        }
        let mut is_active = vec![false; l];
        for &i in &self.active {
            is_active[i] = true;
        }
        let inactive: Vec<usize> = (0..l).filter(|&j| !is_active[j]).collect();
        for &j in &inactive {
            self.grad[j] = self.g_bar[j] - 1.0;
        }
        for i in 0..l {
            if self.bound[i] == Bound::Free {
                let qi = cache.row(i);
                let a = self.alpha[i];
                for &j in &inactive {
                    self.grad[j] += a * qi[j];
                }
            }
        }
        self.active = (0..l).collect();
    }

    /// Removes from the active set the bounded variables that cannot enter a violating pair
    /// soon (LIBSVM's `do_shrinking` and `be_shrunk`).
    fn shrink<S: QRows>(&mut self, cache: &mut RowCache<'_, S>, eps: f64) {
        let (mut gmax1, mut gmax2) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for &i in &self.active {
            let g = self.grad[i];
            let (up, low) = (self.bound[i] != Bound::Upper, self.bound[i] != Bound::Lower);
            if self.y[i] > 0.0 {
                if up {
                    gmax1 = gmax1.max(-g);
                }
                if low {
                    gmax2 = gmax2.max(g);
                }
            } else {
                if up {
                    gmax2 = gmax2.max(-g);
                }
                if low {
                    gmax1 = gmax1.max(g);
                }
            }
        }
        if !self.unshrunk && gmax1 + gmax2 <= eps * 10.0 {
            self.unshrunk = true;
            self.unshrink(cache);
        }
        let (y, grad, bound) = (self.y, &self.grad, &self.bound);
        self.active.retain(|&i| {
            let g = grad[i];
            let shrunk = match bound[i] {
                Bound::Upper => {
                    if y[i] > 0.0 {
                        -g > gmax1
                    } else {
                        -g > gmax2
                    }
                }
                Bound::Lower => {
                    if y[i] > 0.0 {
                        g > gmax2
                    } else {
                        g > gmax1
                    }
                }
                Bound::Free => false,
            };
            !shrunk
        });
    }

    /// The bias ρ (LIBSVM's `calculate_rho`).
    fn rho(&self) -> f64 {
        let mut ub = f64::INFINITY;
        let mut lb = f64::NEG_INFINITY;
        let mut sum_free = 0.0;
        let mut nr_free = 0usize;
        for &i in &self.active {
            let yg = self.y[i] * self.grad[i];
            match self.bound[i] {
                Bound::Upper => {
                    if self.y[i] < 0.0 {
                        ub = ub.min(yg);
                    } else {
                        lb = lb.max(yg);
                    }
                }
                Bound::Lower => {
                    if self.y[i] > 0.0 {
                        ub = ub.min(yg);
                    } else {
                        lb = lb.max(yg);
                    }
                }
                Bound::Free => {
                    nr_free += 1;
                    sum_free += yg;
                }
            }
        }
        if nr_free > 0 {
            sum_free / nr_free as f64
        } else {
            (ub + lb) / 2.0
        }
    }
}

/// Solves the C-SVC dual for labels `y` (±1) with per-sample bounds `c` and stopping tolerance
/// `eps` on the maximal violating pair, from α = 0 or from `warm` (whose α must lie within `c`).
/// The kernel must have K(x, x) = 1 (RBF).
pub(crate) fn solve<S: QRows>(
    cache: &mut RowCache<'_, S>,
    y: &[f64],
    c: Vec<f64>,
    eps: f64,
    max_iter: usize,
    shrinking: bool,
    warm: Option<WarmStart<'_>>,
) -> SmoSolution {
    let l = y.len();
    let mut st = State {
        y,
        alpha: vec![0.0; l],
        grad: vec![-1.0; l],
        bound: vec![Bound::Lower; l],
        // Every α_t = 0: the positives are in I_up only, the negatives in I_low only.
        up: y.iter().map(|&v| v > 0.0).collect(),
        low: y.iter().map(|&v| v <= 0.0).collect(),
        c,
        active: (0..l).collect(),
        g_bar: vec![0.0; l],
        unshrunk: false,
    };
    if let Some(w) = warm {
        debug_assert!(w.alpha.len() == l && w.grad.len() == l);
        st.alpha.copy_from_slice(w.alpha);
        st.grad.copy_from_slice(w.grad);
        for i in 0..l {
            st.update_bound(i);
        }
        // Ḡ from the variables already at their (new) upper bound: none when C grew.
        for i in 0..l {
            if st.bound[i] == Bound::Upper {
                let (ci, qi) = (st.c[i], cache.row(i));
                for (gb, &q) in st.g_bar.iter_mut().zip(qi) {
                    *gb += ci * q;
                }
            }
        }
    }
    let mut iterations = 0;
    let mut converged = false;
    let mut counter = l.min(1000) + 1;
    while iterations < max_iter {
        counter -= 1;
        if counter == 0 {
            counter = l.min(1000);
            if shrinking {
                st.shrink(cache, eps);
            }
        }
        let pair = match st.select(cache, eps) {
            Some(p) => Some(p),
            None if st.active.len() < l => {
                // Converged on the active set: restore every variable and check again.
                st.unshrink(cache);
                counter = 1;
                st.select(cache, eps)
            }
            None => None,
        };
        let Some((i, j)) = pair else {
            converged = true;
            break;
        };
        iterations += 1;
        let (qi, qj) = cache.rows2(i, j);
        let (ci, cj) = (st.c[i], st.c[j]);
        let (old_ai, old_aj) = (st.alpha[i], st.alpha[j]);
        let (mut ai, mut aj) = (old_ai, old_aj);
        if y[i] != y[j] {
            let mut quad = qi[i] + qj[j] + 2.0 * qi[j];
            if quad <= 0.0 {
                quad = TAU;
            }
            let delta = (-st.grad[i] - st.grad[j]) / quad;
            let diff = ai - aj;
            ai += delta;
            aj += delta;
            if diff > 0.0 {
                if aj < 0.0 {
                    aj = 0.0;
                    ai = diff;
                }
            } else if ai < 0.0 {
                ai = 0.0;
                aj = -diff;
            }
            if diff > ci - cj {
                if ai > ci {
                    ai = ci;
                    aj = ci - diff;
                }
            } else if aj > cj {
                aj = cj;
                ai = cj + diff;
            }
        } else {
            let mut quad = qi[i] + qj[j] - 2.0 * qi[j];
            if quad <= 0.0 {
                quad = TAU;
            }
            let delta = (st.grad[i] - st.grad[j]) / quad;
            let sum = ai + aj;
            ai -= delta;
            aj += delta;
            if sum > ci {
                if ai > ci {
                    ai = ci;
                    aj = sum - ci;
                }
            } else if aj < 0.0 {
                aj = 0.0;
                ai = sum;
            }
            if sum > cj {
                if aj > cj {
                    aj = cj;
                    ai = sum - cj;
                }
            } else if ai < 0.0 {
                ai = 0.0;
                aj = sum;
            }
        }
        st.alpha[i] = ai;
        st.alpha[j] = aj;
        let (dai, daj) = (ai - old_ai, aj - old_aj);
        if st.active.len() == l {
            for ((g, &a), &b) in st.grad.iter_mut().zip(qi).zip(qj) {
                *g += a * dai + b * daj;
            }
        } else {
            for &k in &st.active {
                st.grad[k] += qi[k] * dai + qj[k] * daj;
            }
        }
        let (ui, uj) = (st.bound[i] == Bound::Upper, st.bound[j] == Bound::Upper);
        st.update_bound(i);
        st.update_bound(j);
        if shrinking {
            for (t, q, was_upper) in [(i, qi, ui), (j, qj, uj)] {
                let is_upper = st.bound[t] == Bound::Upper;
                if was_upper != is_upper {
                    let ct = if is_upper { st.c[t] } else { -st.c[t] };
                    for (gb, &qk) in st.g_bar.iter_mut().zip(q) {
                        *gb += ct * qk;
                    }
                }
            }
        }
    }
    if shrinking && st.active.len() < l {
        st.unshrink(cache);
    }
    if !converged {
        tracing::warn!(
            iterations,
            "SMO reached its iteration cap before the stopping tolerance"
        );
    }
    let rho = st.rho();
    SmoSolution {
        alpha: st.alpha,
        rho,
        iterations,
        converged,
        grad: st.grad,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use rand::RngExt;

    /// A fixed Q matrix.
    struct Matrix {
        l: usize,
        q: Vec<f64>,
    }

    impl QRows for Matrix {
        fn len(&self) -> usize {
            self.l
        }
        fn fill_row(&self, i: usize, out: &mut [f64]) {
            out.copy_from_slice(&self.q[i * self.l..(i + 1) * self.l]);
        }
    }

    /// LIBSVM's `select_working_set` as it reads, branch by branch (the code `select` replaced).
    fn libsvm_select(st: &State<'_>, q: &Matrix, eps: f64) -> Option<(usize, usize)> {
        let y = st.y;
        let (mut gmax, mut gmax_idx) = (f64::NEG_INFINITY, usize::MAX);
        for &t in &st.active {
            if y[t] > 0.0 {
                if st.bound[t] != Bound::Upper && -st.grad[t] >= gmax {
                    gmax = -st.grad[t];
                    gmax_idx = t;
                }
            } else if st.bound[t] != Bound::Lower && st.grad[t] >= gmax {
                gmax = st.grad[t];
                gmax_idx = t;
            }
        }
        if gmax_idx == usize::MAX {
            return None;
        }
        let i = gmax_idx;
        let yi = y[i];
        let qi = &q.q[i * q.l..(i + 1) * q.l];
        let qd_i = qi[i];
        let (mut gmax2, mut gmin_idx, mut obj_diff_min) =
            (f64::NEG_INFINITY, usize::MAX, f64::INFINITY);
        for &j in &st.active {
            let gj = st.grad[j];
            let (grad_diff, quad) = if y[j] > 0.0 {
                if st.bound[j] == Bound::Lower {
                    continue;
                }
                if gj >= gmax2 {
                    gmax2 = gj;
                }
                (gmax + gj, qd_i + 1.0 - 2.0 * yi * qi[j])
            } else {
                if st.bound[j] == Bound::Upper {
                    continue;
                }
                if -gj >= gmax2 {
                    gmax2 = -gj;
                }
                (gmax - gj, qd_i + 1.0 + 2.0 * yi * qi[j])
            };
            if grad_diff > 0.0 {
                let obj_diff = if quad > 0.0 {
                    -(grad_diff * grad_diff) / quad
                } else {
                    -(grad_diff * grad_diff) / TAU
                };
                if obj_diff <= obj_diff_min {
                    gmin_idx = j;
                    obj_diff_min = obj_diff;
                }
            }
        }
        if gmax + gmax2 < eps || gmin_idx == usize::MAX {
            return None;
        }
        Some((i, gmin_idx))
    }

    /// On random states — gradients on a coarse grid so that ties are common, α at 0, at C or
    /// free, active sets of every size including ones not a multiple of the lane count — the
    /// branch-free selection picks the same pair as LIBSVM's loops, or none when they do.
    #[test]
    fn selection_equals_libsvm_loops() {
        let mut r = pamdp_core::rng::rng(5);
        let mut pairs = 0;
        for case in 0..3000 {
            let l = r.random_range(1..23);
            let y: Vec<f64> = (0..l)
                .map(|_| if r.random_bool(0.5) { 1.0 } else { -1.0 })
                .collect();
            let c: Vec<f64> = (0..l).map(|_| 1.0).collect();
            let alpha: Vec<f64> = (0..l)
                .map(|_| [0.0, 1.0, 0.5][r.random_range(0..3)])
                .collect();
            let grad: Vec<f64> = (0..l)
                .map(|_| (r.random_range(-4..5) as f64) * 0.25)
                .collect();
            let mut q = vec![0.0; l * l];
            for i in 0..l {
                for j in 0..=i {
                    let v = if i == j {
                        1.0
                    } else {
                        y[i] * y[j] * (r.random_range(0..5) as f64) * 0.25
                    };
                    q[i * l + j] = v;
                    q[j * l + i] = v;
                }
            }
            let active: Vec<usize> = if case % 2 == 0 {
                (0..l).collect()
            } else {
                (0..l).filter(|_| r.random_bool(0.7)).collect()
            };
            let mut st = State {
                y: &y,
                alpha,
                grad,
                bound: vec![Bound::Lower; l],
                up: vec![false; l],
                low: vec![false; l],
                c,
                active,
                g_bar: vec![0.0; l],
                unshrunk: false,
            };
            for t in 0..l {
                st.update_bound(t);
            }
            let m = Matrix { l, q };
            let mut cache = RowCache::new(&m, 1 << 20);
            let eps = [1e-3, 0.5][case % 2];
            let want = libsvm_select(&st, &m, eps);
            assert_eq!(st.select(&mut cache, eps), want, "case {case}");
            pairs += usize::from(want.is_some());
        }
        assert!(pairs > 1000, "only {pairs} cases chose a pair");
    }

    /// ½αᵀQα − eᵀα.
    fn dual(q: &Matrix, alpha: &[f64]) -> f64 {
        let l = q.l;
        let mut f = 0.0;
        for i in 0..l {
            for j in 0..l {
                f += 0.5 * alpha[i] * alpha[j] * q.q[i * l + j];
            }
            f -= alpha[i];
        }
        f
    }

    /// An RBF problem: 120 points on a noisy circle boundary, γ = 2.
    fn circle() -> (Matrix, Vec<f64>) {
        let mut r = pamdp_core::rng::rng(11);
        let l = 120;
        let pts: Vec<[f64; 2]> = (0..l)
            .map(|_| [r.random_range(-1.0..1.0), r.random_range(-1.0..1.0)])
            .collect();
        let y: Vec<f64> = pts
            .iter()
            .map(|p| {
                let inside = p[0] * p[0] + p[1] * p[1] < 0.5;
                if inside != r.random_bool(0.05) {
                    1.0
                } else {
                    -1.0
                }
            })
            .collect();
        let mut q = vec![0.0; l * l];
        for i in 0..l {
            for j in 0..l {
                let d2 = (pts[i][0] - pts[j][0]).powi(2) + (pts[i][1] - pts[j][1]).powi(2);
                q[i * l + j] = y[i] * y[j] * (-2.0 * d2).exp();
            }
        }
        (Matrix { l, q }, y)
    }

    #[test]
    fn warm_start_from_a_smaller_c_reaches_the_cold_optimum() {
        let (m, y) = circle();
        let l = y.len();
        let solve_c = |c: f64, warm: Option<WarmStart<'_>>| {
            let mut cache = RowCache::new(&m, 1 << 20);
            solve(&mut cache, &y, vec![c; l], 1e-3, 1_000_000, true, warm)
        };
        let small = solve_c(1.0, None);
        // The returned gradient is Qα − e at the returned α, shrunk variables included.
        for i in 0..l {
            let g: f64 = (0..l).map(|j| m.q[i * l + j] * small.alpha[j]).sum::<f64>() - 1.0;
            assert!(
                (g - small.grad[i]).abs() < 1e-9,
                "∇_{i}: {} vs {g}",
                small.grad[i]
            );
        }
        for c in [4.0, 32.0] {
            let cold = solve_c(c, None);
            let warm = solve_c(
                c,
                Some(WarmStart {
                    alpha: &small.alpha,
                    grad: &small.grad,
                }),
            );
            assert!(cold.converged && warm.converged);
            // Both are within the stopping tolerance of the optimum: their objectives agree to
            // far better than its scale.
            let (fc, fw) = (dual(&m, &cold.alpha), dual(&m, &warm.alpha));
            assert!((fc - fw).abs() <= 1e-3 * fc.abs(), "C = {c}: {fc} vs {fw}");
            assert!(warm.alpha.iter().all(|&a| (0.0..=c).contains(&a)));
            let balance: f64 = warm.alpha.iter().zip(&y).map(|(a, t)| a * t).sum();
            assert!(balance.abs() < 1e-9, "yᵀα = {balance}");
        }
    }
}
