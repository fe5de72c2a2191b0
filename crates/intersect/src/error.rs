//! The one error type of `intersect`.

/// Everything that can go wrong in `intersect`; each variant names the input at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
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
    /// A vector or matrix has the wrong length or width.
    #[error("{what}: expected {expected} value(s), got {got}")]
    DimensionMismatch {
        /// What was being checked.
        what: String,
        /// The length expected.
        expected: usize,
        /// The length found.
        got: usize,
    },
    /// A curve, θ or model output that must be finite is NaN or infinite.
    #[error("{what}: non-finite value {value}")]
    NonFinite {
        /// What the value is (and at which θ).
        what: String,
        /// The value found.
        value: f64,
    },
    /// A precondition model returned a value outside [0, 1].
    #[error("{what}: {value} is not a probability in [0, 1]")]
    NotAProbability {
        /// Which model, at which θ.
        what: String,
        /// The value found.
        value: f64,
    },
    /// Every start state drawn from Z has zero probability under the source skill's
    /// precondition, so the image of Definition 2 (a ratio of integrals) is undefined there.
    #[error(
        "θ = {theta:?}: all {samples} start states have Pre(o_i, s) = 0; Image(Z, o_i, θ) is undefined"
    )]
    NoStartStateInInitiationSet {
        /// The θ being estimated.
        theta: Vec<f64>,
        /// How many start states were drawn.
        samples: usize,
    },
    /// The grid is too coarse to estimate a slope: no dimension has two points `span` apart.
    #[error(
        "grid with {counts:?} points per dimension has no two points {span} step(s) apart along any axis"
    )]
    GridTooCoarse {
        /// Points per dimension.
        counts: Vec<usize>,
        /// The slope span asked for, in grid steps.
        span: usize,
    },
    /// There is nothing to work on.
    #[error("{0} is empty")]
    Empty(String),
    /// The gradient-boosted classifier failed.
    #[error("gradient-boosted classifier: {0}")]
    Classifier(String),
    /// An error from `pamdp-core` (θ ranges, grids, probabilities).
    #[error(transparent)]
    Core(#[from] pamdp_core::Error),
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
}
