//! The conditional KDE p(s′ | θ): reference values (fixtures/density/conditional.json, a
//! brute-force numpy computation by fixtures/density/gen_conditional.py), sampling, bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{assert_rel, matrix, vector};
use density::{ConditionalKde, ConditionalKdeParams, DensityError};
use ndarray::{Array2, array};

fn fixture() -> serde_json::Value {
    serde_json::from_str(include_str!("../../../fixtures/density/conditional.json")).unwrap()
}

#[test]
fn log_densities_equal_the_numpy_reference() {
    let f = fixture();
    let (theta, effect) = (matrix(&f["theta"]), matrix(&f["effect"]));
    let (qt, qe) = (matrix(&f["query_theta"]), matrix(&f["query_effect"]));
    for v in f["values"].as_array().unwrap() {
        let (ht, hs) = (
            v["theta_bandwidth"].as_f64().unwrap(),
            v["effect_bandwidth"].as_f64().unwrap(),
        );
        let m = ConditionalKde::with_bandwidths(
            effect.view(),
            theta.view(),
            ht,
            hs,
            &ConditionalKdeParams::default(),
        )
        .unwrap();
        for (i, want) in vector(&v["log_density"]).into_iter().enumerate() {
            let got = m
                .log_density(qe.row(i).as_slice().unwrap(), qt.row(i).as_slice().unwrap())
                .unwrap();
            assert_rel(got, want, 1e-9, &format!("h = ({ht}, {hs}) query {i}"));
        }
    }
}

#[test]
fn cv_scores_equal_the_numpy_reference() {
    let f = fixture();
    let (theta, effect) = (matrix(&f["theta"]), matrix(&f["effect"]));
    let cv = &f["cv"];
    let params = ConditionalKdeParams {
        theta_bandwidths: vector(&cv["theta_bandwidths"]),
        effect_bandwidths: vector(&cv["effect_bandwidths"]),
        folds: 3,
        shuffle: false,
        ..Default::default()
    };
    let sel = ConditionalKde::select_bandwidths(effect.view(), theta.view(), &params, 0).unwrap();
    let want: Vec<Vec<f64>> = serde_json::from_value(cv["scores"].clone()).unwrap();
    let (mut bi, mut bj) = (0, 0);
    for i in 0..want.len() {
        for j in 0..want[i].len() {
            assert_rel(
                sel.scores[i][j],
                want[i][j],
                1e-9,
                &format!("score ({i}, {j})"),
            );
            if want[i][j] > want[bi][bj] {
                (bi, bj) = (i, j);
            }
        }
    }
    assert_eq!(sel.theta_bandwidth, params.theta_bandwidths[bi]);
    assert_eq!(sel.effect_bandwidth, params.effect_bandwidths[bj]);
}

fn curve(n: usize) -> (Array2<f64>, Array2<f64>) {
    let theta = Array2::from_shape_fn((n, 1), |(i, _)| 1.57 * i as f64 / (n - 1) as f64);
    let effect = Array2::from_shape_fn((n, 1), |(i, _)| {
        5.0 * theta[[i, 0]].cos() + 0.1 * ((i as f64 * 0.618_034).fract() - 0.5)
    });
    (theta, effect)
}

#[test]
fn density_integrates_to_one_over_s_prime_for_each_theta() {
    let (theta, effect) = curve(80);
    let m = ConditionalKde::fit(
        effect.view(),
        theta.view(),
        &ConditionalKdeParams::default(),
        1,
    )
    .unwrap();
    for th in [0.1, 0.9, 1.5, 4.0] {
        let (lo, hi, steps) = (-10.0, 15.0, 50_000);
        let dx = (hi - lo) / steps as f64;
        let total: f64 = (0..steps)
            .map(|i| m.density(&[lo + (i as f64 + 0.5) * dx], &[th]).unwrap() * dx)
            .sum();
        assert!((total - 1.0).abs() < 1e-6, "θ = {th}: {total}");
    }
}

#[test]
fn samples_given_theta_follow_the_curve_and_are_seeded() {
    let (theta, effect) = curve(200);
    let m = ConditionalKde::fit(
        effect.view(),
        theta.view(),
        &ConditionalKdeParams::default(),
        1,
    )
    .unwrap();
    for th in [0.2, 0.8, 1.3] {
        let s = m.sample_n(&[th], 2000, 3).unwrap();
        assert_eq!(s, m.sample_n(&[th], 2000, 3).unwrap());
        let mean = s.column(0).mean().unwrap();
        assert!((mean - 5.0 * f64::cos(th)).abs() < 0.15, "θ = {th}: {mean}");
    }
}

#[test]
fn batch_draws_are_the_single_draws_bit_for_bit() {
    let (theta, effect) = curve(150);
    let m = ConditionalKde::with_bandwidths(
        effect.view(),
        theta.view(),
        0.2,
        0.3,
        &ConditionalKdeParams::default(),
    )
    .unwrap();
    for th in [0.0, 0.7, 5.0] {
        let batch = m
            .sample_batch(&[th], 300, &mut pamdp_core::rng::rng(8))
            .unwrap();
        let mut r = pamdp_core::rng::rng(8);
        for row in batch.outer_iter() {
            let single = m.sample(&[th], &mut r).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(row.as_slice().unwrap()), bits(&single));
        }
        assert_eq!(batch, m.sample_n(&[th], 300, 8).unwrap());
    }
    assert_eq!(
        m.sample_batch(&[0.1], 0, &mut pamdp_core::rng::rng(1))
            .unwrap()
            .dim(),
        (0, m.effect_dim())
    );
    assert!(matches!(
        m.sample_batch(&[0.1, 0.2], 5, &mut pamdp_core::rng::rng(1)),
        Err(DensityError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        m.sample_batch(&[f64::NAN], 5, &mut pamdp_core::rng::rng(1)),
        Err(DensityError::NonFinite { .. })
    ));
}

#[test]
fn batch_draws_choose_components_by_their_theta_weights() {
    // θ = 0, 1 standardize to t = −1, 1; θ = 0.25 to −0.5. With h_θ = 1 the weights are
    // exp(−0.25/2) and exp(−2.25/2), so the first pair is chosen with probability e/(1 + e).
    let theta = array![[0.0], [1.0]];
    let effect = array![[0.0], [100.0]];
    let m = ConditionalKde::with_bandwidths(
        effect.view(),
        theta.view(),
        1.0,
        0.01,
        &ConditionalKdeParams::default(),
    )
    .unwrap();
    let n = 20_000;
    let s = m
        .sample_batch(&[0.25], n, &mut pamdp_core::rng::rng(5))
        .unwrap();
    let first = s.column(0).iter().filter(|&&v| v < 50.0).count() as f64 / n as f64;
    let p = std::f64::consts::E / (1.0 + std::f64::consts::E);
    assert!(
        (first - p).abs() < 3.0 * (p * (1.0 - p) / n as f64).sqrt(),
        "{first} vs {p}"
    );
    // h_s = 0.01 standardized = 0.5 in original units (the effect scale is 50).
    let near: Vec<f64> = s.column(0).iter().copied().filter(|v| *v < 50.0).collect();
    let sd = (near.iter().map(|v| v * v).sum::<f64>() / near.len() as f64).sqrt();
    assert!((sd - 0.5).abs() < 0.02, "{sd}");
}

#[test]
fn constant_theta_reduces_to_the_plain_kde_choice_of_h_s() {
    let (_, effect) = curve(60);
    let theta = Array2::from_elem((60, 1), 0.7);
    let p = ConditionalKdeParams::default();
    let sel = ConditionalKde::select_bandwidths(effect.view(), theta.view(), &p, 2).unwrap();
    // Every h_θ scores the same, so the largest is chosen.
    assert_eq!(sel.theta_bandwidth, 1.0);
    assert!(sel.scores.iter().all(|row| row == &sel.scores[0]));
}

#[test]
fn bad_input_is_refused() {
    let p = ConditionalKdeParams::default();
    let (theta, effect) = curve(20);
    let short = theta.slice(ndarray::s![..10, ..]).to_owned();
    assert!(matches!(
        ConditionalKde::fit(effect.view(), short.view(), &p, 0),
        Err(DensityError::DimensionMismatch {
            expected: 20,
            got: 10,
            ..
        })
    ));
    let mut nan = theta.clone();
    nan[[4, 0]] = f64::NAN;
    assert!(matches!(
        ConditionalKde::fit(effect.view(), nan.view(), &p, 0),
        Err(DensityError::NonFinite { row: 4, .. })
    ));
    let empty = Array2::<f64>::zeros((0, 1));
    assert!(matches!(
        ConditionalKde::fit(empty.view(), empty.view(), &p, 0),
        Err(DensityError::Empty { .. })
    ));
    let one = array![[1.0]];
    assert!(matches!(
        ConditionalKde::fit(one.view(), one.view(), &p, 0),
        Err(DensityError::TooFewSamples { .. })
    ));
    let bad = ConditionalKdeParams {
        folds: 1,
        ..Default::default()
    };
    assert!(matches!(
        ConditionalKde::fit(effect.view(), theta.view(), &bad, 0),
        Err(DensityError::InvalidParameter { .. })
    ));
    let m = ConditionalKde::fit(effect.view(), theta.view(), &p, 0).unwrap();
    assert!(matches!(
        m.log_density(&[1.0], &[1.0, 2.0]),
        Err(DensityError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        m.sample(&[f64::NAN], &mut pamdp_core::rng::rng(0)),
        Err(DensityError::NonFinite { .. })
    ));
}

#[test]
fn cross_validation_is_identical_with_one_and_two_threads() {
    let (theta, effect) = curve(150);
    let p = ConditionalKdeParams::default();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                ConditionalKde::select_bandwidths(effect.view(), theta.view(), &p, 4).unwrap()
            })
    };
    let (a, b) = (run(1), run(2));
    let bits = |s: &density::ConditionalSelection| {
        s.scores
            .iter()
            .flatten()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
}
