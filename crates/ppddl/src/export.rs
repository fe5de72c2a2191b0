//! The learned [`SymbolicModel`] and a [`Problem`] as PPDDL (paper §III: the operators become
//! PPDDL "so that off-the-shelf planners can be used").
//!
//! Each symbol is a 0-ary predicate, each operator a parameterless action commented with its
//! skill and θ range; its outcomes become one `probabilistic` effect. Probabilities are printed
//! with [`DECIMALS`] decimals by [`format_probabilities`], whose printed sum never exceeds 1.

use std::fmt::Write;

use pamdp_core::{Literal, Operator, Problem, SymbolId, SymbolicModel};

use crate::{Error, Result};

/// Decimal places of printed probabilities.
pub const DECIMALS: u32 = 6;

/// Prints probabilities with [`DECIMALS`] decimals so that the printed values sum to at most 1
/// (and to exactly the rounded true sum): each is rounded down, and the rounding residual goes
/// to the largest. Values are clamped into [0, 1] first; a sum above 1 is scaled down to 1.
pub fn format_probabilities(ps: &[f64]) -> Vec<String> {
    let scale = 10u64.pow(DECIMALS);
    let clean: Vec<f64> = ps
        .iter()
        .map(|p| {
            if p.is_finite() {
                p.clamp(0.0, 1.0)
            } else {
                0.0
            }
        })
        .collect();
    let sum: f64 = clean.iter().sum();
    let factor = if sum > 1.0 { 1.0 / sum } else { 1.0 };
    let mut units: Vec<u64> = clean
        .iter()
        .map(|p| ((p * factor * scale as f64).floor() as u64).min(scale))
        .collect();
    let target = ((sum * factor * scale as f64).round() as u64).min(scale);
    let have: u64 = units.iter().sum();
    if target > have
        && let Some(largest) = (0..units.len()).max_by(|&a, &b| {
            clean[a]
                .partial_cmp(&clean[b])
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(b.cmp(&a))
        })
    {
        units[largest] += target - have;
    }
    units
        .iter()
        .map(|u| {
            format!(
                "{}.{:0width$}",
                u / scale,
                u % scale,
                width = DECIMALS as usize
            )
        })
        .collect()
}

/// A finite number as a plain decimal with a point (`1.0`, `0.25`, `1000…0.0` for 1e308):
/// the shortest digits that read back as the same `f64`, never an exponent.
fn decimal(v: f64) -> String {
    let s = format!("{v}");
    if s.contains('.') { s } else { s + ".0" }
}

fn check_name(model: &str, what: &str, name: &str) -> Result<()> {
    let mut chars = name.chars();
    let ok = chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(Error::Model {
            model: model.into(),
            message: format!("{what} name `{name}` is not a PPDDL name"),
        })
    }
}

fn symbol_name(model: &SymbolicModel, id: SymbolId) -> Result<&str> {
    model
        .symbols
        .get(id.index())
        .map(|s| s.name.as_str())
        .ok_or_else(|| Error::Model {
            model: model.name.clone(),
            message: format!("symbol {} does not exist", id.0),
        })
}

fn literal(model: &SymbolicModel, l: &Literal) -> Result<String> {
    let n = symbol_name(model, l.symbol)?;
    Ok(if l.positive {
        format!("({n})")
    } else {
        format!("(not ({n}))")
    })
}

fn operator(model: &SymbolicModel, op: &Operator, out: &mut String) -> Result<()> {
    check_name(&model.name, "operator", &op.name)?;
    let skill = model
        .skills
        .get(op.skill.index())
        .ok_or_else(|| Error::Model {
            model: model.name.clone(),
            message: format!("operator `{}` runs unknown skill {}", op.name, op.skill.0),
        })?;
    let range: Vec<String> = op
        .theta_range
        .lower()
        .iter()
        .zip(op.theta_range.upper())
        .map(|(l, u)| format!("[{l}, {u}]"))
        .collect();
    let range = if range.is_empty() {
        "() (no parameters)".to_string()
    } else {
        range.join(" x ")
    };
    let _ = writeln!(out, "  ; skill {skill}, theta in {range}");
    let _ = writeln!(out, "  (:action {}", op.name);
    let _ = writeln!(out, "    :parameters ()");
    let pre: Vec<String> = op
        .precondition
        .iter()
        .map(|l| literal(model, l))
        .collect::<Result<_>>()?;
    let _ = writeln!(out, "    :precondition (and {})", pre.join(" "));
    let probs: Vec<f64> = op.outcomes.iter().map(|o| o.probability.get()).collect();
    let printed = format_probabilities(&probs);
    let _ = writeln!(out, "    :effect (probabilistic");
    for (o, p) in op.outcomes.iter().zip(&printed) {
        let mut parts = Vec::new();
        for &s in &o.add {
            parts.push(format!("({})", symbol_name(model, s)?));
        }
        for &s in &o.delete {
            parts.push(format!("(not ({}))", symbol_name(model, s)?));
        }
        // Plain decimals (`{}` never writes an exponent), which every PPDDL reader takes.
        if !o.reward.is_finite() {
            return Err(Error::Model {
                model: model.name.clone(),
                message: format!(
                    "operator `{}` has a reward of {} (PPDDL numbers are finite)",
                    op.name, o.reward
                ),
            });
        } else if o.reward > 0.0 {
            parts.push(format!("(increase (reward) {})", decimal(o.reward)));
        } else if o.reward < 0.0 {
            parts.push(format!("(decrease (reward) {})", decimal(-o.reward)));
        }
        let _ = writeln!(out, "      {p} (and {})", parts.join(" "));
    }
    let _ = writeln!(out, "    )\n  )");
    Ok(())
}

/// The model as a PPDDL domain: symbols in id order, operators in model order.
///
/// # Errors
/// [`Error::Model`] when a name is not a PPDDL name, a symbol or skill id does not exist, or a
/// reward is not finite.
pub fn write_domain(model: &SymbolicModel) -> Result<String> {
    check_name(&model.name, "domain", &model.name)?;
    let mut out = format!(
        "; The learned symbolic model `{}`: {} symbols, {} operators.\n",
        model.name,
        model.symbols.len(),
        model.operators.len()
    );
    let _ = writeln!(out, "(define (domain {})", model.name);
    let _ = writeln!(
        out,
        "  (:requirements :probabilistic-effects :negative-preconditions :rewards)"
    );
    let _ = writeln!(out, "  (:predicates");
    for s in &model.symbols {
        check_name(&model.name, "symbol", &s.name)?;
        let desc = s.description.replace('\n', " ");
        let _ = writeln!(out, "    ({}) ; {desc}", s.name);
    }
    let _ = writeln!(out, "  )");
    for op in &model.operators {
        operator(model, op, &mut out)?;
    }
    out.push_str(")\n");
    Ok(out)
}

/// The problem as PPDDL, for the domain [`write_domain`] writes.
///
/// # Errors
/// [`Error::Model`] when a name is not a PPDDL name or a symbol does not exist.
pub fn write_problem(model: &SymbolicModel, problem: &Problem) -> Result<String> {
    check_name(&model.name, "problem", &problem.name)?;
    let mut out = format!(
        "(define (problem {})\n  (:domain {})\n  (:init",
        problem.name, model.name
    );
    for &s in &problem.start {
        let _ = write!(out, " ({})", symbol_name(model, s)?);
    }
    out.push_str(")\n");
    let goal: Vec<String> = problem
        .goal
        .iter()
        .map(|l| literal(model, l))
        .collect::<Result<_>>()?;
    let _ = writeln!(out, "  (:goal (and {}))\n)", goal.join(" "));
    Ok(out)
}
