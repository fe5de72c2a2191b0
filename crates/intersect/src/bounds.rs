//! The error bounds of Lemma 1 and Theorem 3, and their inverse: the Δ that meets a target error.

use pamdp_core::Grid;

use crate::params::{check_non_negative, check_positive};
use crate::{Error, Result};

/// Lemma 1: the error `|m̃ − m|` of the maximum taken over a Δ-spaced grid of a d-dimensional Θ,
/// for an intersection with Lipschitz constant K, is at most
///
/// ```text
/// |m̃ − m| ≤ √d · K · Δ / 2
/// ```
///
/// (every θ lies within `√d·Δ/2` of a grid point, and the curve moves at most K per unit of
/// distance).
///
/// # Errors
/// [`Error::InvalidParameter`] unless `k` is finite and ≥ 0 and `delta` finite and > 0.
///
/// ```
/// let b = intersect::lemma1_bound(2, 3.0, 0.1)?;
/// assert!((b - 2f64.sqrt() * 3.0 * 0.1 / 2.0).abs() < 1e-15);
/// # Ok::<(), intersect::Error>(())
/// ```
pub fn lemma1_bound(d: usize, k: f64, delta: f64) -> Result<f64> {
    check_non_negative("K", k)?;
    check_positive("Δ", delta)?;
    Ok((d as f64).sqrt() * k * delta / 2.0)
}

/// Theorem 3: the error of a plan of length n built from approximate maxima is at most
/// `n · √d · K · Δ / 2`.
///
/// # Errors
/// As [`lemma1_bound`].
pub fn theorem3_bound(n: usize, d: usize, k: f64, delta: f64) -> Result<f64> {
    Ok(n as f64 * lemma1_bound(d, k, delta)?)
}

/// The inverse of Theorem 3: the largest grid spacing whose plan error bound is `epsilon`,
///
/// ```text
/// Δ = 2ε / (n · √d · K).
/// ```
///
/// It is `f64::INFINITY` when the bound is 0 whatever Δ (d = 0, K = 0 or n = 0): one θ per
/// dimension then suffices.
///
/// # Errors
/// [`Error::InvalidParameter`] unless `epsilon` is finite and > 0 and `k` finite and ≥ 0.
///
/// ```
/// // A 1-D θ, K = 2, plans of 4 skills, target error 0.01:
/// let delta = intersect::delta_for_error(0.01, 4, 1, 2.0)?;
/// assert!((delta - 0.0025).abs() < 1e-15);
/// assert!((intersect::theorem3_bound(4, 1, 2.0, delta)? - 0.01).abs() < 1e-15);
/// # Ok::<(), intersect::Error>(())
/// ```
pub fn delta_for_error(epsilon: f64, n: usize, d: usize, k: f64) -> Result<f64> {
    check_positive("ε", epsilon)?;
    check_non_negative("K", k)?;
    let denominator = n as f64 * (d as f64).sqrt() * k;
    if denominator == 0.0 {
        Ok(f64::INFINITY)
    } else {
        let delta = 2.0 * epsilon / denominator;
        if delta.is_finite() {
            Ok(delta)
        } else {
            Err(Error::invalid_parameter(
                "ε",
                epsilon,
                "gives an unrepresentable grid spacing",
            ))
        }
    }
}

/// The covering radius of a cell-centred grid: the largest distance from a θ in the box to its
/// nearest grid point, `½·√(Σ_d h_d²)` for cell widths `h_d ≤ Δ`, so at most `√d·Δ/2`.
/// `K ·` this is the bound of Lemma 1 for the grid actually used.
pub fn covering_radius(grid: &Grid) -> f64 {
    0.5 * grid.spacing().iter().map(|h| h * h).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use pamdp_core::ThetaRange;

    #[test]
    fn bounds_match_hand_values() {
        assert_eq!(lemma1_bound(1, 2.0, 0.1).unwrap(), 0.1);
        assert!((lemma1_bound(4, 1.0, 0.5).unwrap() - 0.5).abs() < 1e-15);
        assert!((theorem3_bound(3, 4, 1.0, 0.5).unwrap() - 1.5).abs() < 1e-15);
        assert_eq!(lemma1_bound(0, 5.0, 0.1).unwrap(), 0.0);
    }

    #[test]
    fn delta_inverts_theorem3() {
        for (eps, n, d, k) in [(0.01, 1, 1, 1.0), (0.05, 3, 2, 0.7), (0.2, 10, 3, 12.0)] {
            let delta = delta_for_error(eps, n, d, k).unwrap();
            assert!((theorem3_bound(n, d, k, delta).unwrap() - eps).abs() < 1e-12);
        }
        assert_eq!(delta_for_error(0.1, 2, 1, 0.0).unwrap(), f64::INFINITY);
    }

    #[test]
    fn bad_inputs_are_refused() {
        let name = |r: Result<f64>| match r {
            Err(Error::InvalidParameter { name, .. }) => name,
            other => panic!("expected a refusal, got {other:?}"),
        };
        assert_eq!(name(lemma1_bound(1, -1.0, 0.1)), "K");
        assert_eq!(name(lemma1_bound(1, 1.0, 0.0)), "Δ");
        assert_eq!(name(theorem3_bound(1, 1, f64::NAN, 0.1)), "K");
        assert_eq!(name(delta_for_error(0.0, 1, 1, 1.0)), "ε");
        assert_eq!(name(delta_for_error(0.1, 1, 1, f64::INFINITY)), "K");
        assert_eq!(name(delta_for_error(1e308, 1, 1, 1e-308)), "ε");
    }

    #[test]
    fn covering_radius_is_within_the_lemma_radius() {
        let range = ThetaRange::new(vec![0.0, 0.0], vec![1.0, 0.35]).unwrap();
        let grid = range.grid(0.1).unwrap();
        // Cells are 0.1 × 0.0875: radius ½√(0.01 + 0.00765625).
        let r = covering_radius(&grid);
        assert!((r - 0.5 * (0.01f64 + 0.0875 * 0.0875).sqrt()).abs() < 1e-15);
        assert!(r <= 2f64.sqrt() * 0.1 / 2.0);
    }
}
