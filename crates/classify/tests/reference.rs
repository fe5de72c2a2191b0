//! Agreement with scikit-learn 1.9.1 (LIBSVM): SVM decision values and support sets, LIBSVM's
//! `sigmoid_train`, and `f_classif`. The numbers come from fixtures/classify/gen_fixtures.py.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use classify::{ClassWeight, Sigmoid, Svm, SvmParams};
use ndarray::Array2;
use serde_json::Value;

fn matrix(v: &Value) -> Array2<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    let (n, d) = (rows.len(), rows[0].len());
    Array2::from_shape_vec((n, d), rows.into_iter().flatten().collect()).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).unwrap()
}

fn bools(v: &Value) -> Vec<bool> {
    serde_json::from_value(v.clone()).unwrap()
}

/// Same data, C, γ and tolerance as scikit-learn's SVC: every decision value within 1e-3
/// relative (relative to max(|f|, 1), so values near the boundary are compared absolutely) and
/// the same support vectors, with and without shrinking.
#[test]
fn svm_matches_libsvm() {
    let fx: Value =
        serde_json::from_str(include_str!("../../../fixtures/classify/svm.json")).unwrap();
    assert_eq!(fx["versions"]["scikit-learn"], "1.9.1");
    let cases = fx["cases"].as_array().unwrap();
    for (case, shrinking) in cases.iter().flat_map(|c| [(c, true), (c, false)]) {
        let name = case["name"].as_str().unwrap();
        let x = matrix(&case["x"]);
        let y = bools(&case["y"]);
        let params = SvmParams {
            c: case["c"].as_f64().unwrap(),
            gamma: case["gamma"].as_f64().unwrap(),
            tol: case["tol"].as_f64().unwrap(),
            class_weight: match case["class_weight"].as_str().unwrap() {
                "balanced" => ClassWeight::Balanced,
                _ => ClassWeight::Uniform,
            },
            shrinking,
            ..SvmParams::default()
        };
        let svm = Svm::fit(x.view(), &y, &params).unwrap();
        let support: Vec<usize> = serde_json::from_value(case["support"].clone()).unwrap();
        assert_eq!(svm.support(), &support[..], "{name}: support set");
        for (set, key) in [
            (x.clone(), "decision_train"),
            (matrix(&case["test"]), "decision_test"),
        ] {
            let ours = svm.decision_function(set.view()).unwrap();
            for (i, (a, b)) in ours.iter().zip(floats(&case[key])).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-3 * b.abs().max(1.0),
                    "{name} {key}[{i}]: ours {a}, LIBSVM {b}"
                );
            }
        }
        let b = case["intercept"].as_f64().unwrap();
        assert!(
            (-svm.rho() - b).abs() <= 1e-3 * b.abs().max(1.0),
            "{name}: intercept"
        );
    }
}

/// Platt's A and B equal LIBSVM's sigmoid_train to 1e-9 on the same decision values.
#[test]
fn sigmoid_matches_libsvm_sigmoid_train() {
    let fx: Value =
        serde_json::from_str(include_str!("../../../fixtures/classify/sigmoid.json")).unwrap();
    for case in fx["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let s = Sigmoid::fit(&floats(&case["dec"]), &bools(&case["y"])).unwrap();
        let (a, b) = (case["a"].as_f64().unwrap(), case["b"].as_f64().unwrap());
        assert!(
            (s.a - a).abs() <= 1e-9 * a.abs().max(1.0),
            "{name}: A {} vs {a}",
            s.a
        );
        assert!(
            (s.b - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{name}: B {} vs {b}",
            s.b
        );
    }
}

/// F statistics equal scikit-learn's f_classif to 1e-9 relative.
#[test]
fn anova_matches_f_classif() {
    let fx: Value =
        serde_json::from_str(include_str!("../../../fixtures/classify/anova.json")).unwrap();
    let x = matrix(&fx["x"]);
    let f = classify::f_classif(x.view(), &bools(&fx["y"])).unwrap();
    for (j, (a, b)) in f.iter().zip(floats(&fx["f"])).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "F[{j}]: ours {a}, sklearn {b}"
        );
    }
    // The strongest two features by the fixture's F values.
    let top = classify::anova_top_k(x.view(), &bools(&fx["y"]), 2).unwrap();
    let mut order: Vec<usize> = (0..f.len()).collect();
    let fs = floats(&fx["f"]);
    order.sort_by(|&a, &b| fs[b].total_cmp(&fs[a]));
    let mut expect = order[..2].to_vec();
    expect.sort_unstable();
    assert_eq!(top, expect);
}

/// L1 logistic regression equals scikit-learn's (saga, tol 1e-12) at three penalties: the same
/// zero pattern, and coefficients within 1e-5.
#[test]
fn l1_logistic_matches_sklearn() {
    let fx: Value =
        serde_json::from_str(include_str!("../../../fixtures/classify/l1_logistic.json")).unwrap();
    let x = matrix(&fx["x"]);
    let y = bools(&fx["y"]);
    for fit in fx["fits"].as_array().unwrap() {
        let lambda = fit["lambda"].as_f64().unwrap();
        let m = classify::L1Logistic::fit(x.view(), &y, lambda).unwrap();
        let coef = floats(&fit["coef"]);
        for (j, (a, b)) in m.coef.iter().zip(&coef).enumerate() {
            assert_eq!(
                *a == 0.0,
                *b == 0.0,
                "λ {lambda}: zero pattern at {j}: {a} vs {b}"
            );
            assert!((a - b).abs() < 1e-5, "λ {lambda}: β[{j}] {a} vs {b}");
        }
        let b0 = fit["intercept"].as_f64().unwrap();
        assert!(
            (m.intercept - b0).abs() < 1e-5,
            "λ {lambda}: b {} vs {b0}",
            m.intercept
        );
    }
}
