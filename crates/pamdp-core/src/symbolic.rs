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
    /// How many of the data's tries its outcome probabilities were counted from: the
    /// executions, and the attempts that could not run, in the situations its precondition
    /// names with θ inside its range. 0 when nothing was counted (an operator read from a
    /// PPDDL file, or one whose probabilities are the classifier's estimate alone).
    #[serde(default)]
    pub tries: u32,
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

impl SymbolicModel {
    /// The operator named `name` (the first, should several share it), as a plan step names
    /// it.
    pub fn operator(&self, name: &str) -> Option<&Operator> {
        self.operators.iter().find(|o| o.name == name)
    }

    /// The probability, in this model, that running `plan`'s steps in order, without looking
    /// at the state in between (open loop), ends in a state where every literal of `goal`
    /// holds, starting with exactly the symbols `start` true: Equation 2's product of the
    /// steps' chances, summed over every path the outcomes allow.
    ///
    /// The abstract state's distribution is carried from step to step. A step runs its skill
    /// with θ in its range whatever the state: where the operator the planner chose applies,
    /// its outcomes follow; elsewhere the first operator (in model order) of the same skill
    /// whose θ range overlaps the step's and whose precondition holds applies; where none does,
    /// the skill does not run and nothing changes (as a skill that cannot run leaves the state
    /// as it was). Probability an operator's outcomes leave unassigned (its precondition's own
    /// doubt) also changes nothing.
    ///
    /// This is what a fixed plan achieves, unlike [`Plan::success_probability`], which is the
    /// policy's, with every step chosen again from the state reached (closed loop).
    ///
    /// ```
    /// use pamdp_core::{Literal, Operator, Outcome, Plan, PlanStep, Probability, SkillId,
    ///     SymbolId, SymbolicModel, ThetaRange};
    /// // One skill that makes symbol 1 true with probability 0.8, from symbol 0.
    /// let op = Operator {
    ///     name: "flip".into(),
    ///     skill: SkillId(0),
    ///     theta_range: ThetaRange::empty(),
    ///     precondition: vec![Literal::pos(SymbolId(0))],
    ///     outcomes: vec![Outcome {
    ///         probability: Probability::new(0.8)?,
    ///         add: vec![SymbolId(1)],
    ///         delete: vec![SymbolId(0)],
    ///         reward: -1.0,
    ///     }],
    ///     partitions: vec![0],
    ///     tries: 0,
    /// };
    /// let model = SymbolicModel {
    ///     name: "m".into(),
    ///     skills: vec!["flip".into()],
    ///     symbols: vec![],
    ///     operators: vec![op],
    /// };
    /// let step = PlanStep { skill: SkillId(0), theta_range: ThetaRange::empty(), operator: "flip".into() };
    /// let plan = Plan { steps: vec![step.clone(), step], success_probability: Probability::ONE };
    /// // Two tries, each 0.8: open loop 1 − 0.2² = 0.96.
    /// let p = model.open_loop_success(&[SymbolId(0)], &[Literal::pos(SymbolId(1))], &plan);
    /// assert!((p - 0.96).abs() < 1e-12);
    /// # Ok::<(), pamdp_core::Error>(())
    /// ```
    pub fn open_loop_success(&self, start: &[SymbolId], goal: &[Literal], plan: &Plan) -> f64 {
        use std::collections::BTreeMap;
        let holds =
            |state: &[SymbolId], l: &Literal| state.binary_search(&l.symbol).is_ok() == l.positive;
        let overlaps = |a: &ThetaRange, b: &ThetaRange| {
            a.dim() == b.dim()
                && (0..a.dim())
                    .all(|d| a.lower()[d] <= b.upper()[d] && b.lower()[d] <= a.upper()[d])
        };
        let mut start: Vec<SymbolId> = start.to_vec();
        start.sort_unstable();
        start.dedup();
        let mut belief: BTreeMap<Vec<SymbolId>, f64> = BTreeMap::from([(start, 1.0)]);
        for step in &plan.steps {
            let chosen = self.operator(&step.operator);
            let mut next: BTreeMap<Vec<SymbolId>, f64> = BTreeMap::new();
            for (state, p) in belief {
                let applies = |o: &&Operator| o.precondition.iter().all(|l| holds(&state, l));
                let op = chosen.filter(applies).or_else(|| {
                    self.operators.iter().find(|o| {
                        o.skill == step.skill
                            && overlaps(&o.theta_range, &step.theta_range)
                            && applies(o)
                    })
                });
                let Some(op) = op else {
                    *next.entry(state).or_default() += p;
                    continue;
                };
                let mut left = 1.0;
                for out in &op.outcomes {
                    let q = out.probability.get();
                    left -= q;
                    let mut s: Vec<SymbolId> = state
                        .iter()
                        .copied()
                        .filter(|x| !out.delete.contains(x))
                        .collect();
                    s.extend(out.add.iter().copied());
                    s.sort_unstable();
                    s.dedup();
                    *next.entry(s).or_default() += p * q;
                }
                if left > 0.0 {
                    *next.entry(state).or_default() += p * left;
                }
            }
            belief = next;
        }
        belief
            .iter()
            .filter(|(s, _)| goal.iter().all(|l| holds(s, l)))
            .map(|(_, p)| p)
            .sum::<f64>()
            .clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn op(name: &str, skill: u32, pre: &[u32], outcomes: &[(f64, &[u32], &[u32])]) -> Operator {
        Operator {
            name: name.into(),
            skill: SkillId(skill),
            theta_range: ThetaRange::interval(0.0, 1.0).unwrap(),
            precondition: pre.iter().map(|&s| Literal::pos(SymbolId(s))).collect(),
            outcomes: outcomes
                .iter()
                .map(|&(p, add, del)| Outcome {
                    probability: Probability::new(p).unwrap(),
                    add: add.iter().map(|&s| SymbolId(s)).collect(),
                    delete: del.iter().map(|&s| SymbolId(s)).collect(),
                    reward: -1.0,
                })
                .collect(),
            tries: 0,
            partitions: vec![0],
        }
    }

    fn step(skill: u32, operator: &str, lo: f64, hi: f64) -> PlanStep {
        PlanStep {
            skill: SkillId(skill),
            theta_range: ThetaRange::interval(lo, hi).unwrap(),
            operator: operator.into(),
        }
    }

    /// Skill 0 opens a door (symbol 0 → 1) with probability 0.9; skill 1 goes through an open
    /// door (1 → 2) always, and from a shut one (symbol 0) bumps into it, nothing changes.
    fn doors() -> SymbolicModel {
        SymbolicModel {
            name: "doors".into(),
            skills: vec!["open".into(), "go".into()],
            symbols: vec![],
            operators: vec![
                op("open", 0, &[0], &[(0.9, &[1], &[0])]),
                op("go", 1, &[1], &[(1.0, &[2], &[1])]),
            ],
        }
    }

    #[test]
    fn operators_are_found_by_name() {
        let m = doors();
        for o in &m.operators {
            assert_eq!(m.operator(&o.name), Some(o));
        }
        assert_eq!(m.operator("no such operator"), None);
    }

    #[test]
    fn open_loop_success_is_the_product_over_the_paths_the_outcomes_allow() {
        let m = doors();
        let plan = Plan {
            steps: vec![step(0, "open", 0.0, 1.0), step(1, "go", 0.0, 1.0)],
            success_probability: Probability::ONE,
        };
        let goal = [Literal::pos(SymbolId(2))];
        // The door opens with 0.9; going through then always works; when it stayed shut, "go"
        // has no operator there and nothing changes.
        let p = m.open_loop_success(&[SymbolId(0)], &goal, &plan);
        assert!((p - 0.9).abs() < 1e-12, "{p}");
        // Opening twice before going: 1 − 0.1² (the second try finds the door open when the
        // first worked, where "open" does not apply, and nothing changes).
        let twice = Plan {
            steps: vec![
                step(0, "open", 0.0, 1.0),
                step(0, "open", 0.0, 1.0),
                step(1, "go", 0.0, 1.0),
            ],
            success_probability: Probability::ONE,
        };
        let p = m.open_loop_success(&[SymbolId(0)], &goal, &twice);
        assert!((p - 0.99).abs() < 1e-12, "{p}");
        // From the far side the goal already holds and stays.
        assert_eq!(m.open_loop_success(&[SymbolId(2)], &goal, &plan), 1.0);
    }

    #[test]
    fn another_operator_of_the_skill_applies_where_the_chosen_one_does_not() {
        // Skill 0 has two partitions: from symbol 0 it reaches 1, from symbol 3 it reaches 2.
        let mut m = doors();
        m.operators
            .push(op("open-b", 0, &[3], &[(0.5, &[2], &[3])]));
        let plan = Plan {
            steps: vec![step(0, "open", 0.2, 0.4)],
            success_probability: Probability::ONE,
        };
        let p = m.open_loop_success(&[SymbolId(3)], &[Literal::pos(SymbolId(2))], &plan);
        assert!((p - 0.5).abs() < 1e-12, "{p}");
        // A step whose θ range misses the other operator's leaves the state alone.
        m.operators[2].theta_range = ThetaRange::interval(0.6, 0.7).unwrap();
        let p = m.open_loop_success(&[SymbolId(3)], &[Literal::pos(SymbolId(2))], &plan);
        assert_eq!(p, 0.0);
    }
}
