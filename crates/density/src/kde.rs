//! The plain Gaussian KDE: the effect distribution Eff(o) of §II-B.

use ndarray::{Array1, Array2, ArrayView2};
use rand::{Rng, RngExt};
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cv::{best, kde_cv_scores, kfold};
use crate::data::{check_point, checked_rows};
use crate::kernel::{cutoff_sq, log_norm, log_sum_from_sq, sq_dists_into};
use crate::{DensityError, KdeParams, Result, Standardizer};

/// The outcome of a bandwidth search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BandwidthSelection {
    /// The bandwidth chosen (standardized units).
    pub bandwidth: f64,
    /// The grid searched, in the order given.
    pub bandwidths: Vec<f64>,
    /// Mean over folds of the total held-out log-likelihood, per grid bandwidth (in standardized
    /// units; the Jacobian is the same constant for every bandwidth, so it does not change the
    /// choice).
    pub scores: Vec<f64>,
    /// The number of folds used (fewer than asked when the data is smaller than the fold count).
    pub folds: usize,
}

/// A Gaussian kernel density estimate over standardized variables:
///
/// ```text
/// p(x) = ∏_j 1/σ_j · (1/n) Σ_i N(z; z_i, h² I),   z = (x − μ) / σ
/// ```
///
/// with the bandwidth h in standardized units and σ from [`Standardizer`]. With standardization off
/// (μ = 0, σ = 1) this is exactly scikit-learn's `KernelDensity(kernel="gaussian",
/// bandwidth=h)`.
///
/// Deserializing checks the model (consistent dimensions, finite values, positive bandwidth),
/// so a damaged model file is an error, not a panic later.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "KdeFile")]
pub struct Kde {
    scaler: Standardizer,
    /// Standardized samples, row-major.
    points: Vec<f64>,
    dim: usize,
    bandwidth: f64,
    /// c² of the kernel cut-off (see [`crate::kernel`]).
    cut2: f64,
    /// log n + log((2π)^{d/2} h^d) + Σ log σ_j: subtracted from every log kernel sum.
    log_offset: f64,
}

impl Kde {
    /// Fits a KDE to `data` (one row per sample), choosing the bandwidth from
    /// `params.bandwidths` by k-fold cross-validation ([`Kde::select_bandwidth`]); `seed` shuffles
    /// the folds.
    ///
    /// # Errors
    /// Bad parameters ([`DensityError::InvalidParameter`]); no rows or columns
    /// ([`DensityError::Empty`]); a NaN or infinite value ([`DensityError::NonFinite`]); fewer
    /// than 2 samples ([`DensityError::TooFewSamples`]).
    pub fn fit(data: ArrayView2<'_, f64>, params: &KdeParams, seed: u64) -> Result<Self> {
        let sel = Self::select_bandwidth(data, params, seed)?;
        Self::with_bandwidth(data, sel.bandwidth, params)
    }

    /// Scores every bandwidth of `params.bandwidths` by the mean held-out log-likelihood over
    /// k folds (as scikit-learn's `GridSearchCV` scores `KernelDensity`) and picks the best;
    /// ties go to the larger bandwidth.
    ///
    /// Degenerate variables (see [`Standardizer`]) are left out of the score: a constant variable
    /// adds −log h to every held-out log-density, which would always favour the smallest
    /// bandwidth. If every variable is degenerate, all scores are 0 and the largest bandwidth
    /// wins. With n < k samples (n ≥ 2), leave-one-out (k = n) is used.
    ///
    /// # Errors
    /// As [`Kde::fit`].
    pub fn select_bandwidth(
        data: ArrayView2<'_, f64>,
        params: &KdeParams,
        seed: u64,
    ) -> Result<BandwidthSelection> {
        params.check()?;
        let rows = checked_rows(data, "KDE data")?;
        let (n, dim) = data.dim();
        if n < 2 {
            return Err(DensityError::TooFewSamples {
                what: "KDE bandwidth cross-validation".into(),
                needed: 2,
                got: n,
            });
        }
        let _span =
            tracing::debug_span!("kde_bandwidth", n, dim, grid = params.bandwidths.len()).entered();
        let scaler = scaler_for(&rows, dim, params);
        let mut z = rows;
        scaler.forward_rows(&mut z);
        let active: Vec<usize> = (0..dim).filter(|&j| !scaler.degenerate[j]).collect();
        let folds = kfold(n, params.folds.min(n), params.shuffle, seed);
        let scores = if active.is_empty() {
            vec![0.0; params.bandwidths.len()]
        } else {
            let sub: Vec<f64> = z
                .chunks_exact(dim)
                .flat_map(|r| active.iter().map(move |&j| r[j]))
                .collect();
            kde_cv_scores(
                &sub,
                active.len(),
                &params.bandwidths,
                &folds,
                params.tolerance,
            )
        };
        let i = best(&scores, &params.bandwidths);
        Ok(BandwidthSelection {
            bandwidth: params.bandwidths[i],
            bandwidths: params.bandwidths.clone(),
            scores,
            folds: folds.len(),
        })
    }

    /// A KDE of `data` with a given bandwidth (standardized units when `params.standardize`);
    /// `params.bandwidths` and the fold settings are not used.
    ///
    /// # Errors
    /// A bandwidth that is not finite and positive, or bad `min_scale`/`tolerance`
    /// ([`DensityError::InvalidParameter`]); no rows or columns; a non-finite value.
    pub fn with_bandwidth(
        data: ArrayView2<'_, f64>,
        bandwidth: f64,
        params: &KdeParams,
    ) -> Result<Self> {
        crate::params::check_bandwidths("bandwidth", &[bandwidth])?;
        crate::params::check_common(2, params.min_scale, params.tolerance)?;
        let mut points = checked_rows(data, "KDE data")?;
        let (n, dim) = data.dim();
        let scaler = scaler_for(&points, dim, params);
        scaler.forward_rows(&mut points);
        let log_offset = (n as f64).ln() + log_norm(dim, bandwidth) + scaler.log_jacobian();
        Ok(Self {
            scaler,
            points,
            dim,
            bandwidth,
            cut2: cutoff_sq(n, params.tolerance),
            log_offset,
        })
    }

    /// The number of variables.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The number of training samples.
    pub fn len(&self) -> usize {
        self.points.len() / self.dim
    }

    /// Always false: a KDE has at least one sample.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The bandwidth h, standardized units.
    pub fn bandwidth(&self) -> f64 {
        self.bandwidth
    }

    /// The standardization used.
    pub fn scaler(&self) -> &Standardizer {
        &self.scaler
    }

    /// log p(x) in original units.
    ///
    /// # Errors
    /// `x` of the wrong length ([`DensityError::DimensionMismatch`]) or not finite
    /// ([`DensityError::NonFinite`]).
    pub fn log_density(&self, x: &[f64]) -> Result<f64> {
        check_point(x, self.dim, "KDE query")?;
        Ok(self.log_density_unchecked(x, &mut Vec::new()))
    }

    pub(crate) fn log_density_unchecked(&self, x: &[f64], buf: &mut Vec<f64>) -> f64 {
        let mut z = x.to_vec();
        self.scaler.forward_into(x, &mut z);
        let min = sq_dists_into(&self.points, &z, buf);
        let inv_h2 = 1.0 / (self.bandwidth * self.bandwidth);
        log_sum_from_sq(buf, min, inv_h2, self.cut2) - self.log_offset
    }

    /// p(x) in original units.
    ///
    /// # Errors
    /// As [`Kde::log_density`].
    pub fn density(&self, x: &[f64]) -> Result<f64> {
        self.log_density(x).map(f64::exp)
    }

    /// log p(x) for every row of `xs`, in parallel.
    ///
    /// # Errors
    /// As [`Kde::log_density`], for the first bad row.
    pub fn log_densities(&self, xs: ArrayView2<'_, f64>) -> Result<Array1<f64>> {
        if xs.ncols() != self.dim {
            return Err(DensityError::DimensionMismatch {
                what: "KDE query columns".into(),
                expected: self.dim,
                got: xs.ncols(),
            });
        }
        let rows = checked_rows(xs, "KDE queries")?;
        let out: Vec<f64> = rows
            .par_chunks_exact(self.dim)
            .map_init(Vec::new, |buf, x| self.log_density_unchecked(x, buf))
            .collect();
        Ok(Array1::from(out))
    }

    /// Draws x ~ p: a training sample chosen uniformly, plus N(0, h²I) noise in standardized
    /// units, mapped back to original units.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Vec<f64> {
        let i = rng.random_range(0..self.len());
        self.sample_around(i, rng)
    }

    /// The standard deviation of the kernel noise on variable `j`, in original units: h σ_j.
    pub(crate) fn noise(&self, j: usize) -> f64 {
        self.bandwidth * self.scaler.scale[j]
    }

    /// Training sample `i` plus kernel noise, in original units.
    pub(crate) fn sample_around<R: Rng + ?Sized>(&self, i: usize, rng: &mut R) -> Vec<f64> {
        let mut z: Vec<f64> = self.points[i * self.dim..(i + 1) * self.dim]
            .iter()
            .map(|&v| v + self.bandwidth * rng.sample::<f64, _>(StandardNormal))
            .collect();
        self.scaler.inverse_in_place(&mut z);
        z
    }

    /// `count` draws (one per row), deterministic given `seed`.
    pub fn sample_n(&self, count: usize, seed: u64) -> Array2<f64> {
        let mut rng = pamdp_core::rng::rng(seed);
        let mut out = Array2::zeros((count, self.dim));
        for mut row in out.outer_iter_mut() {
            let s = self.sample(&mut rng);
            row.iter_mut().zip(s).for_each(|(o, v)| *o = v);
        }
        out
    }
}

/// The serialized form of [`Kde`], checked before it becomes one.
#[derive(Deserialize)]
struct KdeFile {
    scaler: Standardizer,
    points: Vec<f64>,
    dim: usize,
    bandwidth: f64,
    cut2: f64,
    log_offset: f64,
}

impl TryFrom<KdeFile> for Kde {
    type Error = DensityError;

    fn try_from(f: KdeFile) -> Result<Self> {
        crate::data::validate_rows(&f.points, f.dim, "KDE model samples")?;
        f.scaler.validate(f.dim, "KDE model")?;
        crate::params::check_bandwidths("bandwidth", &[f.bandwidth])?;
        if f.cut2.is_nan() || f.cut2 < 0.0 || !f.log_offset.is_finite() {
            return Err(DensityError::invalid(
                "cut2/log_offset",
                format!("{}/{}", f.cut2, f.log_offset),
                "a KDE model needs a non-negative cut-off and a finite offset",
            ));
        }
        Ok(Self {
            scaler: f.scaler,
            points: f.points,
            dim: f.dim,
            bandwidth: f.bandwidth,
            cut2: f.cut2,
            log_offset: f.log_offset,
        })
    }
}

pub(crate) fn scaler_for(rows: &[f64], dim: usize, params: &KdeParams) -> Standardizer {
    if params.standardize {
        Standardizer::fit(rows, dim, params.min_scale)
    } else {
        Standardizer::identity(dim)
    }
}
