//! θ ranges: maximal boxes of the grid where a sampled curve stays at or above a level, each
//! reported with its probability so a symbolic operator can carry it.
//!
//! Theorem 2 needs only the best θ per pair of skills, but a plan hands the robot a θ *range*
//! (Definition 1; the paper's plans draw θ uniformly from ranges such as `UnlockCabinet(66–72)`).
//! [`tolerance_ranges`] returns the ranges whose Inter stays within a tolerance of m̃;
//! [`ranges_above`] those above any level (the gradient-boosted classifier thresholds its
//! predicted probability this way).

use pamdp_core::{Probability, ThetaRange};
use serde::{Deserialize, Serialize};

use crate::curve::Strides;
use crate::{Error, Result, SampledCurve, SearchResult};

/// A θ range with the curve's statistics over the grid points inside it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScoredRange {
    /// The range: a union of grid cells (cell edges, clipped to the sampled range).
    pub range: ThetaRange,
    /// The mean of the curve over the range's grid points. For an intersection, the
    /// probability that the next skill can run when θ is drawn uniformly from the range.
    pub mean: f64,
    /// The standard error of `mean` (`√Σσ_i² / n`, the grid points' estimates taken as
    /// independent; with common random numbers they are correlated and this understates it).
    pub std_error: f64,
    /// The smallest value on the range's grid points.
    pub min: f64,
    /// The largest value on the range's grid points.
    pub max: f64,
    /// The grid point of the largest value.
    pub best_theta: Vec<f64>,
    /// The number of grid points in the range.
    pub points: usize,
}

impl ScoredRange {
    /// `mean` as a [`Probability`], for an operator's outcome.
    ///
    /// # Errors
    /// [`Error::Core`] when the curve is not a probability (mean outside [0, 1]).
    pub fn probability(&self) -> Result<Probability> {
        Ok(Probability::new(self.mean)?)
    }
}

impl SearchResult {
    /// The θ ranges whose estimates stay within `tolerance` of m̃ (see [`tolerance_ranges`]).
    ///
    /// # Errors
    /// As [`tolerance_ranges`].
    pub fn ranges(&self, tolerance: f64) -> Result<Vec<ScoredRange>> {
        tolerance_ranges(&self.curve, tolerance)
    }
}

/// The maximal θ ranges on which the curve stays within `tolerance` of its maximum m̃: the
/// ranges of [`ranges_above`] at level `m̃ − tolerance`. The first range holds m̃ unless another
/// has a higher mean.
///
/// # Errors
/// [`Error::InvalidParameter`] unless `tolerance` is finite and ≥ 0.
///
/// ```
/// use intersect::{tolerance_ranges, SampledCurve};
/// use pamdp_core::ThetaRange;
///
/// // Two plateaus, at 0.9 on [0.2, 0.4) and 0.85 on [0.6, 0.7), 0.1 elsewhere.
/// let f = |t: f64| if (0.2..0.4).contains(&t) { 0.9 } else if (0.6..0.7).contains(&t) { 0.85 } else { 0.1 };
/// let range = ThetaRange::interval(0.0, 1.0)?;
/// let curve = SampledCurve::exact(&range, 0.1, |t| f(t[0]))?;
///
/// let ranges = tolerance_ranges(&curve, 0.1)?;
/// assert_eq!(ranges.len(), 2);
/// assert!((ranges[0].range.lower()[0] - 0.2).abs() < 1e-12 && (ranges[0].range.upper()[0] - 0.4).abs() < 1e-12);
/// assert!((ranges[0].mean - 0.9).abs() < 1e-12);
/// assert!((ranges[1].range.lower()[0] - 0.6).abs() < 1e-12 && (ranges[1].mean - 0.85).abs() < 1e-12);
/// // A tighter tolerance keeps only the best plateau.
/// assert_eq!(tolerance_ranges(&curve, 0.01)?.len(), 1);
/// # Ok::<(), intersect::Error>(())
/// ```
pub fn tolerance_ranges(curve: &SampledCurve, tolerance: f64) -> Result<Vec<ScoredRange>> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(Error::invalid_parameter(
            "tolerance",
            tolerance,
            "must be finite and non-negative",
        ));
    }
    let m_tilde = curve.values()[curve.argmax()];
    ranges_above(curve, m_tilde - tolerance)
}

/// The maximal θ ranges on which the curve stays at or above `level`, best mean first.
///
/// The grid points at or above `level` fall into connected components (grid neighbours along an
/// axis). Each component gives one range, grown from its best point one slab of cells at a time
/// while every grid point of the slab is in the component, until no face can move: in one
/// dimension this is the component's interval exactly; in more, a box inside the component that
/// no face can be pushed out of.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-finite `level`.
pub fn ranges_above(curve: &SampledCurve, level: f64) -> Result<Vec<ScoredRange>> {
    if !level.is_finite() {
        return Err(Error::invalid_parameter("level", level, "must be finite"));
    }
    let strides = Strides::new(curve.grid().counts());
    let values = curve.values();
    let component = components(&strides, values, level);
    let count = component.iter().flatten().max().map_or(0, |c| c + 1);
    let mut seeds = vec![None::<usize>; count];
    for (i, c) in component.iter().enumerate() {
        if let Some(c) = *c {
            match seeds[c] {
                Some(s) if values[s] >= values[i] => {}
                _ => seeds[c] = Some(i),
            }
        }
    }
    let mut ranges: Vec<ScoredRange> = seeds
        .into_iter()
        .flatten()
        .map(|seed| {
            let (lo, hi) = grow_box(&strides, &component, seed);
            score(curve, &strides, &lo, &hi, seed)
        })
        .collect::<Result<_>>()?;
    ranges.sort_by(|a, b| b.mean.total_cmp(&a.mean));
    Ok(ranges)
}

/// Connected components (axis neighbours) of the points at or above `level`, numbered in grid
/// order of their first point.
fn components(strides: &Strides, values: &[f64], level: f64) -> Vec<Option<usize>> {
    let mut label = vec![None; values.len()];
    let mut next = 0;
    for start in 0..values.len() {
        if values[start] < level || label[start].is_some() {
            continue;
        }
        label[start] = Some(next);
        let mut stack = vec![start];
        while let Some(i) = stack.pop() {
            let k = strides.multi(i);
            for d in 0..k.len() {
                for step in [-1i64, 1] {
                    let t = k[d] as i64 + step;
                    if t < 0 || t >= strides.counts[d] as i64 {
                        continue;
                    }
                    let mut kj = k.clone();
                    kj[d] = t as usize;
                    let j = strides.flat(&kj);
                    if values[j] >= level && label[j].is_none() {
                        label[j] = Some(next);
                        stack.push(j);
                    }
                }
            }
        }
        next += 1;
    }
    label
}

/// Grows the box `[lo, hi]` (multi-indices, inclusive) from `seed` while whole slabs stay in the
/// seed's component.
fn grow_box(
    strides: &Strides,
    component: &[Option<usize>],
    seed: usize,
) -> (Vec<usize>, Vec<usize>) {
    let own = component[seed];
    let mut lo = strides.multi(seed);
    let mut hi = lo.clone();
    let mut grew = true;
    while grew {
        grew = false;
        for d in 0..lo.len() {
            for up in [false, true] {
                let target = if up {
                    if hi[d] + 1 >= strides.counts[d] {
                        continue;
                    }
                    hi[d] + 1
                } else {
                    if lo[d] == 0 {
                        continue;
                    }
                    lo[d] - 1
                };
                let (mut slab_lo, mut slab_hi) = (lo.clone(), hi.clone());
                slab_lo[d] = target;
                slab_hi[d] = target;
                if box_indices(strides, &slab_lo, &slab_hi).all(|j| component[j] == own) {
                    if up {
                        hi[d] = target;
                    } else {
                        lo[d] = target;
                    }
                    grew = true;
                }
            }
        }
    }
    (lo, hi)
}

/// The flat indices of the grid points in the box `[lo, hi]` (inclusive), in grid order.
fn box_indices<'a>(
    strides: &'a Strides,
    lo: &'a [usize],
    hi: &'a [usize],
) -> impl Iterator<Item = usize> + 'a {
    let total: usize = lo.iter().zip(hi).map(|(l, h)| h - l + 1).product();
    (0..total).map(move |mut n| {
        let mut k = vec![0; lo.len()];
        for d in (0..lo.len()).rev() {
            let w = hi[d] - lo[d] + 1;
            k[d] = lo[d] + n % w;
            n /= w;
        }
        strides.flat(&k)
    })
}

fn score(
    curve: &SampledCurve,
    strides: &Strides,
    lo: &[usize],
    hi: &[usize],
    seed: usize,
) -> Result<ScoredRange> {
    let full = curve.range();
    let h = curve.grid().spacing();
    let lower: Vec<f64> = (0..lo.len())
        .map(|d| full.lower()[d] + lo[d] as f64 * h[d])
        .collect();
    let upper: Vec<f64> = (0..hi.len())
        .map(|d| {
            if hi[d] + 1 == strides.counts[d] {
                full.upper()[d]
            } else {
                (full.lower()[d] + (hi[d] + 1) as f64 * h[d]).min(full.upper()[d])
            }
        })
        .collect();
    let (values, sigma) = (curve.values(), curve.std_errors());
    let (mut sum, mut var, mut min, mut max, mut n) =
        (0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY, 0);
    for j in box_indices(strides, lo, hi) {
        sum += values[j];
        var += sigma[j] * sigma[j];
        min = min.min(values[j]);
        max = max.max(values[j]);
        n += 1;
    }
    Ok(ScoredRange {
        range: ThetaRange::new(lower, upper)?,
        mean: sum / n as f64,
        std_error: var.sqrt() / n as f64,
        min,
        max,
        best_theta: curve.grid().point(seed),
        points: n,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    fn curve_of(range: &ThetaRange, delta: f64, f: impl Fn(&[f64]) -> f64) -> SampledCurve {
        SampledCurve::exact(range, delta, f).unwrap()
    }

    #[test]
    fn an_l_shaped_region_gives_a_box_inside_it() {
        // On [0,1]² with Δ = 0.1: high on x < 0.5 ∧ y < 0.3 (a 5 × 3 block) and on
        // x < 0.2 ∧ y < 0.8 (a 2 × 8 strip), the peak in the block's corner at (0.05, 0.05).
        let range = ThetaRange::new(vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
        let c = curve_of(&range, 0.1, |t| {
            let inside = (t[0] < 0.5 && t[1] < 0.3) || (t[0] < 0.2 && t[1] < 0.8);
            if !inside {
                0.0
            } else if t[0] < 0.1 && t[1] < 0.1 {
                1.0
            } else {
                0.95
            }
        });
        let r = tolerance_ranges(&c, 0.1).unwrap();
        assert_eq!(r.len(), 1);
        let b = &r[0];
        // Every grid point of the box is within tolerance, and no face can move out.
        assert!(b.min >= 0.9);
        assert_eq!(b.best_theta, vec![0.05, 0.05]);
        let area =
            (b.range.upper()[0] - b.range.lower()[0]) * (b.range.upper()[1] - b.range.lower()[1]);
        assert_eq!(b.points, (area / 0.01).round() as usize);
        // Growth alternates faces, so the box is one of the two maximal ones: 5×3 or 2×8.
        assert!(b.points == 15 || b.points == 16, "{b:?}");
        assert_eq!(b.range.lower(), &[0.0, 0.0]);
    }

    #[test]
    fn levels_above_the_maximum_give_no_range_and_bad_arguments_are_refused() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let c = curve_of(&range, 0.1, |t| t[0]);
        assert!(ranges_above(&c, 2.0).unwrap().is_empty());
        let all = ranges_above(&c, -1.0).unwrap();
        assert_eq!(all.len(), 1);
        assert_eq!(all[0].range, range);
        assert_eq!(all[0].points, 10);
        assert!((all[0].mean - 0.5).abs() < 1e-12);
        assert!(matches!(
            ranges_above(&c, f64::NAN),
            Err(Error::InvalidParameter { .. })
        ));
        for tol in [-0.1, f64::INFINITY] {
            assert!(matches!(
                tolerance_ranges(&c, tol),
                Err(Error::InvalidParameter { name, .. }) if name == "tolerance"
            ));
        }
    }

    #[test]
    fn a_mean_outside_zero_one_is_no_probability() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let c = curve_of(&range, 0.5, |_| 3.0);
        let r = ranges_above(&c, 0.0).unwrap();
        assert!(matches!(r[0].probability(), Err(Error::Core(_))));
        let c = curve_of(&range, 0.5, |_| 0.25);
        assert_eq!(
            ranges_above(&c, 0.0).unwrap()[0]
                .probability()
                .unwrap()
                .get(),
            0.25
        );
    }
}
