//! Subcommands of the `parasym` binary, one module each.

pub mod inspect;
pub mod learn;
pub mod plan;
pub mod solve;

/// Writes a text file atomically.
pub fn write_text(path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    Ok(pamdp_core::io::write_bytes_atomic(path, text.as_bytes())?)
}

/// An error and its causes on one line, `outer: cause: root cause`, for people: a cause whose
/// text the message before it already holds (as an I/O error shown inside the error naming its
/// file) is not repeated. No backtrace is printed.
pub fn report(e: &anyhow::Error) -> String {
    parasym::error_report(e.as_ref())
}
