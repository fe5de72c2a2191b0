//! The θ-range partitioner on skills with θ of two and three dimensions: the effect happens
//! only inside a known box of Θ, and the partition of that effect must carry that box.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use pamdp_core::{ThetaRange, rng::rng};
use partition::{CutMethod, DbscanParams, OptionParams, PartitionParams, ThetaPartition};
use rand::RngExt;

/// A skill on one variable x (start ≈ 0) with θ ~ U(Θ): inside `window` it ends at x′ ≈ 3
/// ("done"), elsewhere at x′ ≈ 1 ("miss"); noise σ-like jitter 0.02 on x and x′.
fn windowed(seed: u64, n: usize, hi: &[f64], window: &[(f64, f64)]) -> pamdp_core::SkillData {
    blurred(seed, n, hi, window, 0.0)
}

/// As [`windowed`], with the skill executing θ + U(−blur, blur) per dimension (so the window's
/// edges are blurred) and, when blurred, the start in one of two clusters (x ≈ 0 or x ≈ 0.5).
fn blurred(
    seed: u64,
    n: usize,
    hi: &[f64],
    window: &[(f64, f64)],
    blur: f64,
) -> pamdp_core::SkillData {
    let d = hi.len();
    let mut r = rng(seed);
    let (mut theta, mut before, mut after) = (vec![], vec![], vec![]);
    for _ in 0..n {
        let t: Vec<f64> = hi.iter().map(|&h| r.random_range(0.0..h)).collect();
        let inside = t.iter().zip(window).all(|(&v, &(a, b))| a <= v && v <= b);
        let x = r.random_range(-0.02..0.02)
            + if blur > 0.0 && r.random_bool(0.5) {
                0.5
            } else {
                0.0
            };
        let x2 = if inside { 3.0 } else { 1.0 } + r.random_range(-0.02..0.02);
        theta.push(t);
        before.push(vec![x]);
        after.push(vec![x2]);
    }
    common::skill_data(
        common::matrix(&theta, d),
        common::matrix(&before, 1),
        common::matrix(&after, 1),
    )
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

/// The partitions whose main outcome is "done" (x′ ≈ 3).
fn done(parts: &[ThetaPartition], data: &pamdp_core::SkillData) -> Vec<ThetaPartition> {
    parts
        .iter()
        .filter(|p| {
            let o = &p.partition.outcomes[0];
            p.partition.outcomes.len() == 1 && data.after[[o.samples[0], 0]] > 2.0
        })
        .cloned()
        .collect()
}

fn assert_near(range: &ThetaRange, window: &[(f64, f64)], tol: f64) {
    for (k, &(a, b)) in window.iter().enumerate() {
        assert!(
            (range.lower()[k] - a).abs() < tol && (range.upper()[k] - b).abs() < tol,
            "dimension {k}: {range} against [{a}, {b}]"
        );
    }
}

#[test]
fn a_two_dimensional_window_becomes_one_box() {
    let window = [(0.8, 1.4), (0.5, 1.2)];
    let data = windowed(11, 2000, &[2.0, 2.0], &window);
    let bounds = ThetaRange::new(vec![0.0, 0.0], vec![2.0, 2.0]).unwrap();
    let p = params().check().unwrap().with_theta_bounds(bounds);
    let parts = p.partition_detailed(&data).unwrap();
    let inside = done(&parts, &data);
    assert_eq!(inside.len(), 1, "{parts:#?}");
    let part = &inside[0].partition;
    assert_near(&part.theta_range, &window, 0.05);
    // Every done sample is in that partition, and every partition's samples lie in its box.
    let done_samples = (0..data.len())
        .filter(|&i| data.after[[i, 0]] > 2.0)
        .count();
    assert_eq!(part.samples.len(), done_samples);
    let mut seen = vec![false; data.len()];
    for q in &parts {
        let r = &q.partition.theta_range;
        assert_eq!(r.dim(), 2);
        for &i in &q.partition.samples {
            assert!(r.contains(&data.theta.row(i).to_vec()));
            assert!(!seen[i]);
            seen[i] = true;
        }
    }
    // The boxes reach Θ_o's bounds and stay few.
    let lowest = parts
        .iter()
        .map(|q| q.partition.theta_range.lower()[0])
        .fold(f64::INFINITY, f64::min);
    let highest = parts
        .iter()
        .map(|q| q.partition.theta_range.upper()[1])
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!((lowest, highest), (0.0, 2.0));
    assert!(parts.len() <= 6, "{} partitions", parts.len());
    // The outcome's effect does not depend on the start state given θ.
    let test = inside[0].tests[0].as_ref().unwrap();
    assert!(!test.depends_on_start, "{test:?}");
}

#[test]
fn blurred_edges_and_two_start_clusters_keep_the_boxes_few() {
    // 20,000 samples from two start clusters, boxes of only 5 samples allowed: the trees of
    // all samples and of each start cluster are pooled, and the window is still one box (one
    // partition per start cluster at most) among few.
    let window = [(0.8, 1.4), (0.5, 1.2)];
    let data = blurred(14, 20_000, &[2.0, 2.0], &window, 0.01);
    let p = PartitionParams {
        min_range_samples: 5,
        ..params()
    }
    .check()
    .unwrap();
    let parts = p.partition_detailed(&data).unwrap();
    assert!(parts.len() <= 9, "{} partitions", parts.len());
    let main = done(&parts, &data);
    let biggest = main
        .iter()
        .max_by_key(|q| q.partition.samples.len())
        .unwrap();
    assert_near(&biggest.partition.theta_range, &window, 0.03);
}

#[test]
fn regression_cuts_use_the_tree_in_two_dimensions() {
    let window = [(0.8, 1.4), (0.5, 1.2)];
    let data = windowed(11, 2000, &[2.0, 2.0], &window);
    let effect = params().check().unwrap().partition_detailed(&data).unwrap();
    let regression = PartitionParams {
        cut: CutMethod::Regression,
        ..params()
    }
    .check()
    .unwrap()
    .partition_detailed(&data)
    .unwrap();
    assert_eq!(effect, regression);
}

#[test]
fn a_three_dimensional_window_becomes_one_box() {
    let window = [(0.5, 1.5), (1.0, 2.0), (0.2, 1.0)];
    let data = windowed(12, 6000, &[2.0, 3.0, 1.5], &window);
    let parts = params().check().unwrap().partition_detailed(&data).unwrap();
    let inside = done(&parts, &data);
    assert_eq!(inside.len(), 1, "{parts:#?}");
    assert_near(&inside[0].partition.theta_range, &window, 0.08);
    for q in &parts {
        assert_eq!(q.partition.theta_range.dim(), 3);
    }
}

#[test]
fn boxes_do_not_depend_on_the_thread_count() {
    let window = [(0.8, 1.4), (0.5, 1.2)];
    let data = windowed(13, 2000, &[2.0, 2.0], &window);
    let p = params().check().unwrap();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| p.partition_detailed(&data).unwrap())
    };
    assert_eq!(run(1), run(3));
}
