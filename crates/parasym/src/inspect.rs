//! A learned model in words: partitions, symbols and operators (`parasym inspect`).

use std::fmt::Write as _;

use density::images::SymbolicPrecondition;

use crate::pipeline::{Error, Learned, LearnedPartition};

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

/// How [`inter_curve`] samples Inter: a grid of `points` θ values per dimension of the skill's
/// parameter space (cell centres), `samples` Monte-Carlo draws at each, seeded with `seed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InterParams {
    /// θ values per dimension (at least 1; at most [`MAX_INTER_POINTS`] in all).
    pub points: usize,
    /// Monte-Carlo draws per θ (at least 2; `intersect::Intersection::estimate` refuses fewer).
    pub samples: usize,
    /// The seed of every draw (the same at each θ, so neighbouring values differ by θ alone).
    pub seed: u64,
}

impl Default for InterParams {
    fn default() -> Self {
        Self {
            points: 21,
            samples: 1000,
            seed: 0,
        }
    }
}

/// The most θ values [`inter_curve`] evaluates.
pub const MAX_INTER_POINTS: usize = 10_000;

/// One θ of an Inter curve and its estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct InterPoint {
    /// The θ.
    pub theta: Vec<f64>,
    /// Inter(o_i, θ, o_j, Z) at it, with its standard error.
    pub estimate: intersect::Estimate,
}

/// The skill intersection Inter(o_i, θ, o_j, Z) of Definition 3 (Eq. 1) over a grid of θ,
/// estimated by Monte Carlo ([`intersect::Intersection`]) on what the model keeps of the data:
/// Z is the data's episode start states ([`density::images::Images::start_distribution`]),
/// the image of `from`'s skill is the k-nearest image of its tries
/// ([`density::images::Images::skill_image`], 10 neighbours), o_i's precondition weighs each
/// start state (the operator `from`'s, read through the symbols,
/// [`density::images::SymbolicPrecondition`]) and o_j's is the operator `next`'s. So it shows
/// where in Θ the paper's Inter says `next` can run after `from`, which the θ search of `learn`
/// estimates from the partitions' own tries instead (`docs/intersect.md`).
///
/// # Errors
/// [`Error::Model`] for an operator the model does not have, a model without its images, bad
/// [`InterParams`], or an estimate `intersect` refuses (its message kept), for instance when
/// `from` can run in none of the data's start states.
pub fn inter_curve(
    learned: &Learned,
    from: &str,
    next: &str,
    params: &InterParams,
) -> Result<Vec<InterPoint>, Error> {
    let operator = |name: &str| {
        learned
            .model
            .operators
            .iter()
            .find(|o| o.name == name)
            .ok_or_else(|| {
                Error::Model(format!(
                    "no operator `{}` in the model (`parasym inspect` lists them)",
                    pamdp_core::io::clip(name)
                ))
            })
    };
    let (o_i, o_j) = (operator(from)?, operator(next)?);
    let images = learned.images.as_ref().ok_or_else(|| {
        Error::Model("the model file keeps no images (written before they were kept)".into())
    })?;
    let skill = learned.skills.get(o_i.skill.index()).ok_or_else(|| {
        Error::Model(format!(
            "operator `{from}` names skill {} of none",
            o_i.skill
        ))
    })?;
    let grid = theta_grid(skill.parameters.bounds(), params)?;
    let image = images.skill_image(o_i.skill, 10);
    let start = images.start_distribution();
    let (Some(image), Some(start)) = (image, start) else {
        return Err(Error::Model(format!(
            "the images keep no tries of `{}` or no start states",
            skill.name
        )));
    };
    let pre = |o: &pamdp_core::Operator| {
        SymbolicPrecondition::new(&o.precondition, &learned.factors, &learned.groundings)
    };
    let (source, target) = (pre(o_i), pre(o_j));
    let inter =
        intersect::Intersection::new(&image, &target, &start).with_source_precondition(&source);
    grid.into_iter()
        .map(|theta| {
            let estimate = inter
                .estimate(&theta, params.samples, params.seed)
                .map_err(|e| Error::Model(format!("Inter({from}, θ = {theta:?}, {next}): {e}")))?;
            Ok(InterPoint { theta, estimate })
        })
        .collect()
}

/// `params.points` cell centres per dimension of `bounds` ([`pamdp_core::Grid`]), at most
/// [`MAX_INTER_POINTS`] in all.
fn theta_grid(
    bounds: &pamdp_core::ThetaRange,
    params: &InterParams,
) -> Result<Vec<Vec<f64>>, Error> {
    let d = bounds.dim();
    let total = u32::try_from(d)
        .ok()
        .and_then(|d| params.points.checked_pow(d))
        .filter(|&n| params.points > 0 && n <= MAX_INTER_POINTS);
    if total.is_none() {
        return Err(Error::Model(format!(
            "Inter points = {} per θ dimension ({d} of them): at least 1 and at most {MAX_INTER_POINTS} in all",
            params.points
        )));
    }
    Ok(bounds.grid_of(params.points)?.points().collect())
}

/// An Inter curve as a table: one line per θ with the estimate and its standard error.
pub fn write_inter(from: &str, next: &str, curve: &[InterPoint]) -> String {
    let mut out = format!("Inter({from}, θ, {next}) on the data's start states\n");
    let _ = writeln!(out, "theta\tinter\tstd_error\teffective_samples");
    for p in curve {
        let theta: Vec<String> = p.theta.iter().map(|t| format!("{t:.4}")).collect();
        let _ = writeln!(
            out,
            "{}\t{:.4}\t{:.4}\t{:.1}",
            theta.join(","),
            p.estimate.value,
            p.estimate.std_error,
            p.estimate.effective_samples
        );
    }
    out
}
