//! Subcommands of the `parasym` binary, one module each.

pub mod explore;
pub mod inspect;
pub mod learn;
pub mod output;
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

/// Whether standard output was closed when the command started (`parasym inspect m >&-`).
///
/// The Rust runtime opens `/dev/null` for a standard stream it finds closed, so that a write
/// to it neither fails nor lands in a file the command opens later; writes then vanish. That
/// `/dev/null` is open for reading and writing, where a shell's `> /dev/null` opens it for
/// writing only, which tells the two apart (on Linux, through `/proc`; elsewhere this says
/// `false`).
pub fn stdout_closed() -> bool {
    let Ok(target) = std::fs::read_link("/proc/self/fd/1") else {
        return false;
    };
    if target != std::path::Path::new("/dev/null") {
        return false;
    }
    let Ok(info) = std::fs::read_to_string("/proc/self/fdinfo/1") else {
        return false;
    };
    info.lines()
        .find_map(|l| l.strip_prefix("flags:"))
        .and_then(|f| u32::from_str_radix(f.trim(), 8).ok())
        // O_ACCMODE = 3, O_RDWR = 2.
        .is_some_and(|flags| flags & 3 == 2)
}

/// Loads a model file. When it is missing because a `learn` into its folder was stopped, the
/// previous model is put back first, and what was done is said on standard error
/// ([`output::recover_model_folder`]).
///
/// # Errors
/// As [`parasym::model::load`].
pub fn load_model(path: &std::path::Path) -> anyhow::Result<parasym::pipeline::Learned> {
    for said in output::recover_model_folder(path)? {
        eprintln!("warning: {said}");
    }
    Ok(parasym::model::load(path)?)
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
