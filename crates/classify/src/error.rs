//! The one error type of `classify`.

/// Everything that can go wrong in `classify`; each variant names the input at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClassifyError {
    /// A hyperparameter is out of its domain.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: String,
        /// The value given, as text.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// A feature value is NaN or infinite.
    #[error("{what}: row {row}, column {column}: non-finite value {value}")]
    NonFinite {
        /// Which input (e.g. `positives`, `training data`).
        what: String,
        /// 0-based row.
        row: usize,
        /// 0-based column.
        column: usize,
        /// The value found.
        value: f64,
    },
    /// A matrix or vector has the wrong width or length.
    #[error("{what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// What was being checked.
        what: String,
        /// The size expected.
        expected: usize,
        /// The size found.
        got: usize,
    },
    /// Only one class is present where a binary classifier needs both.
    #[error(
        "{what}: only the {present} class is present ({count} sample(s)); a classifier needs both"
    )]
    OneClass {
        /// What was being fitted.
        what: String,
        /// `positive` or `negative`.
        present: &'static str,
        /// How many samples of that class there are.
        count: usize,
    },
    /// A class has fewer samples than cross-validation folds.
    #[error("{what}: the {class} class has {count} sample(s), fewer than the {folds} folds")]
    TooFewSamples {
        /// What was being split.
        what: String,
        /// `positive` or `negative`.
        class: &'static str,
        /// Its sample count.
        count: usize,
        /// The number of folds asked for.
        folds: usize,
    },
    /// There is nothing to work on.
    #[error("{0} is empty")]
    Empty(String),
}

/// `Result` with [`ClassifyError`].
pub type Result<T, E = ClassifyError> = std::result::Result<T, E>;

impl ClassifyError {
    /// A [`ClassifyError::InvalidParameter`] from its parts.
    pub fn invalid(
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
}

impl From<ClassifyError> for pamdp_core::Error {
    fn from(e: ClassifyError) -> Self {
        match e {
            ClassifyError::InvalidParameter {
                name,
                value,
                reason,
            } => pamdp_core::Error::InvalidParameter {
                name,
                value,
                reason,
            },
            other => pamdp_core::Error::stage("precondition", other),
        }
    }
}
