//! A learned model in words: partitions, symbols and operators (`parasym inspect`).

use std::fmt::Write as _;

use crate::pipeline::{Learned, LearnedPartition};

/// Describes a learned model for people, one line per partition, symbol and operator.
///
/// A model from [`crate::model::load`] has been checked; for any other, an index that points
/// nowhere is written as `?N` (the index) instead of a name.
pub fn describe(learned: &Learned) -> String {
    let mut out = String::new();
    let names = Names(learned);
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
            .map(|(v, x)| format!("{} {x:.4}", names.variable(v)))
            .collect();
        let _ = writeln!(
            out,
            "clustering scale chosen from the data, per variable: {}",
            scales.join(", ")
        );
    }
    let _ = writeln!(out, "\nPartitions:");
    for (i, p) in learned.partitions.iter().enumerate() {
        write_partition(&mut out, &names, i, p);
    }
    write_symbols(&mut out, learned, &names);
    if !learned.warnings.is_empty() {
        let _ = writeln!(out, "\nLeft out:");
        for w in &learned.warnings {
            let _ = writeln!(out, "  {w}");
        }
    }
    let _ = writeln!(out, "\nOperators:");
    for op in &learned.model.operators {
        write_operator(&mut out, &names, op);
    }
    out
}

/// The names a learned model's indices are written as, `?N` for an index that points nowhere.
struct Names<'a>(&'a Learned);

impl Names<'_> {
    /// The name of state variable `v`.
    fn variable(&self, v: usize) -> String {
        self.0
            .state_space
            .names()
            .get(v)
            .cloned()
            .unwrap_or_else(|| format!("?{v}"))
    }

    /// The name of skill `s`.
    fn skill(&self, s: pamdp_core::SkillId) -> String {
        self.0
            .skills
            .get(s.index())
            .map_or_else(|| format!("?{}", s.0), |k| k.name.clone())
    }

    /// The name of symbol `s`.
    fn symbol(&self, s: pamdp_core::SymbolId) -> String {
        self.0
            .model
            .symbols
            .get(s.index())
            .map_or_else(|| format!("?{}", s.0), |k| k.name.clone())
    }
}

/// Writes partition `i`: its skill, θ ranges and sample count, the intersection searches that
/// cut it, and its outcomes' probabilities and changed variables.
fn write_partition(out: &mut String, names: &Names<'_>, i: usize, p: &LearnedPartition) {
    let skill = names.skill(p.partition.skill);
    let _ = writeln!(
        out,
        "  {i}: {skill} θ ∈ {} (operators use {}), {} samples",
        p.partition.theta_range,
        p.theta_range,
        p.partition.samples.len()
    );
    for c in &p.cut_by {
        write_cut(out, c);
    }
    for o in &p.partition.outcomes {
        let vars: Vec<String> = o.mask.iter().map(|&v| names.variable(v)).collect();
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

/// Writes one intersection search that cut a partition: the range after which the next
/// partition can run, or the box or cut where an outcome is likely.
fn write_cut(out: &mut String, c: &intersect::PairCut) {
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

/// Writes the symbols, the start symbols and, when the episodes start in more than one
/// situation, each situation's symbols and episode count.
fn write_symbols(out: &mut String, learned: &Learned, names: &Names<'_>) {
    let _ = writeln!(out, "\nSymbols:");
    for s in &learned.model.symbols {
        let _ = writeln!(out, "  {}: {}", s.name, s.description);
    }
    let start: Vec<String> = learned
        .start_symbols
        .iter()
        .map(|&s| names.symbol(s))
        .collect();
    let _ = writeln!(out, "  start: {}", start.join(", "));
    if learned.start_situations.len() > 1 {
        let _ = writeln!(
            out,
            "  the episodes start in {} situations (plans start from the first unless told):",
            learned.start_situations.len()
        );
        for s in &learned.start_situations {
            let symbols: Vec<&str> = s
                .symbols
                .iter()
                .filter_map(|id| learned.model.symbols.get(id.index()))
                .map(|sym| sym.name.as_str())
                .collect();
            let _ = writeln!(out, "    {} episode(s): {}", s.episodes, symbols.join(", "));
        }
    }
}

/// Writes an operator: its skill and θ range, precondition and try count, and each outcome's
/// probability and added symbols.
fn write_operator(out: &mut String, names: &Names<'_>, op: &pamdp_core::Operator) {
    let pre: Vec<String> = op
        .precondition
        .iter()
        .map(|l| {
            if l.positive {
                names.symbol(l.symbol)
            } else {
                format!("not {}", names.symbol(l.symbol))
            }
        })
        .collect();
    let _ = writeln!(
        out,
        "  {}: {}({}) if {}{}",
        op.name,
        names.skill(op.skill),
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
        let add: Vec<String> = o.add.iter().map(|&s| names.symbol(s)).collect();
        let _ = writeln!(
            out,
            "     p = {:.3}: {}",
            o.probability.get(),
            add.join(", ")
        );
    }
}
