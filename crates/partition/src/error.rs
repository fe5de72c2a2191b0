//! The one error type of `partition`.

/// Everything that can go wrong while clustering or partitioning; each variant names the input at
/// fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PartitionError {
    /// A hyperparameter is out of its domain (refused by a `check()`).
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: String,
        /// The value given, as text.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// There are no rows to work on.
    #[error("{what} is empty")]
    Empty {
        /// What was empty (a data matrix, a skill's data).
        what: String,
    },
    /// The data has no columns, so there is no distance to cluster on.
    #[error("{what}: the data has no variables (zero columns)")]
    NoVariables {
        /// What was being clustered.
        what: String,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("{what}: row {row}, column {column}: non-finite value {value}")]
    NonFinite {
        /// The matrix it is in (`data`, `before`, `after`, `theta`).
        what: String,
        /// 0-based row.
        row: usize,
        /// 0-based column.
        column: usize,
        /// The value found.
        value: f64,
    },
    /// Matrices that must agree in shape do not.
    #[error("{what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// What was being checked.
        what: String,
        /// The size expected.
        expected: usize,
        /// The size found.
        got: usize,
    },
    /// Too few samples for the requested statistics.
    #[error("{what}: {got} sample(s), at least {need} needed")]
    TooFewSamples {
        /// What was short of samples (names the skill).
        what: String,
        /// Samples given.
        got: usize,
        /// Samples needed.
        need: usize,
    },
    /// DBSCAN labelled every sample noise, so there is no cluster to build a partition from.
    #[error(
        "{what}: all {samples} sample(s) are DBSCAN noise at ε = {eps}, min_samples = {min_samples}"
    )]
    AllNoise {
        /// What was clustered (names the skill).
        what: String,
        /// The number of samples.
        samples: usize,
        /// The radius used.
        eps: f64,
        /// The core-point threshold used.
        min_samples: usize,
    },
    /// The input is valid but this implementation does not handle it.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// An error from `pamdp-core` (building a θ range or a probability).
    #[error(transparent)]
    Core(#[from] CoreError),
}

/// A `pamdp-core` error, kept as its message so that [`PartitionError`] stays `Clone`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct CoreError(pub String);

impl From<pamdp_core::Error> for PartitionError {
    fn from(e: pamdp_core::Error) -> Self {
        Self::Core(CoreError(e.to_string()))
    }
}

impl From<PartitionError> for pamdp_core::Error {
    fn from(e: PartitionError) -> Self {
        match e {
            PartitionError::InvalidParameter {
                name,
                value,
                reason,
            } => pamdp_core::Error::InvalidParameter {
                name,
                value,
                reason,
            },
            PartitionError::Empty { what } => pamdp_core::Error::Empty(what),
            PartitionError::NonFinite {
                what,
                row,
                column,
                value,
            } => pamdp_core::Error::NonFinite {
                what: format!("{what} row {row} column {column}"),
                value,
            },
            PartitionError::DimensionMismatch {
                what,
                expected,
                got,
            } => pamdp_core::Error::DimensionMismatch {
                what,
                expected,
                got,
            },
            PartitionError::Unsupported(what) => pamdp_core::Error::Unsupported(what),
            other => pamdp_core::Error::stage("partition", other),
        }
    }
}

/// `Result` with [`PartitionError`].
pub type Result<T, E = PartitionError> = std::result::Result<T, E>;

impl PartitionError {
    /// An [`PartitionError::InvalidParameter`] from its parts.
    pub(crate) fn invalid(name: &str, value: impl ToString, reason: &str) -> Self {
        Self::InvalidParameter {
            name: name.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converts_into_the_pamdp_core_kind() {
        let e: pamdp_core::Error = PartitionError::invalid("eps", -1.0, "must be positive").into();
        assert!(matches!(e, pamdp_core::Error::InvalidParameter { ref name, .. } if name == "eps"));
        let e: pamdp_core::Error = PartitionError::AllNoise {
            what: "effects of skill#2".into(),
            samples: 7,
            eps: 0.32,
            min_samples: 100,
        }
        .into();
        assert!(
            matches!(e, pamdp_core::Error::Stage { ref stage, ref message }
                if stage == "partition" && message.contains("skill#2") && message.contains("0.32"))
        );
        let e: pamdp_core::Error = PartitionError::NonFinite {
            what: "data".into(),
            row: 3,
            column: 1,
            value: f64::INFINITY,
        }
        .into();
        assert!(
            matches!(e, pamdp_core::Error::NonFinite { ref what, .. } if what == "data row 3 column 1")
        );
        let back: PartitionError = pamdp_core::Error::Empty("x".into()).into();
        assert_eq!(back, PartitionError::Core(CoreError("x is empty".into())));
    }
}
