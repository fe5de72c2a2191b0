//! Checks on a [`SkillData`] before any clustering.

use pamdp_core::SkillData;

use crate::{PartitionError, Result, dbscan::check_finite};

/// Refuses a [`SkillData`] whose columns disagree in length or width, or that holds a NaN or
/// infinite θ, start or next state.
///
/// # Errors
/// [`PartitionError::DimensionMismatch`] or [`PartitionError::NonFinite`].
pub fn check_skill_data(data: &SkillData) -> Result<()> {
    let n = data.rows.len();
    let lengths = [
        ("θ rows", data.theta.nrows()),
        ("start-state rows", data.before.nrows()),
        ("next-state rows", data.after.nrows()),
        ("executed flags", data.executed.len()),
    ];
    for (what, got) in lengths {
        if got != n {
            return Err(PartitionError::DimensionMismatch {
                what: format!("{} {what}", data.skill),
                expected: n,
                got,
            });
        }
    }
    if data.after.ncols() != data.before.ncols() {
        return Err(PartitionError::DimensionMismatch {
            what: format!("{} next-state width", data.skill),
            expected: data.before.ncols(),
            got: data.after.ncols(),
        });
    }
    check_finite(&format!("{} θ", data.skill), data.theta.view())?;
    check_finite(&format!("{} start states", data.skill), data.before.view())?;
    check_finite(&format!("{} next states", data.skill), data.after.view())
}
