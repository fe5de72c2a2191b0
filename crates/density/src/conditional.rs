//! The conditional KDE p(s′ | θ): the parameterized image Image(Z, o, θ) = P(s′ | o, θ) of
//! Definition 2 for a partition where the parameterized subgoal property holds.

use ndarray::{Array2, ArrayView2};
use rand::{Rng, RngExt};
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cv::{complement_rows, kfold};
use crate::data::{check_point, checked_rows};
use crate::kernel::{cutoff_sq, log_norm, sq_dist, sum_exp_neg};
use crate::{ConditionalKdeParams, DensityError, Result, Standardizer};

/// The outcome of the (h_θ, h_s) grid search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConditionalSelection {
    /// The θ bandwidth chosen (standardized units).
    pub theta_bandwidth: f64,
    /// The s′ bandwidth chosen (standardized units).
    pub effect_bandwidth: f64,
    /// Mean over folds of the total held-out log p(s′ | θ): `scores[i][j]` for
    /// `theta_bandwidths[i]` and `effect_bandwidths[j]` (standardized s′ units).
    pub scores: Vec<Vec<f64>>,
    /// The number of folds used.
    pub folds: usize,
}

/// A product-kernel conditional density estimate over standardized θ and s′:
///
/// ```text
///            Σ_i K_{h_θ}(t − t_i) · K_{h_s}(z − z_i)
/// p(s′|θ) = ─────────────────────────────────────────  · ∏_j 1/σ_j
///                 Σ_i K_{h_θ}(t − t_i)
/// ```
///
/// with t = standardized θ, z = standardized s′, Gaussian kernels, and σ_j the scales of the s′
/// variables (the Jacobian; θ's scales cancel). Both sums are exact log-sum-exps, so a θ far
/// from every training θ_i still gives the density of its nearest neighbours in θ.
///
/// Sampling s′ given θ draws a training index i with probability w_i ∝ K_{h_θ}(t − t_i),
/// adds N(0, h_s² I) to z_i, and maps back to original units.
///
/// Deserializing checks the model (consistent dimensions and row counts, finite values, positive
/// bandwidths), so a damaged model file is an error, not a panic later.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ConditionalKdeFile")]
pub struct ConditionalKde {
    theta_scaler: Standardizer,
    effect_scaler: Standardizer,
    /// Standardized θ, row-major.
    theta: Vec<f64>,
    /// Standardized s′, row-major.
    effect: Vec<f64>,
    theta_dim: usize,
    effect_dim: usize,
    theta_bandwidth: f64,
    effect_bandwidth: f64,
}

/// The serialized form of [`ConditionalKde`], checked before it becomes one.
#[derive(Deserialize)]
struct ConditionalKdeFile {
    theta_scaler: Standardizer,
    effect_scaler: Standardizer,
    theta: Vec<f64>,
    effect: Vec<f64>,
    theta_dim: usize,
    effect_dim: usize,
    theta_bandwidth: f64,
    effect_bandwidth: f64,
}

impl TryFrom<ConditionalKdeFile> for ConditionalKde {
    type Error = DensityError;

    fn try_from(f: ConditionalKdeFile) -> Result<Self> {
        let n = crate::data::validate_rows(&f.effect, f.effect_dim, "conditional KDE model s′")?;
        let m = crate::data::validate_rows(&f.theta, f.theta_dim, "conditional KDE model θ")?;
        if m != n {
            return Err(DensityError::DimensionMismatch {
                what: "conditional KDE model: rows of θ".into(),
                expected: n,
                got: m,
            });
        }
        f.effect_scaler
            .validate(f.effect_dim, "conditional KDE model s′")?;
        f.theta_scaler
            .validate(f.theta_dim, "conditional KDE model θ")?;
        crate::params::check_bandwidths("theta_bandwidth", &[f.theta_bandwidth])?;
        crate::params::check_bandwidths("effect_bandwidth", &[f.effect_bandwidth])?;
        Ok(Self {
            theta_scaler: f.theta_scaler,
            effect_scaler: f.effect_scaler,
            theta: f.theta,
            effect: f.effect,
            theta_dim: f.theta_dim,
            effect_dim: f.effect_dim,
            theta_bandwidth: f.theta_bandwidth,
            effect_bandwidth: f.effect_bandwidth,
        })
    }
}

/// The first index whose cumulative weight in `cdf` exceeds u·Σw, u uniform on [0, 1) (one
/// uniform from `rng`, then a binary search).
fn pick<R: Rng + ?Sized>(cdf: &[f64], rng: &mut R) -> usize {
    let total = cdf.last().copied().unwrap_or(0.0);
    let u = rng.random::<f64>() * total;
    cdf.partition_point(|&c| c <= u)
        .min(cdf.len().saturating_sub(1))
}

fn check_pair(
    effect: ArrayView2<'_, f64>,
    theta: ArrayView2<'_, f64>,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let s = checked_rows(effect, "conditional KDE effect data")?;
    let t = checked_rows(theta, "conditional KDE θ data")?;
    if theta.nrows() != effect.nrows() {
        return Err(DensityError::DimensionMismatch {
            what: "rows of θ (one per effect sample)".into(),
            expected: effect.nrows(),
            got: theta.nrows(),
        });
    }
    Ok((s, t))
}

impl ConditionalKde {
    /// Fits p(s′ | θ) to rows of `effect` (s′) and `theta` (same row count), both bandwidths by
    /// k-fold cross-validated conditional log-likelihood ([`ConditionalKde::select_bandwidths`]).
    ///
    /// # Errors
    /// Bad parameters; empty data; NaN or infinite values; row counts that differ
    /// ([`DensityError::DimensionMismatch`]); fewer than 2 samples.
    pub fn fit(
        effect: ArrayView2<'_, f64>,
        theta: ArrayView2<'_, f64>,
        params: &ConditionalKdeParams,
        seed: u64,
    ) -> Result<Self> {
        let sel = Self::select_bandwidths(effect, theta, params, seed)?;
        Self::with_bandwidths(
            effect,
            theta,
            sel.theta_bandwidth,
            sel.effect_bandwidth,
            params,
        )
    }

    /// Scores every (h_θ, h_s) pair of the grids by the mean over folds of the total held-out
    /// log p(s′ | θ) and picks the best (ties to the larger bandwidths). Degenerate s′ variables
    /// (constant ones, see [`Standardizer`]) are left out of the score, as in
    /// [`crate::Kde::select_bandwidth`]; a constant θ makes every h_θ score the same, and the
    /// largest wins. With n < k samples (n ≥ 2), leave-one-out is used.
    ///
    /// # Errors
    /// As [`ConditionalKde::fit`].
    pub fn select_bandwidths(
        effect: ArrayView2<'_, f64>,
        theta: ArrayView2<'_, f64>,
        params: &ConditionalKdeParams,
        seed: u64,
    ) -> Result<ConditionalSelection> {
        params.check()?;
        let (mut s, mut t) = check_pair(effect, theta)?;
        let n = effect.nrows();
        if n < 2 {
            return Err(DensityError::TooFewSamples {
                what: "conditional KDE cross-validation".into(),
                needed: 2,
                got: n,
            });
        }
        let _span = tracing::debug_span!("conditional_kde_bandwidths", n).entered();
        let (sd, td) = (effect.ncols(), theta.ncols());
        let ss = Standardizer::fit(&s, sd, params.min_scale);
        let ts = Standardizer::fit(&t, td, params.min_scale);
        ss.forward_rows(&mut s);
        ts.forward_rows(&mut t);
        let active: Vec<usize> = (0..sd).filter(|&j| !ss.degenerate[j]).collect();
        let s_active: Vec<f64> = s
            .chunks_exact(sd)
            .flat_map(|r| active.iter().map(move |&j| r[j]))
            .collect();
        let folds = kfold(n, params.folds.min(n), params.shuffle, seed);
        let (ht, hs) = (&params.theta_bandwidths, &params.effect_bandwidths);
        let mut scores = vec![vec![0.0; hs.len()]; ht.len()];
        if !active.is_empty() {
            let cv = CvData {
                theta: &t,
                td,
                effect: &s_active,
                sd: active.len(),
            };
            for test in &folds {
                cv.add_fold(test, ht, hs, params.tolerance, &mut scores);
            }
            let k = folds.len() as f64;
            scores.iter_mut().flatten().for_each(|v| *v /= k);
        }
        // The best pair; ties to the larger h_θ, then the larger h_s.
        let (mut bi, mut bj) = (0, 0);
        for (i, row) in scores.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                let b = scores[bi][bj];
                let key = (ht[i], hs[j]);
                if v > b
                    || (v == b
                        && key
                            .partial_cmp(&(ht[bi], hs[bj]))
                            .is_some_and(|o| o.is_gt()))
                {
                    (bi, bj) = (i, j);
                }
            }
        }
        Ok(ConditionalSelection {
            theta_bandwidth: ht[bi],
            effect_bandwidth: hs[bj],
            scores,
            folds: folds.len(),
        })
    }

    /// A conditional KDE with given bandwidths (standardized units); the grids of `params` are
    /// not used.
    ///
    /// # Errors
    /// A bandwidth that is not finite and positive; bad `min_scale`; bad data as in
    /// [`ConditionalKde::fit`].
    pub fn with_bandwidths(
        effect: ArrayView2<'_, f64>,
        theta: ArrayView2<'_, f64>,
        theta_bandwidth: f64,
        effect_bandwidth: f64,
        params: &ConditionalKdeParams,
    ) -> Result<Self> {
        crate::params::check_bandwidths("theta_bandwidth", &[theta_bandwidth])?;
        crate::params::check_bandwidths("effect_bandwidth", &[effect_bandwidth])?;
        crate::params::check_common(2, params.min_scale, params.tolerance)?;
        let (mut s, mut t) = check_pair(effect, theta)?;
        let (sd, td) = (effect.ncols(), theta.ncols());
        let effect_scaler = Standardizer::fit(&s, sd, params.min_scale);
        let theta_scaler = Standardizer::fit(&t, td, params.min_scale);
        effect_scaler.forward_rows(&mut s);
        theta_scaler.forward_rows(&mut t);
        Ok(Self {
            theta_scaler,
            effect_scaler,
            theta: t,
            effect: s,
            theta_dim: td,
            effect_dim: sd,
            theta_bandwidth,
            effect_bandwidth,
        })
    }

    /// The number of s′ variables.
    pub fn effect_dim(&self) -> usize {
        self.effect_dim
    }

    /// The dimension of θ.
    pub fn theta_dim(&self) -> usize {
        self.theta_dim
    }

    /// The number of training samples.
    pub fn len(&self) -> usize {
        self.effect.len() / self.effect_dim
    }

    /// Always false: a model has at least one sample.
    pub fn is_empty(&self) -> bool {
        self.effect.is_empty()
    }

    /// (h_θ, h_s), standardized units.
    pub fn bandwidths(&self) -> (f64, f64) {
        (self.theta_bandwidth, self.effect_bandwidth)
    }

    /// The standardization of θ and of s′.
    pub fn scalers(&self) -> (&Standardizer, &Standardizer) {
        (&self.theta_scaler, &self.effect_scaler)
    }

    /// log p(s′ | θ), s′ in original units.
    ///
    /// # Errors
    /// Wrong lengths ([`DensityError::DimensionMismatch`]) or non-finite values.
    pub fn log_density(&self, effect: &[f64], theta: &[f64]) -> Result<f64> {
        check_point(effect, self.effect_dim, "conditional KDE query s′")?;
        check_point(theta, self.theta_dim, "conditional KDE query θ")?;
        Ok(self.log_density_unchecked(effect, theta))
    }

    /// log K_θ(t − t_i) up to a constant, for every i.
    fn log_theta_weights(&self, theta: &[f64]) -> Vec<f64> {
        let mut t = theta.to_vec();
        self.theta_scaler.forward_into(theta, &mut t);
        let inv = 1.0 / (self.theta_bandwidth * self.theta_bandwidth);
        self.theta
            .chunks_exact(self.theta_dim)
            .map(|ti| -0.5 * sq_dist(ti, &t) * inv)
            .collect()
    }

    pub(crate) fn log_density_unchecked(&self, effect: &[f64], theta: &[f64]) -> f64 {
        let lw = self.log_theta_weights(theta);
        let mut z = effect.to_vec();
        self.effect_scaler.forward_into(effect, &mut z);
        let inv = 1.0 / (self.effect_bandwidth * self.effect_bandwidth);
        let joint: Vec<f64> = self
            .effect
            .chunks_exact(self.effect_dim)
            .zip(&lw)
            .map(|(zi, w)| w - 0.5 * sq_dist(zi, &z) * inv)
            .collect();
        crate::kernel::log_sum_exp(&joint)
            - crate::kernel::log_sum_exp(&lw)
            - log_norm(self.effect_dim, self.effect_bandwidth)
            - self.effect_scaler.log_jacobian()
    }

    /// p(s′ | θ), s′ in original units.
    ///
    /// # Errors
    /// As [`ConditionalKde::log_density`].
    pub fn density(&self, effect: &[f64], theta: &[f64]) -> Result<f64> {
        self.log_density(effect, theta).map(f64::exp)
    }

    /// Draws s′ ~ p(· | θ) (original units).
    ///
    /// # Errors
    /// θ of the wrong length or not finite.
    pub fn sample<R: Rng + ?Sized>(&self, theta: &[f64], rng: &mut R) -> Result<Vec<f64>> {
        check_point(theta, self.theta_dim, "conditional KDE θ")?;
        Ok(self.sample_unchecked(theta, rng))
    }

    pub(crate) fn sample_unchecked<R: Rng + ?Sized>(&self, theta: &[f64], rng: &mut R) -> Vec<f64> {
        let cdf = self.component_cdf(theta);
        let mut z = vec![0.0; self.effect_dim];
        self.draw_component(&cdf, rng, &mut z);
        z
    }

    /// The cumulative sums of the θ-kernel weights w_i ∝ K_{h_θ}(t − t_i), scaled so that the
    /// largest weight is 1: entry i is w_0 + … + w_i.
    fn component_cdf(&self, theta: &[f64]) -> Vec<f64> {
        let mut w = self.log_theta_weights(theta);
        let max = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut acc = 0.0;
        for v in &mut w {
            acc += (*v - max).exp();
            *v = acc;
        }
        w
    }

    /// The index of one training sample drawn with probability w_i ∝ K_{h_θ}(t − t_i), the
    /// first half of [`ConditionalKde::sample`]. The θ-kernel image of a plan
    /// ([`crate::images::ImageKind::ThetaKernel`]) applies the drawn sample's own changes.
    pub(crate) fn draw_index<R: Rng + ?Sized>(&self, theta: &[f64], rng: &mut R) -> usize {
        pick(&self.component_cdf(theta), rng)
    }

    /// The standard deviation of the kernel noise on s′ variable `j`, in original units:
    /// h_s σ_j.
    pub(crate) fn effect_noise(&self, j: usize) -> f64 {
        self.effect_bandwidth * self.effect_scaler.scale[j]
    }

    /// One draw given the component CDF of θ: a training index i with probability w_i / Σw
    /// (the first i whose cumulative sum exceeds u·Σw, by binary search), then z_i plus
    /// N(0, h_s² I), in original units, written into `out` (`effect_dim` values). One uniform
    /// and then `effect_dim` normals per draw.
    fn draw_component<R: Rng + ?Sized>(&self, cdf: &[f64], rng: &mut R, out: &mut [f64]) {
        let i = pick(cdf, rng);
        let d = self.effect_dim;
        for (o, &v) in out.iter_mut().zip(&self.effect[i * d..(i + 1) * d]) {
            *o = v + self.effect_bandwidth * rng.sample::<f64, _>(StandardNormal);
        }
        self.effect_scaler.inverse_in_place(out);
    }

    /// `count` draws of s′ ~ p(· | θ) (one per row, original units) from `rng`: the θ-kernel
    /// weights and their cumulative sums are computed once, so a draw costs a binary search and
    /// the kernel noise instead of a pass over the training data. The draws are those of
    /// `count` calls of [`ConditionalKde::sample`] on the same generator, bit for bit.
    ///
    /// # Errors
    /// As [`ConditionalKde::sample`].
    pub fn sample_batch<R: Rng + ?Sized>(
        &self,
        theta: &[f64],
        count: usize,
        rng: &mut R,
    ) -> Result<Array2<f64>> {
        check_point(theta, self.theta_dim, "conditional KDE θ")?;
        let cdf = self.component_cdf(theta);
        let d = self.effect_dim;
        let mut out = vec![0.0; count * d];
        for row in out.chunks_exact_mut(d.max(1)) {
            self.draw_component(&cdf, rng, row);
        }
        Array2::from_shape_vec((count, d), out).map_err(|e| DensityError::DimensionMismatch {
            what: format!("conditional KDE draws: {e}"),
            expected: count * d,
            got: count * d,
        })
    }

    /// `count` draws of s′ given θ (one per row), deterministic given `seed`: the
    /// [`ConditionalKde::sample_batch`] of a generator seeded with `seed`.
    ///
    /// # Errors
    /// As [`ConditionalKde::sample`].
    pub fn sample_n(&self, theta: &[f64], count: usize, seed: u64) -> Result<Array2<f64>> {
        self.sample_batch(theta, count, &mut pamdp_core::rng::rng(seed))
    }
}

/// Standardized data for the cross-validation (s′ restricted to its non-degenerate variables).
struct CvData<'a> {
    theta: &'a [f64],
    td: usize,
    effect: &'a [f64],
    sd: usize,
}

impl CvData<'_> {
    /// Adds the total held-out log-likelihood of fold `test` to `scores[i][j]`.
    fn add_fold(&self, test: &[usize], ht: &[f64], hs: &[f64], tol: f64, scores: &mut [Vec<f64>]) {
        let train_t = complement_rows(self.theta, self.td, test);
        let train_s = complement_rows(self.effect, self.sd, test);
        let cut = 0.5 * cutoff_sq(train_s.len() / self.sd, tol);
        let per_point: Vec<Vec<f64>> = test
            .par_iter()
            .map_init(Vec::new, |buf, &p| {
                let t = &self.theta[p * self.td..(p + 1) * self.td];
                let s = &self.effect[p * self.sd..(p + 1) * self.sd];
                // Training points in order of θ-distance (a stable sort, so ties keep index
                // order): a bandwidth pair only needs a prefix of them (see `held_out`).
                let mut ab: Vec<(f64, f64)> = train_t
                    .chunks_exact(self.td)
                    .zip(train_s.chunks_exact(self.sd))
                    .map(|(rt, rs)| (sq_dist(rt, t), sq_dist(rs, s)))
                    .collect();
                ab.sort_by(|x, y| x.0.total_cmp(&y.0));
                let (a, b): (Vec<f64>, Vec<f64>) = ab.into_iter().unzip();
                held_out(&a, &b, ht, hs, self.sd, cut, buf)
            })
            .collect();
        for v in per_point {
            for (k, ll) in v.into_iter().enumerate() {
                scores[k / hs.len()][k % hs.len()] += ll;
            }
        }
    }
}

/// log p(s′|θ) of one held-out point for every (h_θ, h_s), from its squared distances `a` (θ,
/// ascending) and `b` (s′) to the training points; terms more than `cut` below the largest (in
/// log) are skipped, which changes a log-sum by at most the tolerance (see [`crate::kernel`]).
///
/// With c_i = a_i/2h_θ² + b_i/2h_s², the smallest c is at most c_0, so a term with
/// (a_i − a_0)/2h_θ² > cut + b_0/2h_s² is negligible; as `a` is sorted, the terms that can count
/// are a prefix.
fn held_out(
    a: &[f64],
    b: &[f64],
    ht: &[f64],
    hs: &[f64],
    sd: usize,
    cut: f64,
    buf: &mut Vec<f64>,
) -> Vec<f64> {
    let mut out = Vec::with_capacity(ht.len() * hs.len());
    let prefix = |limit: f64| a.partition_point(|&v| v - a[0] <= limit);
    for &h_t in ht {
        let it = 0.5 / (h_t * h_t);
        let n_den = prefix(cut / it);
        let den = neg_lse(buf, a[..n_den].iter().map(|v| v * it), cut);
        for &h_s in hs {
            let is = 0.5 / (h_s * h_s);
            let n_num = prefix((cut + b[0] * is) / it);
            let terms = a[..n_num].iter().zip(b).map(|(u, v)| u * it + v * is);
            let num = neg_lse(buf, terms, cut);
            out.push(num - den - log_norm(sd, h_s));
        }
    }
    out
}

/// log Σ_i exp(−c_i) for c_i ≥ 0, shifted by the smallest c; terms with c_i − c_min > `cut`
/// are dropped (a stable compaction, then one vectorized sum).
fn neg_lse(buf: &mut Vec<f64>, c: impl Iterator<Item = f64>, cut: f64) -> f64 {
    buf.clear();
    buf.extend(c);
    let min = buf.iter().copied().fold(f64::INFINITY, f64::min);
    let mut w = 0;
    for r in 0..buf.len() {
        let t = buf[r] - min;
        buf[w] = t;
        w += usize::from(t <= cut);
    }
    -min + sum_exp_neg(&buf[..w], 1.0).ln()
}
