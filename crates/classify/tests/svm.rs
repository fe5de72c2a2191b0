//! Invariants of the SMO solver.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use classify::{Svm, SvmParams};

/// Shrinking changes only the path: at a tight tolerance the support set and the decision
/// values are those of the unshrunk solver, for a hard (large C, large γ) problem.
#[test]
fn shrinking_gives_the_same_solution() {
    let (x, y) = common::calibration_data(600, 21);
    let base = SvmParams {
        c: 32.0,
        gamma: 4.0,
        tol: 1e-6,
        ..SvmParams::default()
    };
    let a = Svm::fit(x.view(), &y, &base).unwrap();
    let b = Svm::fit(
        x.view(),
        &y,
        &SvmParams {
            shrinking: false,
            ..base
        },
    )
    .unwrap();
    assert!(a.converged() && b.converged());
    assert_eq!(a.support(), b.support());
    let (fa, fb) = (
        a.decision_function(x.view()).unwrap(),
        b.decision_function(x.view()).unwrap(),
    );
    for (u, v) in fa.iter().zip(fb.iter()) {
        assert!((u - v).abs() < 1e-4 * v.abs().max(1.0), "{u} vs {v}");
    }
}

/// The KKT conditions hold at the solution: with f the decision value, y f ≥ 1 − tol for
/// α = 0, y f ≤ 1 + tol at the upper bound, and |y f − 1| ≤ tol for free α (up to the
/// tolerance of the stopping rule, here 1e-6, with room for rounding).
#[test]
fn solution_satisfies_kkt() {
    let (x, y) = common::calibration_data(400, 22);
    let p = SvmParams {
        c: 2.0,
        gamma: 1.0,
        tol: 1e-6,
        class_weight: classify::ClassWeight::Uniform,
        ..SvmParams::default()
    };
    let m = Svm::fit(x.view(), &y, &p).unwrap();
    let f = m.decision_function(x.view()).unwrap();
    let mut alpha = vec![0.0; y.len()];
    for (&i, &c) in m.support().iter().zip(m.dual_coef()) {
        alpha[i] = c.abs();
    }
    for i in 0..y.len() {
        let yf = if y[i] { f[i] } else { -f[i] };
        if alpha[i] == 0.0 {
            assert!(yf >= 1.0 - 1e-5, "α = 0 at {i}: y f = {yf}");
        } else if alpha[i] >= p.c {
            assert!(yf <= 1.0 + 1e-5, "α = C at {i}: y f = {yf}");
        } else {
            assert!((yf - 1.0).abs() <= 1e-5, "free α at {i}: y f = {yf}");
        }
    }
}

/// The probabilistic SVM's model (trained on the shared f32 kernel matrix) is the plain SVM (f64
/// kernel) to the stopping tolerance, and its sigmoid gives P > ½ where f is well above 0.
#[test]
fn probabilistic_svm_uses_the_same_svm() {
    let (x, y) = common::calibration_data(500, 23);
    let p = SvmParams {
        tol: 1e-6,
        ..SvmParams::default()
    };
    let plain = Svm::fit(x.view(), &y, &p).unwrap();
    let prob = classify::ProbabilisticSvm::fit(x.view(), &y, &p, 5, 1).unwrap();
    assert_eq!(plain.support(), prob.svm.support());
    let (fa, fb) = (
        plain.decision_function(x.view()).unwrap(),
        prob.svm.decision_function(x.view()).unwrap(),
    );
    for (u, v) in fa.iter().zip(fb.iter()) {
        assert!((u - v).abs() < 1e-4 * v.abs().max(1.0), "{u} vs {v}");
    }
    let pr = prob.predict_proba(x.view()).unwrap();
    for (f, q) in fa.iter().zip(pr.iter()) {
        if *f > 1.0 {
            assert!(*q > 0.5);
        } else if *f < -1.0 {
            assert!(*q < 0.5);
        }
    }
}

/// The probabilistic fit (six SMO runs in parallel over one lazily filled kernel matrix) gives
/// bit-identical models with 1 and 2 threads.
#[test]
fn probabilistic_svm_is_thread_count_independent() {
    let (x, y) = common::calibration_data(600, 29);
    let p = SvmParams::default();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| classify::ProbabilisticSvm::fit(x.view(), &y, &p, 5, 3).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one, two);
    assert_eq!(one.sigmoid.a.to_bits(), two.sigmoid.a.to_bits());
    assert!(one.sigmoid.a < 0.0);
}
