//! Chain worlds from the command line: a world's rules, its data in parasym's CSV layout, its
//! goal, and the success of a plan run back in it.
//!
//! ```text
//! cargo run -p domains --example chain_world -- describe SEED            the rules, and a plan that works
//! cargo run -p domains --example chain_world -- collect SEED ROWS DIR    DIR/data.csv and DIR/manifest.json
//! cargo run -p domains --example chain_world -- run SEED PLAN N [RUN_SEED]  success of an open-loop plan over N runs
//! cargo run -p domains --example chain_world -- goal SEED                the goal as `parasym plan --goal` predicates
//! ```
//!
//! Add `--sensors` to any command for the same world as a robot's logger would record it.
//! PLAN is what `parasym plan --json` prints, or a list of `[skill, lower, upper]`: the JSON
//! itself, a file holding it, or `-` for standard input.
use std::io::Read as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use domains::chain::{ChainEnv, ChainWorld, parse_plan};
use pamdp_core::io::{Manifest, write_csv};

#[derive(Parser, Debug)]
struct Args {
    #[command(subcommand)]
    command: Command,
    /// The world as a robot's logger records it: noisy readings, start spots, continuous
    /// misses, `ResetObjects`.
    #[arg(long, global = true)]
    sensors: bool,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The world's rules as JSON, and a plan that works with its measured success.
    Describe { seed: u64 },
    /// Collect ROWS transitions with the random agent into DIR/data.csv and DIR/manifest.json.
    Collect {
        seed: u64,
        rows: usize,
        dir: PathBuf,
    },
    /// The share of N open-loop runs of PLAN that reach the goal.
    Run {
        seed: u64,
        plan: String,
        n: usize,
        #[arg(default_value_t = 0)]
        run_seed: u64,
    },
    /// The goal as `parasym plan --goal` predicates, one a line.
    Goal { seed: u64 },
}

/// The plan's JSON: the argument itself, standard input for `-`, or the file it names.
fn plan_text(arg: &str) -> Result<String> {
    if arg.trim_start().starts_with(['[', '{']) {
        return Ok(arg.to_string());
    }
    if arg == "-" {
        let mut text = String::new();
        std::io::stdin().read_to_string(&mut text)?;
        return Ok(text);
    }
    std::fs::read_to_string(arg).with_context(|| format!("reading the plan file {arg}"))
}

fn collect(world: ChainWorld, rows: usize, dir: &Path) -> Result<()> {
    let env = ChainEnv::new(world)?;
    let data = pamdp_core::collect(&env, &env.collect_params(rows), &|_| {})?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_csv(&data, &dir.join("data.csv"))?;
    Manifest::new(data.state_space(), data.skills()).write(&dir.join("manifest.json"))?;
    // An episode ends at the goal, so each row that reaches it is a goal transition.
    let goals = data.rewards().iter().filter(|&&r| r == 0.0).count();
    println!(
        "{rows} rows with {goals} goal transitions in {}",
        dir.display()
    );
    Ok(())
}

/// Runs the command; an error is one line on standard error and exit status 1.
fn main() -> std::process::ExitCode {
    match run(&Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<()> {
    let world = |seed| ChainWorld::new(seed, args.sensors);
    match &args.command {
        Command::Describe { seed } => print!("{}", world(*seed).describe()?),
        Command::Collect { seed, rows, dir } => collect(world(*seed), *rows, dir)?,
        Command::Run {
            seed,
            plan,
            n,
            run_seed,
        } => {
            let plan = parse_plan(&plan_text(plan)?)?;
            println!("{}", world(*seed).success_rate(&plan, *n, *run_seed)?);
        }
        Command::Goal { seed } => println!("{}", world(*seed).goal_predicates().join("\n")),
    }
    Ok(())
}
