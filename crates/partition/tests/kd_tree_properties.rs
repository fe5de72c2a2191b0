//! The kd-tree's radius queries against brute force on random data.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ndarray::Array2;
use partition::kd_tree::KdTree;
use proptest::prelude::*;

/// The rows with `Σ (qₖ − pₖ)² ≤ ε²`, summed in index order.
fn brute_force(data: &Array2<f64>, q: &[f64], eps: f64) -> Vec<usize> {
    (0..data.nrows())
        .filter(|&i| {
            let mut s = 0.0;
            for (a, b) in q.iter().zip(data.row(i)) {
                let d = a - b;
                s += d * d;
            }
            s <= eps * eps
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn neighbour_sets_equal_brute_force(
        n in 1usize..400,
        d in 1usize..=8,
        leaf in 1usize..40,
        eps in 0.0f64..1.2,
        grid in any::<bool>(),
        seed in any::<u64>(),
    ) {
        use rand::RngExt;
        let mut r = pamdp_core::rng::rng(seed);
        // On a coarse grid, duplicates and ties at distance exactly ε occur.
        let data = Array2::from_shape_fn((n, d), |_| {
            if grid { r.random_range(0..5) as f64 * 0.3 } else { r.random_range(-1.0..1.0) }
        });
        let tree = KdTree::new(data.view(), leaf).unwrap();
        prop_assert_eq!(tree.len(), n);
        for i in 0..n.min(25) {
            let q = data.row(i).to_vec();
            let want = brute_force(&data, &q, eps);
            prop_assert_eq!(tree.within(&q, eps).unwrap(), want.clone());
            prop_assert_eq!(tree.count_within(&q, eps, usize::MAX).unwrap(), want.len());
            prop_assert_eq!(tree.count_within(&q, eps, 3).unwrap(), want.len().min(3));
        }
        // A query that is not one of the points.
        let q: Vec<f64> = (0..d).map(|_| r.random_range(-1.0..2.0)).collect();
        prop_assert_eq!(tree.within(&q, eps).unwrap(), brute_force(&data, &q, eps));
    }
}
