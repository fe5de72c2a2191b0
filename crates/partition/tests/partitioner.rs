//! The θ-range partitioner on a small catapult-like skill whose partitions are known.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use ndarray::Array2;
use pamdp_core::{Partitioner, SkillData, ThetaRange, rng::rng};
use partition::{
    CutMethod, DbscanParams, OptionParams, PartitionError, PartitionParams, ThetaPartitioner,
};
use rand::RngExt;

const N: usize = 1500;

/// State (x, φ) of one wall; θ ~ U[0, 1.5]. 70 % of starts are upright (x ≈ 5, φ ≈ 0), 30 %
/// already down (x ≈ 6, φ ≈ 1.57). From upright:
/// - θ < 0.5: topple (x′ ≈ 6, φ′ ≈ 1.57) with probability 0.8, else push (x′ ≈ 5.5);
/// - 0.5 ≤ θ < 1.0: push, landing 0.5 beyond where the wall stood (x′ = x + 0.5);
/// - θ ≥ 1.0: miss, nothing changes.
///
/// A wall already down never changes.
fn catapult_like(seed: u64) -> (SkillData, Vec<bool>) {
    let mut r = rng(seed);
    let (mut theta, mut before, mut after, mut upright) = (vec![], vec![], vec![], vec![]);
    for _ in 0..N {
        let t: f64 = r.random_range(0.0..1.5);
        let up = r.random_bool(0.7);
        let mut jitter = || r.random_range(-0.02..0.02);
        let s = if up {
            vec![5.0 + jitter(), jitter()]
        } else {
            vec![6.0 + jitter(), 1.57 + jitter()]
        };
        let topple = r.random_bool(0.8);
        let mut jitter = || r.random_range(-0.02..0.02);
        let next = if !up || t >= 1.0 {
            s.clone()
        } else if t < 0.5 && topple {
            vec![6.0 + jitter(), 1.57 + jitter()]
        } else if t < 0.5 {
            vec![5.5 + jitter(), s[1]]
        } else {
            vec![s[0] + 0.5, s[1]]
        };
        theta.push(vec![t]);
        before.push(s);
        after.push(next);
        upright.push(up);
    }
    let data = common::skill_data(
        common::matrix(&theta, 1),
        common::matrix(&before, 2),
        common::matrix(&after, 2),
    );
    (data, upright)
}

fn params() -> PartitionParams {
    let dbscan = DbscanParams {
        eps: 0.1,
        min_samples: 10,
    };
    PartitionParams::with_option(OptionParams {
        effect: dbscan,
        start: dbscan,
        mask_tolerance: 1e-3,
        noise_sigmas: partition::params::DEFAULT_NOISE_SIGMAS,
    })
}

fn partitioner() -> ThetaPartitioner {
    params()
        .check()
        .unwrap()
        .with_theta_bounds(ThetaRange::interval(0.0, 1.5).unwrap())
}

#[test]
fn catapult_like_skill_is_cut_at_its_theta_windows() {
    let (data, upright) = catapult_like(1);
    let parts = partitioner().partition_detailed(&data).unwrap();
    // Upright/θ<0.5 (topple or push), down/θ<0.5, upright/push, down/θ∈[0.5,1), and one miss
    // partition for θ ≥ 1 (nothing changes whatever the start, so nothing separates them).
    assert_eq!(parts.len(), 5, "{parts:#?}");
    let ranges: Vec<(f64, f64)> = parts
        .iter()
        .map(|p| {
            (
                p.partition.theta_range.lower()[0],
                p.partition.theta_range.upper()[0],
            )
        })
        .collect();
    assert_eq!(ranges[0].0, 0.0);
    assert_eq!(ranges[4].1, 1.5);
    let cuts: Vec<f64> = {
        let mut c: Vec<f64> = ranges.iter().map(|r| r.1).filter(|&u| u < 1.5).collect();
        c.dedup();
        c
    };
    assert_eq!(cuts.len(), 2, "{ranges:?}");
    assert!(
        (cuts[0] - 0.5).abs() < 0.03 && (cuts[1] - 1.0).abs() < 0.03,
        "{cuts:?}"
    );

    let theta = data.theta.column(0);
    let mut seen = vec![false; N];
    for p in &parts {
        let part = &p.partition;
        let (lo, hi) = (part.theta_range.lower()[0], part.theta_range.upper()[0]);
        let total: f64 = part.outcomes.iter().map(|o| o.probability.get()).sum();
        assert!((total - 1.0).abs() < 1e-12);
        for o in &part.outcomes {
            let share = o.samples.len() as f64 / part.samples.len() as f64;
            assert_eq!(o.probability.get(), share);
        }
        for &i in &part.samples {
            assert!(lo <= theta[i] && theta[i] <= hi);
            assert!(!seen[i], "sample {i} in two partitions");
            seen[i] = true;
        }
        if part.theta_range.upper()[0] < 0.9 {
            // Below θ = 1 a partition's start states are all upright or all down.
            let kinds: Vec<bool> = part.samples.iter().map(|&i| upright[i]).collect();
            assert!(kinds.iter().all(|&k| k == kinds[0]));
        }
    }
    // The upright wall below θ = 0.5: topple ≈ 0.8, push ≈ 0.2.
    let low = parts
        .iter()
        .find(|p| p.partition.theta_range.upper()[0] < 0.6 && upright[p.partition.samples[0]])
        .unwrap();
    let mut outcomes: Vec<(Vec<usize>, f64)> = low
        .partition
        .outcomes
        .iter()
        .map(|o| (o.mask.clone(), o.probability.get()))
        .collect();
    outcomes.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(outcomes.len(), 2);
    assert_eq!(outcomes[0].0, vec![0]);
    assert_eq!(outcomes[1].0, vec![0, 1]);
    assert!((outcomes[1].1 - 0.8).abs() < 0.06, "{outcomes:?}");
    // Topple and the low push land at fixed places (a subgoal); the push from θ ∈ [0.5, 1)
    // lands relative to where the wall stood, so it depends on the start state.
    for (o, t) in low.partition.outcomes.iter().zip(&low.tests) {
        assert!(!t.unwrap().depends_on_start, "{o:?} {t:?}");
    }
    let push = parts
        .iter()
        .find(|p| {
            let r = &p.partition.theta_range;
            r.lower()[0] > 0.4 && r.upper()[0] < 1.1 && upright[p.partition.samples[0]]
        })
        .unwrap();
    // Samples just past a cut may bring a stray outcome of the neighbouring range along.
    let (k, main) = push
        .partition
        .outcomes
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.probability.get().total_cmp(&b.1.probability.get()))
        .unwrap();
    assert_eq!(main.mask, vec![0]);
    assert!(main.probability.get() > 0.95);
    assert!(push.tests[k].unwrap().depends_on_start);
    // Outcomes that change nothing have no test.
    let miss = parts.last().unwrap();
    assert_eq!(miss.partition.outcomes[0].mask, Vec::<usize>::new());
    assert_eq!(miss.tests, vec![None]);
}

#[test]
fn the_trait_gives_the_same_partitions() {
    let (data, _) = catapult_like(2);
    let p = partitioner();
    let detailed: Vec<_> = p
        .partition_detailed(&data)
        .unwrap()
        .into_iter()
        .map(|t| t.partition)
        .collect();
    let via_trait = Partitioner::partition(&p, &data).unwrap();
    assert_eq!(detailed, via_trait);
}

#[test]
fn result_does_not_depend_on_the_thread_count() {
    let (data, _) = catapult_like(3);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| partitioner().partition_detailed(&data).unwrap())
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn rows_that_did_not_run_are_left_out() {
    let (mut data, _) = catapult_like(4);
    for i in (0..N).step_by(7) {
        data.executed[i] = false;
    }
    let parts = partitioner().partition_detailed(&data).unwrap();
    for p in &parts {
        assert!(p.partition.samples.iter().all(|&i| i % 7 != 0));
    }
}

#[test]
fn regression_cuts_find_slope_changes() {
    // One start state; x′ is a continuous piecewise-linear function of θ with slope changes at
    // 0.5 and 1.0, so effect clusters cannot see the breaks but regression clustering can.
    let mut r = rng(5);
    let (mut theta, mut before, mut after) = (vec![], vec![], vec![]);
    for _ in 0..N {
        let t: f64 = r.random_range(0.0..1.5);
        let x = if t < 0.5 {
            t
        } else if t < 1.0 {
            0.5 + 3.0 * (t - 0.5)
        } else {
            2.0 - 2.0 * (t - 1.0)
        };
        theta.push(vec![t]);
        before.push(vec![-1.0, 0.0]);
        after.push(vec![x + r.random_range(-0.01..0.01), 0.0]);
    }
    let data = common::skill_data(
        common::matrix(&theta, 1),
        common::matrix(&before, 2),
        common::matrix(&after, 2),
    );
    let p = PartitionParams {
        cut: CutMethod::Regression,
        ..params()
    }
    .check()
    .unwrap();
    let parts = p.partition_detailed(&data).unwrap();
    assert_eq!(parts.len(), 3, "{parts:#?}");
    let c0 = parts[1].partition.theta_range.lower()[0];
    let c1 = parts[2].partition.theta_range.lower()[0];
    assert!(
        (c0 - 0.5).abs() < 0.02 && (c1 - 1.0).abs() < 0.02,
        "{c0} {c1}"
    );
    // Effect clustering alone sees one continuous effect and does not cut.
    let by_effect = params().check().unwrap().partition_detailed(&data).unwrap();
    assert_eq!(by_effect.len(), 1);
}

#[test]
fn unparameterized_skill_gets_the_empty_range() {
    let (data, upright) = catapult_like(6);
    // Keep θ < 0.5 only and forget θ: the skill is then "shoot low", unparameterized.
    let keep: Vec<usize> = (0..N).filter(|&i| data.theta[[i, 0]] < 0.5).collect();
    let mut low = data.select(&keep);
    low.theta = Array2::zeros((keep.len(), 0));
    let parts = partitioner().partition_detailed(&low).unwrap();
    assert_eq!(parts.len(), 2);
    for p in &parts {
        assert_eq!(p.partition.theta_range, ThetaRange::empty());
        let kinds: Vec<bool> = p
            .partition
            .samples
            .iter()
            .map(|&i| upright[keep[i]])
            .collect();
        assert!(kinds.iter().all(|&k| k == kinds[0]));
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let (data, _) = catapult_like(7);
    let p = partitioner();

    let mut none_ran = data.clone();
    none_ran.executed = vec![false; N];
    assert!(matches!(
        p.partition_detailed(&none_ran),
        Err(PartitionError::Empty { .. })
    ));
    // Through the trait the error becomes pamdp-core's.
    assert!(matches!(
        Partitioner::partition(&p, &none_ran),
        Err(pamdp_core::Error::Empty(_))
    ));

    let few = data.select(&[0, 1, 2, 3, 4]);
    assert_eq!(
        p.partition_detailed(&few).unwrap_err(),
        PartitionError::TooFewSamples {
            what: "executed samples of skill#0".into(),
            got: 5,
            need: 10
        }
    );

    let mut nan = data.clone();
    nan.before[[11, 1]] = f64::NAN;
    assert!(matches!(
        p.partition_detailed(&nan),
        Err(PartitionError::NonFinite {
            row: 11,
            column: 1,
            ..
        })
    ));

    // θ of two dimensions is cut into boxes; a constant θ gives one box per effect partition.
    let mut wide = data.clone();
    wide.theta = Array2::zeros((N, 2));
    let boxed = p.partition_detailed(&wide).unwrap();
    assert!(!boxed.is_empty());
    for b in &boxed {
        assert_eq!(b.partition.theta_range.dim(), 2);
    }
    let mut wide_nan = wide.clone();
    wide_nan.theta[[3, 1]] = f64::NAN;
    assert!(matches!(
        p.partition_detailed(&wide_nan),
        Err(PartitionError::NonFinite {
            row: 3,
            column: 1,
            ..
        })
    ));
    let mut wide_short = wide.clone();
    wide_short.theta = Array2::zeros((N - 1, 2));
    assert!(matches!(
        p.partition_detailed(&wide_short),
        Err(PartitionError::DimensionMismatch { .. })
    ));

    let sparse = PartitionParams::with_option(OptionParams {
        effect: DbscanParams {
            eps: 1e-6,
            min_samples: 10,
        },
        start: DbscanParams::coffee(),
        mask_tolerance: 1e-3,
        noise_sigmas: partition::params::DEFAULT_NOISE_SIGMAS,
    });
    // Nothing-changed samples form one effect cluster, so keep only rows that changed.
    let changed: Vec<usize> = (0..N)
        .filter(|&i| data.before.row(i) != data.after.row(i))
        .collect();
    let moved = data.select(&changed);
    assert!(matches!(
        sparse.check().unwrap().partition_detailed(&moved),
        Err(PartitionError::AllNoise { .. })
    ));
}

#[test]
fn bad_params_are_refused() {
    let name = |p: PartitionParams| match p.check() {
        Err(PartitionError::InvalidParameter { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    let d = params();
    assert_eq!(name(PartitionParams { min_run: 0, ..d }), "min_run");
    assert_eq!(
        name(PartitionParams {
            min_range_samples: 0,
            ..d
        }),
        "min_range_samples"
    );
    assert_eq!(
        name(PartitionParams {
            min_width: -0.1,
            ..d
        }),
        "min_width"
    );
    assert_eq!(
        name(PartitionParams {
            min_width: f64::NAN,
            ..d
        }),
        "min_width"
    );
    let mut bad = d;
    bad.option.effect.min_samples = 0;
    assert_eq!(name(bad), "min_samples");
    let mut bad = d;
    bad.regression.alpha = 0.0;
    assert_eq!(name(bad), "alpha");
    assert_eq!(
        PartitionParams::default().option.effect,
        DbscanParams {
            eps: 0.32,
            min_samples: 100
        }
    );
    assert_eq!(
        PartitionParams::coffee().option.effect,
        DbscanParams {
            eps: 0.9,
            min_samples: 5
        }
    );
}

#[test]
fn a_zero_variance_variable_changes_nothing() {
    let (data, _) = catapult_like(8);
    let mut wide = data.clone();
    let add = |m: &Array2<f64>| {
        let mut w = Array2::from_elem((N, 3), 2.5);
        w.slice_mut(ndarray::s![.., ..2]).assign(m);
        w
    };
    wide.before = add(&data.before);
    wide.after = add(&data.after);
    let p = partitioner();
    let narrow = p.partition_detailed(&data).unwrap();
    let wide = p.partition_detailed(&wide).unwrap();
    let strip = |v: Vec<partition::ThetaPartition>| -> Vec<_> {
        v.into_iter().map(|t| t.partition).collect()
    };
    // The partitions are the same; the constant variable never enters a mask or a test.
    let (a, b) = (strip(narrow.clone()), strip(wide.clone()));
    assert_eq!(a, b);
    for (x, y) in narrow.iter().zip(&wide) {
        for (s, t) in x.tests.iter().zip(&y.tests) {
            assert_eq!(
                s.map(|s| (s.df_num, s.depends_on_start)),
                t.map(|t| (t.df_num, t.depends_on_start))
            );
        }
    }
}
