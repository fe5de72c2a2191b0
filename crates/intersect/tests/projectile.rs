//! The projectile example against its closed form.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../examples/projectile.rs"]
#[allow(dead_code)]
mod projectile;

use intersect::{BoostParams, BoostedClassifier, Intersection, theta_grid_search};
use projectile::{
    Basket, LaunchSite, Throw, analytic_lipschitz, analytic_optimum, closed_form_intersection,
    closed_form_slope, params, theta_range,
};

#[test]
fn the_closed_form_peaks_at_the_analytic_optimum() {
    let star = analytic_optimum();
    assert!(closed_form_slope(star).abs() < 1e-9);
    let m = closed_form_intersection(star);
    for d in [-0.05, -0.01, 0.01, 0.05] {
        assert!(closed_form_intersection(star + d) < m);
    }
    // A finite difference agrees with the closed-form slope.
    let h = 1e-6;
    for t in [0.2, 0.33, 0.45] {
        let fd = (closed_form_intersection(t + h) - closed_form_intersection(t - h)) / (2.0 * h);
        assert!((fd - closed_form_slope(t)).abs() < 1e-5, "θ = {t}");
    }
}

#[test]
fn the_best_grid_theta_lies_within_delta_of_the_analytic_optimum() {
    let inter = Intersection::new(&Throw, &Basket, &LaunchSite);
    let p = params();
    let found = theta_grid_search(&inter, &theta_range().unwrap(), &p).unwrap();
    let star = analytic_optimum();
    assert!(
        (found.best_theta[0] - star).abs() <= p.delta,
        "θ̃ = {} vs θ* = {star}",
        found.best_theta[0]
    );
    // m̃ is within Lemma 1's bound plus 3 standard errors of the true maximum.
    let m = closed_form_intersection(star);
    let bound = found.bound.unwrap();
    assert!((found.m_tilde - m).abs() <= bound + 3.0 * found.m_tilde_std_error);
    // K̂ from the common-random-numbers curve is close to the analytic K.
    let k = analytic_lipschitz();
    let khat = found.lipschitz.as_ref().unwrap().k;
    assert!((khat - k).abs() < 0.1 * k, "K̂ = {khat}, K = {k}");
    // Δ = 2ε/(n√d·K̂) for ε = 0.01, n = 4 inverts Theorem 3.
    let delta = found.delta_for(0.01, 4).unwrap().unwrap();
    assert!((delta - 2.0 * 0.01 / (4.0 * khat)).abs() < 1e-15);
    // The tolerance range holds θ* and every grid point in it is within tolerance.
    let ranges = found.ranges(0.05).unwrap();
    assert!(ranges[0].range.contains(&[star]));
    assert!(ranges[0].min >= found.m_tilde - 0.05);
}

#[test]
fn monte_carlo_agrees_with_the_closed_form_within_three_standard_errors() {
    let inter = Intersection::new(&Throw, &Basket, &LaunchSite);
    for (i, theta) in [0.1, 0.25, 0.3, 0.35, 0.38, 0.42, 0.5, 0.6]
        .into_iter()
        .enumerate()
    {
        let e = inter
            .estimate(&[theta], 4000, pamdp_core::rng::task_seed(99, i as u64))
            .unwrap();
        let truth = closed_form_intersection(theta);
        assert!(
            (e.value - truth).abs() <= 3.0 * e.std_error + 1e-12,
            "θ = {theta}: {} ± {} vs {truth}",
            e.value,
            e.std_error
        );
    }
}

#[test]
fn boosted_ranges_cover_the_optimum() {
    let inter = Intersection::new(&Throw, &Basket, &LaunchSite);
    let range = theta_range().unwrap();
    let (theta, labels) = inter.labelled_samples(&range, 2000, 11).unwrap();
    let model = BoostedClassifier::fit(theta.view(), &labels, &BoostParams::default()).unwrap();
    let ranges = model.ranges(&range, 0.01, 0.5).unwrap();
    let star = analytic_optimum();
    assert!(ranges[0].range.contains(&[star]), "{ranges:?}");
    // Where the closed form is above 0.5 — a band around θ* — the range lies (to a few Δ).
    let inside: Vec<f64> = (0..700)
        .map(|i| 0.05 + i as f64 * 0.001)
        .filter(|&t| closed_form_intersection(t) >= 0.5)
        .collect();
    let (lo, hi) = (inside[0], inside[inside.len() - 1]);
    assert!(
        (ranges[0].range.lower()[0] - lo).abs() < 0.04,
        "{lo} {:?}",
        ranges[0].range
    );
    assert!(
        (ranges[0].range.upper()[0] - hi).abs() < 0.04,
        "{hi} {:?}",
        ranges[0].range
    );
}

#[test]
fn two_stage_sampling_refines_only_near_the_maximum_and_finds_the_same_optimum() {
    let inter = Intersection::new(&Throw, &Basket, &LaunchSite);
    let p = intersect::SearchParams {
        pilot_samples: Some(200),
        common_random_numbers: false,
        ..params()
    };
    let found = theta_grid_search(&inter, &theta_range().unwrap(), &p).unwrap();
    let refined: Vec<usize> = (0..found.curve.len())
        .filter(|&i| found.curve.samples()[i] == 4000)
        .collect();
    // Every point has either the pilot's or the full count, and few have the full one.
    assert!(found.curve.samples().iter().all(|&n| n == 200 || n == 4000));
    assert!(
        !refined.is_empty() && refined.len() * 4 < found.curve.len(),
        "{}",
        refined.len()
    );
    assert!(refined.contains(&found.best));
    let star = analytic_optimum();
    assert!(
        (found.best_theta[0] - star).abs() <= 2.0 * p.delta,
        "θ̃ = {}",
        found.best_theta[0]
    );
    // The refined points are within 3 standard errors of the closed form.
    for &i in &refined {
        let t = found.curve.grid().point(i)[0];
        let (v, se) = (found.curve.values()[i], found.curve.std_errors()[i]);
        assert!(
            (v - closed_form_intersection(t)).abs() <= 3.0 * se + 1e-9,
            "θ = {t}"
        );
    }
}
