//! Estimating the Lipschitz constant K of a sampled curve (the K of Lemma 1).

use rand::RngExt;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::curve::Strides;
use crate::{Error, Result, SampledCurve};

/// An estimate of the Lipschitz constant K of a curve, from its grid samples.
///
/// `k` is the largest slope `|f(θ_i) − f(θ_j)| / ‖θ_i − θ_j‖` over all pairs of grid points
/// `span` steps apart along each axis or diagonal (the 3ᵈ − 1 neighbour directions). For an exact
/// curve it is a lower bound of the true K that tends to K as Δ shrinks; for a Monte-Carlo
/// curve, noise biases it upwards, by about `noise_floor` or more, which is why the
/// [`std_error`](Self::std_error) and [`noise_floor`](Self::noise_floor) come with it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LipschitzEstimate {
    /// K̂: the largest sampled slope.
    pub k: f64,
    /// The standard deviation of K̂ under the curve's Monte-Carlo noise, by parametric
    /// bootstrap (each value redrawn as `f_i + σ_i·z`, z standard normal); 0 without noise or
    /// replicates.
    pub std_error: f64,
    /// The median standard error of a single slope, `√(σ_i² + σ_j²)/‖θ_i − θ_j‖`: slopes of
    /// this size are indistinguishable from Monte-Carlo noise.
    pub noise_floor: f64,
    /// The median slope: with `k`, the spread of the slopes.
    pub median_slope: f64,
    /// The grid indices of the pair where the largest slope lies.
    pub pair: (usize, usize),
    /// The number of pairs compared.
    pub pairs: usize,
}

impl LipschitzEstimate {
    /// `k + z · std_error`: a conservative K for the bounds (z = 2 for about 97.5 % one-sided
    /// under a normal approximation).
    pub fn upper(&self, z: f64) -> f64 {
        self.k + z * self.std_error
    }
}

/// Estimates K from `curve` with finite differences spanning `span` grid steps, and its
/// standard error from `bootstrap` parametric-bootstrap replicates seeded from `seed`.
///
/// Deterministic for a seed whatever the thread count.
///
/// # Errors
/// [`Error::InvalidParameter`] for `span == 0`; [`Error::GridTooCoarse`] when no axis has two
/// points `span` steps apart.
///
/// ```
/// use intersect::{estimate_lipschitz, SampledCurve};
/// use pamdp_core::ThetaRange;
///
/// // f(θ) = 3θ on [0, 1]: every slope is 3.
/// let range = ThetaRange::interval(0.0, 1.0)?;
/// let curve = SampledCurve::exact(&range, 0.1, |t| 3.0 * t[0])?;
/// let k = estimate_lipschitz(&curve, 1, 0, 0)?;
/// assert!((k.k - 3.0).abs() < 1e-12 && k.std_error == 0.0);
/// # Ok::<(), intersect::Error>(())
/// ```
pub fn estimate_lipschitz(
    curve: &SampledCurve,
    span: usize,
    bootstrap: usize,
    seed: u64,
) -> Result<LipschitzEstimate> {
    if span == 0 {
        return Err(Error::invalid_parameter(
            "span",
            0,
            "a finite difference spans at least one grid step",
        ));
    }
    let pairs = neighbour_pairs(curve, span)?;
    let values = curve.values();
    let sigma = curve.std_errors();
    let (k, pair) = max_slope(&pairs, values);
    let mut slopes: Vec<f64> = pairs
        .iter()
        .map(|&(i, j, dist)| (values[i] - values[j]).abs() / dist)
        .collect();
    let mut noise: Vec<f64> = pairs
        .iter()
        .map(|&(i, j, dist)| (sigma[i].powi(2) + sigma[j].powi(2)).sqrt() / dist)
        .collect();
    let std_error = if bootstrap > 0 && sigma.iter().any(|&s| s > 0.0) {
        let replicates: Vec<f64> = (0..bootstrap)
            .into_par_iter()
            .map(|b| {
                let mut rng = pamdp_core::rng::task_rng(seed, b as u64);
                let redrawn: Vec<f64> = values
                    .iter()
                    .zip(sigma)
                    .map(|(&v, &s)| v + s * rng.sample::<f64, _>(StandardNormal))
                    .collect();
                max_slope(&pairs, &redrawn).0
            })
            .collect();
        sample_sd(&replicates)
    } else {
        0.0
    };
    Ok(LipschitzEstimate {
        k,
        std_error,
        noise_floor: median(&mut noise),
        median_slope: median(&mut slopes),
        pair,
        pairs: pairs.len(),
    })
}

/// Whether a grid with these counts has two points `span` steps apart along some axis.
pub(crate) fn supports_slopes(counts: &[usize], span: usize) -> bool {
    counts.iter().any(|&c| c > span)
}

/// All pairs `(i, j, ‖θ_i − θ_j‖)` with `j = i + span·o` for the neighbour offsets o ∈ {−1, 0, 1}ᵈ
/// whose first non-zero entry is +1 (each unordered pair once).
fn neighbour_pairs(curve: &SampledCurve, span: usize) -> Result<Vec<(usize, usize, f64)>> {
    let grid = curve.grid();
    let counts = grid.counts();
    if !supports_slopes(counts, span) {
        return Err(Error::GridTooCoarse {
            counts: counts.to_vec(),
            span,
        });
    }
    let d = counts.len();
    let h = grid.spacing();
    let offsets: Vec<Vec<i64>> = (0..3usize.pow(d as u32))
        .map(|mut code| {
            (0..d)
                .map(|_| {
                    let o = (code % 3) as i64 - 1;
                    code /= 3;
                    o
                })
                .collect::<Vec<i64>>()
        })
        .filter(|o| o.iter().find(|&&x| x != 0) == Some(&1))
        .collect();
    let strides = Strides::new(counts);
    let w = span as i64;
    let mut pairs = Vec::new();
    for i in 0..grid.len() {
        let k = strides.multi(i);
        'offsets: for o in &offsets {
            let mut kj = k.clone();
            let mut dist2 = 0.0;
            for dim in 0..d {
                let target = k[dim] as i64 + w * o[dim];
                if target < 0 || target >= counts[dim] as i64 {
                    continue 'offsets;
                }
                kj[dim] = target as usize;
                dist2 += (w as f64 * o[dim] as f64 * h[dim]).powi(2);
            }
            if dist2 > 0.0 {
                pairs.push((i, strides.flat(&kj), dist2.sqrt()));
            }
        }
    }
    Ok(pairs)
}

fn max_slope(pairs: &[(usize, usize, f64)], values: &[f64]) -> (f64, (usize, usize)) {
    let mut best = (0.0, (pairs[0].0, pairs[0].1));
    for &(i, j, dist) in pairs {
        let slope = (values[i] - values[j]).abs() / dist;
        if slope > best.0 {
            best = (slope, (i, j));
        }
    }
    best
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        0.0
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn sample_sd(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use pamdp_core::ThetaRange;

    fn curve_of(range: &ThetaRange, delta: f64, f: impl Fn(&[f64]) -> f64) -> SampledCurve {
        SampledCurve::exact(range, delta, f).unwrap()
    }

    #[test]
    fn a_plane_has_its_gradient_norm_as_k() {
        // f = 3x + 4y has gradient norm 5; the diagonal (1, 1) direction sees (3+4)/√2 ≈ 4.95,
        // the axes 3 and 4, so the sampled maximum lies in [4.9, 5].
        let range = ThetaRange::new(vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
        let c = curve_of(&range, 0.1, |t| 3.0 * t[0] + 4.0 * t[1]);
        let k = estimate_lipschitz(&c, 1, 0, 0).unwrap();
        assert!((k.k - 7.0 / 2f64.sqrt()).abs() < 1e-9, "{k:?}");
        // 10 × 10 grid: horizontal 90 + vertical 90 + two diagonals 81 each.
        assert_eq!(k.pairs, 90 + 90 + 81 + 81);
    }

    #[test]
    fn a_cone_is_k_lipschitz_and_k_is_found_exactly() {
        let range = ThetaRange::interval(-1.0, 1.0).unwrap();
        let c = curve_of(&range, 0.05, |t| 1.0 - 2.5 * t[0].abs());
        let k = estimate_lipschitz(&c, 2, 0, 0).unwrap();
        assert!((k.k - 2.5).abs() < 1e-9);
    }

    #[test]
    fn coarse_grids_and_zero_spans_are_refused() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let c = curve_of(&range, 0.5, |t| t[0]);
        assert!(matches!(
            estimate_lipschitz(&c, 2, 0, 0),
            Err(Error::GridTooCoarse { span: 2, .. })
        ));
        assert!(matches!(
            estimate_lipschitz(&c, 0, 0, 0),
            Err(Error::InvalidParameter { .. })
        ));
    }

    #[test]
    fn noise_gives_a_positive_bootstrap_error_and_floor() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let grid = range.grid(0.1).unwrap();
        let values: Vec<f64> = grid.points().map(|t| t[0]).collect();
        let c = SampledCurve::new(&range, 0.1, values, vec![0.01; 10]).unwrap();
        let k = estimate_lipschitz(&c, 1, 100, 3).unwrap();
        assert!((k.k - 1.0).abs() < 1e-9);
        // Each slope's error is √2·0.01/0.1.
        assert!((k.noise_floor - 2f64.sqrt() * 0.1).abs() < 1e-12);
        assert!(k.std_error > 0.0 && k.std_error < 0.3, "{k:?}");
        assert_eq!(k, estimate_lipschitz(&c, 1, 100, 3).unwrap());
    }
}
