//! The one error type of `ppddl`.

/// Everything that can go wrong reading, grounding or writing PPDDL. Each variant names the
/// input at fault; positions are 1-based lines and columns.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The text is not well-formed PPDDL.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// The file (or the name given to a string being parsed).
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// What is wrong.
        message: String,
    },
    /// A name is used that was never declared (predicate, type, object, variable, domain).
    #[error("{file}:{line}:{column}: unknown {what} `{name}`")]
    Unknown {
        /// The file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The kind of name: `predicate`, `type`, `object`, `variable`, ...
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A construct the crate does not support (e.g. numeric fluents other than `reward`).
    #[error("{file}:{line}:{column}: unsupported: {message}")]
    Unsupported {
        /// The file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// What is not supported.
        message: String,
    },
    /// A file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The files given do not hold what is needed (no problem, no matching domain, ...).
    #[error("{0}")]
    Missing(String),
    /// Grounding produced too large a task (a precondition's disjunctive normal form).
    #[error("action `{action}`: {message}")]
    TooLarge {
        /// The grounded action.
        action: String,
        /// What grew too large.
        message: String,
    },
    /// A symbolic model cannot be written (bad probability, unknown symbol, ...).
    #[error("symbolic model `{model}`: {message}")]
    Model {
        /// The model's name.
        model: String,
        /// What is wrong.
        message: String,
    },
}

/// `Result` with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
