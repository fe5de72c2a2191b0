//! The provided batch methods of the stage traits agree with their one-at-a-time forms.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ndarray::{ArrayView1, array};
use pamdp_core::State;
use pamdp_core::rng::rng;
use pamdp_core::stages::{ImageModel, PreconditionModel};
use rand::{Rng, RngExt};

/// s′ = s + θ + U(0, 1) noise on every variable.
struct Noisy;
impl ImageModel for Noisy {
    fn theta_dim(&self) -> usize {
        1
    }
    fn sample_next(&self, s: &[f64], theta: &[f64], rng: &mut dyn Rng) -> State {
        s.iter()
            .map(|v| v + theta[0] + rng.random::<f64>())
            .collect()
    }
}

#[derive(Debug)]
struct Half;
impl PreconditionModel for Half {
    fn variables(&self) -> &[usize] {
        &[0]
    }
    fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
        if s[0] < 0.5 { 1.0 } else { 0.25 }
    }
}

#[test]
fn default_batch_sampling_is_the_row_by_row_stream() {
    let starts = array![[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]];
    let batch = Noisy.sample_next_batch(starts.view(), &[0.5], &mut rng(4));
    let mut r = rng(4);
    let single: Vec<State> = starts
        .outer_iter()
        .map(|s| Noisy.sample_next(s.as_slice().unwrap(), &[0.5], &mut r))
        .collect();
    assert_eq!(batch, single);
    assert_eq!(batch.len(), 3);
    // Every draw is s + θ + u with u ∈ [0, 1).
    for (s, n) in starts.outer_iter().zip(&batch) {
        for (a, b) in s.iter().zip(n) {
            assert!((0.5..1.5).contains(&(b - a)));
        }
    }
    // Column views (not contiguous rows) give the same draws.
    let t = starts.t().to_owned();
    let cols = Noisy.sample_next_batch(t.t(), &[0.5], &mut rng(4));
    assert_eq!(cols, single);
}

#[test]
fn default_batch_probabilities_are_the_per_row_values() {
    let states = array![[0.1, 9.0], [0.7, 9.0], [0.4, -1.0]];
    assert_eq!(
        Half.probabilities(states.view()).to_vec(),
        vec![1.0, 0.25, 1.0]
    );
}
