//! The user's data on disk: the dataset file, written whole and atomically after every round,
//! and the round state beside it, from which an interrupted run resumes.

use std::path::{Path, PathBuf};

use pamdp_core::{Dataset, Environment};
use serde::{Deserialize, Serialize};

use crate::{ExploreError, RoundReport, StopReason};

/// The format name of the round-state file.
const FORMAT: &str = "parasym-explore-state";
/// Its version.
const VERSION: u32 = 1;

/// The round-state file beside the dataset file `dataset`: its name with `.explore.json`
/// added (`data.msgpack` → `data.msgpack.explore.json`).
pub fn state_path(dataset: &Path) -> PathBuf {
    let mut name = dataset.file_name().unwrap_or_default().to_os_string();
    name.push(".explore.json");
    dataset.with_file_name(name)
}

/// What a run has done so far, as the round-state file keeps it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct RoundState {
    format: String,
    version: u32,
    /// The settings the run must keep to resume ([`crate::ExploreParams::schedule`]).
    pub schedule: serde_json::Value,
    /// The round the run goes on with.
    pub next_round: usize,
    /// Rows of the dataset when the state was written: a dataset file written after it
    /// (rows appended, the state not yet) is cut back to these.
    pub transitions: usize,
    /// Why the run ended, if it did ([`StopReason::Interrupted`] is never stored).
    pub stopped: Option<StopReason>,
    /// Every round's report so far.
    pub rounds: Vec<RoundReport>,
}

impl RoundState {
    pub fn new(schedule: serde_json::Value, transitions: usize) -> Self {
        Self {
            format: FORMAT.into(),
            version: VERSION,
            schedule,
            next_round: 0,
            transitions,
            stopped: None,
            rounds: Vec::new(),
        }
    }
}

/// Loads the dataset file and its round state, when the file exists: the data checked
/// against the environment's spaces, cut back to the rows the state counts, and the state
/// checked against `schedule`. A dataset file without a round state starts at round 0 with
/// its rows.
pub(crate) fn load<E: Environment>(
    path: &Path,
    env: &E,
    schedule: &serde_json::Value,
) -> Result<Option<(Dataset, RoundState)>, ExploreError> {
    if !path.exists() {
        return Ok(None);
    }
    let mut data = pamdp_core::io::read_msgpack(path).map_err(|source| ExploreError::Dataset {
        path: path.to_path_buf(),
        source,
    })?;
    let mismatch = |reason: &str| ExploreError::DatasetMismatch {
        path: path.to_path_buf(),
        reason: reason.into(),
    };
    if data.state_space() != env.state_space() {
        return Err(mismatch("its state variables are not the environment's"));
    }
    if data.skills() != env.skills() {
        return Err(mismatch("its skills are not the environment's"));
    }
    let side = state_path(path);
    if !side.exists() {
        let state = RoundState::new(schedule.clone(), data.len());
        return Ok(Some((data, state)));
    }
    let text = pamdp_core::io::read_text(&side)
        .map_err(|e| ExploreError::round_state(&side, e.to_string()))?;
    let state: RoundState = serde_json::from_str(&text)
        .map_err(|e| ExploreError::round_state(&side, format!("not a round state: {e}")))?;
    if state.format != FORMAT || state.version != VERSION {
        return Err(ExploreError::round_state(
            &side,
            format!(
                "format `{}` version {} (this build reads `{FORMAT}` version {VERSION})",
                state.format, state.version
            ),
        ));
    }
    if let Some(field) = first_difference(&state.schedule, schedule) {
        return Err(ExploreError::round_state(
            &side,
            format!(
                "written by a run with another `{field}` ({} there, {} now); resume with the \
                 same settings, or start afresh with another dataset file",
                state
                    .schedule
                    .get(&field)
                    .unwrap_or(&serde_json::Value::Null),
                schedule.get(&field).unwrap_or(&serde_json::Value::Null),
            ),
        ));
    }
    if data.len() < state.transitions {
        return Err(ExploreError::round_state(
            &side,
            format!(
                "counts {} transitions, but the dataset holds {}",
                state.transitions,
                data.len()
            ),
        ));
    }
    data.truncate(state.transitions);
    Ok(Some((data, state)))
}

/// The first field whose value differs between two JSON objects.
fn first_difference(a: &serde_json::Value, b: &serde_json::Value) -> Option<String> {
    let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
        return (a != b).then(|| "settings".into());
    };
    b.keys()
        .chain(a.keys())
        .find(|k| a.get(*k) != b.get(*k))
        .cloned()
}

/// Writes the dataset, then the round state, each atomically.
pub(crate) fn save(path: &Path, data: &Dataset, state: &RoundState) -> Result<(), ExploreError> {
    let err = |source| ExploreError::Dataset {
        path: path.to_path_buf(),
        source,
    };
    pamdp_core::io::write_msgpack(data, path).map_err(err)?;
    let side = state_path(path);
    let json = serde_json::to_vec_pretty(state)
        .map_err(|e| ExploreError::round_state(&side, e.to_string()))?;
    pamdp_core::io::write_bytes_atomic(&side, &json)
        .map_err(|e| ExploreError::round_state(&side, e.to_string()))
}
