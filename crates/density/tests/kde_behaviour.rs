//! Facts about the plain KDE: bad input, degenerate variables, sampling, determinism.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use density::{DensityError, Kde, KdeParams};
use ndarray::{Array2, array};

fn blob(n: usize, seed: u64) -> Array2<f64> {
    use rand::RngExt;
    let mut rng = pamdp_core::rng::rng(seed);
    Array2::from_shape_fn((n, 2), |(_, j)| {
        let u: f64 = rng.random();
        if j == 0 {
            10.0 + 3.0 * u
        } else {
            -2.0 + 0.1 * u
        }
    })
}

#[test]
fn empty_data_is_refused() {
    let empty = Array2::<f64>::zeros((0, 3));
    assert!(matches!(
        Kde::fit(empty.view(), &KdeParams::default(), 0),
        Err(DensityError::Empty { .. })
    ));
    let no_columns = Array2::<f64>::zeros((5, 0));
    assert!(matches!(
        Kde::with_bandwidth(no_columns.view(), 0.1, &KdeParams::default()),
        Err(DensityError::Empty { .. })
    ));
}

#[test]
fn nan_is_refused_with_its_position() {
    let mut data = blob(20, 1);
    data[[7, 1]] = f64::NAN;
    match Kde::fit(data.view(), &KdeParams::default(), 0) {
        Err(DensityError::NonFinite { row, column, .. }) => assert_eq!((row, column), (7, 1)),
        other => panic!("{other:?}"),
    }
    let kde = Kde::fit(blob(20, 1).view(), &KdeParams::default(), 0).unwrap();
    assert!(matches!(
        kde.log_density(&[f64::INFINITY, 0.0]),
        Err(DensityError::NonFinite { .. })
    ));
    assert!(matches!(
        kde.log_density(&[1.0]),
        Err(DensityError::DimensionMismatch {
            expected: 2,
            got: 1,
            ..
        })
    ));
}

#[test]
fn bad_bandwidth_and_params_are_refused_before_work() {
    let data = blob(20, 1);
    for h in [0.0, -0.1, f64::NAN] {
        assert!(matches!(
            Kde::with_bandwidth(data.view(), h, &KdeParams::default()),
            Err(DensityError::InvalidParameter { .. })
        ));
    }
    let p = KdeParams {
        folds: 0,
        ..Default::default()
    };
    assert!(matches!(
        Kde::fit(data.view(), &p, 0),
        Err(DensityError::InvalidParameter { .. })
    ));
}

#[test]
fn fewer_samples_than_folds_uses_leave_one_out_and_one_sample_is_refused() {
    let data = array![[0.0, 1.0], [1.0, 0.5]];
    let p = KdeParams {
        folds: 5,
        ..Default::default()
    };
    let sel = Kde::select_bandwidth(data.view(), &p, 3).unwrap();
    assert_eq!(sel.folds, 2);
    let one = array![[0.0, 1.0]];
    assert!(matches!(
        Kde::fit(one.view(), &p, 0),
        Err(DensityError::TooFewSamples {
            needed: 2,
            got: 1,
            ..
        })
    ));
    // A fixed bandwidth needs no cross-validation, so one sample is a valid (narrow) KDE.
    let kde = Kde::with_bandwidth(one.view(), 0.5, &p).unwrap();
    // Both variables are constant: σ = min_scale, kernel sd 0.5·10⁻³ in original units.
    let s = 0.5e-3f64;
    let want = -2.0 * (s.ln() + 0.5 * (2.0 * std::f64::consts::PI).ln());
    assert!((kde.log_density(&[0.0, 1.0]).unwrap() - want).abs() < 1e-9);
}

#[test]
fn zero_variance_variable_uses_min_scale_and_does_not_drive_the_bandwidth() {
    // A wall lying flat: y is always 0.25.
    let mut data = blob(200, 4);
    data.column_mut(1).fill(0.25);
    let p = KdeParams::default();
    let kde = Kde::fit(data.view(), &p, 9).unwrap();
    assert_eq!(kde.scaler().scale[1], p.min_scale);
    assert!(kde.scaler().degenerate[1] && !kde.scaler().degenerate[0]);
    // The bandwidth is the one chosen on x alone.
    let x_only = data.column(0).to_owned().insert_axis(ndarray::Axis(1));
    let alone = Kde::fit(x_only.view(), &p, 9).unwrap();
    assert_eq!(kde.bandwidth(), alone.bandwidth());
    // The joint density factorizes: p(x, y=0.25) = p(x) · N(0; 0, (h·min_scale)²).
    let x = [11.0, 0.25];
    let sd = kde.bandwidth() * p.min_scale;
    let y_part = -(sd.ln() + 0.5 * (2.0 * std::f64::consts::PI).ln());
    let joint = kde.log_density(&x).unwrap();
    assert!((joint - (alone.log_density(&[11.0]).unwrap() + y_part)).abs() < 1e-9);
    // Samples keep y within a few kernel widths of the constant.
    let s = kde.sample_n(500, 2);
    assert!(s.column(1).iter().all(|v| (v - 0.25).abs() < 6.0 * sd));
}

#[test]
fn all_constant_data_picks_the_largest_bandwidth() {
    let data = Array2::from_elem((10, 2), 3.0);
    let p = KdeParams::default();
    let sel = Kde::select_bandwidth(data.view(), &p, 0).unwrap();
    assert!(sel.scores.iter().all(|s| *s == 0.0));
    assert_eq!(sel.bandwidth, 1.0);
}

#[test]
fn density_integrates_to_one_in_original_units() {
    // 1-D, scale 3: a Riemann sum over a wide grid.
    let data = blob(50, 7)
        .column(0)
        .to_owned()
        .insert_axis(ndarray::Axis(1));
    let kde = Kde::with_bandwidth(data.view(), 0.3, &KdeParams::default()).unwrap();
    let (lo, hi, steps) = (0.0, 23.0, 20_000);
    let dx = (hi - lo) / steps as f64;
    let total: f64 = (0..steps)
        .map(|i| kde.density(&[lo + (i as f64 + 0.5) * dx]).unwrap() * dx)
        .sum();
    assert!((total - 1.0).abs() < 1e-6, "{total}");
}

#[test]
fn sampling_is_seeded_and_matches_the_mean_and_variance() {
    let data = blob(300, 5);
    let kde = Kde::with_bandwidth(data.view(), 0.2, &KdeParams::default()).unwrap();
    assert_eq!(kde.sample_n(100, 11), kde.sample_n(100, 11));
    assert_ne!(kde.sample_n(100, 11), kde.sample_n(100, 12));
    // E[x] is the data mean; Var[x] is σ²(1 + h²) per variable.
    let s = kde.sample_n(40_000, 1);
    for j in 0..2 {
        let mean = data.column(j).mean().unwrap();
        let sd = data.column(j).std(0.0);
        let sm = s.column(j).mean().unwrap();
        let sv = s.column(j).var(0.0);
        assert!((sm - mean).abs() < 0.03 * sd, "mean {j}");
        assert!((sv / (sd * sd * 1.04) - 1.0).abs() < 0.03, "variance {j}");
    }
}

#[test]
fn cross_validation_is_identical_with_one_and_two_threads() {
    let data = blob(400, 8);
    let p = KdeParams::default();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| Kde::select_bandwidth(data.view(), &p, 5).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(
        a.scores.iter().map(|s| s.to_bits()).collect::<Vec<_>>(),
        b.scores.iter().map(|s| s.to_bits()).collect::<Vec<_>>()
    );
}

#[test]
fn cutoff_changes_log_densities_by_less_than_its_tolerance() {
    let data = blob(500, 3);
    let exact = KdeParams {
        tolerance: 0.0,
        ..Default::default()
    };
    let cut = KdeParams::default();
    for h in [0.01, 0.1, 1.0] {
        let a = Kde::with_bandwidth(data.view(), h, &exact).unwrap();
        let b = Kde::with_bandwidth(data.view(), h, &cut).unwrap();
        let q = blob(50, 99);
        let (la, lb) = (
            a.log_densities(q.view()).unwrap(),
            b.log_densities(q.view()).unwrap(),
        );
        for (x, y) in la.iter().zip(&lb) {
            assert!((x - y).abs() <= 1e-12 + 1e-14 * x.abs(), "{h}: {x} {y}");
        }
    }
}
