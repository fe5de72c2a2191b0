//! pamdp-core's effect stage: [`KdeEffectLearner`] → [`EffectDensity`].

use ndarray::{ArrayView1, ArrayView2};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{ConditionalKde, ConditionalKdeParams, DensityError, Kde, KdeParams, Result};

/// The learned effect distribution of one partition: a plain KDE Eff(o) (§II-B) when the
/// learner got no θ, a conditional KDE P(s′ | o, θ) (Definition 2) when it did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum DensityModel {
    /// p(s′).
    Plain(Kde),
    /// p(s′ | θ).
    Conditional(ConditionalKde),
}

/// An effect model over some state variables; implements [`pamdp_core::EffectModel`] and is
/// serde-serializable (pipeline model files are MessagePack).
///
/// The trait's methods cannot return errors, so bad queries are answered with NaN: a `x` of the
/// wrong length or with a non-finite value gives a NaN log-density, and a θ of the wrong length
/// gives a NaN log-density and a sample of NaNs. A plain model ignores θ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EffectDensity {
    /// The state variables, in column order.
    pub variables: Vec<usize>,
    /// The density.
    pub model: DensityModel,
}

impl EffectDensity {
    fn dim(&self) -> usize {
        match &self.model {
            DensityModel::Plain(k) => k.dim(),
            DensityModel::Conditional(c) => c.effect_dim(),
        }
    }
}

impl pamdp_core::EffectModel for EffectDensity {
    fn variables(&self) -> &[usize] {
        &self.variables
    }

    fn theta_dim(&self) -> usize {
        match &self.model {
            DensityModel::Plain(_) => 0,
            DensityModel::Conditional(c) => c.theta_dim(),
        }
    }

    fn log_density(&self, x: ArrayView1<'_, f64>, theta: &[f64]) -> f64 {
        let x = x.to_vec();
        let r = match &self.model {
            DensityModel::Plain(k) => k.log_density(&x),
            DensityModel::Conditional(c) => c.log_density(&x, theta),
        };
        r.unwrap_or(f64::NAN)
    }

    fn sample(&self, theta: &[f64], rng: &mut dyn Rng) -> Vec<f64> {
        match &self.model {
            DensityModel::Plain(k) => k.sample(rng),
            DensityModel::Conditional(c) => c
                .sample(theta, rng)
                .unwrap_or_else(|_| vec![f64::NAN; self.dim()]),
        }
    }
}

/// The effect learner of parasym: a plain KDE when θ is not given, a conditional KDE when it is,
/// bandwidths by cross-validation in both cases.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct KdeEffectLearner {
    /// Parameters of the plain KDE.
    pub plain: KdeParams,
    /// Parameters of the conditional KDE.
    pub conditional: ConditionalKdeParams,
}

impl KdeEffectLearner {
    /// Fits the model, returning the concrete (serializable) type.
    ///
    /// # Errors
    /// `variables` not matching the columns of `next` ([`DensityError::DimensionMismatch`]), or
    /// any error of [`Kde::fit`] / [`ConditionalKde::fit`].
    pub fn fit(
        &self,
        next: ArrayView2<'_, f64>,
        theta: Option<ArrayView2<'_, f64>>,
        variables: &[usize],
        seed: u64,
    ) -> Result<EffectDensity> {
        if variables.len() != next.ncols() {
            return Err(DensityError::DimensionMismatch {
                what: "effect variables (one per column)".into(),
                expected: next.ncols(),
                got: variables.len(),
            });
        }
        let model = match theta {
            None => DensityModel::Plain(Kde::fit(next, &self.plain, seed)?),
            Some(t) => {
                DensityModel::Conditional(ConditionalKde::fit(next, t, &self.conditional, seed)?)
            }
        };
        Ok(EffectDensity {
            variables: variables.to_vec(),
            model,
        })
    }
}

impl pamdp_core::EffectLearner for KdeEffectLearner {
    fn learn(
        &self,
        next: ArrayView2<'_, f64>,
        theta: Option<ArrayView2<'_, f64>>,
        variables: &[usize],
        seed: u64,
    ) -> pamdp_core::Result<Box<dyn pamdp_core::EffectModel>> {
        Ok(Box::new(self.fit(next, theta, variables, seed)?))
    }
}
