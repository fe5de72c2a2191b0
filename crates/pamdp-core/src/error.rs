//! The one error type of `pamdp-core`.

use std::path::PathBuf;

/// Everything that can go wrong in `pamdp-core`: each variant names the input at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A row of a dataset file is malformed. `line` and `column` are 1-based; the column is the
    /// field's position in the row and `field` its header name.
    #[error("{file}:{line}:{column}: {field}: {message}")]
    Row {
        /// The file being read.
        file: String,
        /// 1-based line number in the file.
        line: u64,
        /// 1-based column (field) number in the row.
        column: usize,
        /// The column's header name.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A dataset file had bad rows: the first 100 are listed, in file order, one per line, and
    /// `total` counts them all.
    #[error("{total} bad row(s) in {file}{}", list_rows(errors, *total))]
    BadRows {
        /// The file being read.
        file: String,
        /// One [`Error::Row`] per problem found, the first 100 in file order.
        errors: Vec<Error>,
        /// How many bad rows the file has in all (at least `errors.len()`).
        total: usize,
    },
    /// A file's header (or a manifest) does not describe the dataset it should.
    #[error("{file}: {message}")]
    Format {
        /// The file being read.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A hyperparameter or argument is out of its domain.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: String,
        /// The value given, as text.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// A skill name that the model or dataset does not know.
    #[error("unknown skill `{0}`")]
    UnknownSkill(String),
    /// A state-variable name that the state space does not know.
    #[error("unknown state variable `{0}`")]
    UnknownVariable(String),
    /// θ lies outside the skill's parameter space Θ_o.
    #[error("skill `{skill}`: θ[{dim}] = {value} lies outside [{lower}, {upper}]")]
    ThetaOutOfBounds {
        /// The skill.
        skill: String,
        /// The θ dimension.
        dim: usize,
        /// The value given.
        value: f64,
        /// The lower bound of Θ_o in that dimension.
        lower: f64,
        /// The upper bound of Θ_o in that dimension.
        upper: f64,
    },
    /// A vector or matrix has the wrong length or width.
    #[error("{what}: expected {expected} value(s), got {got}")]
    DimensionMismatch {
        /// What was being built or checked.
        what: String,
        /// The length expected.
        expected: usize,
        /// The length found.
        got: usize,
    },
    /// A value that must be a probability is not in [0, 1].
    #[error("{what}: {value} is not a probability in [0, 1]")]
    InvalidProbability {
        /// What the value is.
        what: String,
        /// The value given.
        value: f64,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("{what}: non-finite value {value}")]
    NonFinite {
        /// What the value is.
        what: String,
        /// The value given.
        value: f64,
    },
    /// There is nothing to work on.
    #[error("{0} is empty")]
    Empty(String),
    /// The operation is not supported by this implementation.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// A planner found no plan: the goal cannot be reached from the start (a
    /// [`Planner`](crate::Planner)'s answer, not a failure of its own).
    #[error("task `{task}`: the goal cannot be reached from the start state")]
    Unreachable {
        /// The planning task.
        task: String,
    },
    /// A stage of the pipeline failed; the message comes from the implementation.
    #[error("{stage}: {message}")]
    Stage {
        /// The stage (partition, precondition, effect, plan, …).
        stage: String,
        /// What went wrong.
        message: String,
    },
    /// A stage failed in the crate that implements it: `source` is that crate's error, kept
    /// whole so that a caller can match on it.
    #[error("{stage}: {context}")]
    Failed {
        /// The stage (`symbol merging`, `θ search`, …).
        stage: String,
        /// What it was doing.
        context: String,
        /// The implementing crate's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// Encoding or decoding a binary or JSON file failed.
    #[error("{}: {message}", path.display())]
    Encoding {
        /// The file.
        path: PathBuf,
        /// The codec's message.
        message: String,
    },
}

/// The rows of an [`Error::BadRows`], one per line, and how many were left out.
fn list_rows(errors: &[Error], total: usize) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for e in errors {
        let _ = write!(out, "\n  {e}");
    }
    if total > errors.len() {
        let _ = write!(out, "\n  … and {} more", total - errors.len());
    }
    out
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An [`Error::InvalidParameter`] from its parts.
    pub fn invalid_parameter(
        name: impl Into<String>,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        Self::InvalidParameter {
            name: name.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// An [`Error::Failed`] from its parts.
    pub fn failed(
        stage: impl Into<String>,
        context: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Self::Failed {
            stage: stage.into(),
            context: context.into(),
            source: Box::new(source),
        }
    }

    /// An [`Error::Stage`] from its parts.
    pub fn stage(stage: impl Into<String>, message: impl ToString) -> Self {
        Self::Stage {
            stage: stage.into(),
            message: message.to_string(),
        }
    }
}
