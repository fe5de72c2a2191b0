//! Properties over random inputs.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use density::{Kde, KdeParams, KsMethod, MergeParams, ks_2samp, merge_groups};
use ndarray::Array2;
use proptest::prelude::*;

fn matrix(rows: Vec<Vec<f64>>) -> Array2<f64> {
    let (n, d) = (rows.len(), rows[0].len());
    Array2::from_shape_vec((n, d), rows.concat()).unwrap()
}

fn rows(d: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
    prop::collection::vec(prop::collection::vec(-50.0f64..50.0, d), 3..30)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Standardization makes the density equivariant: moving and scaling the data and the query
    /// together changes log p only by the Jacobian, −d·log c.
    #[test]
    fn log_density_transforms_with_the_jacobian(
        data in rows(2), q in prop::collection::vec(-60.0f64..60.0, 2),
        shift in -100.0f64..100.0, scale in 0.1f64..10.0,
    ) {
        let x = matrix(data);
        prop_assume!(x.columns().into_iter().all(|c| c.std(0.0) > 1e-2));
        let p = KdeParams::default();
        let a = Kde::with_bandwidth(x.view(), 0.4, &p).unwrap();
        let y = x.mapv(|v| v * scale + shift);
        let b = Kde::with_bandwidth(y.view(), 0.4, &p).unwrap();
        let qa = a.log_density(&q).unwrap();
        let qb = b.log_density(&[q[0] * scale + shift, q[1] * scale + shift]).unwrap();
        prop_assert!(qa.is_finite());
        let want = qa - 2.0 * scale.ln();
        prop_assert!((qb - want).abs() <= 1e-8 * want.abs().max(1.0), "{} vs {}", qb, want);
    }

    #[test]
    fn ks_is_symmetric_and_in_range(
        a in prop::collection::vec(-5.0f64..5.0, 1..40),
        b in prop::collection::vec(-5.0f64..5.0, 1..40),
    ) {
        for m in [KsMethod::Exact, KsMethod::Asymptotic] {
            let r = ks_2samp(&a, &b, m).unwrap();
            let s = ks_2samp(&b, &a, m).unwrap();
            prop_assert_eq!(r, s);
            prop_assert!((0.0..=1.0).contains(&r.statistic));
            prop_assert!((0.0..=1.0).contains(&r.pvalue));
        }
        let same = ks_2samp(&a, &a, KsMethod::Exact).unwrap();
        prop_assert_eq!((same.statistic, same.pvalue), (0.0, 1.0));
    }

    #[test]
    fn merge_groups_partition_the_sets(
        sets in prop::collection::vec(rows(1), 1..6),
    ) {
        let m: Vec<Array2<f64>> = sets.into_iter().map(matrix).collect();
        let views: Vec<_> = m.iter().map(|s| s.view()).collect();
        let groups = merge_groups(&views, &MergeParams::default()).unwrap();
        let mut all: Vec<usize> = groups.concat();
        all.sort_unstable();
        prop_assert_eq!(all, (0..m.len()).collect::<Vec<_>>());
        prop_assert!(groups.windows(2).all(|w| w[0][0] < w[1][0]));
        prop_assert!(groups.iter().all(|g| g.windows(2).all(|w| w[0] < w[1])));
    }
}
