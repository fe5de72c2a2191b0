//! Shots per second of the catapult on one and two threads, and the time to collect the
//! paper's 10,000-shot dataset (§IV-A1) through the pamdp-core collector.
//!
//! `cargo bench -p domains --bench catapult`
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, Throughput, criterion_group};
use domains::catapult::{Catapult, CatapultParams};
use pamdp_core::collect;
use rayon::prelude::*;

/// 64 shots at θ evenly over [0, 1.57], each from the canonical scene.
fn shots(env: &Catapult) -> Vec<Vec<f64>> {
    (0..64)
        .into_par_iter()
        .map(|k| {
            let mut e = env.clone();
            e.shoot(1.57 * f64::from(k) / 63.0).unwrap()
        })
        .collect()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn bench_shots(c: &mut Criterion) {
    let env = Catapult::new(CatapultParams::default()).unwrap();
    let mut g = c.benchmark_group("catapult_shots");
    g.throughput(Throughput::Elements(64));
    for threads in [1, 2] {
        let p = pool(threads);
        g.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| p.install(|| black_box(shots(&env))));
        });
    }
    g.finish();
}

/// Criterion's samples of the 1,000-shot collection (10 samples per thread count).
fn bench_collect(c: &mut Criterion) {
    let env = Catapult::new(CatapultParams::default()).unwrap();
    let mut params = env.paper_collect_params(0);
    params.transitions = 1_000;
    let mut g = c.benchmark_group("catapult_collect");
    g.sample_size(10);
    g.throughput(Throughput::Elements(params.transitions as u64));
    for threads in [1, 2] {
        let p = pool(threads);
        g.bench_function(format!("1000_shots_{threads}_threads"), |b| {
            b.iter(|| p.install(|| black_box(collect(&env, &params, &|_| {}).unwrap())));
        });
    }
    g.finish();
}

/// The paper's full 10,000-shot collection, timed once per thread count (ten criterion samples
/// of it would take minutes).
fn time_paper_collection() {
    let env = Catapult::new(CatapultParams::default()).unwrap();
    let params = env.paper_collect_params(0);
    for threads in [1, 2] {
        let start = Instant::now();
        let data = pool(threads).install(|| collect(&env, &params, &|_| {}).unwrap());
        let secs = start.elapsed().as_secs_f64();
        println!(
            "catapult_collect/10000_shots_{threads}_threads: {secs:.2} s ({:.0} shots/s, {} shots)",
            data.len() as f64 / secs,
            data.len()
        );
    }
}

criterion_group!(benches, bench_shots, bench_collect);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    // `cargo bench` passes `--bench`; `cargo test --benches` does not, and skips the long timing.
    if std::env::args().any(|a| a == "--bench") {
        time_paper_collection();
    }
}
