//! Collects the Treasure Game data set of the JAIR experiments (40 episodes × 1,000 options drawn
//! uniformly among those that can run) and writes it as `data.csv` and `manifest.json` in a
//! directory, for `parasym learn DIR/data.csv --manifest DIR/manifest.json`. Prints how often
//! each option ran and how often the rare effects happened.
//!
//! `cargo run -p domains --example treasure_collect -- --episodes 40 --options 1000 --seed 1 --out DIR`
use std::path::PathBuf;

use clap::Parser;
use domains::treasure::{self, CollectParams, TreasureOption};
use pamdp_core::io::{Manifest, write_csv};

#[derive(Parser, Debug)]
struct Args {
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Episodes.
    #[arg(long, default_value_t = 40)]
    episodes: usize,
    /// Executed options per episode (an episode also ends at the goal).
    #[arg(long, default_value_t = 1000)]
    options: usize,
    /// Base seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Leave out the rows of options that could not run.
    #[arg(long)]
    executed_only: bool,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let mut params = CollectParams::jair(args.episodes, args.options, args.seed);
    params.record_unavailable = !args.executed_only;
    let start = std::time::Instant::now();
    let data = treasure::collect_with(&params)?;
    let secs = start.elapsed().as_secs_f64();
    std::fs::create_dir_all(&args.out)?;
    write_csv(&data, &args.out.join("data.csv"))?;
    Manifest::new(data.state_space(), data.skills()).write(&args.out.join("manifest.json"))?;

    let (mut ran, mut refused) = ([0usize; 9], [0usize; 9]);
    let (mut keys, mut bolts, mut golds, mut goals) = (0, 0, 0, 0);
    for i in 0..data.len() {
        let t = data.transition(i);
        let o = t.skill.index();
        if !t.executed {
            refused[o] += 1;
            continue;
        }
        ran[o] += 1;
        // Picked up: the key or the coin moves to the bag on the bottom row.
        keys += usize::from(t.before[5] < 0.9 && t.after[5] > 0.9 && t.before[5] > 0.0);
        bolts += usize::from(t.before[6] > 0.5 && t.after[6] < 0.5);
        golds += usize::from(t.before[8] < 0.9 && t.after[8] > 0.9);
        goals += usize::from(treasure::goal_reached(&t.after)?);
    }
    println!(
        "{} rows ({} executed) in {} episodes, {secs:.2} s; wrote {}",
        data.len(),
        ran.iter().sum::<usize>(),
        args.episodes,
        args.out.display()
    );
    println!("{:<12} {:>8} {:>10}", "option", "executed", "not run");
    for o in TreasureOption::ALL {
        let i = o.id().index();
        println!("{:<12} {:>8} {:>10}", o.name(), ran[i], refused[i]);
    }
    println!(
        "key picked up {keys}, bolt opened {bolts}, coin picked up {golds}, goal reached {goals}"
    );
    Ok(())
}
