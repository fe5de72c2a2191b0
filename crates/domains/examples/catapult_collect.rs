//! Collects the paper's catapult dataset (§IV-A1: θ uniform on [0, 1.57] until 10,000 shots)
//! through the pamdp-core collector, with a progress bar, and writes it as CSV or MessagePack,
//! with `manifest.json` beside it, for `parasym learn catapult.csv --manifest manifest.json`.
//!
//! `cargo run -p domains --example catapult_collect -- --out catapult.csv [--seed 0] [--shots 10000]`
use std::path::PathBuf;

use clap::Parser;
use domains::catapult::{Catapult, CatapultParams};
use indicatif::{ProgressBar, ProgressStyle};
use pamdp_core::io::Manifest;

#[derive(Parser, Debug)]
struct Args {
    /// Output file: `.csv` for CSV, anything else for MessagePack.
    #[arg(long)]
    out: PathBuf,
    /// Base seed of the collection.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Number of shots.
    #[arg(long, default_value_t = 10_000)]
    shots: usize,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let env = Catapult::new(CatapultParams::default())?;
    let mut params = env.paper_collect_params(args.seed);
    params.transitions = args.shots;
    let bar = ProgressBar::new(args.shots as u64);
    bar.set_style(ProgressStyle::with_template(
        "{elapsed_precise} [{bar:40}] {pos}/{len} shots ({per_sec})",
    )?);
    let start = std::time::Instant::now();
    let data = pamdp_core::collect(&env, &params, &|p| bar.set_position(p.done as u64))?;
    bar.finish();
    let secs = start.elapsed().as_secs_f64();
    if args.out.extension().is_some_and(|e| e == "csv") {
        pamdp_core::io::write_csv(&data, &args.out)?;
    } else {
        pamdp_core::io::write_msgpack(&data, &args.out)?;
    }
    let manifest = args.out.with_file_name("manifest.json");
    Manifest::new(data.state_space(), data.skills()).write(&manifest)?;
    let episodes = data.episodes().last().map_or(0, |e| e + 1);
    println!(
        "{} shots in {episodes} episodes, {secs:.2} s; wrote {} and {}",
        data.len(),
        args.out.display(),
        manifest.display()
    );
    Ok(())
}
