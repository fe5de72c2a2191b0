//! `cargo xtask bench planner [--vi] [--roundtrip] [--epsilon E]`: solves every problem of the IPPC reference
//! table with our LRTDP (cost objective, ε = 0.001, unit cost, dead end 500, as the reference
//! runs) and prints our time and states beside mini-gpt's. With `--vi`, also value iteration
//! (exact) where it fits in memory; with `--roundtrip`, checks parse → write → parse gives the
//! same grounded task for every IPPC file.
//!
//! `B/st` is the bytes of the state store per stored state; `B/all` adds values, flags and the
//! cached successor distributions (mini-gpt recomputes successors instead of caching them).
//!
//! Times are CPU seconds of the solve alone (grounding excluded, as the reference's are).
//!
//! The IPPC folder is `$IPPC_DIR`, else `../shared/ippc` beside the repository; when absent the
//! bench says so and stops.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use planner::{Algorithm, Heuristic, PlanObjective, PlannerParams};

struct Row {
    instance: String,
    heuristic: String,
    value: Option<f64>,
    seconds: Option<f64>,
    states: Option<u64>,
}

fn ippc_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("IPPC_DIR") {
        return PathBuf::from(d);
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/ippc")
}

fn reference(dir: &Path) -> Result<Vec<Row>> {
    let text = std::fs::read_to_string(dir.join("reference.tsv")).context("reference.tsv")?;
    let mut rows = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        if f.len() < 6 {
            continue;
        }
        rows.push(Row {
            instance: f[0].into(),
            heuristic: f[2].into(),
            value: f[3].parse().ok(),
            seconds: f[4].parse().ok(),
            states: f[5].parse().ok(),
        });
    }
    Ok(rows)
}

/// CPU seconds this thread has run (Linux `/proc/thread-self/schedstat`, in nanoseconds), so the
/// figures compare with the reference's CPU seconds on a shared machine; wall time elsewhere.
fn cpu_seconds(wall: Instant) -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or_else(|| wall.elapsed().as_secs_f64(), |ns| ns * 1e-9)
}

fn fmt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{v:.digits$}"))
}

/// Runs the bench.
pub fn run(args: &[String]) -> Result<()> {
    let dir = ippc_dir();
    if !dir.join("reference.tsv").exists() {
        println!(
            "bench planner: no IPPC folder at {} (set IPPC_DIR); skipping",
            dir.display()
        );
        return Ok(());
    }
    let with_vi = args.iter().any(|a| a == "--vi");
    let epsilon = epsilon(args)?;
    println!("LRTDP, cost objective, epsilon {epsilon}");
    if args.iter().any(|a| a == "--roundtrip") {
        roundtrip(&dir)?;
    }
    print_header();
    let mut misses = Vec::new();
    for r in reference(&dir)? {
        let speedup = bench_one(&dir, &r, epsilon, with_vi)?;
        if r.seconds.is_some_and(|s| s > 0.1) && speedup.is_some_and(|x| x < 2.0) {
            misses.push(format!("{} ({})", r.instance, r.heuristic));
        }
    }
    if misses.is_empty() {
        println!("every problem the reference took over 0.1 s on: at least 2x faster");
    } else {
        println!(
            "under 2x faster than the reference (which took over 0.1 s): {}",
            misses.join(", ")
        );
    }
    Ok(())
}

/// The ε given with `--epsilon`, else the planner's default.
fn epsilon(args: &[String]) -> Result<f64> {
    Ok(match args.iter().position(|a| a == "--epsilon") {
        Some(i) => args
            .get(i + 1)
            .and_then(|e| e.parse::<f64>().ok())
            .context("--epsilon needs a number")?,
        None => PlannerParams::default().epsilon,
    })
}

/// Prints the table's column names.
fn print_header() {
    println!(
        "{:<40} {:<7} {:>10} {:>10} {:>10} {:>9} {:>9} {:>7} {:>8} {:>8} {:>6} {:>6}",
        "instance",
        "h",
        "V ours",
        "V ref",
        "V VI",
        "s ours",
        "s ref",
        "speedup",
        "states",
        "ref",
        "B/st",
        "B/all"
    );
}

/// Solves the reference's problem `r` (under `dir`) with LRTDP at `epsilon` and, with
/// `with_vi`, by value iteration too (for the zero heuristic, except the p04 problems), prints
/// its table line, and returns how many times faster than the reference's time the solve was
/// (`None` where the reference has no time).
fn bench_one(dir: &Path, r: &Row, epsilon: f64, with_vi: bool) -> Result<Option<f64>> {
    let path = dir.join(&r.instance);
    let (d, p) = ppddl::load(&path, None)?;
    let task = ppddl::ground(&d, &p)?;
    let heuristic: Heuristic = r.heuristic.parse().map_err(anyhow::Error::msg)?;
    let params = PlannerParams {
        heuristic,
        epsilon,
        ..PlannerParams::default()
    };
    let (sol, secs) = timed_solve(&task, &params)?;
    let stats = sol.stats();
    let vi = if with_vi && r.heuristic == "zero" && !r.instance.contains("p04") {
        value_iteration(&task)
    } else {
        None
    };
    let speedup = r.seconds.map(|s| s / secs);
    println!(
        "{:<40} {:<7} {:>10.4} {:>10} {:>10} {:>9.4} {:>9} {:>7} {:>8} {:>8} {:>6.1} {:>6.0}",
        r.instance,
        r.heuristic,
        sol.value_s0(),
        fmt(r.value, 4),
        fmt(vi, 4),
        secs,
        fmt(r.seconds, 4),
        fmt(speedup, 1),
        stats.states_seen,
        r.states.map_or_else(|| "-".into(), |s| s.to_string()),
        stats.bytes_per_state,
        stats.total_bytes_per_state,
    );
    Ok(speedup)
}

/// Solves `task` with `params`: the solution, and the solve's CPU seconds (its wall seconds
/// when under 0.05 CPU seconds: the scheduler's counter advances in ticks).
fn timed_solve<'t>(
    task: &'t pamdp_core::Task,
    params: &PlannerParams,
) -> Result<(planner::Solution<'t>, f64)> {
    let origin = Instant::now();
    let t = cpu_seconds(origin);
    let sol = planner::solve(task, params)?;
    let cpu = cpu_seconds(origin) - t;
    // The scheduler's counter advances in ticks: short solves are timed by the wall clock.
    let wall = origin.elapsed().as_secs_f64();
    let secs = if cpu > 0.05 { cpu } else { wall };
    Ok((sol, secs))
}

/// The value of `task`'s start state by value iteration (exact; cost objective, at most
/// 3,000,000 states), `None` where it fails.
fn value_iteration(task: &pamdp_core::Task) -> Option<f64> {
    let params = PlannerParams {
        algorithm: Algorithm::ValueIteration,
        objective: PlanObjective::Cost,
        max_states: 3_000_000,
        ..PlannerParams::default()
    };
    planner::solve(task, &params).ok().map(|s| s.value_s0())
}

fn roundtrip(dir: &Path) -> Result<()> {
    let mut files = Vec::new();
    for year in ["ippc2006", "ippc2008"] {
        let Ok(domains) = std::fs::read_dir(dir.join(year)) else {
            continue;
        };
        for d in domains.flatten() {
            for f in std::fs::read_dir(d.path())?.flatten() {
                let name = f.file_name().to_string_lossy().to_string();
                if name.starts_with('p') && name.ends_with(".pddl") {
                    files.push(f.path());
                }
            }
        }
    }
    files.sort();
    let (mut same, mut failed) = (0, Vec::new());
    for f in &files {
        let result = (|| -> Result<bool> {
            let (d, p) = ppddl::load(f, None)?;
            let task = ppddl::ground(&d, &p)?;
            let text = format!("{}{}", ppddl::domain_text(&d), ppddl::problem_text(&p));
            let (d2, p2) = ppddl::select(ppddl::parse_str(&text, "rewritten")?, None)?;
            Ok(ppddl::ground(&d2, &p2)? == task)
        })();
        match result {
            Ok(true) => same += 1,
            Ok(false) => failed.push(format!("{}: different task", f.display())),
            Err(e) => failed.push(format!("{}: {e}", f.display())),
        }
    }
    println!(
        "roundtrip: {same} of {} IPPC files give the same grounded task",
        files.len()
    );
    for f in failed {
        println!("  {f}");
    }
    Ok(())
}
