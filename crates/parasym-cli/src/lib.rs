//! What the `parasym` command shares with the project's other binaries (the task runner
//! `cargo xtask`): the logging set-up. The commands themselves are the binary's.
#![deny(missing_docs)]

/// Logs to standard error as `RUST_LOG` asks (`info`: each learning stage's span with its time
/// when it closes; `debug`: the per-partition detail; `parasym=debug,classify=info`: per crate).
/// Nothing is logged without `RUST_LOG`, and nothing ever goes to standard output. A
/// `RUST_LOG` that cannot be read is reported on standard error, and warnings only are logged.
/// A second call, or a call after another subscriber was set, changes nothing.
pub fn init_tracing() {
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
