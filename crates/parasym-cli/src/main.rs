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
    /// Learn a symbolic model from a dataset file and its manifest.
    Learn(cli::learn::LearnArgs),
    /// Plan for a goal with a learned model.
    Plan(cli::plan::PlanArgs),
    /// Describe a learned model's partitions, symbols and operators.
    Inspect(cli::inspect::InspectArgs),
    /// Solve a PPDDL problem with LRTDP, RTDP or value iteration.
    Solve(cli::solve::SolveArgs),
    /// Collect where the model is unsure on a built-in domain until a plan reaches its goal.
    Explore(cli::explore::ExploreArgs),
}

/// Runs the command. A user error (a bad file, option or goal) prints one message with its
/// causes and exits with 1, whatever `RUST_BACKTRACE` says; a panic is a bug and keeps Rust's
/// report, backtrace included.
fn main() -> std::process::ExitCode {
    parasym_cli::init_tracing();
    let command = Cli::parse().command;
    // Nothing the command prints could be read: refuse before doing any work.
    if cli::stdout_closed() {
        eprintln!("error: standard output is closed, so nothing this command prints can be read");
        return std::process::ExitCode::FAILURE;
    }
    let result = match command {
        Command::Learn(args) => cli::learn::run(&args),
        Command::Plan(args) => cli::plan::run(&args),
        Command::Inspect(args) => cli::inspect::run(&args),
        Command::Solve(args) => cli::solve::run(&args),
        Command::Explore(args) => cli::explore::run(&args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", cli::report(&e));
            std::process::ExitCode::FAILURE
        }
    }
}
