//! The PAMDP (S, A, R, T, γ) of paper §II-A as a trait that a simulator or a robot implements.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{Error, Result, Skill, SkillId, State, StateSpace};

/// What executing a skill did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// The state s′ after the skill terminated (equal to s when it could not run).
    pub next: State,
    /// The reward R(s, o, θ).
    pub reward: f64,
    /// Whether s ∈ I_o held, so the skill ran.
    pub executed: bool,
}

/// A parameterized-action MDP: skills with parameter spaces, a state space, start states, and
/// the dynamics of running a skill with a parameter.
///
/// The environment owns its current situation, which may hold more than the observed state: the
/// catapult's fallen obstacles carry over from shot to shot but are not state variables. `reset`
/// starts an episode; `execute` runs one skill from the current situation.
///
/// `Clone` lets the [collector](crate::collect()) run episodes in parallel, one clone per episode.
pub trait Environment: Clone + Send + Sync {
    /// The state space S.
    fn state_space(&self) -> &StateSpace;

    /// The skills A, indexed by [`SkillId`].
    fn skills(&self) -> &[Skill];

    /// Starts an episode: draws a start state from the start distribution Z₀ and returns it.
    fn reset(&mut self, rng: &mut dyn Rng) -> State;

    /// Starts an episode from a given start state, where the environment can.
    ///
    /// # Errors
    /// [`Error::Unsupported`] by default; environments that can place themselves override it.
    fn reset_to(&mut self, state: &State) -> Result<State> {
        let _ = state;
        Err(Error::Unsupported(
            "this environment cannot be reset to a given state".into(),
        ))
    }

    /// Runs `skill` with parameter θ from the current situation.
    ///
    /// # Errors
    /// Implementations return [`Error::UnknownSkill`], [`Error::ThetaOutOfBounds`] or
    /// [`Error::DimensionMismatch`] for a bad call; a skill whose initiation set does not hold is
    /// not an error but a [`Step`] with `executed == false`.
    fn execute(&mut self, skill: SkillId, theta: &[f64], rng: &mut dyn Rng) -> Result<Step>;

    /// Whether the episode is over in `state` (a goal or a dead end); the collector resets then.
    fn is_terminal(&self, state: &State) -> bool {
        let _ = state;
        false
    }
}
