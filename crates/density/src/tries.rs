//! The data's kept tries ([`KeptTry`], [`crate::images`]) read in symbols, for the operators
//! estimated from tries rather than from partitions (the goal and subgoal operators of
//! Definition 3's Inter per situation): the tries grouped into situations by their start
//! state's symbols ([`situations`], on the factors [`shared_factors`] gives a skill without
//! operators), and the outcomes where they left the world ([`symbol_groups`],
//! [`TryOutcomes`], [`merge_alike`]).

use std::collections::BTreeMap;

use pamdp_core::{Outcome, Probability, SymbolId};

use crate::images::KeptTry;
use crate::symbols::{SymbolGrounding, SymbolIndex};

/// For a skill without an operator (its precondition is said in no symbols), the factors on
/// which every try that ran started in one symbol: where it ran is then a situation of its
/// own, apart from the many tries where it could not run, and a factor on which its runs
/// differ (a distractor) is not read.
pub fn shared_factors(tries: &[KeptTry], n_factors: usize, index: &SymbolIndex) -> Vec<usize> {
    (0..n_factors)
        .filter(|&f| {
            let mut ran = tries
                .iter()
                .filter(|t| t.executed)
                .map(|t| index.nearest(f, &t.before));
            ran.next()
                .is_some_and(|first| first.is_some() && ran.all(|s| s == first))
        })
        .collect()
}

/// The tries grouped by their start state's symbols on `factors` (ascending by situation): per
/// situation, the indices of its tries. A try some factor of which no symbol describes is left
/// out.
pub fn situations(
    tries: &[KeptTry],
    factors: &[usize],
    index: &SymbolIndex,
) -> BTreeMap<Vec<usize>, Vec<usize>> {
    let mut groups: BTreeMap<Vec<usize>, Vec<usize>> = Default::default();
    for (i, t) in tries.iter().enumerate() {
        if let Some(s) = symbols_on(index, factors, &t.before) {
            groups.entry(s).or_default().push(i);
        }
    }
    groups
}

/// The symbol describing `state` on each factor of `factors`, or `None` when some factor has
/// none.
fn symbols_on(index: &SymbolIndex, factors: &[usize], state: &[f64]) -> Option<Vec<usize>> {
    factors.iter().map(|&f| index.nearest(f, state)).collect()
}

/// One outcome per group of `groups` ([`symbol_groups`]), adding its symbols, with the share
/// `amount · weight / total` of its weight.
fn group_outcomes(
    groups: BTreeMap<Vec<usize>, f64>,
    amount: f64,
    total: f64,
    changes: &[usize],
    symbols: &[SymbolGrounding],
) -> Vec<Outcome> {
    groups
        .into_iter()
        .map(|(add, w)| {
            let share = amount * w / total.max(f64::MIN_POSITIVE);
            outcome_adding(add, changes, symbols, share)
        })
        .collect()
}

/// A skill's kept tries read in symbols, for the outcomes of a situation's tries: which tries
/// reached their target (`hit`), the factors the skill changes, the symbol index that reads
/// the states they left, and the symbols the outcomes add.
#[derive(Clone, Copy, Debug)]
pub struct TryOutcomes<'a> {
    /// The tries.
    pub tries: &'a [KeptTry],
    /// Per try, whether it reached its target.
    pub hit: &'a [bool],
    /// The factors the skill changes.
    pub changes: &'a [usize],
    /// Reads the symbol describing a state on a factor.
    pub index: &'a SymbolIndex,
    /// The symbols, by id.
    pub symbols: &'a [SymbolGrounding],
}

impl TryOutcomes<'_> {
    /// The outcomes of the tries of `rows` that reached their target: per distinct tuple of
    /// symbols on the changed factors after them, an outcome adding those symbols and deleting
    /// the factors' others, its probability its share of `probability`.
    pub fn successes(&self, rows: &[usize], probability: f64) -> Vec<Outcome> {
        let reached = rows.iter().copied().filter(|&r| self.hit[r]);
        let groups = symbol_groups(self.tries, reached, self.changes, self.index);
        let total: f64 = groups.values().sum();
        group_outcomes(groups, probability, total, self.changes, self.symbols)
    }

    /// Where the tries of `rows` that did not reach their target left the world: per distinct
    /// tuple of symbols on the changed factors after them, an outcome as in
    /// [`TryOutcomes::successes`], its probability its share of `rest`. Tries that could not
    /// run change nothing and give no outcome.
    pub fn failures(&self, rows: &[usize], rest: f64) -> Vec<Outcome> {
        let tries = self.tries;
        let total: f64 = rows.iter().map(|&i| tries[i].weight).sum();
        if total <= 0.0 || rest <= 0.0 || self.changes.is_empty() {
            return Vec::new();
        }
        let failed = rows
            .iter()
            .filter(|&&i| !self.hit[i])
            .map(|&i| tries[i].weight)
            .sum::<f64>();
        let executed_misses = rows
            .iter()
            .copied()
            .filter(|&i| !self.hit[i] && tries[i].executed);
        let groups = symbol_groups(tries, executed_misses, self.changes, self.index);
        group_outcomes(groups, rest, failed, self.changes, self.symbols)
    }
}

/// The tries `rows` grouped by the symbols, on each factor of `changes`, of the state they
/// left: per tuple (ascending), the tries' weight. A try some factor of which no symbol
/// describes is left out.
pub fn symbol_groups(
    tries: &[KeptTry],
    rows: impl Iterator<Item = usize>,
    changes: &[usize],
    index: &SymbolIndex,
) -> BTreeMap<Vec<usize>, f64> {
    let mut groups: BTreeMap<Vec<usize>, f64> = Default::default();
    for i in rows {
        if let Some(a) = symbols_on(index, changes, &tries[i].after) {
            *groups.entry(a).or_default() += tries[i].weight;
        }
    }
    groups
}

/// The outcome, with `probability`, that adds the symbols `add` and deletes every other symbol
/// of the factors `changes`.
pub fn outcome_adding(
    add: Vec<usize>,
    changes: &[usize],
    symbols: &[SymbolGrounding],
    probability: f64,
) -> Outcome {
    Outcome {
        probability: Probability::clamped(probability),
        delete: (0..symbols.len())
            .filter(|&s| changes.contains(&symbols[s].factor) && !add.contains(&s))
            .map(|s| SymbolId(s as u32))
            .collect(),
        add: add.into_iter().map(|s| SymbolId(s as u32)).collect(),
        reward: 0.0,
    }
}

/// `outcomes` with those that add the same symbols as one, their probabilities summed, in
/// order of first appearance.
pub fn merge_alike(outcomes: Vec<Outcome>) -> Vec<Outcome> {
    let mut out: Vec<Outcome> = Vec::new();
    for o in outcomes {
        match out.iter_mut().find(|m| m.add == o.add) {
            Some(m) => {
                m.probability = Probability::clamped(m.probability.get() + o.probability.get());
            }
            None => out.push(o),
        }
    }
    out
}
