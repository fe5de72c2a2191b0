//! The Monte-Carlo estimate of Inter(o_i, θ, o_j, Z) against hand-computed values, and its
//! refusals of bad models and arguments.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use intersect::{Error, Intersection, ThetaObjective};
use ndarray::ArrayView1;
use pamdp_core::stages::{ImageModel, PreconditionModel, StateDistribution};
use pamdp_core::{State, ThetaRange};
use rand::{Rng, RngExt};

/// s′ = s + θ.
struct Add;
impl ImageModel for Add {
    fn theta_dim(&self) -> usize {
        1
    }
    fn sample_next(&self, s: &[f64], theta: &[f64], _: &mut dyn Rng) -> State {
        vec![s[0] + theta[0]]
    }
}

/// s ~ Uniform(0, 1).
struct Unit;
impl StateDistribution for Unit {
    fn sample(&self, rng: &mut dyn Rng) -> State {
        vec![rng.random_range(0.0..1.0)]
    }
}

/// Pre(s) = 1 if s < 1, else 0.
#[derive(Debug)]
struct Below1;
impl PreconditionModel for Below1 {
    fn variables(&self) -> &[usize] {
        &[0]
    }
    fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
        if s[0] < 1.0 { 1.0 } else { 0.0 }
    }
}

/// A constant precondition.
#[derive(Debug)]
struct Constant(f64);
impl PreconditionModel for Constant {
    fn variables(&self) -> &[usize] {
        &[]
    }
    fn probability(&self, _: ArrayView1<'_, f64>) -> f64 {
        self.0
    }
}

/// Pre(s) = s clamped to [0, 1]: a weight growing with the start state.
#[derive(Debug)]
struct Ramp;
impl PreconditionModel for Ramp {
    fn variables(&self) -> &[usize] {
        &[0]
    }
    fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
        s[0].clamp(0.0, 1.0)
    }
}

#[test]
fn a_uniform_start_shifted_by_theta_meets_a_step_with_probability_one_minus_theta() {
    // s ~ U(0,1), s′ = s + θ: P(s′ < 1) = 1 − θ for θ ∈ [0, 1].
    let inter = Intersection::new(&Add, &Below1, &Unit);
    for (i, theta) in [0.1, 0.35, 0.5, 0.8].into_iter().enumerate() {
        let e = inter.estimate(&[theta], 4000, i as u64).unwrap();
        let truth = 1.0 - theta;
        // Bernoulli(p) samples: SE = √(p(1−p)/N).
        let se = (truth * theta / 4000.0).sqrt();
        assert!((e.std_error - se).abs() < 0.1 * se, "{e:?} vs {se}");
        assert!(
            (e.value - truth).abs() < 3.0 * e.std_error,
            "θ = {theta}: {e:?}"
        );
        assert_eq!(e.samples, 4000);
        assert_eq!(e.effective_samples, 4000.0);
    }
}

#[test]
fn a_constant_precondition_is_estimated_exactly() {
    let inter = Intersection::new(&Add, &Constant(0.3), &Unit);
    let e = inter.estimate(&[0.2], 100, 0).unwrap();
    assert!((e.value - 0.3).abs() < 1e-15);
    assert!(e.std_error < 1e-15);
}

#[test]
fn source_precondition_weights_the_start_states_as_in_definition_2() {
    // Z = U(0,1) weighted by Pre(o_i, s) = s has density 2s; s′ = s + θ; P(s′ < 1) = P(s < 1 − θ)
    // = (1 − θ)².
    let inter = Intersection::new(&Add, &Below1, &Unit).with_source_precondition(&Ramp);
    let theta = 0.4;
    let e = inter.estimate(&[theta], 20_000, 9).unwrap();
    let truth = (1.0f64 - theta).powi(2);
    assert!(
        (e.value - truth).abs() < 3.0 * e.std_error,
        "{e:?} vs {truth}"
    );
    // Weights s ~ U(0,1): Kish's n_eff = N (E s)² / E s² = N · (1/4)/(1/3) = 0.75 N.
    assert!(
        (e.effective_samples / 20_000.0 - 0.75).abs() < 0.02,
        "{e:?}"
    );
}

#[test]
fn labelled_samples_follow_the_intersection() {
    let inter = Intersection::new(&Add, &Below1, &Unit);
    let range = ThetaRange::interval(0.0, 1.0).unwrap();
    let (theta, labels) = inter.labelled_samples(&range, 5000, 3).unwrap();
    assert_eq!(theta.nrows(), 5000);
    // P(label) = ∫₀¹ (1 − θ) dθ = 1/2; SE √(1/4 / 5000) ≈ 0.007.
    let share = labels.iter().filter(|&&l| l).count() as f64 / 5000.0;
    assert!((share - 0.5).abs() < 0.03, "{share}");
    // Labels agree with θ: those with θ > 0.9 are mostly false.
    let high: Vec<bool> = theta
        .column(0)
        .iter()
        .zip(&labels)
        .filter(|(t, _)| **t > 0.9)
        .map(|(_, &l)| l)
        .collect();
    assert!(high.iter().filter(|&&l| l).count() * 5 < high.len());
}

#[test]
fn bad_arguments_and_models_are_refused() {
    let inter = Intersection::new(&Add, &Below1, &Unit);
    assert!(matches!(
        inter.estimate(&[0.1, 0.2], 100, 0),
        Err(Error::DimensionMismatch {
            expected: 1,
            got: 2,
            ..
        })
    ));
    assert!(matches!(
        inter.estimate(&[f64::NAN], 100, 0),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        inter.estimate(&[0.1], 1, 0),
        Err(Error::InvalidParameter { .. })
    ));
    let bad = Intersection::new(&Add, &Constant(1.5), &Unit);
    assert!(matches!(
        bad.estimate(&[0.1], 10, 0),
        Err(Error::NotAProbability { value, .. }) if value == 1.5
    ));
    let bad_source =
        Intersection::new(&Add, &Below1, &Unit).with_source_precondition(&Constant(-0.1));
    assert!(matches!(
        bad_source.estimate(&[0.1], 10, 0),
        Err(Error::NotAProbability { .. })
    ));
    let never = Intersection::new(&Add, &Below1, &Unit).with_source_precondition(&Constant(0.0));
    assert!(matches!(
        never.estimate(&[0.1], 10, 0),
        Err(Error::NoStartStateInInitiationSet { samples: 10, .. })
    ));
    let range = ThetaRange::interval(0.0, 1.0).unwrap();
    assert!(matches!(
        never.labelled_samples(&range, 3, 0),
        Err(Error::NoStartStateInInitiationSet { .. })
    ));
    assert!(matches!(
        inter.labelled_samples(&range, 0, 0),
        Err(Error::InvalidParameter { .. })
    ));
    let wide = ThetaRange::new(vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
    assert!(matches!(
        intersect::theta_grid_search(&inter, &wide, &intersect::SearchParams::default()),
        Err(Error::DimensionMismatch {
            expected: 1,
            got: 2,
            ..
        })
    ));
    assert_eq!(ThetaObjective::theta_dim(&inter), Some(1));
}

/// An image whose states change length from one draw to the next.
struct Ragged;
impl ImageModel for Ragged {
    fn theta_dim(&self) -> usize {
        1
    }
    fn sample_next(&self, _: &[f64], _: &[f64], rng: &mut dyn Rng) -> State {
        if rng.random_bool(0.5) {
            vec![0.0]
        } else {
            vec![0.0, 0.0]
        }
    }
}

/// An image that returns NaN.
struct Broken;
impl ImageModel for Broken {
    fn theta_dim(&self) -> usize {
        1
    }
    fn sample_next(&self, _: &[f64], _: &[f64], _: &mut dyn Rng) -> State {
        vec![f64::NAN]
    }
}

#[test]
fn malformed_images_are_refused() {
    assert!(matches!(
        Intersection::new(&Ragged, &Below1, &Unit).estimate(&[0.0], 50, 0),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(matches!(
        Intersection::new(&Broken, &Below1, &Unit).estimate(&[0.0], 50, 0),
        Err(Error::NonFinite { .. })
    ));
}

/// A start distribution that returns NaN.
struct BrokenStart;
impl StateDistribution for BrokenStart {
    fn sample(&self, _: &mut dyn Rng) -> State {
        vec![f64::NAN]
    }
}

#[test]
fn malformed_start_states_are_refused() {
    let range = ThetaRange::interval(0.0, 1.0).unwrap();
    let inter = Intersection::new(&Add, &Below1, &BrokenStart);
    assert!(matches!(
        inter.estimate(&[0.0], 50, 0),
        Err(Error::NonFinite { what, .. }) if what.contains("start state")
    ));
    assert!(matches!(
        inter.labelled_samples(&range, 5, 0),
        Err(Error::NonFinite { what, .. }) if what.contains("start state")
    ));
    assert!(matches!(
        Intersection::new(&Broken, &Below1, &Unit).labelled_samples(&range, 5, 0),
        Err(Error::NonFinite { what, .. }) if what.contains("next state")
    ));
}

/// An image whose batch method is not its row-by-row one: the batch draws s′ = 0 (inside
/// `Below1`), single draws s′ = 2 (outside), and a batch of more than 10 loses a state.
struct BatchOnly;
impl ImageModel for BatchOnly {
    fn theta_dim(&self) -> usize {
        1
    }
    fn sample_next(&self, _: &[f64], _: &[f64], _: &mut dyn Rng) -> State {
        vec![2.0]
    }
    fn sample_next_batch(
        &self,
        states: ndarray::ArrayView2<'_, f64>,
        _: &[f64],
        _: &mut dyn Rng,
    ) -> Vec<State> {
        let n = states.nrows();
        vec![vec![0.0]; if n > 10 { n - 1 } else { n }]
    }
}

#[test]
fn the_estimate_draws_each_theta_in_one_batch_and_checks_its_length() {
    // All samples come from the batch method: Pre(o_j, 0) = 1 for every one of them.
    let e = Intersection::new(&BatchOnly, &Below1, &Unit)
        .estimate(&[0.3], 10, 0)
        .unwrap();
    assert_eq!((e.value, e.samples), (1.0, 10));
    assert!(matches!(
        Intersection::new(&BatchOnly, &Below1, &Unit).estimate(&[0.3], 11, 0),
        Err(Error::DimensionMismatch {
            expected: 11,
            got: 10,
            ..
        })
    ));
}
