//! Regression clustering over θ on a piecewise effect with known breakpoints.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ndarray::{Array1, Array2};
use pamdp_core::rng::rng;
use partition::{PartitionError, RegressionParams, subgoal_test};
use rand::RngExt;
use rand_distr::{Distribution, Normal};

/// The recovered breakpoints must lie this close (in θ) to the true ones. With 1,500 samples on
/// [0, 1.5] the blocks of the search are 0.0075 wide; 0.02 allows two blocks and noise.
const TOLERANCE: f64 = 0.02;

/// θ ~ U[0, 1.5], start s ~ U[0, 1]², effect y (two variables), noise σ 0.05:
/// - [0, 0.5):   y = (1 + 2θ, 0.5)
/// - [0.5, 1.0): y = (3 − θ + 0.8·s₀, 1 − θ)   (depends on the start state)
/// - [1.0, 1.5]: y = (−2 + 0.5θ, 2θ)
fn piecewise(n: usize, seed: u64) -> (Array1<f64>, Array2<f64>, Array2<f64>) {
    let mut r = rng(seed);
    let noise = Normal::new(0.0, 0.05).unwrap();
    let mut theta = Array1::zeros(n);
    let mut start = Array2::zeros((n, 3));
    let mut effect = Array2::zeros((n, 2));
    for i in 0..n {
        let t: f64 = r.random_range(0.0..1.5);
        let s0: f64 = r.random_range(0.0..1.0);
        let s1: f64 = r.random_range(0.0..1.0);
        let (y0, y1) = if t < 0.5 {
            (1.0 + 2.0 * t, 0.5)
        } else if t < 1.0 {
            (3.0 - t + 0.8 * s0, 1.0 - t)
        } else {
            (-2.0 + 0.5 * t, 2.0 * t)
        };
        theta[i] = t;
        // The third start variable is constant: it must not disturb the test.
        start.row_mut(i).assign(&ndarray::arr1(&[s0, s1, 7.0]));
        effect[[i, 0]] = y0 + noise.sample(&mut r);
        effect[[i, 1]] = y1 + noise.sample(&mut r);
    }
    (theta, start, effect)
}

#[test]
fn three_pieces_are_recovered_and_the_dependent_one_is_flagged() {
    let (theta, start, effect) = piecewise(1500, 1);
    let rc = RegressionParams::default().check().unwrap();
    let segments = rc.fit(theta.view(), start.view(), effect.view()).unwrap();
    assert_eq!(segments.len(), 3, "{segments:#?}");
    assert!(
        (segments[1].lower - 0.5).abs() < TOLERANCE,
        "{}",
        segments[1].lower
    );
    assert!(
        (segments[2].lower - 1.0).abs() < TOLERANCE,
        "{}",
        segments[2].lower
    );
    assert_eq!(segments[0].upper, segments[1].lower);
    // Only the middle piece depends on the start state.
    let flags: Vec<bool> = segments.iter().map(|s| s.test.depends_on_start).collect();
    assert_eq!(flags, vec![false, true, false]);
    let middle = &segments[1].test;
    assert_eq!(middle.variable, 0);
    assert!(middle.p_value < 1e-10, "{middle:?}");
    // Two start variables vary (s₀, s₁); the constant one is left out.
    assert_eq!(middle.df_num, 2);
    assert_eq!(middle.df_den, segments[1].samples.len() - 4);
    for s in [&segments[0], &segments[2]] {
        assert!(s.test.p_value > 0.01, "{:?}", s.test);
    }
    // The samples are split exactly, each to the range holding its θ.
    let mut all: Vec<usize> = segments.iter().flat_map(|s| s.samples.clone()).collect();
    all.sort_unstable();
    assert_eq!(all, (0..1500).collect::<Vec<_>>());
    for s in &segments {
        assert!(
            s.samples
                .iter()
                .all(|&i| s.lower <= theta[i] && theta[i] <= s.upper)
        );
    }
}

#[test]
fn breakpoints_are_recovered_over_seeds() {
    for seed in 2..6 {
        let (theta, start, effect) = piecewise(1500, seed);
        let rc = RegressionParams::default().check().unwrap();
        let segments = rc.fit(theta.view(), start.view(), effect.view()).unwrap();
        let cuts: Vec<f64> = segments.iter().skip(1).map(|s| s.lower).collect();
        assert_eq!(cuts.len(), 2, "seed {seed}: {cuts:?}");
        assert!((cuts[0] - 0.5).abs() < TOLERANCE && (cuts[1] - 1.0).abs() < TOLERANCE);
        assert!(segments[1].test.depends_on_start, "seed {seed}");
    }
}

#[test]
fn one_linear_effect_is_one_range() {
    let mut r = rng(7);
    let n = 400;
    let theta = Array1::from_iter((0..n).map(|_| r.random_range(0.0..1.0)));
    let start = Array2::from_shape_fn((n, 1), |_| r.random_range(0.0..1.0));
    let effect = Array2::from_shape_fn((n, 1), |(i, _)| {
        2.0 * theta[i] + 0.01 * r.random_range(-1.0..1.0)
    });
    let rc = RegressionParams::default().check().unwrap();
    let segments = rc.fit(theta.view(), start.view(), effect.view()).unwrap();
    assert_eq!(segments.len(), 1);
    assert!(!segments[0].test.depends_on_start);
}

#[test]
fn partial_f_matches_a_hand_computed_case() {
    // y = θ + s exactly on 6 points: the fit on (1, θ) leaves the s part, the fit on (1, θ, s)
    // is exact, so F is infinite and p is 0.
    let theta = Array2::from_shape_vec((6, 1), vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
    let start = Array2::from_shape_vec((6, 1), vec![1.0, -1.0, 1.0, -1.0, 1.0, -1.0]).unwrap();
    let effect = &theta + &start;
    let t = subgoal_test(theta.view(), start.view(), effect.view(), 0.05).unwrap();
    assert!(t.statistic.is_infinite() && t.p_value == 0.0 && t.depends_on_start);
    assert_eq!((t.df_num, t.df_den), (1, 3));

    // With noise e = (0.1, 0, 0, 0, 0, −0.1) and y = θ + e, by hand: centring θ̃ = θ − 2.5,
    // Σθ̃² = 17.5, Σθ̃e = −0.5, so RSS_θ = Σe² − 0.5²/17.5 = 0.02 − 1/70. The start variable
    // has mean 0 and Σθ̃s = −3, so its part orthogonal to (1, θ) is s̃ = s + 3θ̃/17.5 with
    // ‖s̃‖² = 6 − 9/17.5; the residual r = e + θ̃/35 is orthogonal to 1 and θ̃, so
    // s̃·r = s·r = Σse + Σsθ̃/35 = 0.2 − 3/35, and RSS_θ,s = RSS_θ − (s̃·r)²/‖s̃‖².
    let e = [0.1, 0.0, 0.0, 0.0, 0.0, -0.1];
    let effect = Array2::from_shape_fn((6, 1), |(i, _)| theta[[i, 0]] + e[i]);
    let t = subgoal_test(theta.view(), start.view(), effect.view(), 0.05).unwrap();
    let rss_r = 0.02 - 1.0 / 70.0;
    let sr = 0.2 - 3.0 / 35.0;
    let rss_f = rss_r - sr * sr / (6.0 - 9.0 / 17.5);
    let f = (rss_r - rss_f) / (rss_f / 3.0);
    assert!((t.statistic - f).abs() < 1e-9 * f, "{} vs {f}", t.statistic);
}

#[test]
fn bad_input_and_params_are_refused() {
    let (theta, start, effect) = piecewise(100, 1);
    let rc = RegressionParams::default().check().unwrap();
    let few = theta.slice(ndarray::s![..10]);
    let err = rc
        .fit(
            few,
            start.slice(ndarray::s![..10, ..]),
            effect.slice(ndarray::s![..10, ..]),
        )
        .unwrap_err();
    assert_eq!(
        err,
        PartitionError::TooFewSamples {
            what: "regression clustering".into(),
            got: 10,
            need: 30
        }
    );
    let empty = Array1::<f64>::zeros(0);
    assert!(matches!(
        rc.fit(
            empty.view(),
            Array2::zeros((0, 3)).view(),
            Array2::zeros((0, 2)).view()
        ),
        Err(PartitionError::Empty { .. })
    ));
    assert!(matches!(
        rc.fit(theta.view(), start.view(), Array2::zeros((100, 0)).view()),
        Err(PartitionError::NoVariables { .. })
    ));
    assert!(matches!(
        rc.fit(
            theta.view(),
            start.slice(ndarray::s![..99, ..]),
            effect.view()
        ),
        Err(PartitionError::DimensionMismatch {
            expected: 100,
            got: 99,
            ..
        })
    ));
    let mut nan = theta.clone();
    nan[42] = f64::NAN;
    assert!(matches!(
        rc.fit(nan.view(), start.view(), effect.view()),
        Err(PartitionError::NonFinite { row: 42, .. })
    ));
    let name = |p: RegressionParams| match p.check() {
        Err(PartitionError::InvalidParameter { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    let d = RegressionParams::default();
    assert_eq!(name(RegressionParams { max_blocks: 0, ..d }), "max_blocks");
    assert_eq!(
        name(RegressionParams {
            min_segment: 3,
            ..d
        }),
        "min_segment"
    );
    assert_eq!(name(RegressionParams { penalty: -1.0, ..d }), "penalty");
    assert_eq!(name(RegressionParams { alpha: 1.0, ..d }), "alpha");
    assert_eq!(
        name(RegressionParams {
            variance_floor: 0.0,
            ..d
        }),
        "variance_floor"
    );
    assert!(matches!(
        subgoal_test(
            Array2::zeros((5, 1)).view(),
            Array2::zeros((5, 1)).view(),
            Array2::zeros((5, 1)).view(),
            0.0
        ),
        Err(PartitionError::InvalidParameter { .. })
    ));
}

#[test]
fn fit_skill_reads_a_skill_s_executed_rows() {
    let (theta, start, effect) = piecewise(1500, 1);
    let n = theta.len();
    // State = (s₀, s₁, s₂, y₀, y₁): the effect lives on variables 3 and 4.
    let mut before = Array2::zeros((n, 5));
    before.slice_mut(ndarray::s![.., ..3]).assign(&start);
    let mut after = before.clone();
    after.slice_mut(ndarray::s![.., 3..]).assign(&effect);
    let mut data = pamdp_core::SkillData {
        skill: pamdp_core::SkillId(0),
        rows: (0..n).collect(),
        episode: vec![0; n],
        theta: theta.clone().insert_axis(ndarray::Axis(1)),
        before,
        after,
        reward: Array1::zeros(n),
        executed: vec![true; n],
        noise: Vec::new(),
    };
    data.executed[10] = false;
    let rc = RegressionParams::default().check().unwrap();
    let segments = rc.fit_skill(&data, &[3, 4]).unwrap();
    assert_eq!(segments.len(), 3);
    assert!(segments.iter().all(|s| !s.samples.contains(&10)));
    assert!(segments[1].test.depends_on_start);
    assert!(
        segments[1]
            .samples
            .iter()
            .all(|&i| (0.45..1.05).contains(&theta[i]))
    );
    assert!(matches!(
        rc.fit_skill(&data, &[5]),
        Err(PartitionError::DimensionMismatch { .. })
    ));
    data.theta = Array2::zeros((n, 2));
    assert!(matches!(
        rc.fit_skill(&data, &[3]),
        Err(PartitionError::Unsupported(_))
    ));
}
