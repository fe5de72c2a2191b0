//! Subcommands of the `parasym` binary, one module each.

pub mod inspect;
pub mod learn;
pub mod plan;
pub mod solve;

/// Writes `text` to standard output. A closed pipe (`parasym plan … | head -1`) is not an
/// error: the reader has what it wanted.
///
/// # Errors
/// Any other write error.
pub fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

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
