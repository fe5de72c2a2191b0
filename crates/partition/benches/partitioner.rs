//! The θ-range partitioner on a catapult-sized skill: 10,000 shots, three walls × (x, y, φ),
//! the paper's DBSCAN (ε 0.32, min 100).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::Criterion;
use ndarray::{Array1, Array2};
use pamdp_core::{SkillData, SkillId, ThetaRange};
use partition::PartitionParams;
use rand::RngExt;

const N: usize = 10_000;

/// Wall k stands at x = 5 + 2k (y 1, φ 0) or lies 1 m further (y 0.1, φ 1.57). A third of
/// the shots start from the canonical pose exactly; the rest from walls down with
/// probability 0.3 each, jittered by 2 cm. θ windows: topple wall 1 (p 0.9), lob onto
/// wall 2, lob onto wall 3, push wall 1 by 0.5 m, miss.
fn catapult_like() -> SkillData {
    let mut r = pamdp_core::rng::rng(7);
    let mut theta = Array2::zeros((N, 1));
    let mut before = Array2::zeros((N, 9));
    let mut after = Array2::zeros((N, 9));
    let up = |k: usize| [5.0 + 2.0 * k as f64, 1.0, 0.0];
    let down = |k: usize| [6.0 + 2.0 * k as f64, 0.1, 1.57];
    for i in 0..N {
        let t: f64 = r.random_range(0.0..1.57);
        let canonical = r.random_bool(1.0 / 3.0);
        let mut s = [0.0; 9];
        for k in 0..3 {
            let fallen = !canonical && r.random_bool(0.3);
            let pose = if fallen { down(k) } else { up(k) };
            for d in 0..3 {
                let j = if canonical {
                    0.0
                } else {
                    r.random_range(-0.02..0.02)
                };
                s[3 * k + d] = pose[d] + j;
            }
        }
        let mut n = s;
        let standing = |k: usize, s: &[f64; 9]| s[3 * k + 2] < 0.5;
        let topple = |k: usize, n: &mut [f64; 9], r: &mut pamdp_core::rng::SeedRng| {
            for d in 0..3 {
                n[3 * k + d] = down(k)[d] + r.random_range(-0.02..0.02);
            }
        };
        if t < 0.3 && standing(0, &s) && r.random_bool(0.9) {
            topple(0, &mut n, &mut r);
        } else if (0.3..0.6).contains(&t) && standing(1, &s) {
            topple(1, &mut n, &mut r);
        } else if (0.6..0.9).contains(&t) && standing(2, &s) {
            topple(2, &mut n, &mut r);
        } else if (0.9..1.2).contains(&t) && standing(0, &s) {
            n[0] += 0.5;
        }
        theta[[i, 0]] = t;
        before.row_mut(i).assign(&Array1::from(s.to_vec()));
        after.row_mut(i).assign(&Array1::from(n.to_vec()));
    }
    SkillData {
        skill: SkillId(0),
        rows: (0..N).collect(),
        episode: (0..N as u64).collect(),
        theta,
        before,
        after,
        reward: Array1::zeros(N),
        executed: vec![true; N],
        noise: Vec::new(),
    }
}

fn main() {
    let data = catapult_like();
    let p = PartitionParams::catapult()
        .check()
        .unwrap()
        .with_theta_bounds(ThetaRange::interval(0.0, 1.57).unwrap());
    let parts = p.partition_detailed(&data).unwrap();
    println!("{} partitions:", parts.len());
    for t in &parts {
        let probs: Vec<String> = t
            .partition
            .outcomes
            .iter()
            .map(|o| format!("{:?}:{:.2}", o.mask, o.probability.get()))
            .collect();
        println!(
            "  θ {} n {} outcomes {}",
            t.partition.theta_range,
            t.partition.samples.len(),
            probs.join(" ")
        );
    }
    let mut c = Criterion::default().sample_size(10).configure_from_args();
    c.bench_function("partition_catapult_10k", |b| {
        b.iter(|| p.partition_detailed(&data).unwrap())
    });
    c.final_summary();
}
