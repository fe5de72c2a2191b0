//! The Monte-Carlo estimate of skill intersection, Inter(o_i, θ, o_j, Z) (Definition 3, Eq. 1),
//! and the [`ThetaObjective`] trait through which the grid search evaluates any curve of θ.

use ndarray::{Array2, ArrayView1};
use pamdp_core::stages::{ImageModel, PreconditionModel, StateDistribution};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// An estimate of a curve's value at one θ.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The estimated value (for [`Intersection`], the estimated probability Inter(o_i, θ, o_j, Z)).
    pub value: f64,
    /// Its standard error (0 for an exactly known value).
    pub std_error: f64,
    /// The number of Monte-Carlo samples drawn (0 for an exactly known value).
    pub samples: usize,
    /// Kish's effective sample size (Σw)²/Σw² of the weighted estimate; equal to `samples` when
    /// the samples are unweighted, 0 for an exactly known value.
    pub effective_samples: f64,
}

impl Estimate {
    /// An exactly known value: zero standard error, no samples.
    pub fn exact(value: f64) -> Self {
        Self {
            value,
            std_error: 0.0,
            samples: 0,
            effective_samples: 0.0,
        }
    }
}

/// A function of θ that the grid search can evaluate: an exactly known curve or a Monte-Carlo
/// estimate such as [`Intersection`].
///
/// Every plain closure `Fn(&[f64]) -> f64` is a `ThetaObjective` whose estimates are exact, so the
/// search, the Lipschitz estimate, the bounds and the θ ranges work on any curve.
pub trait ThetaObjective: Sync {
    /// The dimension of θ the objective takes, when it knows it (checked against the θ range).
    fn theta_dim(&self) -> Option<usize> {
        None
    }

    /// Estimates the objective at `theta` with `samples` Monte-Carlo samples drawn from a
    /// generator seeded with `seed`. Exact objectives ignore both.
    ///
    /// # Errors
    /// Implementation-specific; a non-finite value is [`Error::NonFinite`].
    fn estimate(&self, theta: &[f64], samples: usize, seed: u64) -> Result<Estimate>;
}

impl<F> ThetaObjective for F
where
    F: Fn(&[f64]) -> f64 + Sync,
{
    fn estimate(&self, theta: &[f64], _samples: usize, _seed: u64) -> Result<Estimate> {
        let value = self(theta);
        if !value.is_finite() {
            return Err(Error::NonFinite {
                what: format!("curve at θ = {theta:?}"),
                value,
            });
        }
        Ok(Estimate::exact(value))
    }
}

/// Skill intersection Inter(o_i, θ, o_j, Z) of Definition 3 (Eq. 1), estimated by Monte Carlo.
///
/// With Image(Z, o_i, θ) of Definition 2,
///
/// ```text
/// Inter(o_i, θ, o_j, Z) = ∫_S Image(Z, o_i, θ)(s′) P(s′ ∈ I_{o_j}) ds′
/// Image(Z, o_i, θ)(s′)  = ∫_S P(s′ | s, o_i, θ) Z(s) P(s ∈ I_{o_i}) ds / ∫_S Z(s) P(s ∈ I_{o_i}) ds
/// ```
///
/// (the paper's Eq. 1 prints `P(s ∈ I_{o_i})` inside the integral; the text around it — "the
/// image of skill i overlapping with the initiation set of skill j" — and Theorem 1 make clear
/// the precondition is that of the *next* skill o_j, which is what is computed here).
///
/// The estimator draws `N` start states `s_k ~ Z`, then one next state
/// `s′_k ~ P(· | s_k, o_i, θ)` each — all `N` in one [`ImageModel::sample_next_batch`] call, and
/// the preconditions in one [`PreconditionModel::probabilities`] call per skill, so batch
/// implementations do their per-θ work once — and returns the self-normalised
/// importance-sampling average
///
/// ```text
/// Inter ≈ Σ_k w_k Pre(o_j, s′_k) / Σ_k w_k,     w_k = Pre(o_i, s_k)  (or 1 without a source precondition)
/// ```
///
/// with the delta-method standard error `√(N/(N−1) · Σ w_k² (y_k − Inter)²) / Σ w_k`, which for
/// unit weights is the usual `sd/√N`. Pass the source skill's precondition with
/// [`Intersection::with_source_precondition`] when Z puts mass outside I_{o_i}; leave it out
/// when Z is already a distribution over states where o_i can run (for instance the effect of
/// the skill before it).
#[derive(Clone, Copy)]
pub struct Intersection<'a> {
    image: &'a dyn ImageModel,
    next: &'a dyn PreconditionModel,
    start: &'a dyn StateDistribution,
    source: Option<&'a dyn PreconditionModel>,
}

impl std::fmt::Debug for Intersection<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Intersection")
            .field("theta_dim", &self.image.theta_dim())
            .field("next", &self.next)
            .field("source", &self.source)
            .finish_non_exhaustive()
    }
}

impl<'a> Intersection<'a> {
    /// Inter(o_i, θ, o_j, Z) for the image of o_i, the precondition of o_j and the start
    /// distribution Z.
    pub fn new(
        image: &'a dyn ImageModel,
        next: &'a dyn PreconditionModel,
        start: &'a dyn StateDistribution,
    ) -> Self {
        Self {
            image,
            next,
            start,
            source: None,
        }
    }

    /// Weights each start state by the source skill's precondition Pre(o_i, s), as
    /// Definition 2 does.
    pub fn with_source_precondition(mut self, source: &'a dyn PreconditionModel) -> Self {
        self.source = Some(source);
        self
    }

    /// Estimates Inter(o_i, θ, o_j, Z) at `theta` with `samples` Monte-Carlo samples from a
    /// generator seeded with `seed`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for fewer than 2 samples; [`Error::DimensionMismatch`] when
    /// θ does not have [`ImageModel::theta_dim`] values or the sampled states differ in length;
    /// [`Error::NonFinite`] for a non-finite θ or state; [`Error::NotAProbability`] when a
    /// precondition returns a value outside [0, 1]; [`Error::NoStartStateInInitiationSet`] when
    /// every weight is 0.
    pub fn estimate(&self, theta: &[f64], samples: usize, seed: u64) -> Result<Estimate> {
        self.check_theta(theta)?;
        if samples < 2 {
            return Err(Error::invalid_parameter(
                "samples",
                samples,
                "a standard error needs at least 2 Monte-Carlo samples",
            ));
        }
        let mut rng = pamdp_core::rng::rng(seed);
        let (starts, nexts) = self.draw(theta, samples, &mut rng)?;
        let y = self.next.probabilities(nexts.view()).to_vec();
        check_probabilities(&y, "Pre(o_j, s′)", theta)?;
        let w = match (self.source, starts) {
            (Some(source), Some(starts)) => {
                let w = source.probabilities(starts.view()).to_vec();
                check_probabilities(&w, "Pre(o_i, s)", theta)?;
                w
            }
            _ => vec![1.0; samples],
        };
        weighted_mean(&w, &y, theta)
    }

    /// Draws labelled θ samples for a θ → "next skill can run" classifier (the paper's θ
    /// probability clustering): θ uniform in `range`, s ~ Z, s′ from the image, and the label
    /// drawn as a Bernoulli(Pre(o_j, s′)) outcome. Start states are accepted with probability
    /// Pre(o_i, s) when a source precondition is set.
    ///
    /// Returns one row of θ per sample and the labels.
    ///
    /// # Errors
    /// As [`Intersection::estimate`]; [`Error::InvalidParameter`] for `samples == 0`.
    pub fn labelled_samples(
        &self,
        range: &pamdp_core::ThetaRange,
        samples: usize,
        seed: u64,
    ) -> Result<(Array2<f64>, Vec<bool>)> {
        if samples == 0 {
            return Err(Error::invalid_parameter(
                "samples",
                samples,
                "need at least one labelled sample",
            ));
        }
        self.check_theta(&range.midpoint())?;
        let mut rng = pamdp_core::rng::rng(seed);
        let mut thetas = Array2::zeros((samples, range.dim()));
        let mut labels = Vec::with_capacity(samples);
        for k in 0..samples {
            let theta = range.sample(&mut rng);
            let start = self.start_state(&theta, &mut rng)?;
            let next = self.image.sample_next(&start, &theta, &mut rng);
            check_finite(&next, "next state s′", &theta)?;
            let p = self.next.probability(ArrayView1::from(&next[..]));
            check_probability(p, "Pre(o_j, s′)", &theta)?;
            labels.push(rng.random_bool(p));
            thetas.row_mut(k).assign(&ArrayView1::from(&theta[..]));
        }
        Ok((thetas, labels))
    }

    fn check_theta(&self, theta: &[f64]) -> Result<()> {
        if theta.len() != self.image.theta_dim() {
            return Err(Error::DimensionMismatch {
                what: "θ of the image model".into(),
                expected: self.image.theta_dim(),
                got: theta.len(),
            });
        }
        check_finite(theta, "θ", theta)
    }

    /// A start state s ~ Z, accepted with probability Pre(o_i, s) when a source is set.
    fn start_state(&self, theta: &[f64], rng: &mut dyn Rng) -> Result<Vec<f64>> {
        const MAX_TRIES: usize = 10_000;
        for _ in 0..MAX_TRIES {
            let s = self.start.sample(rng);
            check_finite(&s, "start state s", theta)?;
            let Some(source) = self.source else {
                return Ok(s);
            };
            let p = source.probability(ArrayView1::from(&s[..]));
            check_probability(p, "Pre(o_i, s)", theta)?;
            if rng.random_bool(p) {
                return Ok(s);
            }
        }
        Err(Error::NoStartStateInInitiationSet {
            theta: theta.to_vec(),
            samples: MAX_TRIES,
        })
    }

    /// `samples` next states as rows, and the start states too when a source precondition
    /// will weigh them. All start states are drawn first, then every next state in one call
    /// to [`ImageModel::sample_next_batch`], so the image can do its per-θ work once.
    fn draw(
        &self,
        theta: &[f64],
        samples: usize,
        rng: &mut dyn Rng,
    ) -> Result<(Option<Array2<f64>>, Array2<f64>)> {
        let mut starts = Rows::new(samples, "start state s");
        for _ in 0..samples {
            let s = self.start.sample(rng);
            check_finite(&s, "start state s", theta)?;
            starts.push(&s)?;
        }
        let starts = starts.finish()?;
        let drawn = self.image.sample_next_batch(starts.view(), theta, rng);
        if drawn.len() != samples {
            return Err(Error::DimensionMismatch {
                what: format!("next states drawn by the image at θ = {theta:?}"),
                expected: samples,
                got: drawn.len(),
            });
        }
        let mut nexts = Rows::new(samples, "next state s′");
        for s2 in &drawn {
            check_finite(s2, "next state s′", theta)?;
            nexts.push(s2)?;
        }
        Ok((self.source.is_some().then_some(starts), nexts.finish()?))
    }
}

impl ThetaObjective for Intersection<'_> {
    fn theta_dim(&self) -> Option<usize> {
        Some(self.image.theta_dim())
    }

    fn estimate(&self, theta: &[f64], samples: usize, seed: u64) -> Result<Estimate> {
        Intersection::estimate(self, theta, samples, seed)
    }
}

/// Rows of equal length gathered into one flat buffer.
struct Rows {
    data: Vec<f64>,
    width: Option<usize>,
    rows: usize,
    capacity: usize,
    what: &'static str,
}

impl Rows {
    fn new(capacity: usize, what: &'static str) -> Self {
        Self {
            data: Vec::new(),
            width: None,
            rows: 0,
            capacity,
            what,
        }
    }

    fn push(&mut self, row: &[f64]) -> Result<()> {
        let width = *self.width.get_or_insert(row.len());
        if width != row.len() {
            return Err(Error::DimensionMismatch {
                what: format!("{} of sample {}", self.what, self.rows),
                expected: width,
                got: row.len(),
            });
        }
        if self.rows == 0 {
            self.data.reserve_exact(self.capacity * width);
        }
        self.data.extend_from_slice(row);
        self.rows += 1;
        Ok(())
    }

    fn finish(self) -> Result<Array2<f64>> {
        let width = self.width.unwrap_or(0);
        Array2::from_shape_vec((self.rows, width), self.data).map_err(|e| {
            Error::DimensionMismatch {
                what: format!("{}: {e}", self.what),
                expected: width,
                got: 0,
            }
        })
    }
}

fn check_finite(values: &[f64], what: &str, theta: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(Error::NonFinite {
            what: format!("{what} at θ = {theta:?}"),
            value,
        }),
        None => Ok(()),
    }
}

fn check_probability(p: f64, what: &str, theta: &[f64]) -> Result<()> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(Error::NotAProbability {
            what: format!("{what} at θ = {theta:?}"),
            value: p,
        })
    }
}

fn check_probabilities(p: &[f64], what: &str, theta: &[f64]) -> Result<()> {
    p.iter()
        .try_for_each(|&v| check_probability(v, what, theta))
}

/// The self-normalised weighted mean of `y` with its delta-method standard error.
fn weighted_mean(w: &[f64], y: &[f64], theta: &[f64]) -> Result<Estimate> {
    let n = y.len();
    let sw: f64 = w.iter().sum();
    if sw <= 0.0 {
        return Err(Error::NoStartStateInInitiationSet {
            theta: theta.to_vec(),
            samples: n,
        });
    }
    let mean = w.iter().zip(y).map(|(w, y)| w * y).sum::<f64>() / sw;
    let sw2: f64 = w.iter().map(|w| w * w).sum();
    let ss: f64 = w.iter().zip(y).map(|(w, y)| (w * (y - mean)).powi(2)).sum();
    let nf = n as f64;
    let std_error = (ss * nf / (nf - 1.0)).sqrt() / sw;
    Ok(Estimate {
        value: mean,
        std_error,
        samples: n,
        effective_samples: sw * sw / sw2,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    #[test]
    fn unit_weights_give_the_sample_mean_and_sd_over_root_n() {
        let y = [0.0, 1.0, 1.0, 0.0, 1.0];
        let e = weighted_mean(&[1.0; 5], &y, &[]).unwrap();
        assert!((e.value - 0.6).abs() < 1e-15);
        // Sample variance with n−1: Σ(y−0.6)² = 3·0.16 + 2·0.36 = 1.2, /4 = 0.3; SE = √(0.3/5).
        assert!((e.std_error - (0.3f64 / 5.0).sqrt()).abs() < 1e-15);
        assert_eq!(e.effective_samples, 5.0);
    }

    #[test]
    fn zero_weights_are_refused() {
        let err = weighted_mean(&[0.0; 3], &[1.0; 3], &[0.5]).unwrap_err();
        assert!(matches!(
            err,
            Error::NoStartStateInInitiationSet { samples: 3, .. }
        ));
    }

    #[test]
    fn closures_are_exact_objectives_and_non_finite_values_refused() {
        let f = |t: &[f64]| t[0] * 2.0;
        let e = ThetaObjective::estimate(&f, &[0.25], 10, 1).unwrap();
        assert_eq!(e, Estimate::exact(0.5));
        let g = |_: &[f64]| f64::NAN;
        assert!(matches!(
            ThetaObjective::estimate(&g, &[0.25], 10, 1),
            Err(Error::NonFinite { .. })
        ));
    }
}
