//! `cargo xtask`: the project's task runner.

use anyhow::{Result, bail};

mod bench_planner;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("bench") if args.get(1).map(String::as_str) == Some("planner") => {
            bench_planner::run(&args[2..])
        }
        Some("reproduce") => bail!("`reproduce` lands with the pipeline; see the README"),
        _ => {
            eprintln!("usage: cargo xtask reproduce <catapult|coffee> [--seed N] [--quick]");
            eprintln!("       cargo xtask bench [NAME]");
            Ok(())
        }
    }
}
