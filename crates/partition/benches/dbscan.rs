//! DBSCAN on 10,000 points in 6-D (five Gaussian blobs σ 0.1 plus 10 % uniform noise, ε 0.3,
//! min 100), with criterion, then the same job in scikit-learn timed in the same run.
//!
//! A second case has the shape of the catapult's start states at scale, where the preset's
//! `min_samples` grows with the data ([`dense`]): 200,000 points in 9-D, min 2,000, criterion
//! only.
//!
//! scikit-learn runs through `benches/sklearn_dbscan.py` with the Python named by
//! `PARASYM_PYTHON` (default `python3`); without scikit-learn that part is skipped.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Write;
use std::process::Command;
use std::time::Instant;

use criterion::Criterion;
use ndarray::Array2;
use partition::DbscanParams;
use rand::RngExt;
use rand_distr::{Distribution, Normal};

const EPS: f64 = 0.3;
const MIN_SAMPLES: usize = 100;

/// Five blobs with centres uniform in [0, 3]⁶, 1,800 points each at σ 0.1, plus 1,000 points
/// uniform in [−0.5, 3.5]⁶.
fn blobs() -> Array2<f64> {
    let mut rng = pamdp_core::rng::rng(42);
    let normal = Normal::new(0.0, 0.1).unwrap();
    let mut rows = Vec::with_capacity(10_000 * 6);
    for _ in 0..5 {
        let centre: Vec<f64> = (0..6).map(|_| rng.random_range(0.0..3.0)).collect();
        for _ in 0..1800 {
            rows.extend(centre.iter().map(|c| c + normal.sample(&mut rng)));
        }
    }
    for _ in 0..1000 {
        rows.extend((0..6).map(|_| rng.random_range(-0.5..3.5)));
    }
    Array2::from_shape_vec((10_000, 6), rows).unwrap()
}

/// Catapult-like start states at scale: 9 variables, three walls of (x, y, φ); 200,000 points
/// in four tight blobs (every wall standing, or one of three fallen at one spot, reading noise
/// σ 0.003) and 40,000 with one wall fallen anywhere along a 2 m stretch (x uniform, φ varying
/// with it), so the data holds dense cores and a long thin cluster whose density is near the
/// threshold. ε 0.32 and min 2,000: the catapult preset's floors for 200,000 transitions.
fn dense() -> Array2<f64> {
    let mut rng = pamdp_core::rng::rng(7);
    let noise = Normal::new(0.0, 0.003).unwrap();
    let up = std::f64::consts::FRAC_PI_2;
    let standing = [1.0, 0.5, up, 2.0, 0.5, up, 3.0, 0.5, up];
    let mut rows = Vec::with_capacity(200_000 * 9);
    for blob in 0..4 {
        let mut centre = standing;
        if blob > 0 {
            let w = 3 * (blob - 1);
            centre[w] += 0.4;
            centre[w + 1] = 0.1;
            centre[w + 2] = 0.0;
        }
        for _ in 0..40_000 {
            rows.extend(centre.iter().map(|c| c + noise.sample(&mut rng)));
        }
    }
    for _ in 0..40_000 {
        let mut s = standing;
        let x: f64 = rng.random_range(0.0..2.0);
        s[3] = 2.0 + x;
        s[4] = 0.1;
        s[5] = 0.3 * x;
        rows.extend(s.iter().map(|c| c + noise.sample(&mut rng)));
    }
    Array2::from_shape_vec((200_000, 9), rows).unwrap()
}

fn main() {
    let data = blobs();
    let dbscan = DbscanParams {
        eps: EPS,
        min_samples: MIN_SAMPLES,
    }
    .check()
    .unwrap();

    let mut c = Criterion::default().sample_size(10).configure_from_args();
    c.bench_function("dbscan_10k_6d", |b| {
        b.iter(|| dbscan.fit(data.view()).unwrap())
    });
    let big = dense();
    let scaled = DbscanParams {
        eps: 0.32,
        min_samples: 2_000,
    }
    .check()
    .unwrap();
    c.bench_function("dbscan_200k_9d_min_2000", |b| {
        b.iter(|| scaled.fit(big.view()).unwrap())
    });
    c.final_summary();

    let repeats = 5;
    let mut ours = f64::INFINITY;
    let mut result = None;
    for _ in 0..repeats {
        let start = Instant::now();
        let r = dbscan.fit(data.view()).unwrap();
        ours = ours.min(start.elapsed().as_secs_f64());
        result = Some(r);
    }
    let result = result.unwrap();
    println!(
        "partition DBSCAN: best of {repeats}: {ours:.4} s, {} clusters, {} noise, {} threads",
        result.n_clusters(),
        result.noise().len(),
        rayon::current_num_threads()
    );

    let python = std::env::var("PARASYM_PYTHON").unwrap_or_else(|_| "python3".into());
    let dir = std::env::temp_dir().join(format!("parasym-dbscan-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("points.csv");
    let mut f = std::fs::File::create(&csv).unwrap();
    for row in data.outer_iter() {
        let line: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
        writeln!(f, "{}", line.join(",")).unwrap();
    }
    drop(f);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/sklearn_dbscan.py");
    let out = Command::new(&python)
        .arg(script)
        .arg(&csv)
        .arg(EPS.to_string())
        .arg(MIN_SAMPLES.to_string())
        .arg(repeats.to_string())
        .output();
    let _ = std::fs::remove_dir_all(&dir);
    match out {
        Ok(o) if o.status.success() => {
            let text = String::from_utf8_lossy(&o.stdout);
            let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
            let seconds = v["seconds"].as_f64().unwrap_or(f64::NAN);
            let (clusters, noise) = (&v["n_clusters"], &v["n_noise"]);
            println!(
                "scikit-learn DBSCAN: best of {repeats}: {seconds:.4} s, {clusters} clusters, {noise} noise"
            );
            println!("{}", text.trim());
            println!("ratio scikit-learn / partition: {:.2}", seconds / ours);
        }
        Ok(o) if o.status.code() == Some(3) => {
            println!("scikit-learn not importable by {python}: comparison skipped");
        }
        Ok(o) => println!(
            "scikit-learn run failed ({}): {}; comparison skipped",
            o.status,
            String::from_utf8_lossy(&o.stderr).trim()
        ),
        Err(e) => println!("cannot run {python} ({e}): comparison skipped"),
    }
}
