//! Every bad-input path of the raw APIs returns its typed error.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use classify::{
    ClassWeight, ClassifyError, GridParams, L1Logistic, ProbabilisticSvm, Scaler, Sigmoid,
    StabilityParams, Svm, SvmParams, WrapperParams, anova_top_k, f_classif, stability_selection,
    stratified_folds, svm_grid_search, wrapper_selection,
};
use ndarray::{Array2, array};

#[test]
fn one_class_is_a_typed_error_in_the_raw_svm() {
    let x = array![[0.0, 1.0], [1.0, 0.0], [2.0, 2.0]];
    let err = Svm::fit(x.view(), &[true, true, true], &SvmParams::default()).unwrap_err();
    assert!(matches!(
        err,
        ClassifyError::OneClass {
            present: "positive",
            count: 3,
            ..
        }
    ));
    let err = f_classif(x.view(), &[false, false, false]).unwrap_err();
    assert!(matches!(
        err,
        ClassifyError::OneClass {
            present: "negative",
            ..
        }
    ));
    assert!(matches!(
        L1Logistic::fit(x.view(), &[true; 3], 0.1),
        Err(ClassifyError::OneClass { .. })
    ));
}

#[test]
fn nan_is_a_typed_error_everywhere() {
    let x = array![[0.0, 1.0], [f64::NAN, 0.0], [2.0, 2.0], [1.0, 1.0]];
    let y = [true, false, true, false];
    let nan_at = |e: ClassifyError| {
        matches!(
            e,
            ClassifyError::NonFinite {
                row: 1,
                column: 0,
                ..
            }
        )
    };
    assert!(nan_at(
        Svm::fit(x.view(), &y, &SvmParams::default()).unwrap_err()
    ));
    assert!(nan_at(Scaler::fit(x.view()).unwrap_err()));
    assert!(nan_at(f_classif(x.view(), &y).unwrap_err()));
    assert!(nan_at(
        svm_grid_search(x.view(), &y, &GridParams::default(), 0).unwrap_err()
    ));
    let ok = array![[0.0, 1.0], [1.0, 0.0]];
    let m = Svm::fit(ok.view(), &[true, false], &SvmParams::default()).unwrap();
    assert!(matches!(
        m.decision_function(array![[f64::INFINITY, 0.0]].view()),
        Err(ClassifyError::NonFinite { .. })
    ));
    assert!(matches!(
        Sigmoid::fit(&[0.0, f64::NAN], &[true, false]),
        Err(ClassifyError::NonFinite { row: 1, .. })
    ));
}

#[test]
fn fewer_samples_than_folds_is_a_typed_error() {
    let y = [true, true, false, false, false, false];
    assert!(matches!(
        stratified_folds(&y, 3, 0),
        Err(ClassifyError::TooFewSamples {
            class: "positive",
            count: 2,
            folds: 3,
            ..
        })
    ));
    let x = Array2::from_shape_fn((6, 1), |(i, _)| i as f64);
    assert!(matches!(
        ProbabilisticSvm::fit(x.view(), &y, &SvmParams::default(), 5, 0),
        Err(ClassifyError::TooFewSamples { .. })
    ));
    assert!(matches!(
        svm_grid_search(x.view(), &y, &GridParams::default(), 0),
        Err(ClassifyError::TooFewSamples { .. })
    ));
}

#[test]
fn shapes_are_checked() {
    let x = array![[0.0, 1.0], [1.0, 0.0]];
    assert!(matches!(
        Svm::fit(x.view(), &[true], &SvmParams::default()),
        Err(ClassifyError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        Svm::fit(
            Array2::<f64>::zeros((0, 2)).view(),
            &[],
            &SvmParams::default()
        ),
        Err(ClassifyError::Empty(_))
    ));
    let m = Svm::fit(x.view(), &[true, false], &SvmParams::default()).unwrap();
    assert!(matches!(
        m.decision_function(array![[0.0, 1.0, 2.0]].view()),
        Err(ClassifyError::DimensionMismatch {
            expected: 2,
            got: 3,
            ..
        })
    ));
    let s = Scaler::fit(x.view()).unwrap();
    assert!(matches!(
        s.transform(array![[1.0]].view()),
        Err(ClassifyError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        Sigmoid::fit(&[1.0, 2.0], &[true]),
        Err(ClassifyError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        Sigmoid::fit(&[], &[]),
        Err(ClassifyError::Empty(_))
    ));
    let (x, y) = common::sparse_problem(30, 2, 1);
    assert!(matches!(
        wrapper_selection(x.view(), &y, Some(&[5]), &WrapperParams::default(), 0),
        Err(ClassifyError::DimensionMismatch { got: 5, .. })
    ));
}

#[test]
fn bad_hyperparameters_are_refused() {
    let x = array![[0.0], [1.0], [2.0], [3.0]];
    let y = [true, false, true, false];
    for p in [
        SvmParams {
            c: 0.0,
            ..SvmParams::default()
        },
        SvmParams {
            gamma: f64::NAN,
            ..SvmParams::default()
        },
        SvmParams {
            tol: -1.0,
            ..SvmParams::default()
        },
        SvmParams {
            cache_mb: 0.0,
            ..SvmParams::default()
        },
        SvmParams {
            class_weight: ClassWeight::Manual {
                positive: 1.0,
                negative: 0.0,
            },
            ..SvmParams::default()
        },
    ] {
        assert!(matches!(
            Svm::fit(x.view(), &y, &p),
            Err(ClassifyError::InvalidParameter { .. })
        ));
    }
    assert!(matches!(
        stratified_folds(&y, 1, 0),
        Err(ClassifyError::InvalidParameter { .. })
    ));
    assert!(matches!(
        anova_top_k(x.view(), &y, 0),
        Err(ClassifyError::InvalidParameter { .. })
    ));
    assert!(matches!(
        L1Logistic::fit(x.view(), &y, -1.0),
        Err(ClassifyError::InvalidParameter { .. })
    ));
    for p in [
        StabilityParams {
            resamples: 0,
            ..StabilityParams::default()
        },
        StabilityParams {
            scaling: 1.0,
            ..StabilityParams::default()
        },
        StabilityParams {
            sample_fraction: 0.0,
            ..StabilityParams::default()
        },
        StabilityParams {
            c: -2.0,
            ..StabilityParams::default()
        },
    ] {
        assert!(matches!(
            stability_selection(x.view(), &y, &p, 0),
            Err(ClassifyError::InvalidParameter { .. })
        ));
    }
    for p in [
        WrapperParams {
            folds: 1,
            ..WrapperParams::default()
        },
        WrapperParams {
            gamma: Some(0.0),
            ..WrapperParams::default()
        },
        WrapperParams {
            tolerance: f64::NAN,
            ..WrapperParams::default()
        },
    ] {
        assert!(matches!(
            wrapper_selection(x.view(), &y, None, &p, 0),
            Err(ClassifyError::InvalidParameter { .. })
        ));
    }
}

/// A zero-variance feature: the scaler keeps std = 1 and maps it to 0.
#[test]
fn scaler_zero_variance_fallback() {
    let x = array![[1.0, 5.0], [3.0, 5.0]];
    let s = Scaler::fit(x.view()).unwrap();
    assert_eq!(s.std(), &[1.0, 1.0]);
    assert_eq!(
        s.transform(x.view()).unwrap(),
        array![[-1.0, 0.0], [1.0, 0.0]]
    );
}

/// Folds are stratified: each fold holds ⌊n_c/k⌋ or ⌈n_c/k⌉ of each class.
#[test]
fn folds_are_stratified() {
    let y: Vec<bool> = (0..53).map(|i| i % 4 == 0).collect();
    let fold = stratified_folds(&y, 5, 3).unwrap();
    for f in 0..5 {
        let pos = (0..53).filter(|&i| fold[i] == f && y[i]).count();
        let neg = (0..53).filter(|&i| fold[i] == f && !y[i]).count();
        assert!((2..=3).contains(&pos), "fold {f}: {pos} positives of 14");
        assert!((7..=8).contains(&neg), "fold {f}: {neg} negatives of 39");
    }
}

/// The grid search gives identical results with 1 and 2 threads, and its best point is the
/// maximum of its scores.
#[test]
fn grid_search_is_thread_count_independent() {
    let (x, y) = common::calibration_data(300, 3);
    let params = GridParams {
        cs: vec![0.5, 4.0],
        gammas: vec![0.25, 2.0],
        ..GridParams::default()
    };
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| svm_grid_search(x.view(), &y, &params, 4).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a, b);
    let max = a.points.iter().map(|p| p.score).fold(0.0, f64::max);
    assert_eq!(a.best_point().score, max);
    assert_eq!(a.points.len(), 4);
}

/// Platt's sigmoid maps larger decision values to larger probabilities when the positives have
/// the larger values, and P is in (0, 1).
#[test]
fn sigmoid_is_monotone_and_bounded() {
    let dec: Vec<f64> = (0..40).map(|i| f64::from(i) / 4.0 - 5.0).collect();
    let y: Vec<bool> = (0..40).map(|i| i >= 18 || i % 7 == 0).collect();
    let s = Sigmoid::fit(&dec, &y).unwrap();
    assert!(s.a < 0.0);
    let p: Vec<f64> = [-50.0, -1.0, 0.0, 1.0, 50.0]
        .iter()
        .map(|&f| s.probability(f))
        .collect();
    assert!(p.windows(2).all(|w| w[0] < w[1]) || p[4] == 1.0);
    assert!(p.iter().all(|&v| (0.0..=1.0).contains(&v)));
}

#[test]
fn a_kept_variable_past_the_state_is_a_typed_error() {
    let pos = array![[0.0, 1.0], [0.1, 1.1], [0.2, 0.9]];
    let neg = array![[2.0, 1.0], [2.1, 1.1], [1.9, 0.9]];
    let learner =
        classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast()).unwrap();
    let err = learner
        .fit_keeping(pos.view(), neg.view(), &[0, 2], 0)
        .unwrap_err();
    assert!(
        matches!(&err, ClassifyError::InvalidParameter { name, .. } if name == "keep"),
        "{err}"
    );
    // Within the state, the kept variable is read whatever the selection chose.
    let fit = learner
        .fit_keeping(pos.view(), neg.view(), &[1], 0)
        .unwrap();
    assert!(pamdp_core::PreconditionModel::variables(&fit).contains(&1));
}

#[test]
fn fitting_on_no_variable_or_one_past_the_state_is_a_typed_error() {
    let pos = array![[0.0, 1.0], [0.1, 1.1], [0.2, 0.9]];
    let neg = array![[2.0, 1.0], [2.1, 1.1], [1.9, 0.9]];
    let learner =
        classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast()).unwrap();
    for bad in [&[][..], &[0, 2][..]] {
        let err = learner.fit_on(pos.view(), neg.view(), bad, 0).unwrap_err();
        assert!(
            matches!(&err, ClassifyError::InvalidParameter { name, .. } if name == "variables"),
            "{bad:?}: {err}"
        );
    }
    let fit = learner.fit_on(pos.view(), neg.view(), &[1], 0).unwrap();
    assert_eq!(pamdp_core::PreconditionModel::variables(&fit), &[1]);
}
