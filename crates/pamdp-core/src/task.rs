//! The grounded propositional probabilistic task: what a PPDDL domain and problem become after
//! grounding, and what a planner searches. It is shared by the `ppddl` crate (which produces it)
//! and the `planner` crate (which solves it), so neither depends on the other.
//!
//! Atoms are `u32` indices and states are bitsets of `u64` words (bit `i` of word `i / 64` is atom
//! `i`). The transition semantics are those of PPDDL 1.0 as implemented by mdpsim:
//!
//! - every condition (`when`, preconditions) is evaluated in the state *before* the action;
//! - all changes of one outcome are applied at once, and an add beats a delete of the same atom;
//! - the probability mass a `probabilistic` effect leaves unassigned means "nothing happens".
//!
//! ```
//! use pamdp_core::task::{Action, Condition, Effect, Lit, Task};
//!
//! // One atom `done`; the action `try` makes it true with probability 0.75.
//! let task = Task {
//!     name: "tiny".into(),
//!     domain: "tiny".into(),
//!     atoms: vec!["(done)".into()],
//!     actions: vec![Action {
//!         name: "(try)".into(),
//!         precondition: vec![],
//!         effect: Effect::Probabilistic(vec![(0.75, Effect::Add(0))]),
//!     }],
//!     init: vec![],
//!     goal: Condition::Lit(Lit::pos(0)),
//!     goal_reward: None,
//!     metric: None,
//! };
//! let s0 = task.initial_state();
//! let next = task.successors(&task.actions[0], &s0);
//! assert_eq!(next.len(), 2);
//! let p_done: f64 = next.iter().filter(|o| task.goal.holds(&o.state)).map(|o| o.probability).sum();
//! assert_eq!(p_done, 0.75);
//! ```

use serde::{Deserialize, Serialize};

/// A literal over an atom: the atom holds (`positive`) or does not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Lit {
    /// The atom's index into [`Task::atoms`].
    pub atom: u32,
    /// `true` for the atom, `false` for its negation.
    pub positive: bool,
}

impl Lit {
    /// The atom itself.
    pub fn pos(atom: u32) -> Self {
        Self {
            atom,
            positive: true,
        }
    }

    /// The atom's negation.
    pub fn neg(atom: u32) -> Self {
        Self {
            atom,
            positive: false,
        }
    }

    /// Whether the literal holds in `state`.
    #[inline]
    pub fn holds(self, state: &[u64]) -> bool {
        get(state, self.atom) == self.positive
    }
}

/// A grounded condition: `And(vec![])` is true and `Or(vec![])` is false.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Condition {
    /// All must hold.
    And(Vec<Condition>),
    /// At least one must hold.
    Or(Vec<Condition>),
    /// A literal.
    Lit(Lit),
}

impl Condition {
    /// The condition that always holds.
    pub fn truth() -> Self {
        Condition::And(Vec::new())
    }

    /// The condition that never holds.
    pub fn falsity() -> Self {
        Condition::Or(Vec::new())
    }

    /// Whether the condition holds in `state`.
    pub fn holds(&self, state: &[u64]) -> bool {
        match self {
            Condition::And(cs) => cs.iter().all(|c| c.holds(state)),
            Condition::Or(cs) => cs.iter().any(|c| c.holds(state)),
            Condition::Lit(l) => l.holds(state),
        }
    }

    /// Every literal occurring in the condition, in order of appearance.
    pub fn literals(&self, out: &mut Vec<Lit>) {
        match self {
            Condition::And(cs) | Condition::Or(cs) => cs.iter().for_each(|c| c.literals(out)),
            Condition::Lit(l) => out.push(*l),
        }
    }
}

/// A grounded effect tree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Effect {
    /// All happen together.
    And(Vec<Effect>),
    /// The atom becomes true.
    Add(u32),
    /// The atom becomes false (unless the same outcome also adds it).
    Del(u32),
    /// The reward changes by this amount (`increase (reward) r`; `decrease` is negative).
    Reward(f64),
    /// The effect happens if the condition holds in the state before the action.
    When(Condition, Box<Effect>),
    /// One of the effects happens with its probability; the remaining mass (1 − Σp) is "nothing
    /// happens".
    Probabilistic(Vec<(f64, Effect)>),
}

impl Effect {
    /// The effect that changes nothing.
    pub fn none() -> Self {
        Effect::And(Vec::new())
    }

    /// Every atom the effect may add or delete (`adds`, `dels`), over all branches.
    pub fn atoms_touched(&self, adds: &mut Vec<u32>, dels: &mut Vec<u32>) {
        match self {
            Effect::And(es) => es.iter().for_each(|e| e.atoms_touched(adds, dels)),
            Effect::Add(a) => adds.push(*a),
            Effect::Del(a) => dels.push(*a),
            Effect::Reward(_) => {}
            Effect::When(_, e) => e.atoms_touched(adds, dels),
            Effect::Probabilistic(bs) => bs.iter().for_each(|(_, e)| e.atoms_touched(adds, dels)),
        }
    }
}

/// A grounded action: a conjunctive precondition and an effect tree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Action {
    /// The action's name with its arguments, e.g. `(move-car l-1-1 l-1-2)`.
    pub name: String,
    /// Literals that must all hold for the action to apply.
    pub precondition: Vec<Lit>,
    /// What it does.
    pub effect: Effect,
}

impl Action {
    /// Whether the action applies in `state`.
    #[inline]
    pub fn applicable(&self, state: &[u64]) -> bool {
        self.precondition.iter().all(|l| l.holds(state))
    }
}

/// Whether the metric is maximized or minimized.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MetricSense {
    /// `(:metric maximize ...)`.
    Maximize,
    /// `(:metric minimize ...)`.
    Minimize,
}

/// A problem's `:metric`, kept as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metric {
    /// Maximize or minimize.
    pub sense: MetricSense,
    /// The expression, as PPDDL text, e.g. `(reward)`.
    pub expression: String,
}

/// A grounded propositional probabilistic planning task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Task {
    /// The problem's name.
    pub name: String,
    /// The domain's name.
    pub domain: String,
    /// Atom names, e.g. `(on a b)`, indexed by atom.
    pub atoms: Vec<String>,
    /// The grounded actions.
    pub actions: Vec<Action>,
    /// The atoms true in the initial state (all others are false).
    pub init: Vec<u32>,
    /// The goal condition.
    pub goal: Condition,
    /// `:goal-reward`, if given.
    pub goal_reward: Option<f64>,
    /// `:metric`, if given.
    pub metric: Option<Metric>,
}

/// One successor of a state under an action.
#[derive(Clone, Debug, PartialEq)]
pub struct Successor {
    /// Its probability (successors with the same state are merged).
    pub probability: f64,
    /// The next state.
    pub state: Vec<u64>,
    /// The expected reward received on the way, given this successor.
    pub reward: f64,
}

/// Bit `atom` of `state`.
#[inline]
pub fn get(state: &[u64], atom: u32) -> bool {
    state
        .get((atom / 64) as usize)
        .is_some_and(|w| w >> (atom % 64) & 1 == 1)
}

/// Sets bit `atom` of `state` to `value` (ignored when out of range).
#[inline]
pub fn set(state: &mut [u64], atom: u32, value: bool) {
    if let Some(w) = state.get_mut((atom / 64) as usize) {
        let bit = 1u64 << (atom % 64);
        if value {
            *w |= bit;
        } else {
            *w &= !bit;
        }
    }
}

/// A partial outcome while expanding an effect tree: probability, reward, and add and delete
/// masks (`2 * words` words: adds first).
struct Change {
    p: f64,
    reward: f64,
    masks: Vec<u64>,
}

impl Task {
    /// The number of `u64` words of a state (at least 1).
    pub fn words(&self) -> usize {
        self.atoms.len().div_ceil(64).max(1)
    }

    /// The initial state as a bitset.
    pub fn initial_state(&self) -> Vec<u64> {
        let mut s = vec![0; self.words()];
        for &a in &self.init {
            set(&mut s, a, true);
        }
        s
    }

    /// Whether `state` satisfies the goal.
    pub fn is_goal(&self, state: &[u64]) -> bool {
        self.goal.holds(state)
    }

    /// The distribution over next states of `action` in `state` (which the caller has checked it
    /// applies in), with successors of equal state merged and probabilities of zero dropped.
    pub fn successors(&self, action: &Action, state: &[u64]) -> Vec<Successor> {
        let words = state.len();
        let changes = expand(&action.effect, state, words);
        let mut out: Vec<Successor> = Vec::with_capacity(changes.len());
        for c in changes {
            if c.p <= 0.0 {
                continue;
            }
            let next: Vec<u64> = (0..words)
                .map(|w| (state[w] & !c.masks[words + w]) | c.masks[w])
                .collect();
            match out.iter_mut().find(|o| o.state == next) {
                Some(o) => {
                    let total = o.probability + c.p;
                    o.reward = (o.reward * o.probability + c.reward * c.p) / total;
                    o.probability = total;
                }
                None => out.push(Successor {
                    probability: c.p,
                    state: next,
                    reward: c.reward,
                }),
            }
        }
        out
    }
}

fn unit(words: usize) -> Vec<Change> {
    vec![Change {
        p: 1.0,
        reward: 0.0,
        masks: vec![0; 2 * words],
    }]
}

/// Expands an effect into its outcomes, reading conditions in `state` (the state before the
/// action).
fn expand(effect: &Effect, state: &[u64], words: usize) -> Vec<Change> {
    match effect {
        Effect::And(es) => {
            let mut acc = unit(words);
            for e in es {
                let part = expand(e, state, words);
                acc = product(acc, &part);
            }
            acc
        }
        Effect::Add(a) => {
            let mut u = unit(words);
            set(&mut u[0].masks[..words], *a, true);
            u
        }
        Effect::Del(a) => {
            let mut u = unit(words);
            set(&mut u[0].masks[words..], *a, true);
            u
        }
        Effect::Reward(r) => {
            let mut u = unit(words);
            u[0].reward = *r;
            u
        }
        Effect::When(c, e) => {
            if c.holds(state) {
                expand(e, state, words)
            } else {
                unit(words)
            }
        }
        Effect::Probabilistic(bs) => {
            let mut out = Vec::new();
            let mut rest = 1.0;
            for (p, e) in bs {
                rest -= p;
                for mut c in expand(e, state, words) {
                    c.p *= p;
                    out.push(c);
                }
            }
            if rest > 1e-12 {
                let mut u = unit(words);
                u[0].p = rest;
                out.extend(u);
            }
            out
        }
    }
}

fn product(acc: Vec<Change>, part: &[Change]) -> Vec<Change> {
    if part.len() == 1 {
        let b = &part[0];
        return acc
            .into_iter()
            .map(|mut a| {
                a.p *= b.p;
                a.reward += b.reward;
                a.masks.iter_mut().zip(&b.masks).for_each(|(x, y)| *x |= y);
                a
            })
            .collect();
    }
    let mut out = Vec::with_capacity(acc.len() * part.len());
    for a in &acc {
        for b in part {
            out.push(Change {
                p: a.p * b.p,
                reward: a.reward + b.reward,
                masks: a.masks.iter().zip(&b.masks).map(|(x, y)| x | y).collect(),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    fn task(atoms: usize, effect: Effect, init: Vec<u32>) -> Task {
        Task {
            name: "t".into(),
            domain: "d".into(),
            atoms: (0..atoms).map(|i| format!("(a{i})")).collect(),
            actions: vec![Action {
                name: "(act)".into(),
                precondition: vec![],
                effect,
            }],
            init,
            goal: Condition::truth(),
            goal_reward: None,
            metric: None,
        }
    }

    #[test]
    fn add_beats_delete_of_the_same_atom() {
        let t = task(1, Effect::And(vec![Effect::Add(0), Effect::Del(0)]), vec![]);
        let s = t.successors(&t.actions[0], &t.initial_state());
        assert_eq!(s.len(), 1);
        assert!(get(&s[0].state, 0));
    }

    #[test]
    fn when_reads_the_state_before_the_action() {
        // (and (a0) (when (a0) (a1))) from the empty state: a1 must stay false.
        let e = Effect::And(vec![
            Effect::Add(0),
            Effect::When(Condition::Lit(Lit::pos(0)), Box::new(Effect::Add(1))),
        ]);
        let t = task(2, e, vec![]);
        let s = t.successors(&t.actions[0], &t.initial_state());
        assert_eq!(s.len(), 1);
        assert!(get(&s[0].state, 0));
        assert!(!get(&s[0].state, 1));
    }

    #[test]
    fn remaining_mass_is_nothing_happens_and_nested_probabilities_multiply() {
        // (probabilistic 0.5 (probabilistic 0.4 (a0))) : a0 with 0.2, unchanged with 0.8.
        let e = Effect::Probabilistic(vec![(
            0.5,
            Effect::Probabilistic(vec![(0.4, Effect::Add(0))]),
        )]);
        let t = task(1, e, vec![]);
        let s = t.successors(&t.actions[0], &t.initial_state());
        assert_eq!(s.len(), 2);
        let p_add: f64 = s
            .iter()
            .filter(|o| get(&o.state, 0))
            .map(|o| o.probability)
            .sum();
        assert!((p_add - 0.2).abs() < 1e-12);
        let total: f64 = s.iter().map(|o| o.probability).sum();
        assert!((total - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bits_beyond_one_word() {
        let mut s = vec![0u64; 2];
        set(&mut s, 70, true);
        assert!(get(&s, 70));
        assert!(!get(&s, 6));
        assert_eq!(s[1], 1 << 6);
        set(&mut s, 70, false);
        assert_eq!(s, vec![0, 0]);
    }
}
