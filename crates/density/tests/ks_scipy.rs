//! The two-sample KS test against scipy's `ks_2samp` and `kstwo` (fixtures/density/ks.json, made
//! by fixtures/density/gen_ks.py; versions recorded there).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::vector;
use density::{DensityError, KsMethod, ks_2samp};

fn fixture() -> serde_json::Value {
    serde_json::from_str(include_str!("../../../fixtures/density/ks.json")).unwrap()
}

fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-6 * want.abs().max(1e-6)
}

fn samples(case: &serde_json::Value) -> (Vec<f64>, Vec<f64>) {
    if let Some(l) = case.get("lattice") {
        let (n1, n2) = (
            l[0].as_u64().unwrap() as usize,
            l[1].as_u64().unwrap() as usize,
        );
        let a = (0..n1)
            .map(|i| ((i * 7919) % n1) as f64 / n1 as f64)
            .collect();
        let b = (0..n2)
            .map(|j| ((j * 104729) % n2) as f64 / n2 as f64 * 1.02 + 0.003)
            .collect();
        (a, b)
    } else {
        (vector(&case["a"]), vector(&case["b"]))
    }
}

#[test]
fn fixture_records_the_reference_versions() {
    assert_eq!(fixture()["versions"]["scipy"], "1.17.1");
}

#[test]
fn statistic_and_pvalue_equal_scipy_in_every_mode() {
    let mut checked = 0;
    for case in fixture()["ks_2samp"].as_array().unwrap() {
        let (a, b) = samples(case);
        for (key, method) in [
            ("exact", KsMethod::Exact),
            ("asymp", KsMethod::Asymptotic),
            ("auto", KsMethod::Auto),
        ] {
            let Some(want) = case.get(key) else { continue };
            let r = ks_2samp(&a, &b, method).unwrap();
            let (ws, wp) = (
                want["statistic"].as_f64().unwrap(),
                want["pvalue"].as_f64().unwrap(),
            );
            let what = format!("n = ({}, {}) {key}", a.len(), b.len());
            assert!(close(r.statistic, ws), "{what}: D {} vs {ws}", r.statistic);
            assert!(close(r.pvalue, wp), "{what}: p {} vs {wp}", r.pvalue);
            // Order of the samples does not matter.
            let s = ks_2samp(&b, &a, method).unwrap();
            assert_eq!(
                (s.statistic, s.pvalue),
                (r.statistic, r.pvalue),
                "{what} swapped"
            );
            checked += 1;
        }
    }
    assert!(checked >= 30);
}

#[test]
fn bad_samples_are_refused() {
    assert!(matches!(
        ks_2samp(&[], &[1.0], KsMethod::Auto),
        Err(DensityError::Empty { .. })
    ));
    assert!(matches!(
        ks_2samp(&[1.0, f64::NAN], &[1.0], KsMethod::Auto),
        Err(DensityError::NonFinite {
            row: 1,
            column: 0,
            ..
        })
    ));
    // Infinities are ordinary (extreme) values.
    let r = ks_2samp(
        &[f64::NEG_INFINITY, 0.0],
        &[1.0, f64::INFINITY],
        KsMethod::Exact,
    )
    .unwrap();
    assert_eq!(r.statistic, 1.0);
}

#[test]
fn auto_is_exact_up_to_ten_thousand_values() {
    let a: Vec<f64> = (0..50).map(f64::from).collect();
    let b: Vec<f64> = (0..60).map(|i| f64::from(i) * 0.9).collect();
    assert_eq!(
        ks_2samp(&a, &b, KsMethod::Auto).unwrap().method,
        KsMethod::Exact
    );
    assert_eq!(
        ks_2samp(&a, &b, KsMethod::Asymptotic).unwrap().method,
        KsMethod::Asymptotic
    );
}
