//! Subcommands of the `parasym` binary, one module each.

pub mod inspect;
pub mod learn;
pub mod plan;
pub mod solve;

/// Writes a text file atomically.
pub fn write_text(path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    pamdp_core::io::write_atomic(path, |w| {
        w.write_all(text.as_bytes())
            .map_err(|source| pamdp_core::Error::Io {
                path: path.into(),
                source,
            })
    })?;
    Ok(())
}
