//! `parasym inspect MODEL`: partitions, symbols and operators in words.

use std::path::PathBuf;

use clap::Args;

/// Arguments of `parasym inspect`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// A model written by `parasym learn`.
    pub model: PathBuf,
}

/// Runs `parasym inspect`.
///
/// # Errors
/// For a bad model file.
pub fn run(args: &InspectArgs) -> anyhow::Result<()> {
    let learned = super::load_model(&args.model)?;
    super::emit(&parasym::inspect::describe(&learned))?;
    Ok(())
}
