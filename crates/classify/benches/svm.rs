//! The `classify` benchmark on 2,000 2-D points (a circle boundary with 5 % label noise), C = 1,
//! γ = 1: fit, fit with Platt probabilities (5-fold, as LIBSVM), 10,000 probability predictions,
//! and the paper-size grid search (8 C × 8 γ × 3 folds, class-balanced).
//!
//! `cargo bench -p classify --bench svm` runs the criterion groups. With
//! `CLASSIFY_BENCH_PYTHON=/path/to/python` (one with scikit-learn) it then runs
//! `fixtures/classify/bench_sklearn.py` on the same points and prints both side by side with the
//! ratios ours / LIBSVM and the test accuracies.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

use classify::{ClassWeight, GridParams, ProbabilisticSvm, Svm, SvmParams, svm_grid_search};
use criterion::{Criterion, criterion_group};
use ndarray::Array2;
use rand::RngExt;

/// n points uniform on [−1.5, 1.5]², label = inside the unit circle, each flipped with
/// probability `noise`.
fn circle(n: usize, noise: f64, seed: u64) -> (Array2<f64>, Vec<bool>) {
    let mut rng = pamdp_core::rng::rng(seed);
    let x = Array2::from_shape_fn((n, 2), |_| rng.random_range(-1.5..1.5));
    let y = x
        .outer_iter()
        .map(|r| (r[0] * r[0] + r[1] * r[1] < 1.0) != rng.random_bool(noise))
        .collect();
    (x, y)
}

fn fit_params() -> SvmParams {
    SvmParams {
        class_weight: ClassWeight::Uniform,
        ..SvmParams::default()
    }
}

fn grid_params() -> GridParams {
    GridParams::default()
}

fn benches(c: &mut Criterion) {
    let (x, y) = circle(2000, 0.05, 1);
    let (xt, _) = circle(10_000, 0.0, 2);
    let mut g = c.benchmark_group("svm_2000");
    g.sample_size(10);
    g.bench_function("fit", |b| {
        b.iter(|| Svm::fit(black_box(x.view()), &y, &fit_params()).unwrap())
    });
    g.bench_function("fit_probability", |b| {
        b.iter(|| ProbabilisticSvm::fit(black_box(x.view()), &y, &fit_params(), 5, 0).unwrap())
    });
    let model = ProbabilisticSvm::fit(x.view(), &y, &fit_params(), 5, 0).unwrap();
    g.bench_function("predict_proba_10000", |b| {
        b.iter(|| model.predict_proba(black_box(xt.view())).unwrap())
    });
    g.bench_function("grid_8x8x3", |b| {
        b.iter(|| svm_grid_search(black_box(x.view()), &y, &grid_params(), 0).unwrap())
    });
    g.finish();
}

criterion_group!(group, benches);

fn median<T>(repeat: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut ts = Vec::new();
    let mut out = None;
    for _ in 0..repeat {
        let t = Instant::now();
        out = Some(f());
        ts.push(t.elapsed().as_secs_f64());
    }
    ts.sort_by(f64::total_cmp);
    (ts[ts.len() / 2], out.unwrap())
}

fn accuracy(model: &Svm, x: &Array2<f64>, y: &[bool]) -> f64 {
    let f = model.decision_function(x.view()).unwrap();
    f.iter().zip(y).filter(|&(&v, &b)| (v > 0.0) == b).count() as f64 / y.len() as f64
}

fn write_csv(path: &std::path::Path, x: &Array2<f64>, y: &[bool]) {
    let mut f = std::fs::File::create(path).unwrap();
    for (r, &b) in x.outer_iter().zip(y) {
        writeln!(f, "{:?},{:?},{}", r[0], r[1], u8::from(b)).unwrap();
    }
}

/// Ours against scikit-learn on the same points, when a Python is given.
fn compare() {
    let Ok(python) = std::env::var("CLASSIFY_BENCH_PYTHON") else {
        println!("(set CLASSIFY_BENCH_PYTHON to a Python with scikit-learn for the comparison)");
        return;
    };
    let (x, y) = circle(2000, 0.05, 1);
    let (xt, yt) = circle(10_000, 0.0, 2);
    let dir = std::env::temp_dir();
    let (train, test) = (
        dir.join("classify_bench_train.csv"),
        dir.join("classify_bench_test.csv"),
    );
    write_csv(&train, &x, &y);
    write_csv(&test, &xt, &yt);
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/classify/bench_sklearn.py"
    );
    let out = std::process::Command::new(python)
        .args([script, train.to_str().unwrap(), test.to_str().unwrap()])
        .output()
        .unwrap();
    let sk: serde_json::Value = match serde_json::from_slice(&out.stdout) {
        Ok(v) => v,
        Err(e) => {
            println!(
                "scikit-learn run failed: {e}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            return;
        }
    };
    let (fit_t, model) = median(7, || Svm::fit(x.view(), &y, &fit_params()).unwrap());
    let (prob_t, pmodel) = median(5, || {
        ProbabilisticSvm::fit(x.view(), &y, &fit_params(), 5, 0).unwrap()
    });
    let (pred_t, _) = median(7, || pmodel.predict_proba(xt.view()).unwrap());
    // How much of a batch prediction a matrix-product (GEMM) formulation could save: the same
    // number of exponentials alone, single-threaded, against the whole decision function on one
    // thread. What a GEMM computes is the difference.
    let nsv = pmodel.svm.support().len();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (direct_t, _) = median(7, || {
        one.install(|| pmodel.svm.decision_function(xt.view()).unwrap())
    });
    let (exp_t, _) = median(7, || {
        let mut s = 0.0;
        for i in 0..xt.nrows() * nsv {
            s += black_box(-(i as f64) * 1e-7).exp();
        }
        black_box(s)
    });
    let (grid_t, gs) = median(2, || {
        svm_grid_search(x.view(), &y, &grid_params(), 0).unwrap()
    });
    let best = gs.best_point();
    let best_model = Svm::fit(
        x.view(),
        &y,
        &SvmParams {
            c: best.c,
            gamma: best.gamma,
            ..SvmParams::default()
        },
    )
    .unwrap();
    println!(
        "\nclassify vs scikit-learn {} (LIBSVM), 2,000 points, same data, same run",
        sk["versions"]["scikit-learn"].as_str().unwrap_or("?")
    );
    println!(
        "{:<28} {:>10} {:>10} {:>8}",
        "operation", "ours (s)", "LIBSVM (s)", "ratio"
    );
    for (name, ours, key) in [
        ("fit C=1 γ=1", fit_t, "fit_s"),
        ("fit with probabilities", prob_t, "fit_probability_s"),
        ("10,000 probabilities", pred_t, "predict_proba_10000_s"),
        ("grid 8 C × 8 γ × 3 folds", grid_t, "grid_8x8x3_s"),
    ] {
        let theirs = sk[key].as_f64().unwrap_or(f64::NAN);
        println!(
            "{name:<28} {ours:>10.4} {theirs:>10.4} {:>8.2}",
            ours / theirs
        );
    }
    println!(
        "test accuracy, C=1 γ=1: ours {:.4} ({} SVs), LIBSVM {:.4} ({} SVs)",
        accuracy(&model, &xt, &yt),
        model.support().len(),
        sk["fit_test_accuracy"].as_f64().unwrap_or(f64::NAN),
        sk["support_vectors"]
    );
    println!(
        "kernel cost, one thread, 10,000 × {nsv} kernel values: direct {direct_t:.4} s, of which \
         the exponentials alone take {exp_t:.4} s ({:.0} %)",
        100.0 * exp_t / direct_t
    );
    println!(
        "grid best: ours (C {}, γ {}) test accuracy {:.4}; LIBSVM (C, γ) = {} test accuracy {:.4}",
        best.c,
        best.gamma,
        accuracy(&best_model, &xt, &yt),
        sk["grid_best"],
        sk["grid_test_accuracy"].as_f64().unwrap_or(f64::NAN)
    );
}

fn main() {
    group();
    Criterion::default().configure_from_args().final_summary();
    compare();
}
