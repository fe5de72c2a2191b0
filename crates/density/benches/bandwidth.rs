//! KDE bandwidth selection on 10,000 standard-normal 3-D points: 20 bandwidths × 3 folds, the
//! job scikit-learn's `GridSearchCV` is timed on in `benches/sklearn_bandwidth.py`.
//!
//! `cargo bench -p density --bench bandwidth` runs it under criterion. With the environment
//! variable `DENSITY_BENCH_ONCE=1` it instead times one run and prints
//! `bandwidth_cv_10k_3d_20x3 <seconds> s <bandwidth>`, which the Python script reads.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group};
use density::{Kde, KdeParams};
use ndarray::Array2;
use rand_distr::{Distribution, StandardNormal};

fn data(n: usize) -> Array2<f64> {
    let mut rng = pamdp_core::rng::rng(42);
    Array2::from_shape_fn((n, 3), |_| StandardNormal.sample(&mut rng))
}

fn bandwidth(c: &mut Criterion) {
    let x = data(10_000);
    let params = KdeParams::default();
    let mut g = c.benchmark_group("kde");
    g.sample_size(10);
    g.bench_function("bandwidth_cv_10k_3d_20x3", |b| {
        b.iter(|| Kde::select_bandwidth(x.view(), &params, 0).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bandwidth);

fn main() {
    if std::env::var_os("DENSITY_BENCH_ONCE").is_some() {
        let x = data(10_000);
        let start = std::time::Instant::now();
        let sel = Kde::select_bandwidth(x.view(), &KdeParams::default(), 0).unwrap();
        let secs = start.elapsed().as_secs_f64();
        println!("bandwidth_cv_10k_3d_20x3 {secs:.4} s {}", sel.bandwidth);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
