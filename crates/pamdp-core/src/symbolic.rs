//! The symbolic side (paper §II-B, §III): symbols, probabilistic operators, the symbolic model, a
//! planning problem, and plans of skills with θ ranges (Definition 1).

use serde::{Deserialize, Serialize};

use crate::{Probability, SkillId, ThetaRange};

/// The index of a symbol in its [`SymbolicModel`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct SymbolId(pub u32);

impl SymbolId {
    /// The index as `usize`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The two kinds of symbol of §II-B.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SymbolKind {
    /// σ_Z names a distribution Z over states (an effect distribution).
    Distributional,
    /// σ_E names a function P(C(s) = True): a probabilistic classifier (a precondition).
    Conditional,
}

/// A symbol: a name for a distribution over, or a classifier of, some state variables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Symbol {
    /// Its index in the model.
    pub id: SymbolId,
    /// Its name as written into PPDDL, e.g. `symbol_0`.
    pub name: String,
    /// Distributional or conditional.
    pub kind: SymbolKind,
    /// The state variables (indices into the state space) it is defined over.
    pub variables: Vec<usize>,
    /// Words for people: what the symbol means.
    pub description: String,
}

/// A literal of a precondition or goal: a symbol that must hold (`positive`) or must not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Literal {
    /// The symbol.
    pub symbol: SymbolId,
    /// `true` for the symbol, `false` for its negation.
    pub positive: bool,
}

impl Literal {
    /// The symbol itself.
    pub fn pos(symbol: SymbolId) -> Self {
        Self {
            symbol,
            positive: true,
        }
    }

    /// The negation of the symbol.
    pub fn neg(symbol: SymbolId) -> Self {
        Self {
            symbol,
            positive: false,
        }
    }
}

/// One outcome of a probabilistic operator: with `probability`, `add` become true and `delete`
/// false, and `reward` is received.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The outcome's probability; an operator's outcomes sum to at most 1 and the rest is
    /// "nothing happens".
    pub probability: Probability,
    /// Symbols made true.
    pub add: Vec<SymbolId>,
    /// Symbols made false.
    pub delete: Vec<SymbolId>,
    /// Reward received.
    pub reward: f64,
}

/// A probabilistic symbolic operator: a skill with a θ range, a precondition over symbols, and
/// outcomes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Operator {
    /// Its name as written into PPDDL.
    pub name: String,
    /// The skill it runs.
    pub skill: SkillId,
    /// The θ range to draw θ from.
    pub theta_range: ThetaRange,
    /// Literals that must hold for it to apply.
    pub precondition: Vec<Literal>,
    /// Its outcomes.
    pub outcomes: Vec<Outcome>,
    /// The partitions it was built from (indices into the learner's partition list).
    pub partitions: Vec<u32>,
}

/// The symbolic model: symbols and operators over one set of skills.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SymbolicModel {
    /// The domain's name as written into PPDDL.
    pub name: String,
    /// Skill names, indexed by [`SkillId`].
    pub skills: Vec<String>,
    /// Symbols, indexed by [`SymbolId`].
    pub symbols: Vec<Symbol>,
    /// Operators.
    pub operators: Vec<Operator>,
}

/// A planning problem over a [`SymbolicModel`]: the symbols true at the start (all others
/// false) and a conjunctive goal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Problem {
    /// The problem's name as written into PPDDL.
    pub name: String,
    /// Symbols true in the start state.
    pub start: Vec<SymbolId>,
    /// Literals that must all hold in a goal state.
    pub goal: Vec<Literal>,
}

/// One step of a plan: a skill to run with θ drawn from a range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanStep {
    /// The skill.
    pub skill: SkillId,
    /// The θ range.
    pub theta_range: ThetaRange,
    /// The operator the planner chose.
    pub operator: String,
}

/// A plan p = {o₁(θ₁) … oₙ(θₙ)} (Definition 1), with θ given as ranges, and the planner's
/// estimate of its success probability from the start distribution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The steps in order.
    pub steps: Vec<PlanStep>,
    /// The planner's probability of reaching the goal.
    pub success_probability: Probability,
}
