//! Speed of the θ search on the shape of the paper's catapult: a 1-D Θ = [0, 1.57], 1,000 grid
//! points × 1,000 Monte-Carlo samples per point.
//!
//! The learned models come from other crates (an RBF SVM precondition with Platt probabilities,
//! a conditional KDE image). This file stands in for them with models of the same cost,
//! implemented here against the `pamdp-core` traits, so that the search is measured without
//! those crates:
//!
//! - [`SvmStandIn`]: `P(s ∈ I) = 1/(1 + exp(A·f(s) + B))`, `f(s) = Σᵢ αᵢ exp(−γ‖s − svᵢ‖²) + b`
//!   over 300 support vectors in a 2-D state — the decision function and Platt scaling of an
//!   RBF SVM.
//! - [`ConditionalKdeStandIn`]: p(s′ | θ) as a Gaussian mixture over 1,000 training pairs
//!   (θᵢ, s′ᵢ) — a draw weighs the pairs by a Gaussian kernel in θ (only those within 4
//!   bandwidths, found by binary search in the θ-sorted pairs), picks one, and adds Gaussian
//!   kernel noise to its s′ — what sampling a product-kernel conditional KDE costs.
//!
//! Run with `cargo bench -p intersect --bench grid_search`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use intersect::{BoostParams, BoostedClassifier, Intersection, SearchParams, theta_grid_search};
use ndarray::ArrayView1;
use pamdp_core::stages::{ImageModel, PreconditionModel, StateDistribution};
use pamdp_core::{State, ThetaRange};
use rand::{Rng, RngExt};
use rand_distr::StandardNormal;

/// The cost of an RBF SVM with Platt probabilities over 300 support vectors in 2-D.
#[derive(Debug)]
struct SvmStandIn {
    support: Vec<[f64; 2]>,
    dual: Vec<f64>,
    bias: f64,
    gamma: f64,
    platt: (f64, f64),
}

impl SvmStandIn {
    /// Support vectors around the disc ‖s − (4, 0)‖ ≈ 1, positive inside, negative outside.
    fn new(seed: u64) -> Self {
        let mut rng = pamdp_core::rng::rng(seed);
        let mut support = Vec::new();
        let mut dual = Vec::new();
        for _ in 0..300 {
            let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let radius: f64 = rng.random_range(0.5..1.5);
            support.push([4.0 + radius * angle.cos(), radius * angle.sin()]);
            dual.push(if radius < 1.0 { 1.0 } else { -1.0 } * rng.random_range(0.1..1.0));
        }
        Self {
            support,
            dual,
            bias: 0.1,
            gamma: 2.0,
            platt: (-3.0, 0.0),
        }
    }
}

impl PreconditionModel for SvmStandIn {
    fn variables(&self) -> &[usize] {
        &[0, 1]
    }

    fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
        let f: f64 = self
            .support
            .iter()
            .zip(&self.dual)
            .map(|(sv, a)| {
                let d2 = (s[0] - sv[0]).powi(2) + (s[1] - sv[1]).powi(2);
                a * (-self.gamma * d2).exp()
            })
            .sum::<f64>()
            + self.bias;
        1.0 / (1.0 + (self.platt.0 * f + self.platt.1).exp())
    }
}

/// The cost of sampling a product-kernel conditional KDE p(s′ | θ) over 1,000 pairs.
struct ConditionalKdeStandIn {
    theta: Vec<f64>,
    next: Vec<[f64; 2]>,
    theta_bandwidth: f64,
    state_bandwidth: f64,
}

impl ConditionalKdeStandIn {
    /// Pairs from a ballistic landing point x′ = 5·sin(2θ) (with noise), y′ near 0.
    fn new(seed: u64) -> Self {
        let mut rng = pamdp_core::rng::rng(seed);
        let mut pairs: Vec<(f64, [f64; 2])> = (0..1000)
            .map(|_| {
                let t: f64 = rng.random_range(0.0..1.57);
                let x = 5.0 * (2.0 * t).sin() + 0.2 * rng.sample::<f64, _>(StandardNormal);
                let y = 0.3 * rng.sample::<f64, _>(StandardNormal);
                (t, [x, y])
            })
            .collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self {
            theta: pairs.iter().map(|p| p.0).collect(),
            next: pairs.iter().map(|p| p.1).collect(),
            theta_bandwidth: 0.05,
            state_bandwidth: 0.1,
        }
    }
}

impl ImageModel for ConditionalKdeStandIn {
    fn theta_dim(&self) -> usize {
        1
    }

    fn sample_next(&self, _state: &[f64], theta: &[f64], rng: &mut dyn Rng) -> State {
        let (t, h) = (theta[0], self.theta_bandwidth);
        let lo = self.theta.partition_point(|&x| x < t - 4.0 * h);
        let hi = self
            .theta
            .partition_point(|&x| x <= t + 4.0 * h)
            .max(lo + 1);
        let weights: Vec<f64> = self.theta[lo..hi]
            .iter()
            .map(|&x| (-0.5 * ((x - t) / h).powi(2)).exp())
            .collect();
        let total: f64 = weights.iter().sum();
        let mut u = rng.random_range(0.0..1.0) * total;
        let mut pick = hi - 1;
        for (k, w) in weights.iter().enumerate() {
            if u < *w {
                pick = lo + k;
                break;
            }
            u -= w;
        }
        let [x, y] = self.next[pick];
        vec![
            x + self.state_bandwidth * rng.sample::<f64, _>(StandardNormal),
            y + self.state_bandwidth * rng.sample::<f64, _>(StandardNormal),
        ]
    }
}

/// The start distribution: the catapult's canonical start (the image does not depend on it).
struct Start;

impl StateDistribution for Start {
    fn sample(&self, _rng: &mut dyn Rng) -> State {
        vec![0.0, 0.0]
    }
}

fn search(c: &mut Criterion) {
    let svm = SvmStandIn::new(1);
    let kde = ConditionalKdeStandIn::new(2);
    let inter = Intersection::new(&kde, &svm, &Start);
    let range = ThetaRange::interval(0.0, 1.57).unwrap_or_else(|e| panic!("{e}"));
    let params = SearchParams {
        delta: 1.57 / 1000.0,
        samples: 1000,
        ..SearchParams::default()
    };
    let mut group = c.benchmark_group("intersect");
    group.sample_size(10);
    group.bench_function("grid_search 1-D, 1000 points x 1000 samples", |b| {
        b.iter(|| {
            let found =
                theta_grid_search(&inter, &range, &params).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(found.curve.len(), 1000);
            black_box(found.m_tilde)
        })
    });
    // The same search in two stages: a 100-sample pilot everywhere, the full 1000 samples only
    // where the maximum may lie (upper 3σ bound above the best lower 3σ bound).
    let two_stage = SearchParams {
        pilot_samples: Some(100),
        ..params.clone()
    };
    group.bench_function(
        "grid_search 1-D, 1000 points x (100 pilot, 1000 refined)",
        |b| {
            b.iter(|| {
                let found =
                    theta_grid_search(&inter, &range, &two_stage).unwrap_or_else(|e| panic!("{e}"));
                black_box(found.m_tilde)
            })
        },
    );
    group.bench_function("one estimate, 1000 samples", |b| {
        b.iter(|| {
            black_box(
                inter
                    .estimate(&[0.4], 1000, 3)
                    .unwrap_or_else(|e| panic!("{e}")),
            )
        })
    });
    // The stand-ins alone, to split the cost of one estimate between the models and the
    // estimator.
    let states: Vec<State> = {
        let mut rng = pamdp_core::rng::rng(4);
        (0..1000)
            .map(|_| kde.sample_next(&[0.0, 0.0], &[0.4], &mut rng))
            .collect()
    };
    group.bench_function("precondition stand-in, 1000 states", |b| {
        b.iter(|| {
            states
                .iter()
                .map(|s| svm.probability(ArrayView1::from(&s[..])))
                .sum::<f64>()
        })
    });
    group.bench_function("image stand-in, 1000 draws", |b| {
        let mut rng = pamdp_core::rng::rng(5);
        b.iter(|| {
            (0..1000)
                .map(|_| kde.sample_next(&[0.0, 0.0], &[0.4], &mut rng)[0])
                .sum::<f64>()
        })
    });
    let (theta, labels) = inter
        .labelled_samples(&range, 2000, 5)
        .unwrap_or_else(|e| panic!("{e}"));
    group.bench_function("boosted fit, 2000 samples, 100 trees", |b| {
        b.iter(|| {
            black_box(
                BoostedClassifier::fit(theta.view(), &labels, &BoostParams::default())
                    .unwrap_or_else(|e| panic!("{e}")),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, search);
criterion_main!(benches);
