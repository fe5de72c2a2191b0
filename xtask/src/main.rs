//! `cargo xtask`: the project's task runner.
//!
//! - `cargo xtask reproduce <experiment> [--seed N] [--quick] [--ks-floor D]`: the paper's
//!   experiments.
//! - `cargo xtask scale catapult [--shots 10000,100000,1000000] [--seed N] [--preset P]
//!   [--runs 200] [--keep-data] [--min-samples N] [--min-partition-samples N]`: the catapult
//!   model's symbols, operators, costs and measured success as the data grows.
//! - `cargo xtask golden [--bless]`: check the golden outputs under `fixtures/golden/` against
//!   what the code makes now, or regenerate them.
//! - `cargo xtask bench [NAME]`: list the benchmarks, or run one.
//! - `cargo xtask explore chain [--seeds 1-10] [--family both|plain|sensors] [--budget 20000]
//!   [--runs 100] [--target 0.95] [--grid 500,1000,...]`: exploration (the `explore` crate)
//!   beside random collection at equal budgets on the chain worlds.

use std::process::Command;

use anyhow::{Context, Result, bail};

/// Criterion benchmarks: (name, package, bench target, what it measures).
const BENCHES: &[(&str, &str, &str, &str)] = &[
    (
        "dataset",
        "pamdp-core",
        "dataset_io",
        "CSV and MessagePack read speed, 1,000,000 rows × 20 state variables",
    ),
    (
        "catapult",
        "domains",
        "catapult",
        "catapult shots per second and the 10,000-shot collection",
    ),
    (
        "dbscan",
        "partition",
        "dbscan",
        "DBSCAN on 10,000 points in 6-D (beside scikit-learn when available)",
    ),
    (
        "partitioner",
        "partition",
        "partitioner",
        "θ-range partitioning of a catapult-sized skill",
    ),
    (
        "kde",
        "density",
        "bandwidth",
        "KDE bandwidth selection on 10,000 3-D points",
    ),
    (
        "svm",
        "classify",
        "svm",
        "SVM fit, Platt fit, predictions and grid search beside LIBSVM",
    ),
    (
        "grid",
        "intersect",
        "grid_search",
        "θ grid search with stand-in models",
    ),
    (
        "solve",
        "planner",
        "solve",
        "planner solve times on small PPDDL problems",
    ),
    (
        "objects",
        "planner",
        "objects",
        "parse, ground and solve a PPDDL problem of 200,000 objects; prints the peak memory",
    ),
    (
        "plan",
        "parasym",
        "plan_model",
        "plans on learned catapult models named in PARASYM_PLAN_MODELS, and their two solves",
    ),
    (
        "theta",
        "parasym",
        "theta_search",
        "θ grid search, 1,000 × 1,000, with the real SVM and conditional KDE",
    ),
];

mod bench_planner;
mod explore;
mod golden;
mod reproduce;
mod scale;

/// Runs the task. An error prints as one message with its causes and exits with 1, whatever
/// `RUST_BACKTRACE` says (as the `parasym` command does), so a list of golden differences
/// reads as it is.
fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<()> {
    // `RUST_LOG` logs as for the `parasym` command.
    parasym_cli::init_tracing();
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("bench") if args.get(1).map(String::as_str) == Some("planner") => {
            bench_planner::run(&args[2..])
        }
        Some("reproduce") => reproduce::run(&args[1..]),
        Some("golden") => golden::run(&args[1..]),
        Some("scale") => scale::run(&args[1..]),
        Some("explore") => explore::run(&args[1..]),
        Some("bench") => bench(args.get(1).map(String::as_str)),
        _ => {
            eprintln!(
                "usage: cargo xtask reproduce <catapult|coffee|treasure> [--seed N] [--quick] [--ks-floor D]"
            );
            eprintln!(
                "       cargo xtask scale catapult [--shots 10000,100000,1000000] [--seed N] [--preset P] [--runs 200] [--keep-data] [--min-samples N] [--min-partition-samples N]"
            );
            eprintln!("       cargo xtask golden [--bless]");
            eprintln!(
                "       cargo xtask explore chain [--seeds 1-10] [--family both|plain|sensors] [--budget 20000] [--runs 100] [--target 0.95] [--grid 500,1000,...]"
            );
            eprintln!("       cargo xtask bench [NAME]");
            Ok(())
        }
    }
}

fn bench(name: Option<&str>) -> Result<()> {
    let Some(name) = name else {
        println!("benchmarks (run one with `cargo xtask bench NAME`):");
        for (name, _, _, what) in BENCHES {
            println!("  {name:<12} {what}");
        }
        return Ok(());
    };
    let Some((_, package, target, _)) = BENCHES.iter().find(|b| b.0 == name) else {
        bail!("no benchmark `{name}`; `cargo xtask bench` lists them");
    };
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(["bench", "--package", package, "--bench", target])
        .status()
        .context("running cargo bench")?;
    if !status.success() {
        bail!("cargo bench failed: {status}");
    }
    Ok(())
}
