//! Synthetic data for the tests.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use ndarray::Array2;
use rand::RngExt;

/// σ(z).
pub fn sigmoid(z: f64) -> f64 {
    1.0 / (1.0 + (-z).exp())
}

/// r₀² = 8/π: the disc of radius r₀ covers half of [−2, 2]², so the classes are balanced.
pub const R0_SQ: f64 = 8.0 / std::f64::consts::PI;

/// The known P(y = 1 | x) of the calibration problem: σ(3(r₀² − ‖x‖²)) on x ∈ [−2, 2]².
pub fn p_true(x: &[f64]) -> f64 {
    sigmoid(3.0 * (R0_SQ - x[0] * x[0] - x[1] * x[1]))
}

/// n points of the calibration problem with labels drawn from [`p_true`].
pub fn calibration_data(n: usize, seed: u64) -> (Array2<f64>, Vec<bool>) {
    let mut rng = pamdp_core::rng::rng(seed);
    let x = Array2::from_shape_fn((n, 2), |_| rng.random_range(-2.0..2.0));
    let y = x
        .outer_iter()
        .map(|r| rng.random_bool(p_true(r.as_slice().unwrap())))
        .collect();
    (x, y)
}

/// A problem with `informative` features carrying the signal (y = [x₀ − x₁ + … > 0] with 5 %
/// label noise) and the rest pure noise, all features N(0, 1) times a per-column scale.
pub fn sparse_problem(n: usize, d: usize, seed: u64) -> (Array2<f64>, Vec<bool>) {
    let mut rng = pamdp_core::rng::rng(seed);
    let x = Array2::from_shape_fn((n, d), |(_, j)| {
        let g: f64 = (0..12).map(|_| rng.random::<f64>()).sum::<f64>() - 6.0;
        g * (1.0 + j as f64)
    });
    let y = x
        .outer_iter()
        .map(|r| {
            let s = r[0] - r[1] / 2.0;
            (s > 0.0) != rng.random_bool(0.05)
        })
        .collect();
    (x, y)
}

/// Splits rows by label into (positives, negatives).
pub fn split(x: &Array2<f64>, y: &[bool]) -> (Array2<f64>, Array2<f64>) {
    let pos: Vec<usize> = (0..y.len()).filter(|&i| y[i]).collect();
    let neg: Vec<usize> = (0..y.len()).filter(|&i| !y[i]).collect();
    (
        x.select(ndarray::Axis(0), &pos),
        x.select(ndarray::Axis(0), &neg),
    )
}
