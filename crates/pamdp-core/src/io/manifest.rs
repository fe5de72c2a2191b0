use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Error, ParameterSpace, Result, Skill, StateSpace};

/// The manifest of a dataset: its state variables and its skills with their parameter bounds.
///
/// ```json
/// {
///   "state_variables": ["wall1.x", "wall1.y", "wall1.phi"],
///   "skills": [
///     { "name": "shootAtAngle", "parameters": [ { "name": "theta", "lower": 0.0, "upper": 1.57 } ] },
///     { "name": "noop", "parameters": [] }
///   ]
/// }
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// State variable names, in the order of the state vector.
    pub state_variables: Vec<String>,
    /// The skills.
    pub skills: Vec<ManifestSkill>,
}

/// A skill in a [`Manifest`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestSkill {
    /// The skill's name.
    pub name: String,
    /// Its parameter dimensions (empty for an unparameterized skill).
    #[serde(default)]
    pub parameters: Vec<ManifestParameter>,
}

/// A parameter dimension in a [`Manifest`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestParameter {
    /// The dimension's name.
    pub name: String,
    /// Lower bound of Θ_o.
    pub lower: f64,
    /// Upper bound of Θ_o.
    pub upper: f64,
}

impl Manifest {
    /// The manifest of a state space and skill list.
    pub fn new(state_space: &StateSpace, skills: &[Skill]) -> Self {
        Self {
            state_variables: state_space.names().to_vec(),
            skills: skills
                .iter()
                .map(|s| ManifestSkill {
                    name: s.name.clone(),
                    parameters: s
                        .parameters
                        .names()
                        .iter()
                        .zip(s.parameters.bounds().lower())
                        .zip(s.parameters.bounds().upper())
                        .map(|((n, &lower), &upper)| ManifestParameter {
                            name: n.clone(),
                            lower,
                            upper,
                        })
                        .collect(),
                })
                .collect(),
        }
    }

    /// The state space and skills the manifest describes, checked.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty or repeated name, bad bounds, or two skills with
    /// one name.
    pub fn spaces(&self) -> Result<(StateSpace, Vec<Skill>)> {
        let space = StateSpace::new(self.state_variables.iter().cloned())?;
        let mut skills: Vec<Skill> = Vec::with_capacity(self.skills.len());
        for s in &self.skills {
            if skills.iter().any(|k| k.name == s.name) {
                return Err(Error::invalid_parameter(
                    "skill name",
                    &s.name,
                    "is repeated",
                ));
            }
            let params = ParameterSpace::new(
                s.parameters
                    .iter()
                    .map(|p| (p.name.clone(), p.lower, p.upper)),
            )
            .map_err(|e| {
                Error::invalid_parameter(
                    format!("parameters of skill `{}`", s.name),
                    "",
                    e.to_string(),
                )
            })?;
            skills.push(Skill::new(s.name.clone(), params)?);
        }
        if skills.is_empty() {
            return Err(Error::Empty("the manifest's skill list".into()));
        }
        Ok((space, skills))
    }

    /// Reads a manifest from a JSON file.
    ///
    /// # Errors
    /// [`Error::Io`] or [`Error::Encoding`] naming the file, with the JSON line and column.
    pub fn read(path: &Path) -> Result<Self> {
        let text = super::read_text(path).map_err(|source| Error::Io {
            path: path.into(),
            source,
        })?;
        // A UTF-8 byte-order mark, as some editors write, is not part of the JSON.
        let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
        serde_json::from_str(text).map_err(|e| Error::Encoding {
            path: path.into(),
            message: format!("line {} column {}: {e}", e.line(), e.column()),
        })
    }

    /// Writes the manifest as pretty JSON, atomically.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file.
    pub fn write(&self, path: &Path) -> Result<()> {
        super::write_atomic(path, |w| {
            serde_json::to_writer_pretty(&mut *w, self).map_err(|e| Error::Encoding {
                path: path.into(),
                message: e.to_string(),
            })?;
            w.write_all(b"\n").map_err(|source| Error::Io {
                path: path.into(),
                source,
            })
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let path = std::env::temp_dir().join(format!("bom-{}.json", std::process::id()));
        std::fs::write(
            &path,
            "\u{feff}{\"state_variables\": [\"x\"], \"skills\": [{\"name\": \"a\"}]}",
        )
        .unwrap();
        let m = Manifest::read(&path).unwrap();
        assert_eq!(m.state_variables, ["x"]);
        let _ = std::fs::remove_file(&path);
    }
}
