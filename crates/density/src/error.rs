//! The error types of `density`: [`DensityError`] for the densities, the tests and the
//! mergers, [`SymbolError`] for building symbols from grounding sets, [`OperatorError`] for
//! building operators from the symbols.

/// Everything that can go wrong in `density`; each variant names the input at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DensityError {
    /// A data set has no rows (or no columns).
    #[error("{what} is empty")]
    Empty {
        /// Which input.
        what: String,
    },
    /// A value in the data is NaN or infinite.
    #[error("{what}: row {row}, column {column}: non-finite value {value}")]
    NonFinite {
        /// Which input.
        what: String,
        /// 0-based row of the value.
        row: usize,
        /// 0-based column of the value.
        column: usize,
        /// The value found.
        value: f64,
    },
    /// Two inputs that must agree in shape do not.
    #[error("{what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// What was checked.
        what: String,
        /// The size expected.
        expected: usize,
        /// The size found.
        got: usize,
    },
    /// Too few samples for the operation.
    #[error("{what}: {got} sample(s), at least {needed} needed")]
    TooFewSamples {
        /// What needs them.
        what: String,
        /// The minimum.
        needed: usize,
        /// How many there are.
        got: usize,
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
}

impl DensityError {
    pub(crate) fn invalid(name: &str, value: impl ToString, reason: &str) -> Self {
        Self::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}

/// `Result` with [`DensityError`].
pub type Result<T, E = DensityError> = std::result::Result<T, E>;

impl From<DensityError> for pamdp_core::Error {
    fn from(e: DensityError) -> Self {
        match e {
            DensityError::InvalidParameter {
                name,
                value,
                reason,
            } => pamdp_core::Error::InvalidParameter {
                name,
                value,
                reason,
            },
            DensityError::DimensionMismatch {
                what,
                expected,
                got,
            } => pamdp_core::Error::DimensionMismatch {
                what,
                expected,
                got,
            },
            DensityError::Empty { what } => pamdp_core::Error::Empty(what),
            DensityError::NonFinite {
                what,
                row,
                column,
                value,
            } => pamdp_core::Error::NonFinite {
                what: format!("{what} (row {row}, column {column})"),
                value,
            },
            other => pamdp_core::Error::stage("effect", other),
        }
    }
}

/// What can go wrong while building symbols from grounding sets
/// ([`build_symbols`](crate::symbols::build_symbols)).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SymbolError {
    /// The symbol merger failed.
    #[error(transparent)]
    Merger(#[from] pamdp_core::Error),
    /// The symbol merger put a set (an index into the sets it was given) into two groups, or
    /// returned an index it was not given.
    #[error("the symbol merger returned set {set} twice or out of range")]
    SetRepeated {
        /// The index returned.
        set: usize,
    },
    /// The symbol merger put a set into no group.
    #[error("the symbol merger left a grounding set out")]
    SetLost,
    /// A symbol's grounding sets could not be pooled into one matrix (their numbers of
    /// variables differ).
    #[error("pooling a symbol's samples")]
    Pooling(#[source] ndarray::ShapeError),
    /// The start clusterer failed on one factor's start states
    /// ([`grounding_sets`](crate::sets::grounding_sets)).
    #[error("clustering the start states on factor {factor} ({variables} variables)")]
    StartClusters {
        /// The factor's index.
        factor: usize,
        /// Its number of variables.
        variables: usize,
        /// The clusterer's error.
        #[source]
        source: pamdp_core::Error,
    },
}

/// What can go wrong while building operators from the symbols
/// ([`build_operators`](crate::operators::build_operators)).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum OperatorError {
    /// A setting of [`OperatorParams`](crate::operators::OperatorParams) is out of its domain;
    /// the message names it.
    #[error("{0}")]
    Params(String),
}
