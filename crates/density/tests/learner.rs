//! The pamdp-core stage implementation and MessagePack round trips.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use density::{DensityModel, EffectDensity, Kde, KdeEffectLearner, KdeParams};
use ndarray::{Array2, array};
use pamdp_core::{EffectLearner, EffectModel};

fn data(n: usize) -> (Array2<f64>, Array2<f64>) {
    let theta = Array2::from_shape_fn((n, 1), |(i, _)| i as f64 / n as f64);
    let next = Array2::from_shape_fn((n, 2), |(i, j)| {
        let t = theta[[i, 0]];
        let noise = (i as f64 * [0.618_034, 0.414_214][j]).fract() - 0.5;
        if j == 0 {
            3.0 * t + 0.1 * noise
        } else {
            1.0 + 0.2 * noise
        }
    });
    (theta, next)
}

#[test]
fn without_theta_the_learner_fits_the_plain_kde() {
    let (_, next) = data(100);
    let learner = KdeEffectLearner::default();
    let model = learner.learn(next.view(), None, &[4, 7], 3).unwrap();
    assert_eq!(model.variables(), &[4, 7]);
    assert_eq!(model.theta_dim(), 0);
    let kde = Kde::fit(next.view(), &KdeParams::default(), 3).unwrap();
    let x = array![1.5, 1.0];
    assert_eq!(
        model.log_density(x.view(), &[]),
        kde.log_density(&[1.5, 1.0]).unwrap()
    );
    let mut rng = pamdp_core::rng::rng(1);
    assert_eq!(model.sample(&[], &mut rng).len(), 2);
}

#[test]
fn with_theta_the_learner_fits_p_of_s_prime_given_theta() {
    let (theta, next) = data(120);
    let model = KdeEffectLearner::default()
        .learn(next.view(), Some(theta.view()), &[0, 1], 3)
        .unwrap();
    assert_eq!(model.theta_dim(), 1);
    // The effect's x follows 3θ: far more density on the curve than off it.
    let on = model.log_density(array![1.5, 1.0].view(), &[0.5]);
    let off = model.log_density(array![0.3, 1.0].view(), &[0.5]);
    assert!(on > off + 4.0, "{on} {off}");
    let mut rng = pamdp_core::rng::rng(2);
    let s = model.sample(&[0.5], &mut rng);
    assert!((s[0] - 1.5).abs() < 0.5, "{s:?}");
}

#[test]
fn bad_queries_through_the_trait_give_nan() {
    let (theta, next) = data(50);
    let model = KdeEffectLearner::default()
        .learn(next.view(), Some(theta.view()), &[0, 1], 3)
        .unwrap();
    assert!(model.log_density(array![1.0].view(), &[0.5]).is_nan());
    assert!(model.log_density(array![1.0, 1.0].view(), &[]).is_nan());
    let mut rng = pamdp_core::rng::rng(2);
    assert!(
        model
            .sample(&[0.1, 0.2], &mut rng)
            .iter()
            .all(|v| v.is_nan())
    );
}

#[test]
fn bad_input_becomes_a_typed_pamdp_error() {
    let (theta, next) = data(50);
    let l = KdeEffectLearner::default();
    assert!(matches!(
        l.learn(next.view(), None, &[0], 0),
        Err(pamdp_core::Error::DimensionMismatch {
            expected: 2,
            got: 1,
            ..
        })
    ));
    let mut nan = next.clone();
    nan[[2, 1]] = f64::NAN;
    assert!(matches!(
        l.learn(nan.view(), None, &[0, 1], 0),
        Err(pamdp_core::Error::NonFinite { .. })
    ));
    let empty = Array2::<f64>::zeros((0, 2));
    assert!(matches!(
        l.learn(empty.view(), None, &[0, 1], 0),
        Err(pamdp_core::Error::Empty(_))
    ));
    let bad = KdeEffectLearner {
        plain: KdeParams {
            folds: 0,
            ..Default::default()
        },
        ..Default::default()
    };
    assert!(matches!(
        bad.learn(next.view(), None, &[0, 1], 0),
        Err(pamdp_core::Error::InvalidParameter { .. })
    ));
    let short = theta.slice(ndarray::s![..5, ..]).to_owned();
    assert!(matches!(
        l.learn(next.view(), Some(short.view()), &[0, 1], 0),
        Err(pamdp_core::Error::DimensionMismatch { .. })
    ));
}

#[test]
fn models_round_trip_through_messagepack_unchanged() {
    let (theta, next) = data(80);
    let l = KdeEffectLearner::default();
    for t in [None, Some(theta.view())] {
        let model = l.fit(next.view(), t, &[2, 5], 9).unwrap();
        let bytes = rmp_serde::to_vec_named(&model).unwrap();
        let back: EffectDensity = rmp_serde::from_slice(&bytes).unwrap();
        assert_eq!(back, model);
        let th: &[f64] = if t.is_some() { &[0.3] } else { &[] };
        let x = array![0.9, 1.05];
        assert_eq!(
            back.log_density(x.view(), th).to_bits(),
            model.log_density(x.view(), th).to_bits()
        );
        let (mut r1, mut r2) = (pamdp_core::rng::rng(4), pamdp_core::rng::rng(4));
        assert_eq!(back.sample(th, &mut r1), model.sample(th, &mut r2));
        assert_eq!(
            matches!(back.model, DensityModel::Conditional(_)),
            t.is_some()
        );
    }
    let params = KdeEffectLearner::default();
    let bytes = rmp_serde::to_vec_named(&params).unwrap();
    assert_eq!(
        rmp_serde::from_slice::<KdeEffectLearner>(&bytes).unwrap(),
        params
    );
}

#[test]
fn damaged_model_files_are_refused_on_reading() {
    let (theta, next) = data(40);
    let l = KdeEffectLearner::default();
    for t in [None, Some(theta.view())] {
        let model = l.fit(next.view(), t, &[0, 1], 1).unwrap();
        let base: serde_json::Value = serde_json::to_value(&model).unwrap();
        assert_eq!(
            serde_json::from_value::<EffectDensity>(base.clone()).unwrap(),
            model
        );
        let with = |key: &str, value: serde_json::Value| {
            let mut v = base.clone();
            match &mut v["model"] {
                serde_json::Value::Object(m) => m.values_mut().next().unwrap()[key] = value,
                other => panic!("{other}"),
            }
            serde_json::from_value::<EffectDensity>(v)
        };
        let (dim, bw) = if t.is_some() {
            ("effect_dim", "effect_bandwidth")
        } else {
            ("dim", "bandwidth")
        };
        // A dimension that does not divide the samples, no dimension, a negative bandwidth.
        assert!(with(dim, serde_json::json!(3)).is_err());
        assert!(with(dim, serde_json::json!(0)).is_err());
        assert!(with(bw, serde_json::json!(-1.0)).is_err());
    }
}
