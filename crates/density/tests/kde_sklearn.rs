//! Log-densities and cross-validation scores against scikit-learn's `KernelDensity`
//! (fixtures/density/kde.json, made by fixtures/density/gen_kde.py; versions recorded there).
//!
//! The fixture carries scikit-learn's values and a brute-force float64 log-sum-exp over all
//! kernel terms. Ours must equal the brute-force value everywhere, and scikit-learn's wherever
//! scikit-learn itself is exact (its kd-tree loses precision for some small-bandwidth queries,
//! by up to 70 % of the log-density here; the fixture flags those).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{assert_rel, matrix, vector};
use density::{Kde, KdeParams};

fn fixture() -> serde_json::Value {
    serde_json::from_str(include_str!("../../../fixtures/density/kde.json")).unwrap()
}

#[test]
fn fixture_records_the_reference_versions() {
    let f = fixture();
    assert_eq!(f["versions"]["scikit-learn"], "1.9.1");
}

fn check_cases(cases: &serde_json::Value, standardize: bool, tolerance: f64) {
    for case in cases.as_array().unwrap() {
        let data = matrix(&case["data"]);
        let queries = matrix(&case["queries"]);
        for v in case["values"].as_array().unwrap() {
            let h = v["bandwidth"].as_f64().unwrap();
            let sklearn = vector(&v["log_density"]);
            let exact = vector(&v["exact"]);
            let agree: Vec<bool> = serde_json::from_value(v["sklearn_exact"].clone()).unwrap();
            // Most queries are ones where scikit-learn is exact, so the comparison has teeth.
            assert!(agree.iter().filter(|a| **a).count() * 5 >= agree.len() * 4);
            let params = KdeParams {
                standardize,
                tolerance,
                ..Default::default()
            };
            let kde = Kde::with_bandwidth(data.view(), h, &params).unwrap();
            let got = kde.log_densities(queries.view()).unwrap();
            for (i, g) in got.iter().enumerate() {
                let what = format!("{} h={h} query {i}", case["name"]);
                assert_rel(*g, exact[i], 1e-9, &what);
                if agree[i] {
                    assert_rel(*g, sklearn[i], 1e-9, &format!("{what} (scikit-learn)"));
                }
                // The single-point path agrees with the batch path.
                let one = kde.log_density(queries.row(i).as_slice().unwrap()).unwrap();
                assert_eq!(one, *g, "{what}");
            }
        }
    }
}

#[test]
fn kernel_sum_equals_sklearn_without_standardization() {
    check_cases(&fixture()["raw"], false, 1e-12);
}

#[test]
fn kernel_sum_equals_sklearn_without_cutoff() {
    check_cases(&fixture()["raw"], false, 0.0);
}

#[test]
fn standardized_density_equals_sklearn_on_standardized_data_with_jacobian() {
    check_cases(&fixture()["standardized"], true, 1e-12);
}

#[test]
fn cv_scores_equal_grid_search_cv() {
    for case in fixture()["cv"].as_array().unwrap() {
        let data = matrix(&case["data"]);
        let params = KdeParams {
            bandwidths: vector(&case["bandwidths"]),
            folds: case["folds"].as_u64().unwrap() as usize,
            shuffle: false,
            standardize: false,
            ..Default::default()
        };
        let sel = Kde::select_bandwidth(data.view(), &params, 0).unwrap();
        let sklearn = vector(&case["mean_test_score"]);
        let exact = vector(&case["exact_mean_test_score"]);
        let agree: Vec<bool> = serde_json::from_value(case["sklearn_exact"].clone()).unwrap();
        for (k, g) in sel.scores.iter().enumerate() {
            let what = format!("{} cv score {k}", case["name"]);
            assert_rel(*g, exact[k], 1e-9, &what);
            if agree[k] {
                assert_rel(*g, sklearn[k], 1e-9, &format!("{what} (scikit-learn)"));
            }
        }
        assert_eq!(
            sel.bandwidth,
            case["exact_best_bandwidth"].as_f64().unwrap()
        );
        assert_eq!(sel.bandwidth, case["best_bandwidth"].as_f64().unwrap());
        assert_eq!(sel.folds, params.folds);
    }
}
