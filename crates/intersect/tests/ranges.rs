//! Properties of the θ ranges over random curves.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use intersect::{SampledCurve, ranges_above};
use pamdp_core::ThetaRange;
use proptest::prelude::*;

fn grid_points_in(curve: &SampledCurve, r: &ThetaRange) -> Vec<usize> {
    (0..curve.len())
        .filter(|&i| r.contains(&curve.grid().point(i)))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// In one dimension the ranges are exactly the runs of grid points at or above the level.
    #[test]
    fn one_dimensional_ranges_are_the_runs_above_the_level(
        values in prop::collection::vec(0.0..1.0f64, 1..60),
        level in 0.0..1.0f64,
    ) {
        let n = values.len();
        let range = ThetaRange::interval(0.0, n as f64).unwrap();
        let curve = SampledCurve::new(&range, 1.0, values.clone(), vec![0.0; n]).unwrap();
        let ranges = ranges_above(&curve, level).unwrap();
        let runs = values
            .iter()
            .enumerate()
            .filter(|&(i, &v)| v >= level && (i == 0 || values[i - 1] < level))
            .count();
        prop_assert_eq!(ranges.len(), runs);
        let mut covered = vec![false; n];
        for r in &ranges {
            for i in grid_points_in(&curve, &r.range) {
                prop_assert!(!covered[i], "ranges overlap at {}", i);
                covered[i] = true;
            }
            let mean = grid_points_in(&curve, &r.range).iter().map(|&i| values[i]).sum::<f64>()
                / r.points as f64;
            prop_assert!((mean - r.mean).abs() < 1e-12);
        }
        for (i, &v) in values.iter().enumerate() {
            prop_assert_eq!(covered[i], v >= level);
        }
        for w in ranges.windows(2) {
            prop_assert!(w[0].mean >= w[1].mean);
        }
    }

    /// In two dimensions every range lies above the level and is disjoint from the others.
    #[test]
    fn two_dimensional_ranges_stay_above_the_level(
        values in prop::collection::vec(0.0..1.0f64, 64),
        level in 0.0..1.0f64,
    ) {
        let range = ThetaRange::new(vec![0.0, 0.0], vec![8.0, 8.0]).unwrap();
        let curve = SampledCurve::new(&range, 1.0, values.clone(), vec![0.0; 64]).unwrap();
        let ranges = ranges_above(&curve, level).unwrap();
        let mut covered = [false; 64];
        for r in &ranges {
            let inside = grid_points_in(&curve, &r.range);
            prop_assert_eq!(inside.len(), r.points);
            for i in inside {
                prop_assert!(values[i] >= level);
                prop_assert!(!covered[i]);
                covered[i] = true;
            }
            prop_assert!(r.min >= level && r.max <= 1.0);
            prop_assert!(r.range.contains(&r.best_theta));
        }
        // Each component above the level gives a range, so there are ranges iff points are above.
        let above = values.iter().filter(|&&v| v >= level).count();
        prop_assert_eq!(ranges.is_empty(), above == 0);
    }
}
