//! A learned model in words: partitions, symbols and operators (`parasym inspect`).

use std::fmt::Write as _;

use crate::pipeline::Learned;

/// Describes a learned model for people, one line per partition, symbol and operator.
///
/// A model from [`crate::model::load`] has been checked; for any other, an index that points
/// nowhere is written as `?N` (the index) instead of a name.
pub fn describe(learned: &Learned) -> String {
    let mut out = String::new();
    let space = &learned.state_space;
    let name = |v: usize| {
        space
            .names()
            .get(v)
            .cloned()
            .unwrap_or_else(|| format!("?{v}"))
    };
    let skill_name = |s: pamdp_core::SkillId| {
        learned
            .skills
            .get(s.index())
            .map_or_else(|| format!("?{}", s.0), |k| k.name.clone())
    };
    let _ = writeln!(
        out,
        "{} partitions, {} symbols, {} operators",
        learned.partitions.len(),
        learned.model.symbols.len(),
        learned.model.operators.len()
    );
    if let Some(r) = &learned.resolution {
        let scales: Vec<String> = r
            .iter()
            .enumerate()
            .map(|(v, x)| format!("{} {x:.4}", name(v)))
            .collect();
        let _ = writeln!(
            out,
            "clustering scale chosen from the data, per variable: {}",
            scales.join(", ")
        );
    }
    let _ = writeln!(out, "\nPartitions:");
    for (i, p) in learned.partitions.iter().enumerate() {
        let skill = skill_name(p.partition.skill);
        let _ = writeln!(
            out,
            "  {i}: {skill} θ ∈ {} (operators use {}), {} samples",
            p.partition.theta_range,
            p.theta_range,
            p.partition.samples.len()
        );
        for c in &p.cut_by {
            let _ = match c.outcome {
                None => writeln!(
                    out,
                    "     cut by the intersection with partition {}: it can run after θ ∈ \
                     [{:.4}, {:.4}] (acceptance {:.2} inside, {:.2} outside)",
                    c.next, c.range.0, c.range.1, c.inside, c.outside
                ),
                Some(o) => match &c.theta_box {
                    Some(b) => writeln!(
                        out,
                        "     box where outcome {o} is likely: θ ∈ {b} (its share {:.2} inside, \
                         {:.2} outside)",
                        c.inside, c.outside
                    ),
                    None => writeln!(
                        out,
                        "     cut where outcome {o} is likely: θ ∈ [{:.4}, {:.4}] (its share \
                         {:.2} inside, {:.2} outside)",
                        c.range.0, c.range.1, c.inside, c.outside
                    ),
                },
            };
        }
        for o in &p.partition.outcomes {
            let vars: Vec<String> = o.mask.iter().map(|&v| name(v)).collect();
            let _ = writeln!(
                out,
                "     p = {:.3}: changes {}",
                o.probability.get(),
                if vars.is_empty() {
                    "nothing".into()
                } else {
                    vars.join(", ")
                }
            );
        }
    }
    let _ = writeln!(out, "\nSymbols:");
    for s in &learned.model.symbols {
        let _ = writeln!(out, "  {}: {}", s.name, s.description);
    }
    let sym = |s: pamdp_core::SymbolId| {
        learned
            .model
            .symbols
            .get(s.index())
            .map_or_else(|| format!("?{}", s.0), |k| k.name.clone())
    };
    let start: Vec<String> = learned.start_symbols.iter().map(|&s| sym(s)).collect();
    let _ = writeln!(out, "  start: {}", start.join(", "));
    if learned.start_situations.len() > 1 {
        let _ = writeln!(
            out,
            "  the episodes start in {} situations (plans start from the first unless told):",
            learned.start_situations.len()
        );
        for s in &learned.start_situations {
            let names: Vec<&str> = s
                .symbols
                .iter()
                .filter_map(|id| learned.model.symbols.get(id.index()))
                .map(|sym| sym.name.as_str())
                .collect();
            let _ = writeln!(out, "    {} episode(s): {}", s.episodes, names.join(", "));
        }
    }
    if !learned.warnings.is_empty() {
        let _ = writeln!(out, "\nLeft out:");
        for w in &learned.warnings {
            let _ = writeln!(out, "  {w}");
        }
    }
    let _ = writeln!(out, "\nOperators:");
    for op in &learned.model.operators {
        let pre: Vec<String> = op
            .precondition
            .iter()
            .map(|l| {
                if l.positive {
                    sym(l.symbol)
                } else {
                    format!("not {}", sym(l.symbol))
                }
            })
            .collect();
        let _ = writeln!(
            out,
            "  {}: {}({}) if {}{}",
            op.name,
            skill_name(op.skill),
            op.theta_range,
            if pre.is_empty() {
                "always".into()
            } else {
                pre.join(" and ")
            },
            match op.tries {
                0 => String::new(),
                1 => " (from 1 try)".into(),
                n => format!(" (from {n} tries)"),
            }
        );
        for o in &op.outcomes {
            let add: Vec<String> = o.add.iter().map(|&s| sym(s)).collect();
            let _ = writeln!(
                out,
                "     p = {:.3}: {}",
                o.probability.get(),
                add.join(", ")
            );
        }
    }
    out
}
