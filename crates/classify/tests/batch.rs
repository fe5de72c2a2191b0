//! Batch probabilities (`PreconditionModel::probabilities`) against the per-state values.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use classify::{PreconditionClassifier, Selection, SvmLearnerParams, SvmPreconditionLearner};
use ndarray::{Array2, array};
use pamdp_core::PreconditionModel;
use rand::RngExt;

fn per_state(m: &PreconditionClassifier, states: &Array2<f64>) -> Vec<f64> {
    states.outer_iter().map(|s| m.probability(s)).collect()
}

fn assert_same(batch: &[f64], single: &[f64]) {
    assert_eq!(batch.len(), single.len());
    for (i, (b, s)) in batch.iter().zip(single).enumerate() {
        if s.is_nan() {
            assert!(b.is_nan(), "row {i}: {b} vs NaN");
        } else {
            assert!((b - s).abs() <= 1e-12, "row {i}: {b} vs {s}");
            // The same arithmetic in the same order: equal bit for bit.
            assert_eq!(b.to_bits(), s.to_bits(), "row {i}");
        }
    }
}

#[test]
fn batch_probabilities_equal_the_per_state_ones() {
    // A model that reads variables 0 and 1 of five, so the batch must gather them.
    let (x, y) = common::sparse_problem(600, 5, 4);
    let (pos, neg) = common::split(&x, &y);
    let m = SvmPreconditionLearner::new(SvmLearnerParams::fast())
        .unwrap()
        .fit(pos.view(), neg.view(), 3)
        .unwrap();
    assert_eq!(m.variables(), &[0, 1]);
    let PreconditionClassifier::Svm { svm, .. } = &m else {
        panic!("expected an SVM model");
    };
    assert!(svm.support().len() > 10);
    // 1,100 states (more than one block, the last one partial), a few of them bad.
    let mut r = pamdp_core::rng::rng(9);
    let mut states = Array2::from_shape_fn((1100, 5), |_| r.random_range(-6.0..6.0));
    states[[3, 0]] = f64::NAN;
    states[[700, 1]] = f64::INFINITY;
    states[[701, 4]] = f64::NAN; // not a selected variable: no effect
    let single = per_state(&m, &states);
    assert!(single[3].is_nan() && single[700].is_nan() && !single[701].is_nan());
    assert_same(m.probabilities(states.view()).as_slice().unwrap(), &single);
    // A column-major view and an empty batch.
    let f = states.t().to_owned();
    assert_same(m.probabilities(f.t()).as_slice().unwrap(), &single);
    assert_eq!(m.probabilities(states.slice(ndarray::s![..0, ..])).len(), 0);
    // States too short for a selected variable are NaN, as one by one.
    let short = array![[0.5], [1.0]];
    assert!(m.probabilities(short.view()).iter().all(|p| p.is_nan()));
    assert!(per_state(&m, &short).iter().all(|p| p.is_nan()));
}

#[test]
fn batch_probabilities_do_not_depend_on_the_thread_count() {
    let (x, y) = common::calibration_data(400, 1);
    let (pos, neg) = common::split(&x, &y);
    let params = SvmLearnerParams {
        selection: Selection::All,
        ..SvmLearnerParams::fast()
    };
    let m = SvmPreconditionLearner::new(params)
        .unwrap()
        .fit(pos.view(), neg.view(), 5)
        .unwrap();
    let (test, _) = common::calibration_data(2000, 2);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| m.probabilities(test.view()).to_vec())
    };
    let (a, b) = (run(1), run(2));
    assert_same(&a, &b);
    assert_same(&a, &per_state(&m, &test));
    // Inside the disc the probability is high, far outside it low.
    let far = array![[0.0, 0.0], [1.95, 1.95]];
    let p = m.probabilities(far.view());
    assert!(p[0] > 0.9 && p[1] < 0.1, "{p}");
}

#[test]
fn a_constant_model_gives_its_probability_for_every_row() {
    let pos = array![[0.0, 0.0]];
    let neg = array![[1.0, 1.0], [2.0, 2.0]];
    let m = SvmPreconditionLearner::new(SvmLearnerParams::fast())
        .unwrap()
        .fit(pos.view(), neg.view(), 1)
        .unwrap();
    // Laplace's rule: (1 + 1)/(3 + 2).
    let states = array![[0.0, 0.0], [f64::NAN, 5.0], [9.0, 9.0]];
    assert_eq!(m.probabilities(states.view()).to_vec(), vec![0.4; 3]);
    assert_eq!(per_state(&m, &states), vec![0.4; 3]);
}
