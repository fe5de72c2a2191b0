//! The θ search with the real learned models: 1-D Θ = [0, 1.57], 1,000 grid points × 1,000
//! Monte-Carlo samples per point, the image a conditional KDE p(s′ | θ) from `density` (1,000
//! training pairs) and the precondition an RBF SVM with Platt probabilities from `classify`.
//!
//! Run with `cargo bench -p parasym --bench theta_search` (or `cargo xtask bench theta`).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use intersect::{Intersection, SearchParams, theta_grid_search};
use ndarray::Array2;
use pamdp_core::stages::{ImageModel, PreconditionLearner, StateDistribution};
use pamdp_core::{State, ThetaRange, rng};
use rand::{Rng, RngExt};

/// Image(Z, o, θ): s′ ~ p(s′ | θ) from a conditional KDE (the subgoal property: s′ does not
/// depend on s).
struct KdeImage(density::ConditionalKde);

impl ImageModel for KdeImage {
    fn theta_dim(&self) -> usize {
        1
    }
    fn sample_next(&self, _state: &[f64], theta: &[f64], rng: &mut dyn Rng) -> State {
        self.0.sample(theta, rng).unwrap()
    }
    /// All draws of one θ at once: the θ-kernel weights are computed once, not per draw.
    fn sample_next_batch(
        &self,
        states: ndarray::ArrayView2<'_, f64>,
        theta: &[f64],
        rng: &mut dyn Rng,
    ) -> Vec<State> {
        let s = self.0.sample_batch(theta, states.nrows(), rng).unwrap();
        s.outer_iter().map(|r| r.to_vec()).collect()
    }
}

struct Fixed(State);

impl StateDistribution for Fixed {
    fn sample(&self, _: &mut dyn Rng) -> State {
        self.0.clone()
    }
}

fn models() -> (KdeImage, Box<dyn pamdp_core::PreconditionModel>) {
    let mut r = rng::rng(7);
    // A projectile: the landing point moves with θ, with noise.
    let n = 1_000;
    let theta = Array2::from_shape_fn((n, 1), |_| r.random_range(0.0..1.57));
    let effect = Array2::from_shape_fn((n, 2), |(i, j)| {
        if j == 0 {
            2.5 + 2.0 * theta[[i, 0]] + 0.1 * r.random::<f64>()
        } else {
            0.1 * r.random::<f64>()
        }
    });
    let kde = density::ConditionalKde::with_bandwidths(
        effect.view(),
        theta.view(),
        0.1,
        0.1,
        &density::ConditionalKdeParams::default(),
    )
    .unwrap();
    // The next skill runs inside the disc ‖s − (4, 0)‖ < 1.
    let m = 600;
    let states: Array2<f64> = Array2::from_shape_fn((m, 2), |(_, j)| {
        if j == 0 {
            r.random_range(1.0..7.0)
        } else {
            r.random_range(-2.0..2.0)
        }
    });
    let inside: Vec<usize> = (0..m)
        .filter(|&i| (states[[i, 0]] - 4.0).hypot(states[[i, 1]]) < 1.0)
        .collect();
    let outside: Vec<usize> = (0..m)
        .filter(|&i| (states[[i, 0]] - 4.0).hypot(states[[i, 1]]) >= 1.0)
        .collect();
    let pos = states.select(ndarray::Axis(0), &inside);
    let neg = states.select(ndarray::Axis(0), &outside);
    let learner =
        classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast()).unwrap();
    let pre = learner.learn(pos.view(), neg.view(), 3).unwrap();
    (KdeImage(kde), pre)
}

fn bench(c: &mut Criterion) {
    let (image, pre) = models();
    let start = Fixed(vec![0.0, 0.0]);
    let inter = Intersection::new(&image, pre.as_ref(), &start);
    let range = ThetaRange::interval(0.0, 1.57).unwrap();
    let params = SearchParams {
        delta: 1.57 / 1000.0,
        samples: 1000,
        ..SearchParams::default()
    };
    let found = theta_grid_search(&inter, &range, &params).unwrap();
    assert_eq!(found.curve.len(), 1000);
    // The landing point 2.5 + 2θ is at the disc's centre for θ = 0.75.
    assert!(
        (found.best_theta[0] - 0.75).abs() < 0.15,
        "best θ {:?}",
        found.best_theta
    );
    let mut g = c.benchmark_group("theta_search_real_models");
    g.sample_size(10);
    g.bench_function("grid_1000_x_mc_1000", |b| {
        b.iter(|| theta_grid_search(&inter, &range, &params).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
