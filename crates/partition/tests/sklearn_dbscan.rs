//! DBSCAN against scikit-learn 1.9.1: the fixtures in `fixtures/partition/dbscan_fixtures.json`
//! were written by `fixtures/partition/gen_dbscan.py` (versions recorded in the file).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::collections::HashMap;

use ndarray::Array2;
use partition::DbscanParams;
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixtures {
    versions: HashMap<String, String>,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    eps: f64,
    min_samples: usize,
    data: Vec<Vec<f64>>,
    labels: Vec<i64>,
    core: Vec<bool>,
    ambiguous_border_points: Option<usize>,
}

fn fixtures() -> Fixtures {
    serde_json::from_str(include_str!(
        "../../../fixtures/partition/dbscan_fixtures.json"
    ))
    .unwrap()
}

fn matrix(rows: &[Vec<f64>]) -> Array2<f64> {
    let d = rows[0].len();
    Array2::from_shape_vec((rows.len(), d), rows.concat()).unwrap()
}

/// Whether `a` and `b` are the same labelling up to a renaming of clusters (noise fixed).
fn same_up_to_renaming(a: &[i64], b: &[i64]) -> bool {
    let mut ab = HashMap::new();
    let mut ba = HashMap::new();
    a.len() == b.len()
        && a.iter().zip(b).all(|(&x, &y)| {
            (x == -1) == (y == -1)
                && *ab.entry(x).or_insert(y) == y
                && *ba.entry(y).or_insert(x) == x
        })
}

#[test]
fn fixtures_come_from_the_recorded_scikit_learn() {
    let f = fixtures();
    assert_eq!(f.versions["scikit-learn"], "1.9.1");
    // The border-point order is exercised: several cases hold points within ε of core points of
    // two clusters.
    let shared: usize = f
        .cases
        .iter()
        .filter_map(|c| c.ambiguous_border_points)
        .sum();
    assert!(shared >= 20, "only {shared} shared border points");
}

#[test]
fn labels_and_core_points_equal_scikit_learn() {
    for case in fixtures().cases {
        let data = matrix(&case.data);
        let params = DbscanParams {
            eps: case.eps,
            min_samples: case.min_samples,
        };
        let c = params.check().unwrap().fit(data.view()).unwrap();
        assert_eq!(c.core(), case.core.as_slice(), "{}: core points", case.name);
        let ours = c.sklearn_labels();
        assert!(
            same_up_to_renaming(&ours, &case.labels),
            "{}: labels differ",
            case.name
        );
        // scikit-learn numbers clusters in the order its search finds them, and so do we.
        assert_eq!(ours, case.labels, "{}: cluster numbers", case.name);
        let expected_clusters = case.labels.iter().max().map_or(0, |&m| (m + 1) as usize);
        assert_eq!(c.n_clusters(), expected_clusters, "{}", case.name);
    }
}

#[test]
fn every_point_noise_is_a_result_not_an_error() {
    let case = fixtures()
        .cases
        .into_iter()
        .find(|c| c.name == "all_noise")
        .unwrap();
    let c = DbscanParams {
        eps: case.eps,
        min_samples: case.min_samples,
    }
    .check()
    .unwrap()
    .fit(matrix(&case.data).view())
    .unwrap();
    assert!(c.all_noise());
    assert_eq!(c.noise().len(), case.data.len());
}

#[test]
fn result_does_not_depend_on_the_thread_count() {
    let case = fixtures()
        .cases
        .into_iter()
        .find(|c| c.name == "touching_dense_2d")
        .unwrap();
    let data = matrix(&case.data);
    let dbscan = DbscanParams {
        eps: case.eps,
        min_samples: case.min_samples,
    }
    .check()
    .unwrap();
    let run = |threads: usize| common::on_threads(threads, || dbscan.fit(data.view()).unwrap());
    assert_eq!(run(1), run(2));
}
