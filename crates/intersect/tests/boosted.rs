//! The gradient-boosted θ → "next skill can run" classifier and its ranges.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use intersect::{BoostParams, BoostedClassifier, Error, boosted_ranges};
use ndarray::Array2;
use pamdp_core::ThetaRange;
use rand::RngExt;

/// θ uniform on [0, 1]; the next skill runs when θ ∈ [0.3, 0.6], with 5 % of labels flipped.
fn step_data(n: usize, seed: u64) -> (Array2<f64>, Vec<bool>) {
    let mut rng = pamdp_core::rng::rng(seed);
    let mut theta = Array2::zeros((n, 1));
    let mut labels = Vec::with_capacity(n);
    for i in 0..n {
        let t: f64 = rng.random_range(0.0..1.0);
        theta[[i, 0]] = t;
        labels.push(((0.3..=0.6).contains(&t)) != rng.random_bool(0.05));
    }
    (theta, labels)
}

#[test]
fn a_noisy_step_is_recovered_as_one_range() {
    let (theta, labels) = step_data(2000, 1);
    let range = ThetaRange::interval(0.0, 1.0).unwrap();
    let (model, ranges) = boosted_ranges(
        theta.view(),
        &labels,
        &range,
        0.005,
        &BoostParams::default(),
    )
    .unwrap();
    assert_eq!(model.theta_dim(), 1);
    let best = &ranges[0];
    assert!((best.range.lower()[0] - 0.3).abs() < 0.02, "{best:?}");
    assert!((best.range.upper()[0] - 0.6).abs() < 0.02, "{best:?}");
    // Inside, the next skill runs 95 % of the time.
    assert!((best.mean - 0.95).abs() < 0.05, "{best:?}");
    // Spurious islands from label noise, if any, are small.
    for r in &ranges[1..] {
        assert!(r.range.upper()[0] - r.range.lower()[0] < 0.05, "{r:?}");
    }
    let p = model
        .predict_proba(
            Array2::from_shape_vec((2, 1), vec![0.45, 0.9])
                .unwrap()
                .view(),
        )
        .unwrap();
    assert!(p[0] > 0.8 && p[1] < 0.2, "{p:?}");
}

#[test]
fn the_model_is_the_same_with_one_and_two_threads() {
    let (theta, labels) = step_data(500, 2);
    let range = ThetaRange::interval(0.0, 1.0).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let m = BoostedClassifier::fit(theta.view(), &labels, &BoostParams::default()).unwrap();
            m.curve(&range, 0.01).unwrap()
        })
    };
    let (a, b) = (run(1), run(2));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(a.values()), bits(b.values()));
}

#[test]
fn bad_inputs_are_refused() {
    let (theta, labels) = step_data(50, 3);
    let p = BoostParams::default();
    assert!(matches!(
        BoostedClassifier::fit(theta.view(), &labels[..49], &p),
        Err(Error::DimensionMismatch {
            expected: 50,
            got: 49,
            ..
        })
    ));
    assert!(matches!(
        BoostedClassifier::fit(theta.view(), &[true; 50], &p),
        Err(Error::InvalidParameter { name, .. }) if name == "labels"
    ));
    assert!(matches!(
        BoostedClassifier::fit(Array2::zeros((0, 1)).view(), &[], &p),
        Err(Error::Empty(_))
    ));
    assert!(matches!(
        BoostedClassifier::fit(Array2::zeros((3, 0)).view(), &[true, false, true], &p),
        Err(Error::Empty(_))
    ));
    let mut bad = theta.clone();
    bad[[7, 0]] = f64::NAN;
    assert!(matches!(
        BoostedClassifier::fit(bad.view(), &labels, &p),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        BoostedClassifier::fit(theta.view(), &labels, &BoostParams { trees: 0, ..p.clone() }),
        Err(Error::InvalidParameter { name, .. }) if name == "trees"
    ));
    let model = BoostedClassifier::fit(theta.view(), &labels, &p).unwrap();
    assert!(matches!(
        model.predict_proba(Array2::zeros((2, 2)).view()),
        Err(Error::DimensionMismatch {
            expected: 1,
            got: 2,
            ..
        })
    ));
    let range = ThetaRange::interval(0.0, 1.0).unwrap();
    assert!(matches!(
        model.ranges(&range, 0.1, 1.5),
        Err(Error::InvalidParameter { name, .. }) if name == "threshold"
    ));
    assert!(matches!(model.curve(&range, -1.0), Err(Error::Core(_))));
}
