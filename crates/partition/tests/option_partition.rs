//! Option partitioning (JAIR): hand-built skills whose partitions are known.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use ndarray::Array2;
use pamdp_core::rng::rng;
use partition::{DbscanParams, OptionParams, PartitionError};
use rand::RngExt;

fn params() -> OptionParams {
    OptionParams {
        effect: DbscanParams {
            eps: 0.3,
            min_samples: 5,
        },
        start: DbscanParams {
            eps: 0.3,
            min_samples: 5,
        },
        mask_tolerance: 1e-6,
        noise_sigmas: partition::params::DEFAULT_NOISE_SIGMAS,
    }
}

/// State (s, e): s is where the skill starts (kept), e the effect variable (0 before).
/// Region R1 (s ≈ 0): e → 10 always. Region R2 (s ≈ 5): e → 10 or e → 20, alternately.
fn split_case() -> pamdp_core::SkillData {
    let mut r = rng(3);
    let (mut before, mut after) = (Vec::new(), Vec::new());
    for i in 0..120 {
        let in_r2 = i % 3 != 0;
        let s = if in_r2 { 5.0 } else { 0.0 } + r.random_range(-0.1..0.1);
        let e = if in_r2 && i % 2 == 0 { 20.0 } else { 10.0 } + r.random_range(-0.1..0.1);
        before.push(vec![s, 0.0]);
        after.push(vec![s, e]);
    }
    common::skill_data(
        Array2::zeros((120, 0)),
        common::matrix(&before, 2),
        common::matrix(&after, 2),
    )
}

#[test]
fn a_cluster_whose_starts_overlap_in_part_is_split_and_merged() {
    let data = split_case();
    let op = params().check().unwrap();
    let all: Vec<usize> = (0..data.len()).collect();
    let clusters = op.effect_clusters(&data, &all).unwrap();
    // One mask ({e}), two effect clusters: e ≈ 10 and e ≈ 20.
    assert_eq!(clusters.len(), 2);
    assert!(clusters.iter().all(|c| c.mask == vec![1]));

    let parts = op.partition(&data, &all).unwrap();
    // e ≈ 10 from R1, and {e ≈ 10, e ≈ 20} from R2.
    assert_eq!(parts.len(), 2);
    let r1: Vec<usize> = (0..120).filter(|i| i % 3 == 0).collect();
    let r2: Vec<usize> = (0..120).filter(|i| i % 3 != 0).collect();
    let p1 = parts
        .iter()
        .find(|p| p.samples == r1)
        .expect("R1 partition");
    let p2 = parts
        .iter()
        .find(|p| p.samples == r2)
        .expect("R2 partition");
    assert_eq!(p1.outcomes.len(), 1);
    assert_eq!(p1.outcomes[0].probability.get(), 1.0);
    assert_eq!(p2.outcomes.len(), 2);
    // In R2, i even ↔ e ≈ 20: 40 of the 80 samples.
    let twenty: Vec<usize> = r2.iter().copied().filter(|i| i % 2 == 0).collect();
    let o20 = p2.outcomes.iter().find(|o| o.samples == twenty).unwrap();
    assert_eq!(o20.probability.get(), 0.5);
    let total: f64 = p2.outcomes.iter().map(|o| o.probability.get()).sum();
    assert!((total - 1.0).abs() < 1e-12);
}

#[test]
fn distinct_starts_with_distinct_effects_stay_apart() {
    // Start at s ≈ 0 → e ≈ 1; start at s ≈ 3 → e ≈ 2: two partitions with one outcome each.
    let mut r = rng(9);
    let (mut before, mut after) = (Vec::new(), Vec::new());
    for i in 0..60 {
        let far = i % 2 == 1;
        let s = if far { 3.0 } else { 0.0 } + r.random_range(-0.1..0.1);
        let e = if far { 2.0 } else { 1.0 } + r.random_range(-0.1..0.1);
        before.push(vec![s, 0.0]);
        after.push(vec![s, e]);
    }
    let data = common::skill_data(
        Array2::zeros((60, 0)),
        common::matrix(&before, 2),
        common::matrix(&after, 2),
    );
    let all: Vec<usize> = (0..60).collect();
    let parts = params().check().unwrap().partition(&data, &all).unwrap();
    assert_eq!(parts.len(), 2);
    assert_eq!(parts[0].samples, (0..60).step_by(2).collect::<Vec<_>>());
    assert_eq!(parts[1].samples, (1..60).step_by(2).collect::<Vec<_>>());
}

#[test]
fn effects_with_different_masks_from_one_start_are_one_probabilistic_partition() {
    // From one start region: 3 in 4 executions change e, 1 in 4 change f instead.
    let mut r = rng(11);
    let (mut before, mut after) = (Vec::new(), Vec::new());
    for i in 0..80 {
        let s = r.random_range(-0.1..0.1);
        before.push(vec![s, 0.0, 0.0]);
        if i % 4 == 0 {
            after.push(vec![s, 0.0, 4.0 + r.random_range(-0.1..0.1)]);
        } else {
            after.push(vec![s, 2.0 + r.random_range(-0.1..0.1), 0.0]);
        }
    }
    let data = common::skill_data(
        Array2::zeros((80, 0)),
        common::matrix(&before, 3),
        common::matrix(&after, 3),
    );
    let all: Vec<usize> = (0..80).collect();
    let parts = params().check().unwrap().partition(&data, &all).unwrap();
    assert_eq!(parts.len(), 1);
    let p = &parts[0];
    assert_eq!(p.samples, all);
    let mut masks: Vec<(Vec<usize>, f64)> = p
        .outcomes
        .iter()
        .map(|o| (o.mask.clone(), o.probability.get()))
        .collect();
    masks.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(masks, vec![(vec![1], 0.75), (vec![2], 0.25)]);
}

#[test]
fn noise_effects_are_dropped_and_all_noise_is_an_error() {
    let data = split_case();
    let all: Vec<usize> = (0..data.len()).collect();
    let strict = OptionParams {
        effect: DbscanParams {
            eps: 0.01,
            min_samples: 50,
        },
        ..params()
    };
    let err = strict.check().unwrap().partition(&data, &all).unwrap_err();
    assert!(matches!(
        err,
        PartitionError::AllNoise {
            samples: 120,
            min_samples: 50,
            ..
        }
    ));
    assert!(err.to_string().contains("skill#0"));
}

#[test]
fn bad_input_is_refused() {
    let data = split_case();
    let op = params().check().unwrap();
    assert!(matches!(
        op.partition(&data, &[]),
        Err(PartitionError::Empty { .. })
    ));
    let mut nan = data.clone();
    nan.after[[7, 1]] = f64::NAN;
    let all: Vec<usize> = (0..nan.len()).collect();
    assert!(matches!(
        op.partition(&nan, &all),
        Err(PartitionError::NonFinite {
            row: 7,
            column: 1,
            ..
        })
    ));
    let mut short = data.clone();
    short.executed.pop();
    assert!(matches!(
        op.partition(&short, &all),
        Err(PartitionError::DimensionMismatch {
            expected: 120,
            got: 119,
            ..
        })
    ));
}

#[test]
fn bad_params_are_refused() {
    for tol in [-1.0, f64::NAN, f64::INFINITY] {
        let p = OptionParams {
            mask_tolerance: tol,
            ..params()
        };
        assert!(matches!(
            p.check(),
            Err(PartitionError::InvalidParameter { ref name, .. }) if name == "mask_tolerance"
        ));
    }
    let p = OptionParams {
        start: DbscanParams {
            eps: 0.0,
            min_samples: 5,
        },
        ..params()
    };
    assert!(matches!(
        p.check(),
        Err(PartitionError::InvalidParameter { ref name, .. }) if name == "eps"
    ));
    assert_eq!(OptionParams::default().effect, DbscanParams::catapult());
    assert_eq!(OptionParams::coffee().start, DbscanParams::coffee());
}

#[test]
fn a_tiny_cluster_does_not_chain_unrelated_partitions() {
    // Two start regions with their own effects, and three stray samples from region A with a
    // third effect: too few for their start states to form a cluster. They join region A's
    // partition and leave region B's apart.
    let mut r = rng(21);
    let (mut before, mut after) = (Vec::new(), Vec::new());
    for i in 0..63 {
        let (s, e) = match i {
            0..30 => (0.0, 1.0),
            30..60 => (3.0, 2.0),
            _ => (0.0, 5.0),
        };
        let s = s + r.random_range(-0.1..0.1);
        before.push(vec![s, 0.0]);
        after.push(vec![s, e + r.random_range(-0.1..0.1)]);
    }
    let data = common::skill_data(
        Array2::zeros((63, 0)),
        common::matrix(&before, 2),
        common::matrix(&after, 2),
    );
    let op = OptionParams {
        effect: DbscanParams {
            eps: 0.3,
            min_samples: 3,
        },
        ..params()
    }
    .check()
    .unwrap();
    let all: Vec<usize> = (0..63).collect();
    let parts = op.partition(&data, &all).unwrap();
    assert_eq!(parts.len(), 2, "{parts:#?}");
    let a: Vec<usize> = (0..30).chain(60..63).collect();
    assert_eq!(parts[0].samples, a);
    assert_eq!(parts[1].samples, (30..60).collect::<Vec<_>>());
    let stray = parts[0]
        .outcomes
        .iter()
        .find(|o| o.samples == vec![60, 61, 62])
        .unwrap();
    assert_eq!(stray.probability.get(), 3.0 / 33.0);
}

/// Lengths in kilometres: a skill moves an object 0.8 m (0.0008 km) from x ≈ 0.004 km; y only
/// ever holds 0.002 km. A change must count relative to the variable's own spread, not as an
/// absolute 10⁻³ (which 0.0008 km is under).
#[test]
fn changes_count_relative_to_each_variables_spread() {
    let mut r = rng(5);
    let (mut before, mut after) = (Vec::new(), Vec::new());
    for _ in 0..60 {
        let x = 0.004 + r.random_range(-1e-5..1e-5);
        before.push(vec![x, 0.002]);
        after.push(vec![x + 0.0008 + r.random_range(-1e-5..1e-5), 0.002]);
    }
    let data = common::skill_data(
        Array2::zeros((60, 0)),
        common::matrix(&before, 2),
        common::matrix(&after, 2),
    );
    let op = OptionParams {
        mask_tolerance: 1e-3,
        noise_sigmas: partition::params::DEFAULT_NOISE_SIGMAS,
        effect: DbscanParams {
            eps: 1e-4,
            min_samples: 5,
        },
        start: DbscanParams {
            eps: 1e-4,
            min_samples: 5,
        },
    }
    .check()
    .unwrap();
    let thresholds = op.mask_thresholds(&data);
    assert!(
        thresholds[0] > 0.0 && thresholds[0] < 1e-6,
        "{thresholds:?}"
    );
    assert_eq!(
        thresholds[1], 0.0,
        "a variable that never varies never changes"
    );
    let all: Vec<usize> = (0..60).collect();
    let clusters = op.effect_clusters(&data, &all).unwrap();
    assert_eq!(clusters.len(), 1);
    assert_eq!(clusters[0].mask, vec![0]);
    assert_eq!(clusters[0].samples.len(), 60);
}

/// Effects over five start regions, three of them beside one another within ε (so their
/// comparisons need a DBSCAN of the union) and two far away (decided by their bounding boxes),
/// with effects shared in part between neighbouring regions and a few stray samples: the
/// partitions are the same on 1, 2 and 3 threads. On one thread the comparisons of a new
/// cluster with the kept ones run one at a time in order, the sequential algorithm; on more
/// they run in batches whose tail is redone after a split.
#[test]
fn split_and_merge_is_the_same_on_any_number_of_threads() {
    let mut r = rng(17);
    let (mut before, mut after) = (Vec::new(), Vec::new());
    for i in 0..900 {
        let region = i % 5;
        let s = [0.0, 0.25, 0.5, 5.0, 9.0][region] + r.random_range(-0.1..0.1);
        let e = match (region, i % 4) {
            (0 | 1, 0) => 10.0,
            (1 | 2, _) => 20.0,
            (3, 1 | 2) => 30.0,
            (_, k) => 40.0 + 10.0 * k as f64,
        } + r.random_range(-0.1..0.1);
        before.push(vec![s, 0.0]);
        after.push(vec![s, e]);
    }
    // Strays: starts between the regions, effects of their own.
    for k in 0..6 {
        before.push(vec![2.0 + k as f64, 0.0]);
        after.push(vec![2.0 + k as f64, 10.0 + 3.0 * k as f64]);
    }
    let n = before.len();
    let data = common::skill_data(
        Array2::zeros((n, 0)),
        common::matrix(&before, 2),
        common::matrix(&after, 2),
    );
    let op = params().check().unwrap();
    let all: Vec<usize> = (0..n).collect();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| op.partition(&data, &all).unwrap())
    };
    let one = run(1);
    assert!(one.len() >= 4, "{} partitions", one.len());
    assert!(one.iter().any(|p| p.outcomes.len() >= 2));
    assert_eq!(run(2), one);
    assert_eq!(run(3), one);
}
