//! The one error type of `domains`.

/// Everything that can go wrong in `domains`: each variant names the input at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A domain parameter is out of its domain.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: String,
        /// The value given, as text.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// A state handed to a domain function has the wrong length or a non-finite value.
    #[error("bad state: {0}")]
    State(#[source] pamdp_core::Error),
    /// A plan handed to a domain cannot be read or run in it (the message names the step).
    #[error("bad plan: {0}")]
    Plan(String),
    /// Building a data set from a domain's transitions failed.
    #[error("building the data set failed: {0}")]
    Dataset(#[source] pamdp_core::Error),
}

impl Error {
    pub(crate) fn invalid(name: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        Self::InvalidParameter {
            name: name.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

impl From<Error> for pamdp_core::Error {
    fn from(e: Error) -> Self {
        match e {
            Error::InvalidParameter {
                name,
                value,
                reason,
            } => pamdp_core::Error::InvalidParameter {
                name,
                value,
                reason,
            },
            Error::Plan(message) => pamdp_core::Error::InvalidParameter {
                name: "plan".into(),
                value: String::new(),
                reason: message,
            },
            Error::State(inner) | Error::Dataset(inner) => inner,
        }
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
