//! The Python exceptions and the mapping from the Rust errors to them.
//!
//! Every Rust error is mapped explicitly: a dataset problem to [`DatasetError`] with the file,
//! line, column, field and row where the Rust error has them; a model file or model-building
//! problem to [`ModelError`]; a goal to [`GoalError`]; a planning failure to [`PlanError`]; a
//! setting out of its domain to `ValueError`; a file system error to `OSError`.

use pyo3::exceptions::{PyException, PyOSError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    parasym,
    ParasymError,
    PyException,
    "The base class of parasym's errors."
);
pyo3::create_exception!(
    parasym,
    DatasetError,
    ParasymError,
    "A dataset, its arrays or its manifest are malformed. Attributes (None where unknown): `file`, \
     `line` and `column` (1-based), `field` (the column's name), `row` (0-based row of the \
     arrays), and `errors` (one DatasetError per bad row when a file had several)."
);
pyo3::create_exception!(
    parasym,
    ModelError,
    ParasymError,
    "A model file cannot be read, or a learned model is inconsistent or too large."
);
pyo3::create_exception!(
    parasym,
    GoalError,
    ParasymError,
    "A goal cannot be read, names an unknown variable, or no symbol satisfies it."
);
pyo3::create_exception!(
    parasym,
    PlanError,
    ParasymError,
    "Planning failed: the goal cannot be reached, or the search gave up."
);

/// Where a dataset error lies, as far as it is known.
#[derive(Debug, Default, Clone)]
pub struct Location {
    /// The file.
    pub file: Option<String>,
    /// 1-based line.
    pub line: Option<u64>,
    /// 1-based column.
    pub column: Option<usize>,
    /// The column's name.
    pub field: Option<String>,
    /// 0-based row of the arrays.
    pub row: Option<usize>,
}

/// A [`DatasetError`] with its attributes set.
pub fn dataset_error(py: Python<'_>, message: String, at: Location) -> PyErr {
    dataset_error_with(py, message, at, Vec::new())
}

fn dataset_error_with(py: Python<'_>, message: String, at: Location, errors: Vec<PyErr>) -> PyErr {
    let err = DatasetError::new_err(message);
    let value = err.value(py);
    let set = |name: &str, v: Bound<'_, PyAny>| {
        // Setting an attribute on a fresh exception object does not fail.
        let _ = value.setattr(name, v);
    };
    let none = || py.None().into_bound(py);
    set(
        "file",
        at.file
            .and_then(|f| f.into_pyobject(py).ok().map(Bound::into_any))
            .unwrap_or_else(none),
    );
    set(
        "line",
        at.line
            .and_then(|f| f.into_pyobject(py).ok().map(Bound::into_any))
            .unwrap_or_else(none),
    );
    set(
        "column",
        at.column
            .and_then(|f| f.into_pyobject(py).ok().map(Bound::into_any))
            .unwrap_or_else(none),
    );
    set(
        "field",
        at.field
            .and_then(|f| f.into_pyobject(py).ok().map(Bound::into_any))
            .unwrap_or_else(none),
    );
    set(
        "row",
        at.row
            .and_then(|f| f.into_pyobject(py).ok().map(Bound::into_any))
            .unwrap_or_else(none),
    );
    let list: Vec<Bound<'_, PyAny>> = errors
        .into_iter()
        .map(|e| e.value(py).clone().into_any())
        .collect();
    if let Ok(l) = pyo3::types::PyList::new(py, list) {
        set("errors", l.into_any());
    }
    err
}

/// A `pamdp_core` error met while reading or building a dataset.
pub fn from_dataset(py: Python<'_>, e: pamdp_core::Error, row: Option<usize>) -> PyErr {
    use pamdp_core::Error as E;
    match e {
        E::Row {
            ref file,
            line,
            column,
            ref field,
            ..
        } => {
            let at = Location {
                file: Some(file.clone()),
                line: Some(line),
                column: Some(column),
                field: Some(field.clone()),
                row: row.or_else(|| line.checked_sub(2).map(|r| r as usize)),
            };
            dataset_error(py, e.to_string(), at)
        }
        E::BadRows {
            ref file,
            ref errors,
            ..
        } => {
            let first = errors.first().map(|r| match r {
                E::Row {
                    line,
                    column,
                    field,
                    ..
                } => (*line, *column, field.clone()),
                _ => (0, 0, String::new()),
            });
            let message = e.to_string();
            let file = file.clone();
            let E::BadRows { errors, .. } = e else {
                return dataset_error(py, message, Location::default());
            };
            let each: Vec<PyErr> = errors
                .into_iter()
                .map(|r| from_dataset(py, r, None))
                .collect();
            let at = Location {
                file: Some(file),
                line: first.as_ref().map(|f| f.0),
                column: first.as_ref().map(|f| f.1),
                field: first.map(|f| f.2),
                row: None,
            };
            dataset_error_with(py, message, at, each)
        }
        E::Format { ref file, .. } => {
            let at = Location {
                file: Some(file.clone()),
                row,
                ..Location::default()
            };
            dataset_error(py, e.to_string(), at)
        }
        E::Encoding { ref path, .. } => {
            let at = Location {
                file: Some(path.display().to_string()),
                row,
                ..Location::default()
            };
            dataset_error(py, e.to_string(), at)
        }
        E::Io { .. } => PyOSError::new_err(e.to_string()),
        other => {
            let message = match row {
                Some(r) => format!("row {r}: {other}"),
                None => other.to_string(),
            };
            dataset_error(
                py,
                message,
                Location {
                    row,
                    ..Location::default()
                },
            )
        }
    }
}

/// A pipeline error met while learning.
pub fn from_pipeline(py: Python<'_>, e: parasym::pipeline::Error) -> PyErr {
    use parasym::pipeline::Error as E;
    match e {
        E::Params(m) => PyValueError::new_err(format!("invalid pipeline setting: {m}")),
        E::Goal(m) => GoalError::new_err(format!("goal: {m}")),
        E::Model(m) => ModelError::new_err(format!("model: {m}")),
        E::Core(pamdp_core::Error::InvalidParameter { .. }) => PyValueError::new_err(e.to_string()),
        E::Core(pamdp_core::Error::Io { .. }) => PyOSError::new_err(e.to_string()),
        E::Core(c @ (pamdp_core::Error::Row { .. } | pamdp_core::Error::BadRows { .. })) => {
            from_dataset(py, c, None)
        }
        // A stage's failure carries the error of the crate it called: the message says both.
        other => ModelError::new_err(other.chain()),
    }
}

/// A pipeline error met while planning: a goal problem stays a [`GoalError`], a stage's failure
/// becomes a [`PlanError`].
pub fn from_plan(py: Python<'_>, e: parasym::pipeline::Error) -> PyErr {
    use parasym::pipeline::Error as E;
    match e {
        E::Core(c) => PlanError::new_err(c.to_string()),
        other => from_pipeline(py, other),
    }
}

/// A model file error.
pub fn from_model_file(e: parasym::pipeline::Error) -> PyErr {
    use parasym::pipeline::Error as E;
    match e {
        E::Core(pamdp_core::Error::Io { .. }) => PyOSError::new_err(e.to_string()),
        other => ModelError::new_err(other.chain()),
    }
}

/// An environment error: a bad skill or θ is the caller's `ValueError`.
pub fn from_env(e: pamdp_core::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// An error of the exploration loop: a bad setting is a `ValueError`; a dataset or round-state
/// file that cannot be resumed is a [`DatasetError`] naming it (an unreadable or unwritable one
/// an `OSError`); the environment's failure a [`ParasymError`]; a failure while running the
/// plan as [`from_plan`] maps it.
pub fn explore_error(py: Python<'_>, e: ::explore::ExploreError) -> PyErr {
    use ::explore::ExploreError as E;
    let at = |path: &std::path::Path| Location {
        file: Some(path.display().to_string()),
        ..Location::default()
    };
    match e {
        E::Setting { .. } => PyValueError::new_err(e.to_string()),
        E::Dataset {
            ref path,
            ref source,
        } => match source {
            pamdp_core::Error::Io { .. } => PyOSError::new_err(e.to_string()),
            _ => dataset_error(py, e.to_string(), at(path)),
        },
        E::DatasetMismatch { ref path, .. } | E::RoundState { ref path, .. } => {
            dataset_error(py, e.to_string(), at(path))
        }
        E::Environment(_) => ParasymError::new_err(e.to_string()),
        E::Pipeline(p) => from_plan(py, p),
        other => ParasymError::new_err(other.to_string()),
    }
}
