//! The planner's settings.

use serde::{Deserialize, Serialize};

use crate::{Error, Heuristic, Result};

/// What the planner optimizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlanObjective {
    /// Maximize the probability of reaching the goal (the paper's skill-optimal plan), ties
    /// broken by fewest expected steps. Always solved by value iteration over the reachable
    /// states, whatever [`PlannerParams::algorithm`] says: trial-based search with an optimistic
    /// heuristic labels zero-cost loops solved (a step cost small enough not to change the
    /// probabilities is below any useful ε), so it would be unsound here.
    MaxProb,
    /// Minimize the expected number of actions (unit cost) with a dead-end penalty: a state
    /// from which no action applies, or whose value reaches the penalty, is worth the penalty
    /// (mini-gpt's objective).
    Cost,
}

impl std::str::FromStr for PlanObjective {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "maxprob" => Ok(PlanObjective::MaxProb),
            "cost" => Ok(PlanObjective::Cost),
            _ => Err(format!("unknown objective `{s}` (maxprob or cost)")),
        }
    }
}

/// The search algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Algorithm {
    /// Labelled RTDP (Bonet & Geffner 2003): trials plus checkSolved labelling.
    Lrtdp,
    /// RTDP (Barto, Bradtke & Singh 1995): trials until the greedy graph from s₀ has residuals
    /// below ε.
    Rtdp,
    /// Value iteration over every state reachable from s₀ (the exact reference).
    ValueIteration,
}

impl std::str::FromStr for Algorithm {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "lrtdp" => Ok(Algorithm::Lrtdp),
            "rtdp" => Ok(Algorithm::Rtdp),
            "vi" | "value-iteration" => Ok(Algorithm::ValueIteration),
            _ => Err(format!("unknown algorithm `{s}` (lrtdp, rtdp or vi)")),
        }
    }
}

/// Planner settings. The defaults are mini-gpt's as the paper used it: LRTDP, ε = 0.001, unit
/// cost, dead end 500.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannerParams {
    /// The algorithm for the cost objective (default LRTDP); maxprob always uses value
    /// iteration.
    pub algorithm: Algorithm,
    /// The heuristic (default zero).
    pub heuristic: Heuristic,
    /// The objective (default cost).
    pub objective: PlanObjective,
    /// Residual below which a state counts as converged (default 0.001).
    pub epsilon: f64,
    /// Residual at which value iteration stops (default 1e-9).
    pub vi_epsilon: f64,
    /// Value of a dead end under the cost objective (default 500).
    pub dead_end: f64,
    /// The most states to store before giving up (default 30 million).
    pub max_states: usize,
    /// The most trials (default 10 million).
    pub max_trials: u64,
    /// The seed of the trials' outcome sampling (default 0).
    pub seed: u64,
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            algorithm: Algorithm::Lrtdp,
            heuristic: Heuristic::Zero,
            objective: PlanObjective::Cost,
            epsilon: 1e-3,
            vi_epsilon: 1e-9,
            dead_end: 500.0,
            max_states: 30_000_000,
            max_trials: 10_000_000,
            seed: 0,
        }
    }
}

impl PlannerParams {
    /// Validates the settings.
    ///
    /// # Errors
    /// [`Error::Params`] naming the first bad setting.
    pub fn check(&self) -> Result<()> {
        let bad = |name: &'static str, value: f64| Err(Error::Params { name, value });
        if !(self.epsilon.is_finite() && self.epsilon > 0.0) {
            return bad("epsilon", self.epsilon);
        }
        if !(self.vi_epsilon.is_finite() && self.vi_epsilon > 0.0) {
            return bad("vi_epsilon", self.vi_epsilon);
        }
        if !(self.dead_end.is_finite() && self.dead_end > 0.0) {
            return bad("dead_end", self.dead_end);
        }
        if self.max_states == 0 {
            return bad("max_states", 0.0);
        }
        if self.max_trials == 0 {
            return bad("max_trials", 0.0);
        }
        Ok(())
    }

    /// The cost of one action and the value of giving up, for the trial-based algorithms.
    pub(crate) fn costs(&self) -> (f64, f64) {
        match self.objective {
            PlanObjective::Cost => (1.0, self.dead_end),
            PlanObjective::MaxProb => (0.0, 1.0),
        }
    }
}
