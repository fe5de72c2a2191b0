//! Lemma 1 on functions of known Lipschitz constant: the grid maximum is within √d·K·Δ/2 of the
//! true maximum, and the bound is attained by the worst case of the lemma's proof.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use intersect::{SearchParams, lemma1_bound, theta_grid_search};
use pamdp_core::ThetaRange;
use proptest::prelude::*;

/// f(θ) = max_k (h_k − K_k ‖θ − c_k‖): each cone is K_k-Lipschitz, so f is max_k K_k ≤ K
/// Lipschitz; with every apex c_k inside the box, the true maximum is max_j f(c_j).
#[derive(Clone, Debug)]
struct Cones {
    apexes: Vec<Vec<f64>>,
    heights: Vec<f64>,
    slopes: Vec<f64>,
}

impl Cones {
    fn eval(&self, theta: &[f64]) -> f64 {
        self.apexes
            .iter()
            .zip(&self.heights)
            .zip(&self.slopes)
            .map(|((c, h), k)| h - k * dist(theta, c))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn true_max(&self) -> f64 {
        self.apexes
            .iter()
            .map(|c| self.eval(c))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// A box, Δ (at most 25 points per dimension), K and cones with apexes in the box.
fn case(d: usize) -> impl Strategy<Value = (ThetaRange, f64, f64, Cones)> {
    let lowers = prop::collection::vec(-1.0..1.0f64, d);
    let widths = prop::collection::vec(0.2..2.0f64, d);
    (lowers, widths, 3usize..25, 0.1..20.0f64, 1usize..5).prop_flat_map(
        move |(lo, w, cells, k, n)| {
            let hi: Vec<f64> = lo.iter().zip(&w).map(|(l, w)| l + w).collect();
            let range = ThetaRange::new(lo.clone(), hi.clone()).unwrap();
            let wmax = w.iter().copied().fold(0.0, f64::max);
            let delta = wmax / cells as f64;
            let apex = lo.iter().zip(&hi).map(|(&l, &h)| l..=h).collect::<Vec<_>>();
            let cones = (
                prop::collection::vec(apex, n),
                prop::collection::vec(0.0..1.0f64, n),
                prop::collection::vec(0.0..=1.0f64, n),
            )
                .prop_map(move |(apexes, heights, fractions)| Cones {
                    apexes,
                    heights,
                    slopes: fractions.iter().map(|f| f * k).collect(),
                });
            (Just(range), Just(delta), Just(k), cones)
        },
    )
}

fn check_lemma1(
    range: &ThetaRange,
    delta: f64,
    k: f64,
    cones: &Cones,
) -> Result<(), TestCaseError> {
    let params = SearchParams {
        delta,
        lipschitz_constant: Some(k),
        bootstrap: 0,
        ..SearchParams::default()
    };
    let f = |t: &[f64]| cones.eval(t);
    let found = theta_grid_search(&f, range, &params).unwrap();
    let m = cones.true_max();
    let bound = lemma1_bound(range.dim(), k, delta).unwrap();
    prop_assert_eq!(found.bound, Some(bound));
    // The grid's own covering radius gives a bound at most Lemma 1's, and it holds too.
    let grid_bound = found.grid_bound.unwrap();
    prop_assert!(grid_bound <= bound * (1.0 + 1e-12));
    prop_assert!((m - found.m_tilde).abs() <= grid_bound + 1e-12);
    prop_assert!(
        found.m_tilde <= m + 1e-12,
        "grid max {} above true max {}",
        found.m_tilde,
        m
    );
    prop_assert!(
        (m - found.m_tilde).abs() <= bound + 1e-12,
        "|m̃ − m| = {} > bound {}",
        (m - found.m_tilde).abs(),
        bound
    );
    // The sampled slopes of an exact K-Lipschitz curve never exceed K.
    let khat = found.lipschitz.map(|l| l.k).unwrap_or(0.0);
    prop_assert!(khat <= k * (1.0 + 1e-9), "K̂ = {khat} > K = {k}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn lemma1_holds_in_one_dimension((range, delta, k, cones) in case(1)) {
        check_lemma1(&range, delta, k, &cones)?;
    }

    #[test]
    fn lemma1_holds_in_two_dimensions((range, delta, k, cones) in case(2)) {
        check_lemma1(&range, delta, k, &cones)?;
    }

    #[test]
    fn lemma1_holds_in_three_dimensions((range, delta, k, cones) in case(3)) {
        check_lemma1(&range, delta, k, &cones)?;
    }
}

/// The proof's worst case: from m̃ at the grid points the curve rises at rate K for √d·Δ/2
/// towards the point farthest from every grid point (a corner shared by 2ᵈ cells), and falls at
/// rate K after it. The grid sees only m̃; the true maximum is m̃ + √d·K·Δ/2.
#[test]
fn the_bound_is_attained_by_the_lemmas_worst_case() {
    for d in 1..=3 {
        let (delta, k, m_tilde) = (0.1, 4.0, 0.3);
        let range = ThetaRange::new(vec![0.0; d], vec![1.0; d]).unwrap();
        // Cell centres sit at 0.05, 0.15, …; 0.5 is a cell corner in every dimension.
        let corner = vec![0.5; d];
        let radius = (d as f64).sqrt() * delta / 2.0;
        let f = |t: &[f64]| m_tilde + (k * (radius - dist(t, &corner))).max(0.0);
        let params = SearchParams {
            delta,
            lipschitz_constant: Some(k),
            ..SearchParams::default()
        };
        let found = theta_grid_search(&f, &range, &params).unwrap();
        let m = f(&corner);
        let error = m - found.m_tilde;
        let bound = found.bound.unwrap();
        assert!((bound - lemma1_bound(d, k, delta).unwrap()).abs() < 1e-15);
        assert!(
            error <= bound + 1e-12,
            "d = {d}: error {error} > bound {bound}"
        );
        assert!(
            error >= bound / 2.0,
            "d = {d}: error {error} is less than half the bound {bound}"
        );
        // In fact the construction meets the bound up to rounding.
        assert!((error - bound).abs() < 1e-9, "d = {d}: {error} vs {bound}");
        // The feature hides between grid points, so the sampled curve is flat and K̂ ≈ 0: an
        // estimated K cannot see what the grid does not, which is why a known K can be given.
        let khat = found.lipschitz.unwrap().k;
        assert!(khat < 1e-9, "d = {d}: K̂ = {khat}");
    }
}
