//! Feature selection finds the informative features of problems where they are known.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use classify::{
    StabilityParams, WrapperParams, stability_selected, stability_selection, wrapper_selection,
};

/// y depends on x₀ and x₁ only; x₂…x₅ are noise. Stability selection keeps exactly {0, 1}:
/// the informative features are selected in (nearly) every resample and the noise ones in few.
#[test]
fn stability_selection_keeps_informative_and_drops_noise() {
    let (x, y) = common::sparse_problem(600, 6, 3);
    let params = StabilityParams {
        resamples: 200,
        ..StabilityParams::default()
    };
    let st = stability_selection(x.view(), &y, &params, 11).unwrap();
    assert_eq!(st.selected, vec![0, 1], "frequencies {:?}", st.frequencies);
    assert!(st.frequencies[0] > 0.95 && st.frequencies[1] > 0.95);
    for j in 2..6 {
        assert!(
            st.frequencies[j] < 0.55,
            "noise feature {j}: {}",
            st.frequencies[j]
        );
    }
}

/// Stopping once every decision is settled selects what the full run selects, on problems
/// whose noise features sit near the threshold as well as far from it, at thresholds from 0
/// to 0.9; on the clear problem it runs just over half the resamples (a feature selected in
/// every resample is settled once its count exceeds 0.55 of them).
#[test]
fn settled_stability_selection_selects_what_the_full_run_selects() {
    for (n, d, seed) in [(600, 6, 3), (120, 5, 4), (60, 8, 6), (300, 4, 5)] {
        let (x, y) = common::sparse_problem(n, d, seed);
        for threshold in [0.0, 0.2, 0.55, 0.9] {
            let params = StabilityParams {
                resamples: 100,
                threshold,
                ..StabilityParams::default()
            };
            let full = stability_selection(x.view(), &y, &params, 11).unwrap();
            let (selected, run) = stability_selected(x.view(), &y, &params, 11).unwrap();
            assert_eq!(
                selected, full.selected,
                "n {n}, d {d}, threshold {threshold}: frequencies {:?}",
                full.frequencies
            );
            assert!(run <= params.resamples);
        }
    }
    let (x, y) = common::sparse_problem(600, 6, 3);
    let params = StabilityParams {
        resamples: 500,
        ..StabilityParams::default()
    };
    let full = stability_selection(x.view(), &y, &params, 11).unwrap();
    let (selected, run) = stability_selected(x.view(), &y, &params, 11).unwrap();
    assert_eq!(selected, full.selected);
    assert!(
        run < 400,
        "ran {run} of 500 resamples; frequencies {:?}",
        full.frequencies
    );
}

/// The same seed gives the same frequencies with 1 and 2 threads.
#[test]
fn stability_selection_is_thread_count_independent() {
    let (x, y) = common::sparse_problem(300, 4, 5);
    let params = StabilityParams {
        resamples: 40,
        ..StabilityParams::default()
    };
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| stability_selection(x.view(), &y, &params, 9).unwrap())
    };
    assert_eq!(run(1), run(2));
}

/// A constant feature never gets a non-zero coefficient.
#[test]
fn stability_selection_never_selects_a_constant_feature() {
    let (mut x, y) = common::sparse_problem(300, 3, 8);
    x.column_mut(2).fill(4.2);
    let params = StabilityParams {
        resamples: 30,
        threshold: 0.0,
        ..StabilityParams::default()
    };
    let st = stability_selection(x.view(), &y, &params, 1).unwrap();
    assert_eq!(st.frequencies[2], 0.0);
}

/// The wrapper drops the noise features and keeps the informative ones.
#[test]
fn wrapper_keeps_informative_features() {
    let (x, y) = common::sparse_problem(300, 4, 21);
    let kept = wrapper_selection(x.view(), &y, None, &WrapperParams::default(), 4).unwrap();
    assert!(kept.contains(&0) && kept.contains(&1), "kept {kept:?}");
    assert!(kept.len() <= 3, "kept {kept:?}");
}

/// Constant features are never kept, however many there are; the informative ones are found
/// as among the informative features alone. All features constant: the first stays.
#[test]
fn wrapper_never_keeps_constant_features() {
    let (x, y) = common::sparse_problem(200, 2, 21);
    let mut wide = ndarray::Array2::from_elem((200, 502), 1.0);
    wide.column_mut(0).assign(&x.column(0));
    wide.column_mut(501).assign(&x.column(1));
    let kept = wrapper_selection(wide.view(), &y, None, &WrapperParams::default(), 4).unwrap();
    let narrow = wrapper_selection(x.view(), &y, None, &WrapperParams::default(), 4).unwrap();
    let expect: Vec<usize> = narrow
        .iter()
        .map(|&j| if j == 0 { 0 } else { 501 })
        .collect();
    assert_eq!(kept, expect);
    let flat = ndarray::Array2::from_elem((200, 5), 2.0);
    let kept = wrapper_selection(flat.view(), &y, Some(&[3, 1]), &WrapperParams::default(), 4);
    assert_eq!(kept.unwrap(), vec![1]);
}

/// A constant feature has F = 0 (the documented fallback for scikit-learn's NaN).
#[test]
fn anova_constant_feature_is_zero() {
    let (mut x, y) = common::sparse_problem(100, 3, 2);
    x.column_mut(1).fill(-3.0);
    let f = classify::f_classif(x.view(), &y).unwrap();
    assert_eq!(f[1], 0.0);
    assert!(f[0] > 10.0);
}

/// Refitting on the variables an earlier fit read plus one more, on the same rows and seed,
/// skips the selection and gives the model `fit_keeping` with that one kept gives: the
/// selection on the same rows would choose within them again.
#[test]
fn fit_on_a_superset_of_the_selection_equals_fit_keeping() {
    use pamdp_core::PreconditionModel;
    let (x, y) = common::sparse_problem(240, 5, 9);
    let pos = x.select(
        ndarray::Axis(0),
        &(0..240).filter(|&i| y[i]).collect::<Vec<_>>(),
    );
    let neg = x.select(
        ndarray::Axis(0),
        &(0..240).filter(|&i| !y[i]).collect::<Vec<_>>(),
    );
    let learner =
        classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast()).unwrap();
    let first = learner.fit(pos.view(), neg.view(), 4).unwrap();
    let read = first.variables().to_vec();
    assert_eq!(read, vec![0, 1]);
    let kept = learner
        .fit_keeping(pos.view(), neg.view(), &[4], 4)
        .unwrap();
    let on = learner
        .fit_on(pos.view(), neg.view(), &[0, 1, 4], 4)
        .unwrap();
    assert_eq!(on, kept);
    assert_eq!(on.variables(), &[0, 1, 4]);
}
