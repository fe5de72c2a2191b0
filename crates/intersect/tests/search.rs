//! Edge cases of the grid search: unparameterized skills, one-point grids, sub-boxes, errors.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use intersect::{Error, SearchParams, theta_grid_search};
use pamdp_core::ThetaRange;

#[test]
fn an_unparameterized_skill_has_one_empty_theta_and_no_grid_error() {
    let f = |t: &[f64]| {
        assert!(t.is_empty());
        0.7
    };
    let params = SearchParams {
        lipschitz_constant: Some(3.0),
        ..SearchParams::default()
    };
    let found = theta_grid_search(&f, &ThetaRange::empty(), &params).unwrap();
    assert_eq!(found.curve.len(), 1);
    assert!(found.best_theta.is_empty());
    assert_eq!(found.m_tilde, 0.7);
    assert!(found.lipschitz.is_none());
    // d = 0: √0·K·Δ/2 = 0, for any plan length.
    assert_eq!(found.bound, Some(0.0));
    assert_eq!(found.plan_bound(5), Some(0.0));
}

#[test]
fn a_one_point_grid_has_no_k_estimate_and_so_no_bound() {
    let f = |t: &[f64]| t[0];
    let range = ThetaRange::interval(0.0, 0.5).unwrap();
    let found = theta_grid_search(
        &f,
        &range,
        &SearchParams {
            delta: 1.0,
            ..SearchParams::default()
        },
    )
    .unwrap();
    assert_eq!(found.curve.len(), 1);
    assert_eq!(found.best_theta, vec![0.25]);
    assert!(found.lipschitz.is_none() && found.bound.is_none() && found.plan_bound(2).is_none());
    assert_eq!(found.delta_for(0.1, 2).unwrap(), None);
}

#[test]
fn a_sub_box_is_searched_on_its_own_grid() {
    // f peaks at θ = (0.8, −0.2); searching only [0, 0.5] × [−1, 1] finds the box's best edge.
    let f = |t: &[f64]| -((t[0] - 0.8).powi(2) + (t[1] + 0.2).powi(2)).sqrt();
    let sub = ThetaRange::new(vec![0.0, -1.0], vec![0.5, 1.0]).unwrap();
    let found = theta_grid_search(
        &f,
        &sub,
        &SearchParams {
            delta: 0.05,
            ..SearchParams::default()
        },
    )
    .unwrap();
    assert_eq!(found.curve.grid().counts(), &[10, 40]);
    assert!((found.best_theta[0] - 0.475).abs() < 1e-12);
    assert!(
        (found.best_theta[1] + 0.225).abs() < 1e-12 || (found.best_theta[1] + 0.175).abs() < 1e-12
    );
    assert!(
        found
            .curve
            .points()
            .rows()
            .into_iter()
            .all(|p| sub.contains(&p.to_vec()))
    );
    // A cone of slope 1: the sampled K̂ is 1 up to rounding.
    assert!((found.lipschitz.unwrap().k - 1.0).abs() < 1e-9);
}

#[test]
fn bad_params_and_curves_are_refused_before_or_during_the_search() {
    let f = |t: &[f64]| t[0];
    let range = ThetaRange::interval(0.0, 1.0).unwrap();
    assert!(matches!(
        theta_grid_search(&f, &range, &SearchParams { delta: -1.0, ..SearchParams::default() }),
        Err(Error::InvalidParameter { name, .. }) if name == "delta"
    ));
    let nan_at_half = |t: &[f64]| if t[0] > 0.5 { f64::NAN } else { t[0] };
    assert!(matches!(
        theta_grid_search(&nan_at_half, &range, &SearchParams::default()),
        Err(Error::NonFinite { .. })
    ));
}
