//! A curve of θ sampled on a grid: values, standard errors and sample counts per grid point.

use ndarray::Array2;
use pamdp_core::{Grid, ThetaRange};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{Error, Estimate, Result, ThetaObjective};

/// A curve sampled at the points of a cell-centred [`Grid`] (index order of [`Grid::point`]:
/// the last θ dimension varies fastest).
///
/// Deserializing checks that the parts agree (one value, standard error, sample count and point
/// row per grid point, finite values), so a curve read from a file cannot make later calls fail.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawCurve")]
pub struct SampledCurve {
    range: ThetaRange,
    grid: Grid,
    points: Array2<f64>,
    values: Vec<f64>,
    std_errors: Vec<f64>,
    samples: Vec<usize>,
}

impl SampledCurve {
    /// A curve from values (and standard errors, 0 for exact values) at the points of the grid
    /// of spacing `delta` over `range`.
    ///
    /// # Errors
    /// [`Error::Core`] for a bad `delta`; [`Error::DimensionMismatch`] when `values` or
    /// `std_errors` do not have one entry per grid point; [`Error::NonFinite`] for a non-finite
    /// value or a standard error that is negative or non-finite.
    pub fn new(
        range: &ThetaRange,
        delta: f64,
        values: Vec<f64>,
        std_errors: Vec<f64>,
    ) -> Result<Self> {
        let grid = range.grid(delta)?;
        let estimates = values
            .iter()
            .zip(&std_errors)
            .map(|(&value, &std_error)| Estimate {
                value,
                std_error,
                samples: 0,
                effective_samples: 0.0,
            })
            .collect::<Vec<_>>();
        for (what, len) in [
            ("curve values", values.len()),
            ("standard errors", std_errors.len()),
        ] {
            if len != grid.len() {
                return Err(Error::DimensionMismatch {
                    what: what.into(),
                    expected: grid.len(),
                    got: len,
                });
            }
        }
        Self::from_estimates(range.clone(), grid, estimates)
    }

    /// A curve of exact values: `f` at every point of the grid of spacing `delta` over `range`,
    /// with standard errors 0 (a closed-form function, or one computed elsewhere).
    ///
    /// # Errors
    /// As [`SampledCurve::new`]: a bad `delta`, a non-finite value of `f`.
    pub fn exact(range: &ThetaRange, delta: f64, f: impl Fn(&[f64]) -> f64) -> Result<Self> {
        let grid = range.grid(delta)?;
        let values = grid.points().map(|t| f(&t)).collect();
        Self::new(range, delta, values, vec![0.0; grid.len()])
    }

    /// Evaluates `objective` at every grid point of spacing `delta` over `range`, in parallel.
    ///
    /// Grid point `i` draws from a generator seeded with `task_seed(seed, i)` (or
    /// `task_seed(seed, 0)` everywhere with `common_random_numbers`), so the curve is the same
    /// for a seed whatever the number of threads.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] when the objective's θ dimension differs from the range's;
    /// the first error (in grid order) of any grid point's estimate.
    pub fn sample(
        objective: &dyn ThetaObjective,
        range: &ThetaRange,
        delta: f64,
        samples: usize,
        seed: u64,
        common_random_numbers: bool,
    ) -> Result<Self> {
        if let Some(d) = objective.theta_dim()
            && d != range.dim()
        {
            return Err(Error::DimensionMismatch {
                what: "θ range of the objective".into(),
                expected: d,
                got: range.dim(),
            });
        }
        let grid = range.grid(delta)?;
        let _span = tracing::info_span!("sample_curve", points = grid.len(), samples).entered();
        let indices: Vec<usize> = (0..grid.len()).collect();
        let estimates = estimate_at(
            objective,
            &grid,
            &indices,
            samples,
            seed,
            common_random_numbers,
        )?;
        Self::from_estimates(range.clone(), grid, estimates)
    }

    fn from_estimates(range: ThetaRange, grid: Grid, estimates: Vec<Estimate>) -> Result<Self> {
        let mut points = Array2::zeros((grid.len(), range.dim()));
        for (i, mut row) in points.outer_iter_mut().enumerate() {
            for (r, t) in row.iter_mut().zip(grid.point(i)) {
                *r = t;
            }
        }
        for (i, e) in estimates.iter().enumerate() {
            check_estimate(&grid, i, e)?;
        }
        Ok(Self {
            range,
            grid,
            points,
            values: estimates.iter().map(|e| e.value).collect(),
            std_errors: estimates.iter().map(|e| e.std_error).collect(),
            samples: estimates.iter().map(|e| e.samples).collect(),
        })
    }

    /// Re-estimates the points `indices` with `samples` samples each (same seeds as
    /// [`SampledCurve::sample`], so each new estimate extends the old one's random stream).
    pub(crate) fn refine(
        &mut self,
        objective: &dyn ThetaObjective,
        indices: &[usize],
        samples: usize,
        seed: u64,
        common_random_numbers: bool,
    ) -> Result<()> {
        let estimates = estimate_at(
            objective,
            &self.grid,
            indices,
            samples,
            seed,
            common_random_numbers,
        )?;
        for (&i, e) in indices.iter().zip(estimates) {
            check_estimate(&self.grid, i, &e)?;
            self.values[i] = e.value;
            self.std_errors[i] = e.std_error;
            self.samples[i] = e.samples;
        }
        Ok(())
    }

    /// The θ range sampled.
    pub fn range(&self) -> &ThetaRange {
        &self.range
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The grid points, one row per point.
    pub fn points(&self) -> &Array2<f64> {
        &self.points
    }

    /// The estimated value at each grid point.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The standard error of each value (0 for exact values).
    pub fn std_errors(&self) -> &[f64] {
        &self.std_errors
    }

    /// The Monte-Carlo sample count of each value (0 for exact values).
    pub fn samples(&self) -> &[usize] {
        &self.samples
    }

    /// The number of grid points.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether the curve has no points (never: a grid has at least one).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The index of the largest value (the first one on ties).
    pub fn argmax(&self) -> usize {
        let mut best = 0;
        for (i, &v) in self.values.iter().enumerate() {
            if v > self.values[best] {
                best = i;
            }
        }
        best
    }

    /// The θ dimension d.
    pub fn dim(&self) -> usize {
        self.range.dim()
    }
}

/// The serialized form of a [`SampledCurve`], checked on the way in.
#[derive(Deserialize)]
struct RawCurve {
    range: ThetaRange,
    grid: Grid,
    points: Array2<f64>,
    values: Vec<f64>,
    std_errors: Vec<f64>,
    samples: Vec<usize>,
}

impl TryFrom<RawCurve> for SampledCurve {
    type Error = Error;

    fn try_from(raw: RawCurve) -> Result<Self> {
        let counts = raw.grid.counts();
        if counts.len() != raw.range.dim() {
            return Err(Error::DimensionMismatch {
                what: "grid dimensions of the curve".into(),
                expected: raw.range.dim(),
                got: counts.len(),
            });
        }
        if counts.contains(&0) {
            return Err(Error::Empty("a grid dimension of the curve".into()));
        }
        let n = raw.grid.len();
        for (what, len) in [
            ("curve values", raw.values.len()),
            ("standard errors", raw.std_errors.len()),
            ("sample counts", raw.samples.len()),
            ("grid point rows", raw.points.nrows()),
        ] {
            if len != n {
                return Err(Error::DimensionMismatch {
                    what: what.into(),
                    expected: n,
                    got: len,
                });
            }
        }
        if raw.points.ncols() != raw.range.dim() {
            return Err(Error::DimensionMismatch {
                what: "grid point columns".into(),
                expected: raw.range.dim(),
                got: raw.points.ncols(),
            });
        }
        let estimates: Vec<Estimate> = raw
            .values
            .iter()
            .zip(&raw.std_errors)
            .zip(&raw.samples)
            .map(|((&value, &std_error), &samples)| Estimate {
                value,
                std_error,
                samples,
                effective_samples: samples as f64,
            })
            .collect();
        Self::from_estimates(raw.range, raw.grid, estimates)
    }
}

/// Estimates `objective` at the grid points `indices`, in parallel; grid point `i` is seeded
/// with `task_seed(seed, i)` (or `task_seed(seed, 0)` with common random numbers). Returns the
/// first error in `indices` order.
fn estimate_at(
    objective: &dyn ThetaObjective,
    grid: &Grid,
    indices: &[usize],
    samples: usize,
    seed: u64,
    common_random_numbers: bool,
) -> Result<Vec<Estimate>> {
    let estimates: Vec<Result<Estimate>> = indices
        .par_iter()
        .map(|&i| {
            let task = if common_random_numbers { 0 } else { i as u64 };
            objective.estimate(
                &grid.point(i),
                samples,
                pamdp_core::rng::task_seed(seed, task),
            )
        })
        .collect();
    estimates.into_iter().collect()
}

fn check_estimate(grid: &Grid, i: usize, e: &Estimate) -> Result<()> {
    if !e.value.is_finite() {
        return Err(Error::NonFinite {
            what: format!("curve value at θ = {:?}", grid.point(i)),
            value: e.value,
        });
    }
    if !(e.std_error.is_finite() && e.std_error >= 0.0) {
        return Err(Error::NonFinite {
            what: format!("standard error at θ = {:?}", grid.point(i)),
            value: e.std_error,
        });
    }
    Ok(())
}

/// Row-major multi-index arithmetic over a grid's point counts (last dimension fastest).
#[derive(Clone, Debug)]
pub(crate) struct Strides {
    pub counts: Vec<usize>,
    strides: Vec<usize>,
}

impl Strides {
    pub fn new(counts: &[usize]) -> Self {
        let mut strides = vec![1; counts.len()];
        for d in (0..counts.len().saturating_sub(1)).rev() {
            strides[d] = strides[d + 1] * counts[d + 1];
        }
        Self {
            counts: counts.to_vec(),
            strides,
        }
    }

    pub fn multi(&self, mut index: usize) -> Vec<usize> {
        let mut k = vec![0; self.counts.len()];
        for d in (0..self.counts.len()).rev() {
            k[d] = index % self.counts[d];
            index /= self.counts[d];
        }
        k
    }

    pub fn flat(&self, k: &[usize]) -> usize {
        k.iter().zip(&self.strides).map(|(k, s)| k * s).sum()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    #[test]
    fn strides_round_trip_and_match_grid_order() {
        let range = ThetaRange::new(vec![0.0, 0.0, 0.0], vec![3.0, 2.0, 4.0]).unwrap();
        let grid = range.grid(1.0).unwrap();
        let s = Strides::new(grid.counts());
        for i in 0..grid.len() {
            let k = s.multi(i);
            assert_eq!(s.flat(&k), i);
            let p = grid.point(i);
            for d in 0..3 {
                assert_eq!(p[d], k[d] as f64 + 0.5);
            }
        }
    }

    #[test]
    fn deserializing_checks_the_parts_agree() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let curve =
            SampledCurve::new(&range, 0.25, vec![0.1, 0.2, 0.3, 0.4], vec![0.0; 4]).unwrap();
        let json = serde_json::to_string(&curve).unwrap();
        let back: SampledCurve = serde_json::from_str(&json).unwrap();
        assert_eq!(back, curve);
        let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
        value["values"] = serde_json::json!([0.1, 0.2]);
        let err = serde_json::from_value::<SampledCurve>(value).unwrap_err();
        assert!(err.to_string().contains("curve values"), "{err}");
    }

    #[test]
    fn wrong_lengths_are_refused() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let err = SampledCurve::new(&range, 0.25, vec![0.0; 3], vec![0.0; 4]).unwrap_err();
        assert!(matches!(
            err,
            Error::DimensionMismatch {
                expected: 4,
                got: 3,
                ..
            }
        ));
        let err = SampledCurve::new(&range, 0.25, vec![0.0; 4], vec![-1.0; 4]).unwrap_err();
        assert!(matches!(err, Error::NonFinite { .. }));
        let err = SampledCurve::new(&range, 0.0, vec![], vec![]).unwrap_err();
        assert!(matches!(err, Error::Core(_)));
    }
}
