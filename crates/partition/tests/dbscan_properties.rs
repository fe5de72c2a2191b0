//! DBSCAN against a brute-force transcription of scikit-learn's algorithm on random data.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use ndarray::Array2;
use partition::DbscanParams;
use proptest::prelude::*;

/// scikit-learn's DBSCAN with O(n²) neighbourhoods: core iff |N_ε(i)| ≥ min (i included), then
/// the depth-first search of `dbscan_inner`.
fn brute_force(data: &Array2<f64>, eps: f64, min: usize) -> (Vec<i64>, Vec<bool>) {
    let n = data.nrows();
    let nb: Vec<Vec<usize>> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| {
                    let d: f64 = data
                        .row(i)
                        .iter()
                        .zip(data.row(j))
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum();
                    d <= eps * eps
                })
                .collect()
        })
        .collect();
    let core: Vec<bool> = nb.iter().map(|v| v.len() >= min).collect();
    let mut labels = vec![-1i64; n];
    let mut label = 0;
    for s in 0..n {
        if labels[s] != -1 || !core[s] {
            continue;
        }
        let mut stack = vec![s];
        while let Some(i) = stack.pop() {
            if labels[i] != -1 {
                continue;
            }
            labels[i] = label;
            if core[i] {
                stack.extend(nb[i].iter().copied().filter(|&v| labels[v] == -1));
            }
        }
        label += 1;
    }
    (labels, core)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn equals_the_brute_force_reference(
        n in 1usize..120,
        d in 1usize..5,
        eps in 0.05f64..0.6,
        min in 1usize..8,
        seed in any::<u64>(),
    ) {
        use rand::RngExt;
        let mut r = pamdp_core::rng::rng(seed);
        // Points on a coarse grid, so that ties at distance exactly ε and duplicates occur.
        let data = Array2::from_shape_fn((n, d), |_| (r.random_range(0..12) as f64) * 0.1);
        let dbscan = DbscanParams { eps, min_samples: min }.check().unwrap();
        let c = dbscan.fit(data.view()).unwrap();
        let (labels, core) = brute_force(&data, eps, min);
        prop_assert_eq!(c.sklearn_labels(), labels);
        prop_assert_eq!(c.core(), core.as_slice());
        // Told that the points core in either half alone are core, the fit is the same.
        let half = n / 2;
        if half > 0 {
            let a = dbscan.fit(data.slice(ndarray::s![..half, ..])).unwrap();
            let b = dbscan.fit(data.slice(ndarray::s![half.., ..])).unwrap();
            let known: Vec<bool> = a.core().iter().chain(b.core()).copied().collect();
            prop_assert_eq!(dbscan.fit_known_core(data.view(), &known).unwrap(), c);
        }
    }
}

/// 3,000 points in three Gaussian blobs in 3-D and uniform noise: equal to the brute force, and
/// the same with 1 and 2 threads.
#[test]
fn blobs_equal_brute_force_on_1_and_2_threads() {
    use rand::RngExt;
    use rand_distr::{Distribution, Normal};
    let mut r = pamdp_core::rng::rng(11);
    let normal = Normal::new(0.0, 0.15).unwrap();
    let mut rows = Vec::new();
    for c in [0.0, 1.0, 2.0] {
        for _ in 0..900 {
            rows.extend((0..3).map(|_| c + normal.sample(&mut r)));
        }
    }
    rows.extend((0..300 * 3).map(|_| r.random_range(-0.5..2.5)));
    let data = Array2::from_shape_vec((3000, 3), rows).unwrap();
    let dbscan = DbscanParams {
        eps: 0.2,
        min_samples: 40,
    }
    .check()
    .unwrap();
    let run = |threads: usize| common::on_threads(threads, || dbscan.fit(data.view()).unwrap());
    let (one, two) = (run(1), run(2));
    assert_eq!(one, two);
    let (labels, core) = brute_force(&data, 0.2, 40);
    assert_eq!(one.sklearn_labels(), labels);
    assert_eq!(one.core(), core.as_slice());
    assert!(one.n_clusters() >= 2, "{} clusters", one.n_clusters());
}

/// Dense data, where a core point's ε-ball holds many times `min_samples` points and whole
/// kd-tree nodes are decided as groups: tight blobs, a blob stretched along a line (nodes at the
/// edge of a cluster), and sparse noise, at minimums from a few points to nearly all of them.
/// Equal to the brute force on 1 and 2 threads.
#[test]
fn dense_data_decided_in_groups_equals_brute_force() {
    use rand::RngExt;
    use rand_distr::{Distribution, Normal};
    let mut r = pamdp_core::rng::rng(5);
    let tight = Normal::new(0.0, 0.02).unwrap();
    let mut rows = Vec::new();
    for c in [0.0, 0.5, 2.0] {
        for _ in 0..800 {
            rows.extend((0..4).map(|_| c + tight.sample(&mut r)));
        }
    }
    for _ in 0..800 {
        let t = r.random_range(0.0..3.0);
        rows.extend([t, 1.0 + tight.sample(&mut r), 1.0, 1.0]);
    }
    rows.extend((0..200 * 4).map(|_| r.random_range(-0.5..3.0)));
    let data = Array2::from_shape_vec((3400, 4), rows).unwrap();
    for (eps, min) in [
        (0.3, 5),
        (0.3, 150),
        (0.3, 700),
        (0.6, 900),
        (1.0, 3300),
        (0.3, 3400),
    ] {
        let dbscan = DbscanParams {
            eps,
            min_samples: min,
        }
        .check()
        .unwrap();
        let run = |threads: usize| common::on_threads(threads, || dbscan.fit(data.view()).unwrap());
        let (one, two) = (run(1), run(2));
        assert_eq!(one, two, "eps {eps} min {min}");
        let (labels, core) = brute_force(&data, eps, min);
        assert_eq!(one.sklearn_labels(), labels, "eps {eps} min {min}");
        assert_eq!(one.core(), core.as_slice(), "eps {eps} min {min}");
        // The blobs and the line alone, then the noise: what is core in either is core in
        // all, and the fit told so is the same.
        let a = dbscan.fit(data.slice(ndarray::s![..3200, ..])).unwrap();
        let b = dbscan.fit(data.slice(ndarray::s![3200.., ..])).unwrap();
        let known: Vec<bool> = a.core().iter().chain(b.core()).copied().collect();
        assert_eq!(dbscan.fit_known_core(data.view(), &known).unwrap(), one);
    }
}

#[test]
fn known_core_flags_of_the_wrong_length_are_refused() {
    let data = Array2::from_shape_fn((5, 2), |(i, j)| (i + j) as f64);
    let dbscan = DbscanParams {
        eps: 1.5,
        min_samples: 2,
    }
    .check()
    .unwrap();
    let err = dbscan.fit_known_core(data.view(), &[true; 4]).unwrap_err();
    assert!(
        matches!(
            err,
            partition::PartitionError::DimensionMismatch { ref what, expected: 5, got: 4 }
                if what == "known_core"
        ),
        "{err}"
    );
}
