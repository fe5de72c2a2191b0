//! The grid search for the θ that maximizes a skill intersection (Theorem 2, Lemma 1).

use pamdp_core::ThetaRange;
use serde::{Deserialize, Serialize};

use crate::lipschitz::supports_slopes;
use crate::{
    LipschitzEstimate, Result, SampledCurve, SearchParams, ThetaObjective, covering_radius,
    estimate_lipschitz, lemma1_bound, theorem3_bound,
};

/// The result of [`theta_grid_search`]: the sampled curve, its best grid point, m̃, K and the
/// bound of Lemma 1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchResult {
    /// The curve at every grid point (points, estimates, standard errors, sample counts).
    pub curve: SampledCurve,
    /// The grid spacing Δ asked for (cells are at most this wide).
    pub delta: f64,
    /// The index of the best grid point (the first on ties).
    pub best: usize,
    /// The best grid point θ̃.
    pub best_theta: Vec<f64>,
    /// m̃: the maximum over the grid, the estimate at θ̃.
    pub m_tilde: f64,
    /// The standard error of m̃ as an estimate of the curve at θ̃ (0 for an exact curve).
    pub m_tilde_std_error: f64,
    /// K estimated from the sampled curve; `None` when the grid has a single point per
    /// dimension.
    pub lipschitz: Option<LipschitzEstimate>,
    /// The K the bounds use: [`SearchParams::lipschitz_constant`] when given, else the estimate's
    /// `k`.
    pub lipschitz_constant: Option<f64>,
    /// Lemma 1's bound `√d·K·Δ/2` on `|m̃ − m|` (for the true curve at the grid points; Monte
    /// Carlo adds the error in `m_tilde_std_error`). `None` without a K.
    pub bound: Option<f64>,
    /// The tighter bound `K·r` for the grid actually used, with `r` its
    /// [`covering_radius`] (`r ≤ √d·Δ/2`).
    pub grid_bound: Option<f64>,
}

impl SearchResult {
    /// Theorem 3's bound `n·√d·K·Δ/2` for a plan of `n` skills searched at this Δ and K.
    pub fn plan_bound(&self, n: usize) -> Option<f64> {
        let k = self.lipschitz_constant?;
        theorem3_bound(n, self.curve.dim(), k, self.delta).ok()
    }

    /// The Δ that would bound a plan of `n` skills by `epsilon` at this K (`Δ = 2ε/(n√d·K)`,
    /// see [`delta_for_error`](crate::delta_for_error)); `None` without a K.
    ///
    /// # Errors
    /// As [`delta_for_error`](crate::delta_for_error).
    pub fn delta_for(&self, epsilon: f64, n: usize) -> Result<Option<f64>> {
        self.lipschitz_constant
            .map(|k| crate::delta_for_error(epsilon, n, self.curve.dim(), k))
            .transpose()
    }
}

/// Searches the grid of spacing [`SearchParams::delta`] over `range` for the θ maximizing
/// `objective` (Lemma 1): evaluates it at every grid point in parallel, takes the maximum m̃,
/// estimates K from the curve and bounds `|m̃ − m|`.
///
/// With [`SearchParams::pilot_samples`] the search samples in two stages and spends the full
/// [`SearchParams::samples`] only where the maximum may lie.
///
/// Deterministic for [`SearchParams::seed`] whatever the number of threads.
///
/// # Errors
/// [`SearchParams::check`]'s errors; [`Error::DimensionMismatch`](crate::Error::DimensionMismatch)
/// when the objective's θ dimension differs from the range's; any error of the objective, the first in grid order.
///
/// ```
/// use intersect::{theta_grid_search, SearchParams};
/// use pamdp_core::ThetaRange;
///
/// // An exact curve with its peak at θ = 0.3 and slope 2.
/// let curve = |t: &[f64]| 1.0 - 2.0 * (t[0] - 0.3).abs();
/// let range = ThetaRange::interval(0.0, 1.0)?;
/// let params = SearchParams { delta: 0.01, ..SearchParams::default() };
/// let found = theta_grid_search(&curve, &range, &params)?;
/// assert!((found.best_theta[0] - 0.3).abs() <= 0.005 + 1e-12);
/// let k = found.lipschitz_constant.unwrap_or_default();
/// assert!((k - 2.0).abs() < 1e-9);
/// assert!(1.0 - found.m_tilde <= found.bound.unwrap_or_default());
/// # Ok::<(), intersect::Error>(())
/// ```
pub fn theta_grid_search(
    objective: &dyn ThetaObjective,
    range: &ThetaRange,
    params: &SearchParams,
) -> Result<SearchResult> {
    params.check()?;
    let _span = tracing::info_span!("grid_search", d = range.dim(), delta = params.delta).entered();
    let first = params.pilot_samples.unwrap_or(params.samples);
    let mut curve = SampledCurve::sample(
        objective,
        range,
        params.delta,
        first,
        params.seed,
        params.common_random_numbers,
    )?;
    if params.pilot_samples.is_some() {
        let candidates = could_be_maximum(&curve, params.pilot_z);
        tracing::debug!(refined = candidates.len(), "pilot done");
        curve.refine(
            objective,
            &candidates,
            params.samples,
            params.seed,
            params.common_random_numbers,
        )?;
    }
    let best = curve.argmax();
    let lipschitz = if supports_slopes(curve.grid().counts(), params.slope_span) {
        let seed = pamdp_core::rng::task_seed(params.seed, u64::MAX);
        Some(estimate_lipschitz(
            &curve,
            params.slope_span,
            params.bootstrap,
            seed,
        )?)
    } else {
        None
    };
    let lipschitz_constant = params
        .lipschitz_constant
        .or(lipschitz.as_ref().map(|l| l.k));
    let bound = lipschitz_constant
        .map(|k| lemma1_bound(range.dim(), k, params.delta))
        .transpose()?;
    let grid_bound = lipschitz_constant.map(|k| k * covering_radius(curve.grid()));
    tracing::debug!(
        best,
        m_tilde = curve.values()[best],
        ?bound,
        "grid search done"
    );
    Ok(SearchResult {
        best_theta: curve.grid().point(best),
        m_tilde: curve.values()[best],
        m_tilde_std_error: curve.std_errors()[best],
        best,
        delta: params.delta,
        lipschitz,
        lipschitz_constant,
        bound,
        grid_bound,
        curve,
    })
}

/// The grid points whose upper bound `v + z·σ` reaches the best lower bound `max(v − z·σ)`.
fn could_be_maximum(curve: &SampledCurve, z: f64) -> Vec<usize> {
    let (v, s) = (curve.values(), curve.std_errors());
    let best_lower = v
        .iter()
        .zip(s)
        .map(|(v, s)| v - z * s)
        .fold(f64::NEG_INFINITY, f64::max);
    (0..v.len())
        .filter(|&i| v[i] + z * s[i] >= best_lower)
        .collect()
}
