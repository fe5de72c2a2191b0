//! Regression clustering over θ: cut Θ into ranges within which the effect is a function of θ
//! that does not depend on the start state, the strong parameterized subgoal property
//! (Definition 5: Image(Z, o, θ) = Effect_{θl,θu}(o) for θl ≤ θ ≤ θu), and test that property
//! in each range.
//!
//! **Cutting.** Sort the samples by θ. Model the effect in each range as a linear regression of
//! each effect variable on θ with Gaussian noise of its own variance, and choose the ranges that
//! minimize the BIC of the piecewise model:
//!
//! ```text
//! Σ_ranges Σ_j (n_r / 2)·ln σ̂²_{r,j}  +  penalty · (3k + 1)/2 · ln n  per range
//! ```
//!
//! where σ̂²_{r,j} = RSS/n_r of variable j's fit in range r, k is the number of effect variables
//! (each range spends an intercept, a slope and a variance per variable, plus its cut). The
//! optimum over cuts at block boundaries (at most `max_blocks` blocks of equal count; equal θ
//! values are never separated) is found exactly by dynamic programming ("optimal
//! partitioning", Jackson et al. 2005), with each range's fit read from prefix sums in O(k);
//! the search is then repeated with every sample position within a block of each chosen cut
//! added as a candidate, until the cuts stay put.
//! This replaces DESIGN.md's EM mixture of regressions: it is deterministic, needs no
//! smoothing of labels, and a range whose effect depends on the start state is not cut further,
//! since its scatter does not shrink when cut by θ.
//!
//! **Testing.** In each range, for each effect variable, compare the least-squares fit of s′ⱼ
//! on (1, θ) with that on (1, θ, s) by the partial F-test
//!
//! ```text
//! F = ((RSS_θ − RSS_θ,s) / q) / (RSS_θ,s / (n − p)),   F ~ F(q, n − p) under H₀
//! ```
//!
//! with q the number of start variables that are not constant or collinear in the range and p
//! the rank of the full design. H₀ is "the effect does not depend on the start state given θ".
//! The p-value is the smallest over effect variables, times their number (Bonferroni).

use ndarray::{ArrayView1, ArrayView2};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, FisherSnedecor};

use crate::{PartitionError, RegressionParams, Result, dbscan::check_finite};

/// Regression clustering with validated parameters; build it with [`RegressionParams::check`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegressionClustering {
    params: RegressionParams,
}

/// The partial F-test of start-state dependence in one θ range.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubgoalTest {
    /// The partial F statistic of the effect variable with the smallest p-value (0 when no
    /// start variable varies in the range).
    pub statistic: f64,
    /// Numerator degrees of freedom q: start variables that enter the fit.
    pub df_num: usize,
    /// Denominator degrees of freedom n − p.
    pub df_den: usize,
    /// The Bonferroni-corrected p-value (1 when the test has no degrees of freedom).
    pub p_value: f64,
    /// The effect column (index into the effect matrix) with the largest statistic.
    pub variable: usize,
    /// Whether H₀ (no dependence on the start state) is rejected at the level `alpha`.
    pub depends_on_start: bool,
}

/// One θ range found by regression clustering.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThetaSegment {
    /// Its lower end: the smallest θ for the first range, else the midpoint between the last θ
    /// of the previous range and its own first θ.
    pub lower: f64,
    /// Its upper end, likewise (the largest θ for the last range).
    pub upper: f64,
    /// Its samples (row indices), ascending.
    pub samples: Vec<usize>,
    /// The slope-and-intercept fit's log-likelihood term Σⱼ (n/2)·ln σ̂²ⱼ.
    pub cost: f64,
    /// The test of the subgoal property in the range.
    pub test: SubgoalTest,
}

impl RegressionClustering {
    pub(crate) fn from_checked(params: RegressionParams) -> Self {
        Self { params }
    }

    /// The parameters.
    pub fn params(&self) -> RegressionParams {
        self.params
    }

    /// Cuts the samples (one per row) into θ ranges and tests each. `theta` is the skill's
    /// one-dimensional parameter, `start` the start states, `effect` the effect variables of
    /// the next state (the columns on the effect mask).
    ///
    /// # Errors
    /// [`PartitionError::Empty`], [`PartitionError::NoVariables`] (no effect columns),
    /// [`PartitionError::DimensionMismatch`] (row counts differ), [`PartitionError::NonFinite`],
    /// [`PartitionError::TooFewSamples`] for fewer than `min_segment` rows.
    pub fn fit(
        &self,
        theta: ArrayView1<'_, f64>,
        start: ArrayView2<'_, f64>,
        effect: ArrayView2<'_, f64>,
    ) -> Result<Vec<ThetaSegment>> {
        let _span = tracing::debug_span!("regression_clustering", rows = theta.len()).entered();
        let n = theta.len();
        check_inputs(theta.insert_axis(ndarray::Axis(1)), start, effect)?;
        if n < self.params.min_segment {
            return Err(PartitionError::TooFewSamples {
                what: "regression clustering".into(),
                got: n,
                need: self.params.min_segment,
            });
        }
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| theta[a].total_cmp(&theta[b]).then(a.cmp(&b)));
        let sorted_theta: Vec<f64> = order.iter().map(|&i| theta[i]).collect();
        let sums = PrefixSums::new(&order, theta, effect, self.params.variance_floor);
        let blocks = self.candidate_cuts(&sorted_theta);
        let mut chosen = self.optimal_cuts(&blocks, &sums);
        // Refine: allow every position within a block of each chosen cut, and solve again until
        // the cuts stay put, so a cut is not held one block away from the true break.
        let block = n.div_ceil(self.params.max_blocks).max(1);
        for _ in 0..8 {
            let mut cuts = blocks.clone();
            for &c in &chosen[1..chosen.len() - 1] {
                let (lo, hi) = (c.saturating_sub(block).max(1), (c + block).min(n - 1));
                cuts.extend((lo..=hi).filter(|&p| sorted_theta[p] != sorted_theta[p - 1]));
            }
            cuts.sort_unstable();
            cuts.dedup();
            let next = self.optimal_cuts(&cuts, &sums);
            if next == chosen {
                break;
            }
            chosen = next;
        }
        let mut segments = Vec::with_capacity(chosen.len() - 1);
        for w in chosen.windows(2) {
            let (a, b) = (w[0], w[1]);
            let lower = if a == 0 {
                sorted_theta[0]
            } else {
                0.5 * (sorted_theta[a - 1] + sorted_theta[a])
            };
            let upper = if b == n {
                sorted_theta[n - 1]
            } else {
                0.5 * (sorted_theta[b - 1] + sorted_theta[b])
            };
            let mut samples = order[a..b].to_vec();
            samples.sort_unstable();
            let test = subgoal_test_rows(theta, start, effect, &samples, self.params.alpha);
            segments.push(ThetaSegment {
                lower,
                upper,
                cost: sums.cost(a, b),
                samples,
                test,
            });
        }
        Ok(segments)
    }

    /// [`RegressionClustering::fit`] on the executed rows of one skill's data, with the effect
    /// on `mask` (state-variable indices); segment samples are indices into `data`.
    ///
    /// # Errors
    /// As [`crate::check_skill_data`] and [`RegressionClustering::fit`];
    /// [`PartitionError::Unsupported`] unless θ has one dimension;
    /// [`PartitionError::DimensionMismatch`] for a mask index past the state.
    pub fn fit_skill(
        &self,
        data: &pamdp_core::SkillData,
        mask: &[usize],
    ) -> Result<Vec<ThetaSegment>> {
        crate::check_skill_data(data)?;
        if data.theta.ncols() != 1 {
            return Err(PartitionError::Unsupported(format!(
                "{} has {} θ dimensions; regression clustering cuts one",
                data.skill,
                data.theta.ncols()
            )));
        }
        if let Some(&bad) = mask.iter().find(|&&j| j >= data.after.ncols()) {
            return Err(PartitionError::DimensionMismatch {
                what: format!("{} effect mask index {bad}: state variables", data.skill),
                expected: data.after.ncols(),
                got: bad + 1,
            });
        }
        let rows: Vec<usize> = (0..data.len()).filter(|&i| data.executed[i]).collect();
        let theta = data.theta.column(0).select(ndarray::Axis(0), &rows);
        let start = data.before.select(ndarray::Axis(0), &rows);
        let effect = data
            .after
            .select(ndarray::Axis(0), &rows)
            .select(ndarray::Axis(1), mask);
        let mut segments = self.fit(theta.view(), start.view(), effect.view())?;
        for s in &mut segments {
            s.samples.iter_mut().for_each(|i| *i = rows[*i]);
        }
        Ok(segments)
    }

    /// Positions (into the θ-sorted order) where a range may start: block boundaries moved
    /// forward past equal θ values, with 0 and n.
    fn candidate_cuts(&self, sorted_theta: &[f64]) -> Vec<usize> {
        let n = sorted_theta.len();
        let block = n.div_ceil(self.params.max_blocks).max(1);
        let mut cuts = vec![0];
        let mut pos = block;
        while pos < n {
            let mut p = pos;
            while p < n && sorted_theta[p] == sorted_theta[p - 1] {
                p += 1;
            }
            if p < n && cuts.last() != Some(&p) {
                cuts.push(p);
            }
            pos = p.max(pos) + block;
        }
        cuts.push(n);
        cuts
    }

    /// The BIC-optimal subset of `cuts` (always holding 0 and n), by dynamic programming.
    fn optimal_cuts(&self, cuts: &[usize], sums: &PrefixSums) -> Vec<usize> {
        let n = sums.n as f64;
        let beta = self.params.penalty * (3.0 * sums.k as f64 + 1.0) / 2.0 * n.ln();
        let m = cuts.len();
        let mut best = vec![f64::INFINITY; m];
        let mut back = vec![0usize; m];
        best[0] = 0.0;
        for e in 1..m {
            for s in 0..e {
                if !best[s].is_finite() || cuts[e] - cuts[s] < self.params.min_segment {
                    continue;
                }
                let v = best[s] + sums.cost(cuts[s], cuts[e]) + beta;
                if v < best[e] {
                    best[e] = v;
                    back[e] = s;
                }
            }
        }
        // The last block may be shorter than `min_segment`; then the best end is the latest
        // reachable one, and the tail joins the range before it.
        let mut end = m - 1;
        if !best[end].is_finite() {
            end = (0..m)
                .rev()
                .find(|&e| best[e].is_finite() && e > 0)
                .unwrap_or(0);
        }
        let mut chosen = vec![sums.n];
        let mut e = end;
        if e == 0 {
            return vec![0, sums.n];
        }
        while e > 0 {
            e = back[e];
            chosen.push(cuts[e]);
        }
        chosen.reverse();
        chosen
    }
}

/// Prefix sums over the θ-sorted samples of θ, θ², y, θy, y² per effect variable, all centred
/// on their global means to keep the differences accurate.
struct PrefixSums {
    n: usize,
    k: usize,
    t: Vec<f64>,
    tt: Vec<f64>,
    /// Per variable j, at index j·(n+1) + i.
    y: Vec<f64>,
    ty: Vec<f64>,
    yy: Vec<f64>,
    floor: Vec<f64>,
}

impl PrefixSums {
    fn new(
        order: &[usize],
        theta: ArrayView1<'_, f64>,
        effect: ArrayView2<'_, f64>,
        rel_floor: f64,
    ) -> Self {
        let n = order.len();
        let k = effect.ncols();
        let nf = n as f64;
        let tmean = theta.sum() / nf;
        let mut t = vec![0.0; n + 1];
        let mut tt = vec![0.0; n + 1];
        for (i, &r) in order.iter().enumerate() {
            let x = theta[r] - tmean;
            t[i + 1] = t[i] + x;
            tt[i + 1] = tt[i] + x * x;
        }
        let mut y = vec![0.0; k * (n + 1)];
        let mut ty = vec![0.0; k * (n + 1)];
        let mut yy = vec![0.0; k * (n + 1)];
        let mut floor = vec![0.0; k];
        for (j, fl) in floor.iter_mut().enumerate() {
            let col = effect.column(j);
            let ymean = col.sum() / nf;
            let base = j * (n + 1);
            for (i, &r) in order.iter().enumerate() {
                let x = theta[r] - tmean;
                let v = col[r] - ymean;
                y[base + i + 1] = y[base + i] + v;
                ty[base + i + 1] = ty[base + i] + x * v;
                yy[base + i + 1] = yy[base + i] + v * v;
            }
            let total_var = yy[base + n] / nf;
            *fl = rel_floor * if total_var > 0.0 { total_var } else { 1.0 };
        }
        Self {
            n,
            k,
            t,
            tt,
            y,
            ty,
            yy,
            floor,
        }
    }

    /// Σⱼ (m/2)·ln σ̂²ⱼ for the samples at sorted positions [a, b), σ̂² from the fit on (1, θ).
    fn cost(&self, a: usize, b: usize) -> f64 {
        let m = (b - a) as f64;
        let st = self.t[b] - self.t[a];
        let sxx = (self.tt[b] - self.tt[a]) - st * st / m;
        let mut cost = 0.0;
        for j in 0..self.k {
            let base = j * (self.n + 1);
            let sy = self.y[base + b] - self.y[base + a];
            let syy = (self.yy[base + b] - self.yy[base + a]) - sy * sy / m;
            let sxy = (self.ty[base + b] - self.ty[base + a]) - st * sy / m;
            let explained = if sxx > 1e-12 * m {
                sxy * sxy / sxx
            } else {
                0.0
            };
            let rss = (syy - explained).max(0.0);
            cost += 0.5 * m * (rss / m).max(self.floor[j]).ln();
        }
        cost
    }
}

/// Rows of θ (one sample per row), start states and effects: non-empty, as many rows each,
/// some effect variable, all finite.
fn check_inputs(
    theta: ArrayView2<'_, f64>,
    start: ArrayView2<'_, f64>,
    effect: ArrayView2<'_, f64>,
) -> Result<()> {
    let n = theta.nrows();
    if n == 0 {
        return Err(PartitionError::Empty { what: "θ".into() });
    }
    if effect.ncols() == 0 {
        return Err(PartitionError::NoVariables {
            what: "effect".into(),
        });
    }
    for (what, got) in [
        ("start-state rows", start.nrows()),
        ("effect rows", effect.nrows()),
    ] {
        if got != n {
            return Err(PartitionError::DimensionMismatch {
                what: what.into(),
                expected: n,
                got,
            });
        }
    }
    check_finite("θ", theta)?;
    check_finite("start states", start)?;
    check_finite("effect", effect)
}

/// The partial F-test of Definition 5's property on rows `theta`, `start`, `effect` (one sample
/// per row; θ may have several columns): does adding the start state to a linear fit of each
/// effect variable on θ reduce its residual more than chance?
///
/// Start variables that are constant or collinear with θ and earlier variables are left out
/// (so a zero-variance variable changes nothing); with none left, or no residual degrees of
/// freedom, the test has no power and reports statistic 0 and p-value 1.
///
/// # Errors
/// [`PartitionError::Empty`], [`PartitionError::NoVariables`] (no effect columns),
/// [`PartitionError::DimensionMismatch`], [`PartitionError::NonFinite`],
/// [`PartitionError::InvalidParameter`] for `alpha` outside (0, 1).
pub fn subgoal_test(
    theta: ArrayView2<'_, f64>,
    start: ArrayView2<'_, f64>,
    effect: ArrayView2<'_, f64>,
    alpha: f64,
) -> Result<SubgoalTest> {
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(PartitionError::invalid(
            "alpha",
            alpha,
            "a significance level lies in (0, 1)",
        ));
    }
    check_inputs(theta, start, effect)?;
    let n = theta.nrows();
    let rows: Vec<usize> = (0..n).collect();
    let columns: Vec<usize> = (0..effect.ncols()).collect();
    Ok(partial_f(
        |r, c| theta[[r, c]],
        theta.ncols(),
        start,
        (effect, &columns),
        &rows,
        alpha,
    ))
}

/// [`subgoal_test`] on the given rows of already checked data with one θ column.
pub(crate) fn subgoal_test_rows(
    theta: ArrayView1<'_, f64>,
    start: ArrayView2<'_, f64>,
    effect: ArrayView2<'_, f64>,
    rows: &[usize],
    alpha: f64,
) -> SubgoalTest {
    let columns: Vec<usize> = (0..effect.ncols()).collect();
    partial_f(|r, _| theta[r], 1, start, (effect, &columns), rows, alpha)
}

/// [`subgoal_test`] on the given rows of already checked data, with all of θ's columns (the
/// restricted model regresses the effect on every θ dimension of a box), the effect being the
/// `mask` columns of `after`. Read in place: a copy of the mask's columns would copy every row
/// of the skill for each outcome (at 10⁶ catapult shots a fifth of the partition stage).
pub(crate) fn subgoal_test_rows_all(
    theta: ArrayView2<'_, f64>,
    start: ArrayView2<'_, f64>,
    after: ArrayView2<'_, f64>,
    mask: &[usize],
    rows: &[usize],
    alpha: f64,
) -> SubgoalTest {
    partial_f(
        |r, c| theta[[r, c]],
        theta.ncols(),
        start,
        (after, mask),
        rows,
        alpha,
    )
}

/// The partial F-test on `rows`; the effect is the given columns of its matrix.
fn partial_f(
    theta: impl Fn(usize, usize) -> f64,
    theta_cols: usize,
    start: ArrayView2<'_, f64>,
    (effect, columns): (ArrayView2<'_, f64>, &[usize]),
    rows: &[usize],
    alpha: f64,
) -> SubgoalTest {
    let n = rows.len();
    let mut restricted: Vec<Vec<f64>> = vec![vec![1.0; n]];
    for c in 0..theta_cols {
        restricted.push(rows.iter().map(|&r| theta(r, c)).collect());
    }
    let extra: Vec<Vec<f64>> = (0..start.ncols())
        .map(|c| rows.iter().map(|&r| start[[r, c]]).collect())
        .collect();
    let ys: Vec<Vec<f64>> = columns
        .iter()
        .map(|&c| rows.iter().map(|&r| effect[[r, c]]).collect())
        .collect();
    let fit = nested_least_squares(restricted, extra, ys);
    let q = fit.rank_full - fit.rank_restricted;
    let df_den = n.saturating_sub(fit.rank_full);
    let none = SubgoalTest {
        statistic: 0.0,
        df_num: q,
        df_den,
        p_value: 1.0,
        variable: 0,
        depends_on_start: false,
    };
    if q == 0 || df_den == 0 {
        return none;
    }
    let Ok(dist) = FisherSnedecor::new(q as f64, df_den as f64) else {
        return none;
    };
    let mut best = none;
    let mut best_p = f64::INFINITY;
    for (j, (&r, &f)) in fit.rss_restricted.iter().zip(&fit.rss_full).enumerate() {
        let scale = r.max(f64::MIN_POSITIVE);
        let (stat, p) = if f <= 1e-14 * scale {
            if r - f > 1e-12 * scale {
                (f64::INFINITY, 0.0)
            } else {
                (0.0, 1.0)
            }
        } else {
            let stat = ((r - f).max(0.0) / q as f64) / (f / df_den as f64);
            (stat, dist.sf(stat))
        };
        if p < best_p {
            best_p = p;
            best.statistic = stat;
            best.variable = j;
        }
    }
    best.p_value = (best_p * ys_len(&fit) as f64).min(1.0);
    best.depends_on_start = best.p_value < alpha;
    best
}

fn ys_len(fit: &NestedFit) -> usize {
    fit.rss_full.len()
}

struct NestedFit {
    rank_restricted: usize,
    rank_full: usize,
    rss_restricted: Vec<f64>,
    rss_full: Vec<f64>,
}

/// Least squares of each y on the `restricted` columns and then on those plus `extra`, by
/// modified Gram–Schmidt with re-orthogonalization; a column whose remainder is below 10⁻⁹ of
/// its (centred) norm is dependent and left out.
fn nested_least_squares(
    restricted: Vec<Vec<f64>>,
    extra: Vec<Vec<f64>>,
    mut ys: Vec<Vec<f64>>,
) -> NestedFit {
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let add = |mut col: Vec<f64>, basis: &mut Vec<Vec<f64>>, ys: &mut [Vec<f64>]| {
        let norm0 = dot(&col, &col).sqrt();
        if norm0 == 0.0 {
            return;
        }
        for _ in 0..2 {
            for q in basis.iter() {
                let c = dot(q, &col);
                col.iter_mut().zip(q).for_each(|(x, qi)| *x -= c * qi);
            }
        }
        let norm = dot(&col, &col).sqrt();
        if norm <= 1e-9 * norm0 {
            return;
        }
        col.iter_mut().for_each(|x| *x /= norm);
        for y in ys.iter_mut() {
            let c = dot(&col, y);
            y.iter_mut().zip(&col).for_each(|(yi, qi)| *yi -= c * qi);
        }
        basis.push(col);
    };
    for col in restricted {
        add(col, &mut basis, &mut ys);
    }
    let rank_restricted = basis.len();
    let rss_restricted = ys.iter().map(|y| dot(y, y)).collect();
    for col in extra {
        add(col, &mut basis, &mut ys);
    }
    NestedFit {
        rank_restricted,
        rank_full: basis.len(),
        rss_restricted,
        rss_full: ys.iter().map(|y| dot(y, y)).collect(),
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
