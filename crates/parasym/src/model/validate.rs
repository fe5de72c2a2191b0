//! The checks a model file passes after decoding: every index points into what it indexes and
//! every length matches, so that planning with and describing a loaded model cannot fail on it.

use pamdp_core::io::{check_spaces, check_theta_range, clip};
use pamdp_core::{Operator, Skill, SymbolId, ThetaRange};

use crate::pipeline::factors::Factor;
use crate::pipeline::{Learned, LearnedPartition, SymbolGrounding};

/// Whether every item of `items` is in `of`, both ascending: one walk through both.
fn is_sorted_subset<T: Ord>(items: &[T], of: &[T]) -> bool {
    let mut rest = of.iter();
    items.iter().all(|x| rest.by_ref().any(|y| y == x))
}

/// How far above 1 an operator's outcome probabilities may sum by rounding.
pub const PROBABILITY_ROUNDING: f64 = 1e-9;

/// Checks a decoded model: its state space and skills ([`check_spaces`]); the symbolic model's
/// skill names against the skills; each symbol's id and variables; each factor's variables; one
/// grounding per symbol, over a known factor, as wide as the factor, with finite samples; each
/// partition's skill, θ ranges, θ curve, outcomes (variables, and samples among the
/// partition's); each operator's skill, θ range, symbols, rewards, outcome probabilities (each
/// in [0, 1], their sum at most 1 + [`PROBABILITY_ROUNDING`]) and partitions; the start
/// symbols; and the images' shapes and values ([`crate::pipeline::images::Images`]).
///
/// # Errors
/// [`pamdp_core::Error::Format`] naming `file` and the first entry at fault.
pub fn validate(learned: &Learned, file: &str) -> Result<(), pamdp_core::Error> {
    check_spaces(file, &learned.state_space, &learned.skills)?;
    let model = &learned.model;
    let checks = Checks {
        file,
        n: learned.state_space.dim(),
        skills: &learned.skills,
        symbols: model.symbols.len(),
    };
    checks.skill_names(&model.skills)?;
    for (i, s) in model.symbols.iter().enumerate() {
        if s.id.index() != i {
            return Err(checks.bad(format!("symbol {i} carries the id {}", s.id.0)));
        }
        checks.variables(&format!("symbol {i} (`{}`)", clip(&s.name)), &s.variables)?;
    }
    for (f, factor) in learned.factors.iter().enumerate() {
        checks.variables(&format!("factor {f}"), &factor.variables)?;
    }
    checks.groundings(&learned.groundings, &learned.factors)?;
    for (i, lp) in learned.partitions.iter().enumerate() {
        checks.partition(i, lp)?;
    }
    for (i, op) in model.operators.iter().enumerate() {
        checks.operator(i, op, learned.partitions.len())?;
    }
    for &s in &learned.start_symbols {
        checks.symbol("the start state", s)?;
    }
    if let Some(images) = &learned.images {
        let dims: Vec<usize> = checks.skills.iter().map(|s| s.parameters.dim()).collect();
        images.check(checks.n, &dims).map_err(|m| {
            checks.bad(format!(
                "the images (the data's tries a plan is carried through): {m}"
            ))
        })?;
    }
    Ok(())
}

/// What a model's entries are checked against: the file named in errors, the number of state
/// variables, the skills and the number of symbols.
struct Checks<'a> {
    file: &'a str,
    n: usize,
    skills: &'a [Skill],
    symbols: usize,
}

impl Checks<'_> {
    /// The format error naming the file, with `message`.
    fn bad(&self, message: String) -> pamdp_core::Error {
        pamdp_core::Error::Format {
            file: self.file.into(),
            message,
        }
    }

    /// Whether the symbolic model names the skills, in order.
    fn skill_names(&self, names: &[String]) -> Result<(), pamdp_core::Error> {
        let skills = self.skills;
        if names.len() == skills.len() && names.iter().zip(skills).all(|(a, b)| *a == b.name) {
            return Ok(());
        }
        Err(self.bad(format!(
            "the symbolic model names {} skill(s) [{}], the model file has {} [{}]",
            names.len(),
            clip(&names.join(", ")),
            skills.len(),
            clip(
                &skills
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        )))
    }

    /// Whether every state variable `what` speaks of is one of the state's.
    fn variables(&self, what: &str, vars: &[usize]) -> Result<(), pamdp_core::Error> {
        let n = self.n;
        match vars.iter().find(|&&v| v >= n) {
            Some(v) => Err(self.bad(format!(
                "{what} speaks of state variable {v}, but the state has {n} variable(s)"
            ))),
            None => Ok(()),
        }
    }

    /// Whether the symbol `what` names is one of the model's.
    fn symbol(&self, what: &str, s: SymbolId) -> Result<(), pamdp_core::Error> {
        let symbols = self.symbols;
        if s.index() < symbols {
            Ok(())
        } else {
            Err(self.bad(format!(
                "{what} names symbol {}, but the model has {symbols} symbol(s)",
                s.0
            )))
        }
    }

    /// The skill `what` runs, when it is one of the model's.
    fn skill(&self, what: &str, s: pamdp_core::SkillId) -> Result<&Skill, pamdp_core::Error> {
        self.skills.get(s.index()).ok_or_else(|| {
            self.bad(format!(
                "{what} runs skill {}, but the model has {} skill(s)",
                s.0,
                self.skills.len()
            ))
        })
    }

    /// Whether `r` is a θ range of `skill`'s parameters ([`check_theta_range`]).
    fn range(&self, what: &str, r: &ThetaRange, skill: &Skill) -> Result<(), pamdp_core::Error> {
        check_theta_range(r, &skill.parameters)
            .map_err(|m| self.bad(format!("{what} (skill `{}`): {m}", clip(&skill.name))))
    }

    /// Whether there is one grounding per symbol, each over a known factor, as wide as the
    /// factor, with finite samples.
    fn groundings(
        &self,
        groundings: &[SymbolGrounding],
        factors: &[Factor],
    ) -> Result<(), pamdp_core::Error> {
        let symbols = self.symbols;
        if groundings.len() != symbols {
            return Err(self.bad(format!(
                "{} grounding(s) for {symbols} symbol(s)",
                groundings.len()
            )));
        }
        for (i, g) in groundings.iter().enumerate() {
            let factor = factors.get(g.factor).ok_or_else(|| {
                self.bad(format!(
                    "the grounding of symbol {i} is over factor {}, but the model has {} \
                     factor(s)",
                    g.factor,
                    factors.len()
                ))
            })?;
            if g.samples.ncols() != factor.variables.len() {
                return Err(self.bad(format!(
                    "the grounding of symbol {i} has {} column(s), but its factor {} has {} \
                     variable(s)",
                    g.samples.ncols(),
                    g.factor,
                    factor.variables.len()
                )));
            }
            if let Some(v) = g.samples.iter().find(|v| !v.is_finite()) {
                return Err(self.bad(format!(
                    "the grounding of symbol {i} holds the non-finite value {v}"
                )));
            }
        }
        Ok(())
    }

    /// Whether partition `i` runs a known skill, its θ ranges and θ curve fit the skill's
    /// parameters, and each outcome speaks of state variables and holds samples among the
    /// partition's.
    fn partition(&self, i: usize, lp: &LearnedPartition) -> Result<(), pamdp_core::Error> {
        let p = &lp.partition;
        let what = format!("partition {i}");
        let s = self.skill(&what, p.skill)?;
        self.range(&what, &p.theta_range, s)?;
        self.range(&format!("{what}'s searched range"), &lp.theta_range, s)?;
        if let Some((theta, _)) = lp
            .theta_curve
            .iter()
            .find(|(t, y)| t.len() != s.parameters.dim() || !y.is_finite())
        {
            return Err(self.bad(format!(
                "{what}'s θ curve has a point of {} dimension(s) or a non-finite value; the \
                 skill has {}",
                theta.len(),
                s.parameters.dim()
            )));
        }
        // The partition's samples in order (as learning writes them; sorted here otherwise),
        // so that an outcome's are checked by one walk when they are in order too.
        let sorted;
        let samples = if p.samples.is_sorted() {
            &p.samples
        } else {
            let mut s = p.samples.clone();
            s.sort_unstable();
            sorted = s;
            &sorted
        };
        for (k, o) in p.outcomes.iter().enumerate() {
            self.variables(&format!("{what}, outcome {k}"), &o.mask)?;
            if o.samples.is_sorted() && is_sorted_subset(&o.samples, samples) {
                continue;
            }
            if let Some(x) = o.samples.iter().find(|x| samples.binary_search(x).is_err()) {
                return Err(self.bad(format!(
                    "{what}, outcome {k} holds sample {x}, which is not among the partition's \
                     {} sample(s)",
                    p.samples.len()
                )));
            }
        }
        Ok(())
    }

    /// Whether operator `i` runs a known skill over a θ range of its parameters, names known
    /// symbols, has finite rewards and outcome probabilities that sum to at most 1 (within
    /// [`PROBABILITY_ROUNDING`]), and was built from partitions among the model's
    /// `partitions`.
    fn operator(
        &self,
        i: usize,
        op: &Operator,
        partitions: usize,
    ) -> Result<(), pamdp_core::Error> {
        let what = format!("operator {i} (`{}`)", clip(&op.name));
        let s = self.skill(&what, op.skill)?;
        self.range(&what, &op.theta_range, s)?;
        for l in &op.precondition {
            self.symbol(&format!("{what}'s precondition"), l.symbol)?;
        }
        for (k, o) in op.outcomes.iter().enumerate() {
            let w = format!("{what}, outcome {k}");
            for &x in o.add.iter().chain(&o.delete) {
                self.symbol(&w, x)?;
            }
            if !o.reward.is_finite() {
                return Err(self.bad(format!("{w} has the reward {}", o.reward)));
            }
        }
        // Each probability is in [0, 1] (the type refuses others when decoding); their sum
        // must be too, the rest being "nothing happens".
        let total: f64 = op.outcomes.iter().map(|o| o.probability.get()).sum();
        if total > 1.0 + PROBABILITY_ROUNDING {
            let each: Vec<String> = op
                .outcomes
                .iter()
                .map(|o| o.probability.get().to_string())
                .collect();
            return Err(self.bad(format!(
                "{what}'s outcome probabilities sum to {total} ({}), more than 1",
                clip(&each.join(" + "))
            )));
        }
        if let Some(p) = op.partitions.iter().find(|&&p| p as usize >= partitions) {
            return Err(self.bad(format!(
                "{what} was built from partition {p}, but the model has {partitions} \
                 partition(s)"
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sorted_subset_is_found_by_one_walk() {
        let of = [1, 3, 4, 8, 9];
        assert!(is_sorted_subset(&[], &of));
        assert!(is_sorted_subset(&[1, 4, 9], &of));
        assert!(is_sorted_subset(&of, &of));
        assert!(!is_sorted_subset(&[2], &of));
        assert!(!is_sorted_subset(&[4, 10], &of));
        // A repeat is not found twice: the slower check then decides.
        assert!(!is_sorted_subset(&[3, 3], &of));
        assert!(!is_sorted_subset(&[1], &[]));
    }
}
