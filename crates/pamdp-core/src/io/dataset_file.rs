//! One entry point for a dataset file of either kind, checked against its manifest.

use std::path::Path;

use crate::{Dataset, Error, Result, Skill, StateSpace};

/// The kind of a dataset file, told by its extension (case-insensitive).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DatasetFormat {
    /// `.csv`.
    Csv,
    /// `.msgpack` or `.mpk`.
    MessagePack,
}

impl DatasetFormat {
    /// The kind of the file at `path`, by its extension: `.csv`, or `.msgpack`/`.mpk`, in any
    /// case.
    ///
    /// # Errors
    /// [`Error::Format`] naming the file for any other extension or none.
    pub fn of(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("csv") => Ok(Self::Csv),
            Some("msgpack" | "mpk") => Ok(Self::MessagePack),
            other => Err(Error::Format {
                file: path.display().to_string(),
                message: format!(
                    "{}: a dataset file must end in .csv, .msgpack or .mpk",
                    match other {
                        Some(e) => format!("unknown extension `.{}`", super::clip(e)),
                        None => "no extension".into(),
                    }
                ),
            }),
        }
    }
}

/// Reads a dataset file of either kind ([`DatasetFormat::of`]) for the state space and skills of
/// its manifest, and refuses one that has no rows or (MessagePack, which carries its own) whose
/// state variables or skills differ from the manifest's, naming the first difference.
///
/// # Errors
/// As [`super::read_csv`] and [`super::read_msgpack`]; [`Error::Format`] naming the file for an
/// unknown extension, a dataset without rows, or a difference from the manifest.
pub fn read_dataset(path: &Path, space: &StateSpace, skills: &[Skill]) -> Result<Dataset> {
    let file = path.display().to_string();
    let data = match DatasetFormat::of(path)? {
        DatasetFormat::Csv => super::read_csv(path, space, skills)?,
        DatasetFormat::MessagePack => {
            let data = super::read_msgpack(path)?;
            if let Some(diff) = first_difference(data.state_space(), data.skills(), space, skills) {
                return Err(Error::Format {
                    file,
                    message: format!("the dataset differs from the manifest: {diff}"),
                });
            }
            data
        }
    };
    if data.is_empty() {
        return Err(Error::Format {
            file,
            message: "the dataset has no rows".into(),
        });
    }
    Ok(data)
}

/// The first entry in which a dataset's spaces (`d…`) differ from a manifest's (`m…`), in words.
pub(crate) fn first_difference(
    dspace: &StateSpace,
    dskills: &[Skill],
    mspace: &StateSpace,
    mskills: &[Skill],
) -> Option<String> {
    let clip = super::clip;
    let (dn, mn) = (dspace.names(), mspace.names());
    for i in 0..dn.len().max(mn.len()) {
        match (dn.get(i), mn.get(i)) {
            (Some(d), Some(m)) if d == m => {}
            (Some(d), Some(m)) => {
                return Some(format!(
                    "state variable {} is `{}` in the dataset but `{}` in the manifest",
                    i + 1,
                    clip(d),
                    clip(m)
                ));
            }
            (Some(extra), None) | (None, Some(extra)) => {
                let whose = if dn.len() > mn.len() {
                    "dataset's"
                } else {
                    "manifest's"
                };
                return Some(format!(
                    "the dataset has {} state variables, the manifest {} (the {whose} \
                     variable {} is `{}`)",
                    dn.len(),
                    mn.len(),
                    i + 1,
                    clip(extra)
                ));
            }
            (None, None) => {}
        }
    }
    for i in 0..dskills.len().max(mskills.len()) {
        match (dskills.get(i), mskills.get(i)) {
            (Some(d), Some(m)) if d == m => {}
            (Some(d), Some(m)) if d.name != m.name => {
                return Some(format!(
                    "skill {} is `{}` in the dataset but `{}` in the manifest",
                    i + 1,
                    clip(&d.name),
                    clip(&m.name)
                ));
            }
            (Some(d), Some(m)) => {
                let (dp, mp) = (&d.parameters, &m.parameters);
                return Some(if dp.names() != mp.names() {
                    format!(
                        "skill `{}` has θ dimensions [{}] in the dataset but [{}] in the manifest",
                        clip(&d.name),
                        clip(&dp.names().join(", ")),
                        clip(&mp.names().join(", "))
                    )
                } else {
                    format!(
                        "skill `{}` has Θ {} in the dataset but {} in the manifest",
                        clip(&d.name),
                        dp.bounds(),
                        mp.bounds()
                    )
                });
            }
            (Some(d), None) => {
                return Some(format!(
                    "the dataset has {} skills, the manifest {} (the dataset's skill {} is `{}`)",
                    dskills.len(),
                    mskills.len(),
                    i + 1,
                    clip(&d.name)
                ));
            }
            (None, Some(m)) => {
                return Some(format!(
                    "the dataset has {} skills, the manifest {} (the manifest's skill {} is `{}`)",
                    dskills.len(),
                    mskills.len(),
                    i + 1,
                    clip(&m.name)
                ));
            }
            (None, None) => {}
        }
    }
    None
}
