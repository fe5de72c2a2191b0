//! Symbol merging by Bonferroni-corrected KS tests.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use density::{DensityError, KsMethod, MergeParams, compare, ks_2samp, merge_groups};
use ndarray::Array2;

/// n quasi-random points in [c, c + 1) per column (a different stride per column).
fn set(n: usize, c: [f64; 2], phase: f64) -> Array2<f64> {
    Array2::from_shape_fn((n, 2), |(i, j)| {
        c[j] + (phase + i as f64 * [0.618_034, 0.414_214][j]).fract()
    })
}

#[test]
fn same_distributions_merge_and_different_ones_do_not() {
    let sets = [
        set(80, [0.0, 0.0], 0.1),
        set(90, [0.0, 3.0], 0.2),
        set(70, [0.0, 0.0], 0.3),
        set(85, [0.0, 3.0], 0.4),
        set(60, [9.0, 9.0], 0.5),
    ];
    let views: Vec<_> = sets.iter().map(|s| s.view()).collect();
    let groups = merge_groups(&views, &MergeParams::default()).unwrap();
    assert_eq!(groups, vec![vec![0, 2], vec![1, 3], vec![4]]);
}

#[test]
fn groups_do_not_depend_on_input_order() {
    let sets = [
        set(80, [0.0, 0.0], 0.1),
        set(90, [0.0, 3.0], 0.2),
        set(70, [0.0, 0.0], 0.3),
        set(85, [0.0, 3.0], 0.4),
        set(60, [9.0, 9.0], 0.5),
    ];
    let base = merge_groups(
        &sets.iter().map(|s| s.view()).collect::<Vec<_>>(),
        &MergeParams::default(),
    )
    .unwrap();
    let perm = [3, 0, 4, 2, 1]; // new position k holds old set perm[k]
    let views: Vec<_> = perm.iter().map(|&i| sets[i].view()).collect();
    let got = merge_groups(&views, &MergeParams::default()).unwrap();
    let mut mapped: Vec<Vec<usize>> = got
        .iter()
        .map(|g| {
            let mut v: Vec<usize> = g.iter().map(|&k| perm[k]).collect();
            v.sort_unstable();
            v
        })
        .collect();
    mapped.sort();
    assert_eq!(mapped, base);
}

#[test]
fn bonferroni_divides_alpha_by_the_dimension() {
    // Find a shift whose first-column p-value lies in [α/2, α): an uncorrected test would split
    // the pair, the corrected one keeps it one symbol.
    let a = set(100, [0.0, 0.0], 0.0);
    let params = MergeParams::default();
    let mut found = false;
    for k in 1..200 {
        let shift = k as f64 * 0.002;
        let b = set(100, [shift, 0.0], 0.05);
        let p0 = ks_2samp(&a.column(0).to_vec(), &b.column(0).to_vec(), KsMethod::Auto)
            .unwrap()
            .pvalue;
        let c = compare(a.view(), b.view(), &params).unwrap();
        assert_eq!(c.threshold, 0.025);
        assert_eq!(c.same, c.tests.iter().all(|t| t.pvalue >= 0.025));
        if (0.025..0.05).contains(&p0) && c.tests[1].pvalue >= 0.05 {
            assert!(c.same, "shift {shift}: p = {p0}");
            found = true;
            break;
        }
    }
    assert!(found);
}

#[test]
fn bad_sets_are_refused() {
    let p = MergeParams::default();
    let a = set(10, [0.0, 0.0], 0.0);
    let one_col = Array2::<f64>::zeros((10, 1));
    assert!(matches!(
        merge_groups(&[a.view(), one_col.view()], &p),
        Err(DensityError::DimensionMismatch {
            expected: 2,
            got: 1,
            ..
        })
    ));
    let empty = Array2::<f64>::zeros((0, 2));
    assert!(matches!(
        merge_groups(&[a.view(), empty.view()], &p),
        Err(DensityError::Empty { .. })
    ));
    let mut nan = a.clone();
    nan[[3, 1]] = f64::NAN;
    assert!(matches!(
        merge_groups(&[a.view(), nan.view()], &p),
        Err(DensityError::NonFinite { row: 3, .. })
    ));
    let bad = MergeParams {
        alpha: 2.0,
        ..Default::default()
    };
    assert!(matches!(
        merge_groups(&[a.view()], &bad),
        Err(DensityError::InvalidParameter { .. })
    ));
    for floor in [-0.1, 1.5, f64::NAN] {
        let bad = MergeParams {
            min_statistic: floor,
            ..Default::default()
        };
        assert!(
            matches!(
                merge_groups(&[a.view()], &bad),
                Err(DensityError::InvalidParameter { ref name, .. }) if name == "min_statistic"
            ),
            "{floor}"
        );
    }
    assert_eq!(merge_groups(&[], &p).unwrap(), Vec::<Vec<usize>>::new());
}

/// Two large sets, 0, 1, …, 1,999 and the same shifted by 400: D = 400 / 2,000 = 0.2 exactly,
/// significant at 2,000 samples each, so the paper's test keeps them apart and a floor of
/// D ≤ 0.25 merges them.
#[test]
fn a_floor_on_the_statistic_merges_small_but_significant_shifts() {
    let n = 2_000;
    let a = Array2::from_shape_fn((n, 1), |(i, _)| i as f64);
    let b = Array2::from_shape_fn((n, 1), |(i, _)| (i + 400) as f64);
    let paper = compare(a.view(), b.view(), &MergeParams::default()).unwrap();
    assert!((paper.tests[0].statistic - 0.2).abs() < 1e-12);
    assert!(paper.tests[0].pvalue < 1e-10);
    assert!(!paper.same);
    let floor = |min_statistic| MergeParams {
        min_statistic,
        ..Default::default()
    };
    assert!(compare(a.view(), b.view(), &floor(0.25)).unwrap().same);
    assert!(!compare(a.view(), b.view(), &floor(0.15)).unwrap().same);
}
