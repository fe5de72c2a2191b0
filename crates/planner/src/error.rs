//! The one error type of `planner`.

/// Everything that can go wrong planning.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A setting is out of its domain.
    #[error("planner parameter `{name}` = {value} is out of range")]
    Params {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The search stored more states than allowed.
    #[error("task `{task}`: more than {limit} states (raise max_states)")]
    TooManyStates {
        /// The task.
        task: String,
        /// The limit.
        limit: usize,
    },
    /// The search ran out of trials before s₀ was solved.
    #[error("task `{task}`: not solved after {trials} trials")]
    NotConverged {
        /// The task.
        task: String,
        /// Trials run.
        trials: u64,
    },
    /// The goal cannot be reached from the start state.
    #[error("task `{task}`: the goal cannot be reached from the start state")]
    Unreachable {
        /// The task.
        task: String,
    },
    /// A symbolic model refers to a symbol or skill that does not exist, or is malformed.
    #[error("symbolic model `{model}`: {message}")]
    Model {
        /// The model.
        model: String,
        /// What is wrong.
        message: String,
    },
}

/// `Result` with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl From<Error> for pamdp_core::Error {
    fn from(e: Error) -> Self {
        match e {
            Error::Unreachable { task } => pamdp_core::Error::Unreachable { task },
            e => pamdp_core::Error::Stage {
                stage: "planner".into(),
                message: e.to_string(),
            },
        }
    }
}
