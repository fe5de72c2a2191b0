//! The `parasym` command.

use clap::{Parser, Subcommand};

mod cli;

/// Learning symbolic representations for planning with parameterized skills.
#[derive(Debug, Parser)]
#[command(name = "parasym", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Solve a PPDDL problem with LRTDP, RTDP or value iteration.
    Solve(cli::solve::SolveArgs),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Solve(args) => cli::solve::run(&args),
    }
}
