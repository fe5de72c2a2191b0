//! What can go wrong while exploring.

use std::path::PathBuf;

/// What can go wrong while exploring: a setting out of its domain, a dataset or round-state
/// file that cannot be read or does not belong to the run, or an environment that fails.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExploreError {
    /// A setting of [`ExploreParams`](crate::ExploreParams) is out of its domain.
    #[error("explore setting `{setting}` = {value}: {reason}")]
    Setting {
        /// The setting's field name.
        setting: &'static str,
        /// The value given, as written.
        value: String,
        /// What the value must be.
        reason: &'static str,
    },
    /// The dataset file exists but could not be read as a parasym dataset (or could not be
    /// written).
    #[error("dataset file {}: {source}", path.display())]
    Dataset {
        /// The file.
        path: PathBuf,
        /// What reading or writing it said.
        #[source]
        source: pamdp_core::Error,
    },
    /// The dataset file is a parasym dataset, but over another state space or skill list than
    /// the environment's.
    #[error("dataset file {}: {reason}", path.display())]
    DatasetMismatch {
        /// The file.
        path: PathBuf,
        /// What differs.
        reason: String,
    },
    /// The round-state file beside the dataset (see [`crate::state_path`]) cannot be read, does
    /// not agree with the dataset, or was written by a run with other settings.
    #[error("round state file {}: {reason}", path.display())]
    RoundState {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// The environment failed (a bad call or a simulator error); the run stops there, and the
    /// file keeps the data of the rounds before.
    #[error("the environment: {0}")]
    Environment(#[source] pamdp_core::Error),
    /// Running a plan failed for a reason other than the environment's.
    #[error("running the plan: {0}")]
    Pipeline(#[source] parasym::pipeline::Error),
}

impl ExploreError {
    pub(crate) fn setting(
        setting: &'static str,
        value: impl std::fmt::Display,
        reason: &'static str,
    ) -> Self {
        Self::Setting {
            setting,
            value: value.to_string(),
            reason,
        }
    }

    pub(crate) fn round_state(path: &std::path::Path, reason: impl Into<String>) -> Self {
        Self::RoundState {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }
}
