//! Goals as predicates over named state variables (`wall1.phi > 1.2`), mapped to the symbols
//! whose distributions satisfy them with high probability.

use pamdp_core::io::clip;
use pamdp_core::{Literal, StateSpace, SymbolId};
use serde::{Deserialize, Serialize};

use crate::factors::{Factor, factor_of};
use crate::symbols::{SymbolGrounding, share_at_least};

/// A goal that cannot be read or mapped to symbols; the message names the text or the variable
/// at fault (`parasym` reports it as its `Error::Goal`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("goal: {0}")]
pub struct GoalError(pub String);

/// A comparison operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Comparison {
    /// `<`
    Less,
    /// `<=`
    LessEq,
    /// `>`
    Greater,
    /// `>=`
    GreaterEq,
}

/// `variable op value` (or `|variable| op value`), over one named state variable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Predicate {
    /// The variable's name, as in the state space.
    pub variable: String,
    /// Whether the variable's absolute value is compared (`|wall1.phi| > 1.2`).
    pub abs: bool,
    /// The comparison.
    pub op: Comparison,
    /// The value compared with.
    pub value: f64,
}

impl Predicate {
    /// Parses `name op value` with op one of `<`, `<=`, `>`, `>=`, e.g. `wall1.phi > 1.2`; the
    /// name may stand between bars to compare its absolute value: `|wall1.phi| > 1.2`.
    ///
    /// # Errors
    /// [`GoalError`] naming the text.
    pub fn parse(text: &str) -> Result<Self, GoalError> {
        let bad = |why: &str| GoalError(format!("`{}`: {why}", clip(text)));
        let ops = [
            ("<=", Comparison::LessEq),
            (">=", Comparison::GreaterEq),
            ("<", Comparison::Less),
            (">", Comparison::Greater),
        ];
        let (at, sym, op) = ops
            .iter()
            .filter_map(|&(s, op)| text.find(s).map(|i| (i, s, op)))
            .min_by_key(|&(i, s, _)| (i, std::cmp::Reverse(s.len())))
            .ok_or_else(|| bad("expected `variable < value` (or <=, >, >=)"))?;
        // `=>`, `=<`, `==`, `!=` and the like are no comparison here: name them rather than
        // read a variable ending in `=`.
        if let Some(c) = text[..at]
            .chars()
            .next_back()
            .filter(|c| matches!(c, '=' | '!' | '<' | '>'))
        {
            let written: String = text[at - c.len_utf8()..]
                .chars()
                .take_while(|c| matches!(c, '=' | '!' | '<' | '>'))
                .collect();
            return Err(bad(&format!(
                "`{written}` is not a comparison; use <, <=, > or >="
            )));
        }
        if text[at + sym.len()..].starts_with(['=', '<', '>', '!']) {
            let written: String = text[at..]
                .chars()
                .take_while(|c| matches!(c, '=' | '!' | '<' | '>'))
                .collect();
            return Err(bad(&format!(
                "`{written}` is not a comparison; use <, <=, > or >="
            )));
        }
        let variable = text[..at].trim();
        let value = text[at + sym.len()..].trim();
        let (variable, abs) = match variable.strip_prefix('|').and_then(|v| v.strip_suffix('|')) {
            Some(inner) => (inner.trim(), true),
            None => (variable, false),
        };
        if variable.is_empty() || variable.contains('|') {
            return Err(bad("no variable before the comparison"));
        }
        let value: f64 = value
            .parse()
            .map_err(|_| bad(&format!("`{}` is not a number", clip(value))))?;
        if !value.is_finite() {
            return Err(bad("the value is not finite"));
        }
        Ok(Self {
            variable: variable.to_string(),
            abs,
            op,
            value,
        })
    }

    /// Whether `x` satisfies the comparison.
    pub fn holds(&self, x: f64) -> bool {
        let x = if self.abs { x.abs() } else { x };
        match self.op {
            Comparison::Less => x < self.value,
            Comparison::LessEq => x <= self.value,
            Comparison::Greater => x > self.value,
            Comparison::GreaterEq => x >= self.value,
        }
    }

    /// Whether a full state satisfies the predicate.
    ///
    /// # Errors
    /// [`GoalError`] for a variable the state space does not name.
    pub fn holds_in(&self, space: &StateSpace, state: &[f64]) -> Result<bool, GoalError> {
        let v = self.index_in(space)?;
        Ok(state.get(v).is_some_and(|&x| self.holds(x)))
    }

    /// The index of the predicate's variable in `space`.
    ///
    /// # Errors
    /// [`GoalError`] for a variable the state space does not name, listing the ones it does.
    pub fn index_in(&self, space: &StateSpace) -> Result<usize, GoalError> {
        space
            .index(&self.variable)
            .map_err(|_| unknown_variable(&self.variable, space))
    }
}

/// Whether every predicate of `goal` holds in `state`; a predicate over a variable `space` does
/// not name does not hold (check them once with [`Predicate::index_in`]).
pub fn all_hold(goal: &[Predicate], space: &StateSpace, state: &[f64]) -> bool {
    goal.iter()
        .all(|p| p.holds_in(space, state).unwrap_or(false))
}

/// An unknown goal variable, with the variables the state space does know.
fn unknown_variable(name: &str, space: &StateSpace) -> GoalError {
    GoalError(format!(
        "unknown goal variable `{}`; the state variables are {}",
        clip(name),
        name_list(space.names())
    ))
}

/// At most this many variable names are listed in a message.
const LISTED: usize = 12;

/// Names for a message: each cut to 40 characters, at most 12 of them, then how many in all.
fn name_list(names: &[String]) -> String {
    let shown: Vec<String> = names
        .iter()
        .take(LISTED)
        .map(|n| clip(n).into_owned())
        .collect();
    if names.len() > LISTED {
        format!("{}, … ({} in all)", shown.join(", "), names.len())
    } else {
        shown.join(", ")
    }
}

/// A predicate for a message: its variable cut to 40 characters.
fn shown(p: &Predicate) -> String {
    Predicate {
        variable: clip(&p.variable).into_owned(),
        ..p.clone()
    }
    .to_string()
}

impl std::fmt::Display for Predicate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let op = match self.op {
            Comparison::Less => "<",
            Comparison::LessEq => "<=",
            Comparison::Greater => ">",
            Comparison::GreaterEq => ">=",
        };
        if self.abs {
            write!(f, "|{}| {op} {}", self.variable, self.value)
        } else {
            write!(f, "{} {op} {}", self.variable, self.value)
        }
    }
}

/// The share of a symbol's samples that must satisfy a goal predicate for the symbol to
/// satisfy it ([`goal_literals`]): a number in (0, 1], checked when made.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(try_from = "f64", into = "f64")]
pub struct GoalFraction(f64);

impl GoalFraction {
    /// The fraction `parasym`'s pipeline starts with: 0.9.
    pub const DEFAULT: Self = Self(0.9);

    /// `share` if it lies in (0, 1].
    ///
    /// # Errors
    /// [`GoalError`] naming the value otherwise (NaN included).
    pub fn new(share: f64) -> Result<Self, GoalError> {
        if share > 0.0 && share <= 1.0 {
            Ok(Self(share))
        } else {
            Err(GoalError(format!(
                "goal_fraction = {share} is not in (0, 1]"
            )))
        }
    }

    /// The share.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl Default for GoalFraction {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl TryFrom<f64> for GoalFraction {
    type Error = GoalError;

    fn try_from(share: f64) -> Result<Self, GoalError> {
        Self::new(share)
    }
}

impl From<GoalFraction> for f64 {
    fn from(g: GoalFraction) -> f64 {
        g.0
    }
}

/// The goal literals for a conjunction of predicates.
///
/// Per factor that a predicate speaks of, a symbol satisfies the goal when at least
/// `min_fraction` of its grounding samples satisfy every predicate on that factor. Exactly one
/// symbol per factor holds in any state the model describes, so "one of the satisfying symbols
/// holds" is written as the negation of every symbol of the factor that does not satisfy.
///
/// # Errors
/// [`GoalError`] for an unknown variable, a variable no symbol speaks of, or a factor on which
/// no symbol satisfies the goal.
pub fn goal_literals(
    predicates: &[Predicate],
    space: &StateSpace,
    factors: &[Factor],
    symbols: &[SymbolGrounding],
    min_fraction: GoalFraction,
) -> Result<Vec<Literal>, GoalError> {
    let min_fraction = min_fraction.get();
    if predicates.is_empty() {
        return Err(GoalError("the goal has no predicate".into()));
    }
    let mut by_factor: Vec<(usize, Vec<(usize, &Predicate)>)> = Vec::new();
    for p in predicates {
        let v = p.index_in(space)?;
        let f = factor_of(factors, v).ok_or_else(|| {
            GoalError(format!(
                "no learned symbol speaks of `{}`: no skill in the data changes it",
                clip(&p.variable)
            ))
        })?;
        let col = factors[f]
            .variables
            .iter()
            .position(|&x| x == v)
            .unwrap_or(0);
        match by_factor.iter_mut().find(|(g, _)| *g == f) {
            Some((_, ps)) => ps.push((col, p)),
            None => by_factor.push((f, vec![(col, p)])),
        }
    }
    by_factor.sort_by_key(|(f, _)| *f);
    let mut literals = Vec::new();
    for (f, preds) in by_factor {
        let ids: Vec<usize> = (0..symbols.len())
            .filter(|&s| symbols[s].factor == f)
            .collect();
        let satisfies = |s: usize| {
            share_at_least(&symbols[s], min_fraction, |row| {
                preds.iter().all(|(c, p)| p.holds(row[*c]))
            })
        };
        let (good, bad): (Vec<usize>, Vec<usize>) = ids.iter().partition(|&&s| satisfies(s));
        if good.is_empty() {
            let names: Vec<String> = preds.iter().map(|(_, p)| shown(p)).collect();
            return Err(GoalError(format!(
                "no learned symbol satisfies {}",
                names.join(" and ")
            )));
        }
        if good.len() == 1 {
            literals.push(Literal::pos(SymbolId(good[0] as u32)));
        } else {
            literals.extend(bad.into_iter().map(|s| Literal::neg(SymbolId(s as u32))));
        }
    }
    Ok(literals)
}
