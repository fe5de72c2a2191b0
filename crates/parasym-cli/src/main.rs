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
}

/// Logs to standard error as `RUST_LOG` asks (`info`: each learning stage's span with its time
/// when it closes; `debug`: the per-partition detail; `parasym=debug,classify=info`: per crate).
/// Nothing is logged without `RUST_LOG`, and nothing ever goes to standard output.
fn init_tracing() {
    use tracing_subscriber::prelude::*;
    let Ok(spec) = std::env::var("RUST_LOG") else {
        return;
    };
    let filter: tracing_subscriber::filter::Targets = spec.parse().unwrap_or_else(|e| {
        eprintln!("RUST_LOG=`{spec}`: {e}; logging warnings only");
        tracing_subscriber::filter::Targets::new().with_default(tracing::Level::WARN)
    });
    let layer = tracing_subscriber::fmt::layer()
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_span_events(tracing_subscriber::fmt::format::FmtSpan::CLOSE);
    let _ = tracing_subscriber::registry()
        .with(layer)
        .with(filter)
        .try_init();
}

/// Runs the command. A user error (a bad file, option or goal) prints one message with its
/// causes and exits with 1, whatever `RUST_BACKTRACE` says; a panic is a bug and keeps Rust's
/// report, backtrace included.
fn main() -> std::process::ExitCode {
    init_tracing();
    let result = match Cli::parse().command {
        Command::Learn(args) => cli::learn::run(&args),
        Command::Plan(args) => cli::plan::run(&args),
        Command::Inspect(args) => cli::inspect::run(&args),
        Command::Solve(args) => cli::solve::run(&args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", cli::report(&e));
            std::process::ExitCode::FAILURE
        }
    }
}
