//! Inter over a d-dimensional Θ from a skill's own tries, and the box of Θ where it is high:
//! Definitions 3–4 of the paper on data, with Lemma 1's grid.
//!
//! A skill o_i was tried at θ_k and left the world in s′_k; `a_k` is what matters next at s′_k:
//! the next skill's precondition `Pre(o_j, s′_k)`, or 1 where a goal holds. The image of o_i at
//! θ (Definition 2) is estimated as a θ-conditional kernel density over the tries, each try
//! weighted by a Gaussian kernel in θ (`w_k(θ) ∝ exp(−‖θ − θ_k‖² / 2h²)`, θ in units of the
//! range's width per dimension), the θ half of `density::ConditionalKde`. Its intersection with
//! the next precondition (Definition 3, Eq. 1) is then the Nadaraya–Watson mean
//!
//! `Inter(θ) = Σ_k w_k(θ) a_k / Σ_k w_k(θ)`,
//!
//! the Monte-Carlo estimate over the image's own samples ([`KernelInter`]). Unlike a
//! k-nearest mean it is smooth in θ, with a Lipschitz constant K of order `1/h`, so that
//! Lemma 1's bound `√d·K·Δ/2` on the grid maximum shrinks with Δ, as the paper means it to.
//!
//! [`high_box`] samples Inter on a cell-centred grid. A pilot grid at spacing `h/2` gives K̂,
//! and Lemma 1 inverted gives the spacing `Δ = 2ε/(√d·K̂)` that bounds the error of the grid
//! maximum m̃ by ε ([`RegionParams::epsilon`]); the grid is resampled at that Δ when it is finer
//! (at most [`RegionParams::max_grid_points`] points, otherwise the bound reported is the one
//! the grid reaches). The argmax over the grid is Definition 4's θ for this pair; the box is
//! grown from it, one grid step at a time on every face, over grid points whose Inter stays
//! within the tolerance (`max(min_tolerance, bound)`) of m̃. The box thus lies inside the
//! region where Inter is high, its reliable core, rather than around every try that happened
//! to succeed; its ends are grid points, where Inter was evaluated.

use ndarray::ArrayView2;
use pamdp_core::ThetaRange;
use serde::{Deserialize, Serialize};

use crate::curve::Strides;
use crate::{Error, Result};

/// Settings of [`high_box`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionParams {
    /// Lemma 1's target: the grid maximum m̃ lies within ε of the curve's maximum, so a plan
    /// of n steps lies within n·ε of the best θs on the curves (Theorem 3). Default 0.01.
    pub epsilon: f64,
    /// The kernel's width h is set so that a ball of radius h holds this many tries on
    /// average (default 10): `h = ½ (k/n)^{1/d}` in units of the range's width.
    pub neighbours: usize,
    /// The most grid points sampled (default 65,536): in two dimensions 256 per side, in
    /// three 40.
    pub max_grid_points: usize,
    /// The box keeps grid points within this of m̃ (or within the Lemma 1 bound, when that is
    /// larger). Default 0.1.
    pub min_tolerance: f64,
}

impl Default for RegionParams {
    fn default() -> Self {
        Self {
            epsilon: 0.01,
            neighbours: 10,
            max_grid_points: 65_536,
            min_tolerance: 0.1,
        }
    }
}

impl RegionParams {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an ε or tolerance outside (0, 1], no neighbours, or a
    /// grid of fewer than 2 points.
    pub fn check(&self) -> Result<()> {
        for (name, v) in [
            ("epsilon", self.epsilon),
            ("min_tolerance", self.min_tolerance),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(Error::invalid_parameter(name, v, "must lie in (0, 1]"));
            }
        }
        if self.neighbours == 0 {
            return Err(Error::invalid_parameter(
                "neighbours",
                0,
                "must be at least 1",
            ));
        }
        if self.max_grid_points < 2 {
            return Err(Error::invalid_parameter(
                "max_grid_points",
                self.max_grid_points,
                "must be at least 2",
            ));
        }
        Ok(())
    }
}

/// Inter(θ) as the Nadaraya–Watson mean of the tries' values under a Gaussian kernel in θ
/// (module docs).
#[derive(Clone, Debug)]
pub struct KernelInter {
    /// The tries' θ in units of the range (0 at its lower end, 1 at its upper), row-major.
    unit: Vec<f64>,
    values: Vec<f64>,
    dim: usize,
    lower: Vec<f64>,
    width: Vec<f64>,
    h: f64,
    /// Tries sorted by their first unit coordinate, for the kernel's cut-off at 4h.
    order: Vec<usize>,
}

impl KernelInter {
    /// The estimator over tries at `theta` (one row each) with values `values` in [0, 1],
    /// θ read in units of `range`, with the kernel width of `neighbours` tries.
    ///
    /// # Errors
    /// [`Error::Empty`] for no tries or a range of no dimension; [`Error::DimensionMismatch`]
    /// when `theta`, `values` and `range` disagree; [`Error::NonFinite`] for a non-finite θ;
    /// [`Error::NotAProbability`] for a value outside [0, 1].
    pub fn new(
        theta: ArrayView2<'_, f64>,
        values: &[f64],
        range: &ThetaRange,
        neighbours: usize,
    ) -> Result<Self> {
        let (n, dim) = theta.dim();
        if n == 0 {
            return Err(Error::Empty("tries".into()));
        }
        if dim == 0 || range.dim() == 0 {
            return Err(Error::Empty("θ dimensions".into()));
        }
        if range.dim() != dim {
            return Err(Error::DimensionMismatch {
                what: "θ range".into(),
                expected: dim,
                got: range.dim(),
            });
        }
        if values.len() != n {
            return Err(Error::DimensionMismatch {
                what: "values".into(),
                expected: n,
                got: values.len(),
            });
        }
        if let Some(&v) = values.iter().find(|v| !(0.0..=1.0).contains(*v)) {
            return Err(Error::NotAProbability {
                what: "a try's value".into(),
                value: v,
            });
        }
        let lower = range.lower().to_vec();
        let width: Vec<f64> = range
            .lower()
            .iter()
            .zip(range.upper())
            .map(|(l, u)| if u > l { u - l } else { 1.0 })
            .collect();
        let mut unit = Vec::with_capacity(n * dim);
        for (r, row) in theta.outer_iter().enumerate() {
            for (k, &t) in row.iter().enumerate() {
                if !t.is_finite() {
                    return Err(Error::NonFinite {
                        what: format!("θ of try {r}, dimension {k}"),
                        value: t,
                    });
                }
                unit.push((t - lower[k]) / width[k]);
            }
        }
        let h = 0.5 * (neighbours.max(1) as f64 / n as f64).powf(1.0 / dim as f64);
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| unit[a * dim].total_cmp(&unit[b * dim]).then(a.cmp(&b)));
        Ok(Self {
            unit,
            values: values.to_vec(),
            dim,
            lower,
            width,
            h,
            order,
        })
    }

    /// The kernel's width h, in units of the range's width.
    pub fn bandwidth(&self) -> f64 {
        self.h
    }

    /// The number of tries.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether there are no tries (never: [`KernelInter::new`] refuses none).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// θ in units of the range.
    fn to_unit(&self, theta: &[f64]) -> Vec<f64> {
        theta
            .iter()
            .zip(&self.lower)
            .zip(&self.width)
            .map(|((t, l), w)| (t - l) / w)
            .collect()
    }

    /// Inter at `theta` (in the range's own units). Where no try lies within 4h, the nearest
    /// try's value.
    pub fn at(&self, theta: &[f64]) -> f64 {
        self.at_unit(&self.to_unit(theta))
    }

    fn at_unit(&self, u: &[f64]) -> f64 {
        let d = self.dim;
        let cut = 4.0 * self.h;
        let two_h2 = 2.0 * self.h * self.h;
        let start = self
            .order
            .partition_point(|&i| self.unit[i * d] < u[0] - cut);
        let (mut sw, mut swa) = (0.0, 0.0);
        for &i in &self.order[start..] {
            let x = &self.unit[i * d..(i + 1) * d];
            if x[0] > u[0] + cut {
                break;
            }
            let r2: f64 = x.iter().zip(u).map(|(a, b)| (a - b).powi(2)).sum();
            if r2 <= cut * cut {
                let w = (-r2 / two_h2).exp();
                sw += w;
                swa += w * self.values[i];
            }
        }
        if sw > 1e-300 {
            return swa / sw;
        }
        // No try near: the nearest one (ties to the lowest index).
        let mut best = (f64::INFINITY, 0usize);
        for i in 0..self.values.len() {
            let x = &self.unit[i * d..(i + 1) * d];
            let r2: f64 = x.iter().zip(u).map(|(a, b)| (a - b).powi(2)).sum();
            if r2 < best.0 {
                best = (r2, i);
            }
        }
        self.values[best.1]
    }
}

/// The box of Θ where Inter is high, found by [`high_box`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HighBox {
    /// The box, in the range's units; its ends are grid points.
    pub theta_box: ThetaRange,
    /// Definition 4's θ: the grid point where Inter is largest.
    pub argmax: Vec<f64>,
    /// m̃, Inter at the argmax.
    pub m_tilde: f64,
    /// The mean value of the tries inside the box.
    pub inside: f64,
    /// The mean value of the tries outside it (0 when none lies outside).
    pub outside: f64,
    /// The tries inside the box.
    pub tries_inside: usize,
    /// The tries outside it.
    pub tries_outside: usize,
    /// K̂, the largest slope of the sampled curve, per unit of the range's width.
    pub lipschitz: f64,
    /// Δ, the grid's spacing, in units of the range's width.
    pub delta: f64,
    /// Lemma 1's bound `√d·K̂·Δ/2` on m̃.
    pub bound: f64,
    /// The tolerance below m̃ the box kept to.
    pub tolerance: f64,
    /// Grid points sampled (pilot and final).
    pub grid_points: usize,
}

/// The box of `range` around Definition 4's argmax where Inter (a [`KernelInter`] over the
/// tries at `theta` with `values`) stays within the tolerance of its maximum, on Lemma 1's grid
/// for [`RegionParams::epsilon`] (module docs). `None` when the box would hold no try.
///
/// # Errors
/// Bad `params`; [`KernelInter::new`]'s errors.
///
/// ```
/// use intersect::region::{high_box, RegionParams};
/// use ndarray::Array2;
/// use pamdp_core::ThetaRange;
///
/// // 2,000 tries spread evenly over [0, 1]²; the next skill can run after those with θ in
/// // [0.3, 0.5] × [0.6, 0.9].
/// let n = 2_000;
/// let theta = Array2::from_shape_fn((n, 2), |(i, k)| {
///     let g = if k == 0 { 0.754_877_666 } else { 0.569_840_291 };
///     (i as f64 * g + 0.5).fract()
/// });
/// let hit = |t: &[f64]| (0.3..=0.5).contains(&t[0]) && (0.6..=0.9).contains(&t[1]);
/// let values: Vec<f64> = theta.outer_iter().map(|t| f64::from(u8::from(hit(&t.to_vec())))).collect();
/// let range = ThetaRange::new(vec![0.0, 0.0], vec![1.0, 1.0])?;
/// let found = high_box(theta.view(), &values, &range, &RegionParams::default())?.unwrap();
/// let (lo, hi) = (found.theta_box.lower(), found.theta_box.upper());
/// // Inside the window, and half of it or more: the kernel blurs its edges over a few h.
/// assert!(lo[0] >= 0.3 && hi[0] <= 0.5 && lo[1] >= 0.6 && hi[1] <= 0.9, "{}", found.theta_box);
/// assert!(hi[0] - lo[0] > 0.1 && hi[1] - lo[1] > 0.1, "{}", found.theta_box);
/// assert!(found.inside == 1.0 && found.outside < 0.05);
/// // Lemma 1 wants Δ ≈ 0.0013 for ε = 0.01 here; 256 points per side (the default budget of
/// // 65,536) give Δ = 1/256, and the bound says what that reaches.
/// assert!((found.delta - 1.0 / 256.0).abs() < 1e-12);
/// assert!(found.bound > 0.01 && found.bound < 0.05, "{}", found.bound);
/// # Ok::<(), intersect::Error>(())
/// ```
pub fn high_box(
    theta: ArrayView2<'_, f64>,
    values: &[f64],
    range: &ThetaRange,
    params: &RegionParams,
) -> Result<Option<HighBox>> {
    params.check()?;
    let inter = KernelInter::new(theta, values, range, params.neighbours)?;
    let (grid, lipschitz, grid_points) = lemma1_sample(&inter, params);
    let bound = (inter.dim as f64).sqrt() * lipschitz * grid.delta / 2.0;
    let tolerance = params.min_tolerance.max(bound);
    let best = grid.argmax();
    let m_tilde = grid.values[best];
    let (lo, hi) = grid.grow(best, m_tilde - tolerance);
    let to_theta = |k: &[usize]| -> Vec<f64> {
        k.iter()
            .enumerate()
            .map(|(dim, &i)| inter.lower[dim] + grid.coordinate(i) * inter.width[dim])
            .collect()
    };
    let theta_box = ThetaRange::new(to_theta(&lo), to_theta(&hi))?;
    let argmax = to_theta(&grid.strides.multi(best));
    let means = BoxMeans::of(theta.outer_iter(), values, &theta_box);
    if means.tries_inside == 0 {
        return Ok(None);
    }
    Ok(Some(HighBox {
        theta_box,
        argmax,
        m_tilde,
        inside: means.inside,
        outside: means.outside,
        tries_inside: means.tries_inside,
        tries_outside: means.tries_outside,
        lipschitz,
        delta: grid.delta,
        bound,
        tolerance,
        grid_points,
    }))
}

/// The mean value of the tries inside a θ box and of those outside it (0 for a side with no
/// try), with their counts: how [`high_box`] reports its box, and how the intersection cuts
/// judge a box on tries it was not found on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BoxMeans {
    pub(crate) inside: f64,
    pub(crate) outside: f64,
    pub(crate) tries_inside: usize,
    pub(crate) tries_outside: usize,
}

impl BoxMeans {
    /// The means over the tries at `theta` (one row each) with `values`, split by `theta_box`.
    pub(crate) fn of<'a>(
        theta: impl IntoIterator<Item = ndarray::ArrayView1<'a, f64>>,
        values: &[f64],
        theta_box: &ThetaRange,
    ) -> Self {
        let (mut sum_in, mut n_in, mut sum_out, mut n_out) = (0.0, 0usize, 0.0, 0usize);
        for (row, &v) in theta.into_iter().zip(values) {
            if theta_box.contains(&row.to_vec()) {
                (sum_in, n_in) = (sum_in + v, n_in + 1);
            } else {
                (sum_out, n_out) = (sum_out + v, n_out + 1);
            }
        }
        let mean = |s: f64, n: usize| if n == 0 { 0.0 } else { s / n as f64 };
        Self {
            inside: mean(sum_in, n_in),
            outside: mean(sum_out, n_out),
            tries_inside: n_in,
            tries_outside: n_out,
        }
    }
}

/// Inter on Lemma 1's grid for [`RegionParams::epsilon`]: a pilot at half the kernel's width
/// (no finer than the grid budget allows) gives K̂, then Lemma 1 inverted, with a tenth to
/// spare, gives the spacing `Δ = 2ε/(√d·K̂)`, resampled twice at most (a finer grid can see a
/// steeper slope). The grid, K̂ (per unit of the range's width) and the points sampled.
fn lemma1_sample(inter: &KernelInter, params: &RegionParams) -> (UnitGrid, f64, usize) {
    let d = inter.dim;
    let sqrt_d = (d as f64).sqrt();
    let finest = finest_spacing(d, params.max_grid_points);
    let mut grid = UnitGrid::sample(inter, (0.5 * inter.h).max(finest));
    let mut grid_points = grid.values.len();
    let mut lipschitz = grid.max_slope();
    for _ in 0..2 {
        if lipschitz <= 0.0 {
            break;
        }
        let wanted = (0.9 * 2.0 * params.epsilon / (sqrt_d * lipschitz)).max(finest);
        if wanted >= grid.delta {
            break;
        }
        grid = UnitGrid::sample(inter, wanted);
        grid_points += grid.values.len();
        lipschitz = lipschitz.max(grid.max_slope());
    }
    (grid, lipschitz, grid_points)
}

/// Lemma 1's grid for a curve: K̂ of the kernel estimate of Inter and the spacing Δ that
/// bounds its grid maximum's error by ε ([`lemma1_grid`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Lemma1Grid {
    /// K̂, the largest slope of the sampled kernel curve, per unit of the range's width.
    pub lipschitz: f64,
    /// Δ, the grid's spacing, in units of the range's width.
    pub delta: f64,
    /// Lemma 1's bound `√d·K̂·Δ/2`: at most ε unless the grid budget stopped short.
    pub bound: f64,
}

/// K̂ and Lemma 1's Δ for the curve whose values at the tries at `theta` are `values`:
/// the [`KernelInter`] over them sampled on the grid [`high_box`] samples
/// ([`RegionParams::epsilon`], [`RegionParams::max_grid_points`]). A search that maximizes
/// another estimate of the same curve (a booster's step function, whose slope is a jump over
/// Δ whatever Δ is, so that Lemma 1 would bound nothing) samples it at this Δ and reports
/// this K̂, so that its Theorem 3 bound is ε's.
///
/// # Errors
/// As [`KernelInter::new`], and [`Error::InvalidParameter`] for bad `params`.
///
/// # Example
///
/// ```
/// use intersect::{RegionParams, lemma1_grid};
/// use ndarray::Array2;
/// use pamdp_core::ThetaRange;
///
/// // A step at θ = 0.5 seen by 400 tries: the kernel smooths it over a few h.
/// let theta = Array2::from_shape_fn((400, 1), |(i, _)| (i as f64 + 0.5) / 400.0);
/// let values: Vec<f64> = theta.iter().map(|&t| f64::from(u8::from(t > 0.5))).collect();
/// let range = ThetaRange::interval(0.0, 1.0)?;
/// for eps in [0.05, 0.01] {
///     let grid = lemma1_grid(theta.view(), &values, &range, &RegionParams { epsilon: eps, ..RegionParams::default() })?;
///     assert!(grid.bound <= eps && grid.lipschitz > 1.0, "{grid:?}");
/// }
/// # Ok::<(), intersect::Error>(())
/// ```
pub fn lemma1_grid(
    theta: ArrayView2<'_, f64>,
    values: &[f64],
    range: &ThetaRange,
    params: &RegionParams,
) -> Result<Lemma1Grid> {
    params.check()?;
    let inter = KernelInter::new(theta, values, range, params.neighbours)?;
    let (grid, lipschitz, _) = lemma1_sample(&inter, params);
    Ok(Lemma1Grid {
        lipschitz,
        delta: grid.delta,
        bound: (inter.dim as f64).sqrt() * lipschitz * grid.delta / 2.0,
    })
}

/// The finest spacing of a unit-cube grid of at most `max_points` points in `d` dimensions.
fn finest_spacing(d: usize, max_points: usize) -> f64 {
    let per_side = ((max_points as f64).powf(1.0 / d as f64) + 1e-9)
        .floor()
        .max(1.0);
    1.0 / per_side
}

/// Inter sampled on the cell-centred grid of spacing at most `delta` over the unit cube.
#[derive(Clone, Debug)]
struct UnitGrid {
    strides: Strides,
    /// The actual spacing, 1 / points per side.
    delta: f64,
    per_side: usize,
    values: Vec<f64>,
}

impl UnitGrid {
    fn sample(inter: &KernelInter, delta: f64) -> Self {
        use rayon::prelude::*;
        let d = inter.dim;
        let per_side = ((1.0 / delta).ceil() as usize).max(1);
        let strides = Strides::new(&vec![per_side; d]);
        let total = per_side.pow(d as u32);
        let delta = 1.0 / per_side as f64;
        let values = (0..total)
            .into_par_iter()
            .map(|g| {
                let u: Vec<f64> = strides
                    .multi(g)
                    .iter()
                    .map(|&i| (i as f64 + 0.5) * delta)
                    .collect();
                inter.at_unit(&u)
            })
            .collect();
        Self {
            strides,
            delta,
            per_side,
            values,
        }
    }

    fn coordinate(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.delta
    }

    /// The largest slope between grid points one step apart along an axis.
    fn max_slope(&self) -> f64 {
        let d = self.strides.counts.len();
        let mut k: f64 = 0.0;
        for g in 0..self.values.len() {
            let m = self.strides.multi(g);
            for dim in 0..d {
                if m[dim] + 1 < self.per_side {
                    let mut n = m.clone();
                    n[dim] += 1;
                    let j = self.strides.flat(&n);
                    k = k.max((self.values[g] - self.values[j]).abs() / self.delta);
                }
            }
        }
        k
    }

    /// The first grid point with the largest value.
    fn argmax(&self) -> usize {
        let mut best = 0;
        for (i, &v) in self.values.iter().enumerate() {
            if v > self.values[best] {
                best = i;
            }
        }
        best
    }

    /// The box of grid indices grown from `seed`, a step on each face per round, while every
    /// grid point of the new slab is at least `floor`.
    fn grow(&self, seed: usize, floor: f64) -> (Vec<usize>, Vec<usize>) {
        let d = self.strides.counts.len();
        let mut lo = self.strides.multi(seed);
        let mut hi = lo.clone();
        loop {
            let mut grew = false;
            for dim in 0..d {
                for up in [false, true] {
                    let edge = if up {
                        if hi[dim] + 1 >= self.per_side {
                            continue;
                        }
                        hi[dim] + 1
                    } else {
                        if lo[dim] == 0 {
                            continue;
                        }
                        lo[dim] - 1
                    };
                    if self.slab_holds(&lo, &hi, dim, edge, floor) {
                        if up {
                            hi[dim] = edge;
                        } else {
                            lo[dim] = edge;
                        }
                        grew = true;
                    }
                }
            }
            if !grew {
                return (lo, hi);
            }
        }
    }

    /// Whether every grid point of the box `lo..=hi` with coordinate `dim` set to `edge` is at
    /// least `floor`.
    fn slab_holds(&self, lo: &[usize], hi: &[usize], dim: usize, edge: usize, floor: f64) -> bool {
        let d = lo.len();
        let mut k: Vec<usize> = lo.to_vec();
        k[dim] = edge;
        loop {
            if self.values[self.strides.flat(&k)] < floor {
                return false;
            }
            // The next multi-index of the slab, dimension `dim` held at `edge`.
            let mut carry = true;
            for a in (0..d).rev() {
                if a == dim {
                    continue;
                }
                if k[a] < hi[a] {
                    k[a] += 1;
                    carry = false;
                    break;
                }
                k[a] = lo[a];
            }
            if carry {
                return true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use ndarray::Array2;

    fn spread(n: usize, d: usize) -> Array2<f64> {
        let g = [0.754_877_666, 0.569_840_291, 0.438_289_33];
        Array2::from_shape_fn((n, d), |(i, k)| (i as f64 * g[k] + 0.5).fract())
    }

    #[test]
    fn the_kernel_mean_is_the_mean_of_equal_values_and_smooth_between() {
        let theta = spread(500, 1);
        let values: Vec<f64> = theta
            .column(0)
            .iter()
            .map(|&t| f64::from(u8::from(t > 0.5)))
            .collect();
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let inter = KernelInter::new(theta.view(), &values, &range, 10).unwrap();
        assert!(inter.at(&[0.1]) < 1e-6 && inter.at(&[0.9]) > 1.0 - 1e-6);
        let mid = inter.at(&[0.5]);
        assert!((mid - 0.5).abs() < 0.1, "{mid}");
        // h = ½·(10/500) = 0.01: the step is smoothed over a few h, no steeper than 1/(h√(2π)).
        assert!((inter.bandwidth() - 0.01).abs() < 1e-12);
        let slope = (inter.at(&[0.505]) - inter.at(&[0.495])) / 0.01;
        assert!(slope > 10.0 && slope < 1.0 / (0.01 * (2.0 * std::f64::consts::PI).sqrt()) + 5.0);
    }

    #[test]
    fn the_bound_meets_epsilon_and_shrinks_with_it() {
        let theta = spread(3000, 1);
        let values: Vec<f64> = theta
            .column(0)
            .iter()
            .map(|&t| f64::from(u8::from((0.4..0.6).contains(&t))))
            .collect();
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let mut last = f64::INFINITY;
        for eps in [0.05, 0.01, 0.002] {
            let p = RegionParams {
                epsilon: eps,
                ..RegionParams::default()
            };
            let b = high_box(theta.view(), &values, &range, &p)
                .unwrap()
                .unwrap();
            assert!(b.bound <= eps + 1e-12, "ε {eps}: {}", b.bound);
            assert!(b.bound < last);
            last = b.bound;
            let (lo, hi) = (b.theta_box.lower()[0], b.theta_box.upper()[0]);
            assert!(lo >= 0.4 && hi <= 0.6 && hi - lo > 0.15, "[{lo}, {hi}]");
        }
    }

    #[test]
    fn a_3d_window_is_found_inside() {
        let theta = spread(6000, 3);
        let win = [(0.2, 0.5), (0.5, 0.8), (0.1, 0.6)];
        let values: Vec<f64> = theta
            .outer_iter()
            .map(|t| {
                f64::from(u8::from(
                    t.iter().zip(&win).all(|(&x, &(a, b))| a <= x && x <= b),
                ))
            })
            .collect();
        let range = ThetaRange::new(vec![0.0; 3], vec![1.0; 3]).unwrap();
        let b = high_box(theta.view(), &values, &range, &RegionParams::default())
            .unwrap()
            .unwrap();
        for (k, &(a, z)) in win.iter().enumerate() {
            let (lo, hi) = (b.theta_box.lower()[k], b.theta_box.upper()[k]);
            assert!(lo >= a - 1e-9 && hi <= z + 1e-9, "{}", b.theta_box);
            assert!(hi - lo > 0.3 * (z - a), "{}", b.theta_box);
        }
        assert!(b.grid_points <= 2 * RegionParams::default().max_grid_points);
        assert!(b.inside > 0.95 && b.outside < 0.05);
    }

    #[test]
    fn bad_input_is_named() {
        let theta = spread(10, 2);
        let range = ThetaRange::new(vec![0.0; 2], vec![1.0; 2]).unwrap();
        assert!(matches!(
            high_box(theta.view(), &[0.5; 9], &range, &RegionParams::default()),
            Err(Error::DimensionMismatch { .. })
        ));
        assert!(matches!(
            high_box(theta.view(), &[2.0; 10], &range, &RegionParams::default()),
            Err(Error::NotAProbability { .. })
        ));
        let bad = RegionParams {
            epsilon: 0.0,
            ..RegionParams::default()
        };
        assert!(matches!(
            high_box(theta.view(), &[0.5; 10], &range, &bad),
            Err(Error::InvalidParameter { ref name, .. }) if name == "epsilon"
        ));
        let one_d = ThetaRange::interval(0.0, 1.0).unwrap();
        assert!(matches!(
            KernelInter::new(theta.view(), &[0.5; 10], &one_d, 10),
            Err(Error::DimensionMismatch { .. })
        ));
    }
}
