//! The checks a model file passes after decoding: every index points into what it indexes and
//! every length matches, so that planning with and describing a loaded model cannot fail on it.

use pamdp_core::io::{check_spaces, check_theta_range, clip};
use pamdp_core::{SymbolId, ThetaRange};

use crate::pipeline::Learned;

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
    let bad = |message: String| pamdp_core::Error::Format {
        file: file.into(),
        message,
    };
    check_spaces(file, &learned.state_space, &learned.skills)?;
    let n = learned.state_space.dim();
    let skills = &learned.skills;
    let model = &learned.model;
    let symbols = model.symbols.len();
    if model.skills.len() != skills.len()
        || model.skills.iter().zip(skills).any(|(a, b)| *a != b.name)
    {
        return Err(bad(format!(
            "the symbolic model names {} skill(s) [{}], the model file has {} [{}]",
            model.skills.len(),
            clip(&model.skills.join(", ")),
            skills.len(),
            clip(
                &skills
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        )));
    }
    let variables = |what: &str, vars: &[usize]| match vars.iter().find(|&&v| v >= n) {
        Some(v) => Err(bad(format!(
            "{what} speaks of state variable {v}, but the state has {n} variable(s)"
        ))),
        None => Ok(()),
    };
    let symbol = |what: &str, s: SymbolId| {
        if s.index() < symbols {
            Ok(())
        } else {
            Err(bad(format!(
                "{what} names symbol {}, but the model has {symbols} symbol(s)",
                s.0
            )))
        }
    };
    let skill = |what: &str, s: pamdp_core::SkillId| {
        skills.get(s.index()).ok_or_else(|| {
            bad(format!(
                "{what} runs skill {}, but the model has {} skill(s)",
                s.0,
                skills.len()
            ))
        })
    };
    let range = |what: &str, r: &ThetaRange, skill: &pamdp_core::Skill| {
        check_theta_range(r, &skill.parameters)
            .map_err(|m| bad(format!("{what} (skill `{}`): {m}", clip(&skill.name))))
    };
    for (i, s) in model.symbols.iter().enumerate() {
        if s.id.index() != i {
            return Err(bad(format!("symbol {i} carries the id {}", s.id.0)));
        }
        variables(&format!("symbol {i} (`{}`)", clip(&s.name)), &s.variables)?;
    }
    for (f, factor) in learned.factors.iter().enumerate() {
        variables(&format!("factor {f}"), &factor.variables)?;
    }
    if learned.groundings.len() != symbols {
        return Err(bad(format!(
            "{} grounding(s) for {symbols} symbol(s)",
            learned.groundings.len()
        )));
    }
    for (i, g) in learned.groundings.iter().enumerate() {
        let factor = learned.factors.get(g.factor).ok_or_else(|| {
            bad(format!(
                "the grounding of symbol {i} is over factor {}, but the model has {} factor(s)",
                g.factor,
                learned.factors.len()
            ))
        })?;
        if g.samples.ncols() != factor.variables.len() {
            return Err(bad(format!(
                "the grounding of symbol {i} has {} column(s), but its factor {} has {} \
                 variable(s)",
                g.samples.ncols(),
                g.factor,
                factor.variables.len()
            )));
        }
        if let Some(v) = g.samples.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!(
                "the grounding of symbol {i} holds the non-finite value {v}"
            )));
        }
    }
    let partitions = learned.partitions.len();
    for (i, lp) in learned.partitions.iter().enumerate() {
        let p = &lp.partition;
        let what = format!("partition {i}");
        let s = skill(&what, p.skill)?;
        range(&what, &p.theta_range, s)?;
        range(&format!("{what}'s searched range"), &lp.theta_range, s)?;
        if let Some((theta, _)) = lp
            .theta_curve
            .iter()
            .find(|(t, y)| t.len() != s.parameters.dim() || !y.is_finite())
        {
            return Err(bad(format!(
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
            variables(&format!("{what}, outcome {k}"), &o.mask)?;
            if o.samples.is_sorted() && is_sorted_subset(&o.samples, samples) {
                continue;
            }
            if let Some(x) = o.samples.iter().find(|x| samples.binary_search(x).is_err()) {
                return Err(bad(format!(
                    "{what}, outcome {k} holds sample {x}, which is not among the partition's \
                     {} sample(s)",
                    p.samples.len()
                )));
            }
        }
    }
    for (i, op) in model.operators.iter().enumerate() {
        let what = format!("operator {i} (`{}`)", clip(&op.name));
        let s = skill(&what, op.skill)?;
        range(&what, &op.theta_range, s)?;
        for l in &op.precondition {
            symbol(&format!("{what}'s precondition"), l.symbol)?;
        }
        for (k, o) in op.outcomes.iter().enumerate() {
            let w = format!("{what}, outcome {k}");
            for &x in o.add.iter().chain(&o.delete) {
                symbol(&w, x)?;
            }
            if !o.reward.is_finite() {
                return Err(bad(format!("{w} has the reward {}", o.reward)));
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
            return Err(bad(format!(
                "{what}'s outcome probabilities sum to {total} ({}), more than 1",
                clip(&each.join(" + "))
            )));
        }
        if let Some(p) = op.partitions.iter().find(|&&p| p as usize >= partitions) {
            return Err(bad(format!(
                "{what} was built from partition {p}, but the model has {partitions} \
                 partition(s)"
            )));
        }
    }
    for &s in &learned.start_symbols {
        symbol("the start state", s)?;
    }
    if let Some(images) = &learned.images {
        let dims: Vec<usize> = skills.iter().map(|s| s.parameters.dim()).collect();
        images.check(n, &dims).map_err(|m| {
            bad(format!(
                "the images (the data's tries a plan is carried through): {m}"
            ))
        })?;
    }
    Ok(())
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
