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
        self.bound[i] = if self.alpha[i] >= self.c[i] {
            Bound::Upper
        } else if self.alpha[i] <= 0.0 {
            Bound::Lower
        } else {
            Bound::Free
        };
    }

    /// Second-order working-set selection (WSS 2 of Fan, Chen & Lin; LIBSVM's
    /// `select_working_set`). `None` when the maximal violation is below `eps`.
    fn select<S: QRows>(&self, cache: &mut RowCache<'_, S>, eps: f64) -> Option<(usize, usize)> {
        let y = self.y;
        let mut gmax = f64::NEG_INFINITY;
        let mut gmax_idx = usize::MAX;
        for &t in &self.active {
            if y[t] > 0.0 {
                if self.bound[t] != Bound::Upper && -self.grad[t] >= gmax {
                    gmax = -self.grad[t];
                    gmax_idx = t;
                }
            } else if self.bound[t] != Bound::Lower && self.grad[t] >= gmax {
                gmax = self.grad[t];
                gmax_idx = t;
            }
        }
        if gmax_idx == usize::MAX {
            return None;
        }
        let i = gmax_idx;
        let yi = y[i];
        let qi = cache.row(i);
        let qd_i = qi[i];
        let mut gmax2 = f64::NEG_INFINITY;
        let mut gmin_idx = usize::MAX;
        let mut obj_diff_min = f64::INFINITY;
        for &j in &self.active {
            let gj = self.grad[j];
            let (grad_diff, quad) = if y[j] > 0.0 {
                if self.bound[j] == Bound::Lower {
                    continue;
                }
                if gj >= gmax2 {
                    gmax2 = gj;
                }
                // a_ij = Q_ii + Q_jj − 2 y_i Q_ij, with Q_jj = K(x_j, x_j) = 1 for the RBF kernel.
                (gmax + gj, qd_i + 1.0 - 2.0 * yi * qi[j])
            } else {
                if self.bound[j] == Bound::Upper {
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
/// `eps` on the maximal violating pair. The kernel must have K(x, x) = 1 (RBF).
pub(crate) fn solve<S: QRows>(
    cache: &mut RowCache<'_, S>,
    y: &[f64],
    c: Vec<f64>,
    eps: f64,
    max_iter: usize,
    shrinking: bool,
) -> SmoSolution {
    let l = y.len();
    let mut st = State {
        y,
        alpha: vec![0.0; l],
        grad: vec![-1.0; l],
        bound: vec![Bound::Lower; l],
        c,
        active: (0..l).collect(),
        g_bar: vec![0.0; l],
        unshrunk: false,
    };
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
    }
}
