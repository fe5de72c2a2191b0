//! Subcommands of the `parasym` binary, one module each.

pub mod inspect;
pub mod learn;
pub mod plan;
pub mod solve;

/// Writes a text file atomically.
pub fn write_text(path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    Ok(pamdp_core::io::write_bytes_atomic(path, text.as_bytes())?)
}
