//! The precondition learner through pamdp-core's traits: selection, calibration, model files.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use classify::{
    GridParams, PreconditionClassifier, Selection, StabilityParams, SvmLearnerParams,
    SvmPreconditionLearner,
};
use ndarray::{Array2, Axis, concatenate};
use pamdp_core::{PreconditionLearner, PreconditionModel};

fn fast_all() -> SvmLearnerParams {
    SvmLearnerParams {
        selection: Selection::All,
        ..SvmLearnerParams::fast()
    }
}

/// Calibration on a problem with known P(y | x) = σ(3(r₀² − ‖x‖²)), x uniform on [−2, 2]²,
/// classes balanced (r₀² = 8/π), 2,000 training points (all used), default class weights and
/// the fast grid: the expected Brier score of the predicted probabilities,
/// E[(p̂ − y)²] = E[(p̂ − p)²] + E[p(1 − p)] over 4,000 test points, is within 10 % of the
/// Bayes-optimal E[p(1 − p)].
#[test]
fn brier_score_within_ten_percent_of_bayes() {
    let (x, y) = common::calibration_data(2000, 1);
    let (pos, neg) = common::split(&x, &y);
    let params = SvmLearnerParams {
        max_per_class: 2000,
        ..fast_all()
    };
    let learner = SvmPreconditionLearner::new(params).unwrap();
    let model = learner.learn(pos.view(), neg.view(), 5).unwrap();
    let (test, _) = common::calibration_data(4000, 2);
    let p_hat = model.probabilities(test.view());
    let (mut brier, mut bayes) = (0.0, 0.0);
    for (row, &q) in test.outer_iter().zip(p_hat.iter()) {
        let p = common::p_true(row.as_slice().unwrap());
        brier += (q - p) * (q - p) + p * (1.0 - p);
        bayes += p * (1.0 - p);
    }
    let (brier, bayes) = (brier / 4000.0, bayes / 4000.0);
    assert!(brier <= 1.10 * bayes, "Brier {brier} vs Bayes {bayes}");
}

/// Stability selection inside the learner: the model reads the informative variables only.
#[test]
fn learner_selects_informative_variables() {
    let (x, y) = common::sparse_problem(800, 5, 4);
    let (pos, neg) = common::split(&x, &y);
    let learner = SvmPreconditionLearner::new(SvmLearnerParams::fast()).unwrap();
    let model = learner.learn(pos.view(), neg.view(), 3).unwrap();
    assert_eq!(model.variables(), &[0, 1]);
    // Well inside each class, probabilities are on the right side of 1/2.
    assert!(model.probability(ndarray::array![1.5, -2.0, 0.0, 0.0, 0.0].view()) > 0.8);
    assert!(model.probability(ndarray::array![-1.5, 2.0, 9.0, 9.0, 9.0].view()) < 0.2);
}

/// ANOVA top-k keeps the k best variables.
#[test]
fn learner_with_anova_keeps_k_variables() {
    let (x, y) = common::sparse_problem(400, 6, 6);
    let (pos, neg) = common::split(&x, &y);
    let params = SvmLearnerParams {
        selection: Selection::AnovaTopK { k: 2 },
        ..SvmLearnerParams::fast()
    };
    let model = SvmPreconditionLearner::new(params)
        .unwrap()
        .fit(pos.view(), neg.view(), 1)
        .unwrap();
    assert_eq!(model.variables_list(), vec![0, 1]);
}

trait Vars {
    fn variables_list(&self) -> Vec<usize>;
}
impl Vars for PreconditionClassifier {
    fn variables_list(&self) -> Vec<usize> {
        PreconditionModel::variables(self).to_vec()
    }
}

/// A model written with MessagePack and JSON and read back gives bit-identical predictions.
#[test]
fn model_reloads_to_identical_predictions() {
    let (x, y) = common::calibration_data(600, 9);
    let (pos, neg) = common::split(&x, &y);
    let model = SvmPreconditionLearner::new(fast_all())
        .unwrap()
        .fit(pos.view(), neg.view(), 2)
        .unwrap();
    let bytes = rmp_serde::to_vec(&model).unwrap();
    let back: PreconditionClassifier = rmp_serde::from_slice(&bytes).unwrap();
    assert_eq!(back, model);
    // JSON (text) is exact to the last bit or two of a float; MessagePack is bit-exact.
    let json = serde_json::to_string(&model).unwrap();
    let back_json: PreconditionClassifier = serde_json::from_str(&json).unwrap();
    let (test, _) = common::calibration_data(500, 10);
    let a = model.probabilities(test.view());
    let b = back.probabilities(test.view());
    let c = back_json.probabilities(test.view());
    for i in 0..a.len() {
        assert_eq!(a[i].to_bits(), b[i].to_bits());
        assert!((a[i] - c[i]).abs() < 1e-12);
    }
}

/// The learner gives the same model with 1 and 2 threads.
#[test]
fn learner_is_thread_count_independent() {
    let (x, y) = common::sparse_problem(300, 3, 12);
    let (pos, neg) = common::split(&x, &y);
    let learner = SvmPreconditionLearner::new(SvmLearnerParams::fast()).unwrap();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| learner.fit(pos.view(), neg.view(), 77).unwrap())
    };
    assert_eq!(run(1), run(2));
}

/// One class only is the common case of a partition that ran from every state seen: the
/// learner returns the constant model (N₊ + 1)/(N₊ + 2), reading no variable.
#[test]
fn one_class_falls_back_to_constant() {
    let (x, _) = common::calibration_data(50, 3);
    let none = Array2::<f64>::zeros((0, 2));
    let learner = SvmPreconditionLearner::new(fast_all()).unwrap();
    let m = learner.fit(x.view(), none.view(), 0).unwrap();
    assert!(matches!(m, PreconditionClassifier::Constant { .. }));
    assert_eq!(m.probability(ndarray::array![0.0, 0.0].view()), 51.0 / 52.0);
    assert!(PreconditionModel::variables(&m).is_empty());
    let m = learner.fit(none.view(), x.view(), 0).unwrap();
    assert_eq!(m.probability(ndarray::array![0.0, 0.0].view()), 1.0 / 52.0);
}

/// Fewer samples of a class than folds: the learner lowers the folds to that count.
#[test]
fn fewer_samples_than_folds_lowers_the_folds() {
    let (x, y) = common::calibration_data(200, 4);
    let (pos, neg) = common::split(&x, &y);
    let two = pos.select(Axis(0), &[0, 1]);
    let params = SvmLearnerParams {
        grid: GridParams {
            folds: 5,
            ..SvmLearnerParams::fast().grid
        },
        ..fast_all()
    };
    let m = SvmPreconditionLearner::new(params)
        .unwrap()
        .fit(two.view(), neg.view(), 0)
        .unwrap();
    assert!(matches!(m, PreconditionClassifier::Svm { .. }));
    // A single positive is too few for any classifier: the constant model.
    let one = pos.select(Axis(0), &[0]);
    let m = SvmPreconditionLearner::new(fast_all())
        .unwrap()
        .fit(one.view(), neg.view(), 0)
        .unwrap();
    assert!(matches!(m, PreconditionClassifier::Constant { .. }));
}

/// NaN in either set is refused, naming the set, row and column.
#[test]
fn nan_is_refused() {
    let (x, y) = common::calibration_data(100, 5);
    let (mut pos, neg) = common::split(&x, &y);
    pos[[3, 1]] = f64::NAN;
    let learner = SvmPreconditionLearner::new(fast_all()).unwrap();
    match learner.fit(pos.view(), neg.view(), 0) {
        Err(classify::ClassifyError::NonFinite {
            what, row, column, ..
        }) => {
            assert_eq!((what.as_str(), row, column), ("positives", 3, 1));
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    // Through the trait, it is a pamdp-core stage error.
    assert!(matches!(
        learner.learn(pos.view(), neg.view(), 0),
        Err(pamdp_core::Error::Stage { .. })
    ));
}

/// Sets of different widths are refused.
#[test]
fn width_mismatch_is_refused() {
    let a = Array2::<f64>::zeros((5, 3));
    let b = Array2::<f64>::zeros((5, 2));
    let learner = SvmPreconditionLearner::new(fast_all()).unwrap();
    assert!(matches!(
        learner.fit(a.view(), b.view(), 0),
        Err(classify::ClassifyError::DimensionMismatch { .. })
    ));
}

/// A zero-variance variable is harmless: the scaler keeps std = 1 (it maps to 0) and the model
/// still separates the classes on the other variable.
#[test]
fn zero_variance_variable_is_harmless() {
    let (x, y) = common::calibration_data(400, 6);
    let x = concatenate(
        Axis(1),
        &[x.view(), Array2::from_elem((400, 1), 7.0).view()],
    )
    .unwrap();
    let (pos, neg) = common::split(&x, &y);
    let m = SvmPreconditionLearner::new(fast_all())
        .unwrap()
        .fit(pos.view(), neg.view(), 0)
        .unwrap();
    let PreconditionClassifier::Svm { scaler, .. } = &m else {
        panic!("expected an SVM model")
    };
    assert_eq!(scaler.std()[2], 1.0);
    assert!(m.probability(ndarray::array![0.0, 0.0, 7.0].view()) > 0.9);
    assert!(m.probability(ndarray::array![1.9, 1.9, 7.0].view()) < 0.1);
}

/// A state too short for the selected variables gives an error (NaN through the trait).
#[test]
fn short_state_is_an_error() {
    let (x, y) = common::calibration_data(200, 7);
    let (pos, neg) = common::split(&x, &y);
    let m = SvmPreconditionLearner::new(fast_all())
        .unwrap()
        .fit(pos.view(), neg.view(), 0)
        .unwrap();
    assert!(matches!(
        m.try_probability(ndarray::array![0.0].view()),
        Err(classify::ClassifyError::DimensionMismatch { .. })
    ));
    assert!(m.probability(ndarray::array![0.0].view()).is_nan());
}

/// Bad hyperparameters are refused before any work.
#[test]
fn bad_params_are_refused() {
    let bad = [
        SvmLearnerParams {
            max_per_class: 1,
            ..SvmLearnerParams::default()
        },
        SvmLearnerParams {
            selection: Selection::AnovaTopK { k: 0 },
            ..SvmLearnerParams::default()
        },
        SvmLearnerParams {
            selection: Selection::Stability(StabilityParams {
                threshold: 1.5,
                ..StabilityParams::default()
            }),
            ..SvmLearnerParams::default()
        },
        SvmLearnerParams {
            grid: GridParams {
                cs: vec![],
                ..GridParams::default()
            },
            ..SvmLearnerParams::default()
        },
        SvmLearnerParams {
            grid: GridParams {
                gammas: vec![-1.0],
                ..GridParams::default()
            },
            ..SvmLearnerParams::default()
        },
        SvmLearnerParams {
            grid: GridParams {
                folds: 1,
                ..GridParams::default()
            },
            ..SvmLearnerParams::default()
        },
    ];
    for p in bad {
        assert!(
            matches!(
                SvmPreconditionLearner::new(p.clone()),
                Err(classify::ClassifyError::InvalidParameter { .. })
            ),
            "{p:?}"
        );
    }
    assert!(
        SvmLearnerParams::default().check().is_ok() && SvmLearnerParams::fast().check().is_ok()
    );
    assert!(SvmLearnerParams::coffee().check().is_ok());
    assert_eq!(
        SvmLearnerParams::coffee().selection,
        Selection::AnovaTopK { k: 4 }
    );
}

/// A disc-shaped precondition has no linear signal, so stability selection keeps nothing; the
/// learner then keeps every variable and the SVM still finds the disc.
#[test]
fn no_linear_signal_keeps_every_variable() {
    let (x, y) = common::calibration_data(800, 13);
    let (pos, neg) = common::split(&x, &y);
    let m = SvmPreconditionLearner::new(SvmLearnerParams::fast())
        .unwrap()
        .fit(pos.view(), neg.view(), 3)
        .unwrap();
    assert_eq!(PreconditionModel::variables(&m), &[0, 1]);
    assert!(m.probability(ndarray::array![0.0, 0.0].view()) > 0.9);
    assert!(m.probability(ndarray::array![1.9, 1.9].view()) < 0.1);
}

/// No rows at all, or rows without columns, are refused as empty.
#[test]
fn empty_input_is_refused() {
    let learner = SvmPreconditionLearner::new(fast_all()).unwrap();
    let none = Array2::<f64>::zeros((0, 3));
    assert!(matches!(
        learner.fit(none.view(), none.view(), 0),
        Err(classify::ClassifyError::Empty(_))
    ));
    let no_cols = Array2::<f64>::zeros((4, 0));
    assert!(matches!(
        learner.fit(no_cols.view(), no_cols.view(), 0),
        Err(classify::ClassifyError::Empty(_))
    ));
}
