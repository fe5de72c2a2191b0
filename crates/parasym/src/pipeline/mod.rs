//! The learning pipeline of the paper, stage by stage: partition the skills, learn
//! preconditions (conditional symbols) and effects (distributional symbols), merge symbols,
//! search θ, and build probabilistic operators.

pub mod factors;
pub mod goal;
pub mod operators;
pub mod symbols;

/// What can go wrong while learning or using a symbolic model.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A pipeline setting is out of its domain.
    #[error("invalid pipeline setting: {0}")]
    Params(String),
    /// A goal could not be read or mapped to symbols.
    #[error("goal: {0}")]
    Goal(String),
    /// The learned model is inconsistent or too large to build.
    #[error("model: {0}")]
    Model(String),
    /// A stage failed.
    #[error(transparent)]
    Core(#[from] pamdp_core::Error),
}
