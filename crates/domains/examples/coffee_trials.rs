//! Summarises the paper's make-coffee data set over many seeds: how many trials of each skill
//! ran, how many unlocked the cabinet, and how many placements left the button visible; with
//! `--csv FILE` writes the data set of the first seed as a pamdp-core CSV file.
//!
//! `cargo run -p domains --example coffee_trials -- --seeds 100`
use std::path::PathBuf;

use clap::Parser;
use domains::coffee::{BUTTON_AREA, CoffeeSkill, TAG1_X, paper_dataset};

#[derive(Parser, Debug)]
struct Args {
    /// Number of seeds (0, 1, …) to summarise.
    #[arg(long, default_value_t = 100)]
    seeds: u64,
    /// Write the first seed's data set to this CSV file.
    #[arg(long)]
    csv: Option<PathBuf>,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let mut unlocks = Vec::new();
    let mut beside = Vec::new();
    let mut covering = Vec::new();
    for seed in 0..args.seeds {
        let data = paper_dataset(seed)?;
        if seed == 0 {
            println!("skill            trials  ran");
            for s in CoffeeSkill::ALL {
                let d = data.skill_data(s.id())?;
                let ran = d.executed.iter().filter(|&&x| x).count();
                println!("{:<16} {:>6} {:>4}", s.name(), d.len(), ran);
            }
            if let Some(path) = &args.csv {
                pamdp_core::io::write_csv(&data, path)?;
            }
        }
        let u = data.skill_data(CoffeeSkill::UnlockCabinet.id())?;
        unlocks.push(
            (0..u.len())
                .filter(|&i| u.before[[i, TAG1_X]] < 2.5 && u.after[[i, TAG1_X]] > 2.5)
                .count(),
        );
        let p = data.skill_data(CoffeeSkill::PickPlaceCup.id())?;
        let ran: Vec<usize> = (0..p.len()).filter(|&i| p.executed[i]).collect();
        let vis = ran
            .iter()
            .filter(|&&i| p.after[[i, BUTTON_AREA]] > 0.0)
            .count();
        beside.push(vis);
        covering.push(ran.len() - vis);
    }
    let range = |v: &[usize]| {
        let mean = v.iter().sum::<usize>() as f64 / v.len().max(1) as f64;
        let (lo, hi) = (v.iter().min(), v.iter().max());
        format!(
            "mean {mean:.1}, min {}, max {}",
            lo.unwrap_or(&0),
            hi.unwrap_or(&0)
        )
    };
    println!("over {} seeds:", args.seeds);
    println!("  unlocks of a locked cabinet (of 42): {}", range(&unlocks));
    println!("  placements beside the button (of 32): {}", range(&beside));
    println!(
        "  placements covering the button (of 32): {}",
        range(&covering)
    );
    Ok(())
}
