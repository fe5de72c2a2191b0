//! Parameterized skills o = (π_o, Θ_o, I_o, β_o) (paper §II-A), as the learner sees them: a name
//! and a parameter space. Policy, initiation set and termination live in the [`Environment`].
//!
//! [`Environment`]: crate::Environment

use serde::{Deserialize, Serialize};

use crate::{Error, ParameterSpace, Result};

/// The index of a skill in its environment's or dataset's skill list.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct SkillId(pub u32);

impl SkillId {
    /// The index as `usize`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl std::fmt::Display for SkillId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "skill#{}", self.0)
    }
}

/// A skill: its name and its parameter space Θ_o.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Skill {
    /// The skill's name, e.g. `shootAtAngle`.
    pub name: String,
    /// Θ_o; `ParameterSpace::none()` for an ordinary skill.
    pub parameters: ParameterSpace,
}

impl Skill {
    /// A skill called `name` with parameter space `parameters`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty name or one with white space or parentheses
    /// (names go into PPDDL and CSV files).
    pub fn new(name: impl Into<String>, parameters: ParameterSpace) -> Result<Self> {
        let name = name.into();
        if name.is_empty()
            || name
                .chars()
                .any(|c| c.is_whitespace() || matches!(c, '(' | ')' | ',' | ';' | '"'))
        {
            return Err(Error::invalid_parameter(
                "skill name",
                &name,
                "must be non-empty, without white space, parentheses, commas, semicolons or quotes",
            ));
        }
        Ok(Self { name, parameters })
    }

    /// Whether the skill takes a parameter (m > 0).
    pub fn is_parameterized(&self) -> bool {
        self.parameters.dim() > 0
    }

    /// Checks that θ ∈ Θ_o, naming the skill and dimension when it is not.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::ThetaOutOfBounds`].
    pub fn check_theta(&self, theta: &[f64]) -> Result<()> {
        let b = self.parameters.bounds();
        if theta.len() != b.dim() {
            return Err(Error::DimensionMismatch {
                what: format!("θ of skill `{}`", self.name),
                expected: b.dim(),
                got: theta.len(),
            });
        }
        for (dim, ((&value, &lower), &upper)) in
            theta.iter().zip(b.lower()).zip(b.upper()).enumerate()
        {
            if !(lower <= value && value <= upper) {
                return Err(Error::ThetaOutOfBounds {
                    skill: self.name.clone(),
                    dim,
                    value,
                    lower,
                    upper,
                });
            }
        }
        Ok(())
    }
}

/// Looks a skill up by name in a list.
///
/// # Errors
/// [`Error::UnknownSkill`].
pub fn skill_by_name(skills: &[Skill], name: &str) -> Result<SkillId> {
    skills
        .iter()
        .position(|s| s.name == name)
        .map(|i| SkillId(i as u32))
        .ok_or_else(|| Error::UnknownSkill(name.into()))
}
