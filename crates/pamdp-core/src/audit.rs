//! Checks of a dataset's content before learning: what a file reader cannot see row by row.
//!
//! - [`audit`] finds rows that are read but are likely mistakes, and names them
//!   ([`DataWarning`]): a step of an episode given twice (the same row repeated, or two
//!   different rows), an episode whose next row does not start where the row before it ended
//!   (`s′` of step k is not `s` of step k + 1), and outlying readings. A reading is an outlier
//!   when it lies more than [`AuditParams::spreads`] robust spreads from the median of its
//!   variable (over `s` and `s′` of all rows), where the spread is 1.4826 × the median absolute
//!   deviation (MAD: the standard deviation of normal data), and fewer than
//!   [`AuditParams::neighbours`] readings of the variable (itself included) lie within that
//!   distance of it. A rare effect seen twice stays; one wild reading (a sensor's 10⁶
//!   among values near 5) does not. When more than half the readings share one value (the MAD
//!   is 0), the spread is that of the readings that differ from it. The rows holding outliers
//!   are [`Audit::outlier_rows`]; the caller leaves them out ([`without_rows`]).
//! - [`cannot_learn`] says in one sentence why a dataset cannot give a model at all, before
//!   any learning.
//!
//! Rows are named by their position in the dataset, from 1 (`row 5`: the fifth transition,
//! line 6 of a CSV file with its header and no blank lines).

use crate::{Dataset, DatasetBuilder};

/// The settings of [`audit`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AuditParams {
    /// A reading farther than this many robust spreads from its variable's median may be an
    /// outlier (default 20).
    pub spreads: f64,
    /// ... and is one when fewer than this many readings of the variable, itself included,
    /// lie within that many spreads of it (default 2: no other reading does). Two rows that
    /// land in the same far place are a rare effect seen twice (a goal reached twice in
    /// 20,000 random transitions), not a sensor's glitch, which does not repeat its value.
    pub neighbours: usize,
    /// At most this many instances of one kind of warning are named; the rest are counted
    /// (default 5).
    pub listed: usize,
}

impl Default for AuditParams {
    fn default() -> Self {
        Self {
            spreads: 20.0,
            neighbours: 2,
            listed: 5,
        }
    }
}

/// The largest magnitude of a value learning can use: squares of larger ones overflow.
pub const MAX_MAGNITUDE: f64 = 1e150;

/// A row or rows of a dataset that are read but are likely mistakes. Rows are 1-based.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum DataWarning {
    /// One step of one episode is given by two rows.
    RepeatedStep {
        /// The episode.
        episode: u64,
        /// The step.
        step: u32,
        /// The two rows (1-based).
        rows: (usize, usize),
        /// Whether the two rows are equal in every column.
        identical: bool,
        /// How many more such pairs there are.
        more: usize,
    },
    /// Step k + 1 of an episode does not start where step k ended.
    BrokenChain {
        /// The episode.
        episode: u64,
        /// The row of step k (1-based).
        row: usize,
        /// The row of step k + 1 (1-based).
        next: usize,
        /// The first variable on which they differ.
        variable: String,
        /// `s′` of the row.
        ended: f64,
        /// `s` of the next row.
        started: f64,
        /// How many more such pairs there are.
        more: usize,
    },
    /// An outlying reading; its row is left out of learning.
    Outlier {
        /// The row (1-based).
        row: usize,
        /// The column (`s.x` or `s'.x`).
        column: String,
        /// The reading.
        value: f64,
        /// The median of the variable's readings.
        median: f64,
        /// The robust spread (1.4826 × MAD).
        spread: f64,
    },
    /// More outliers than are listed.
    MoreOutliers {
        /// How many more readings.
        readings: usize,
        /// In how many more rows.
        rows: usize,
    },
}

fn more(n: usize) -> String {
    if n == 0 {
        String::new()
    } else {
        format!("; and {n} more such pair(s)")
    }
}

impl std::fmt::Display for DataWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::RepeatedStep {
                episode,
                step,
                rows: (a, b),
                identical,
                more: m,
            } => {
                let how = if *identical {
                    "the same row twice"
                } else {
                    "two different rows"
                };
                write!(
                    f,
                    "rows {a} and {b} are both episode {episode}, step {step} ({how}); both are \
                     used{}",
                    more(*m)
                )
            }
            Self::BrokenChain {
                episode,
                row,
                next,
                variable,
                ended,
                started,
                more: m,
            } => write!(
                f,
                "episode {episode}: row {next} does not start where row {row} before it ended \
                 (s'.{variable} = {ended} but s.{variable} = {started}); each row is used as \
                 given{}",
                more(*m)
            ),
            Self::Outlier {
                row,
                column,
                value,
                median,
                spread,
            } => write!(
                f,
                "row {row}, column {column}: {value} is an outlier ({:.3e} robust spreads from \
                 the median {median}, spread 1.4826 × MAD = {spread:.4}, and no other reading \
                 near it): the row is left out of learning",
                (value - median).abs() / spread
            ),
            Self::MoreOutliers { readings, rows } => write!(
                f,
                "{readings} more outlying reading(s) in {rows} more row(s) are left out of \
                 learning"
            ),
        }
    }
}

/// What [`audit`] found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Audit {
    /// Warnings, in the order: outliers, repeated steps, broken chains.
    pub warnings: Vec<DataWarning>,
    /// The rows (0-based, ascending) holding an outlier.
    pub outlier_rows: Vec<usize>,
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

fn rows_equal(data: &Dataset, i: usize, j: usize) -> bool {
    let row = |m: ndarray::ArrayView2<'_, f64>, k: usize| m.row(k).to_vec();
    data.skill_ids()[i] == data.skill_ids()[j]
        && data.executed()[i] == data.executed()[j]
        && data.rewards()[i].to_bits() == data.rewards()[j].to_bits()
        && row(data.theta(), i) == row(data.theta(), j)
        && row(data.before(), i) == row(data.before(), j)
        && row(data.after(), i) == row(data.after(), j)
}

/// Checks a dataset's episodes and readings (see the module docs).
pub fn audit(data: &Dataset, params: &AuditParams) -> Audit {
    let mut out = Audit::default();
    outliers(data, params, &mut out);
    episodes(data, params, &out.outlier_rows, &mut out.warnings);
    out
}

fn episodes(
    data: &Dataset,
    params: &AuditParams,
    outlier_rows: &[usize],
    warnings: &mut Vec<DataWarning>,
) {
    let mut order: Vec<usize> = (0..data.len()).collect();
    let (ep, st) = (data.episodes(), data.steps());
    order.sort_by_key(|&i| (ep[i], st[i], i));
    let names = data.state_space().names();
    let (before, after) = (data.before(), data.after());
    let mut repeated = Vec::new();
    let mut broken = Vec::new();
    for w in order.windows(2) {
        let (i, j) = (w[0], w[1]);
        if ep[i] != ep[j] {
            continue;
        }
        if st[i] == st[j] {
            repeated.push((i, j));
        } else if st[j] == st[i] + 1
            // An outlier breaks the chain it is in; it is named already.
            && outlier_rows.binary_search(&i).is_err()
            && outlier_rows.binary_search(&j).is_err()
            && let Some(v) = (0..names.len()).find(|&v| !close(after[[i, v]], before[[j, v]]))
        {
            broken.push((i, j, v));
        }
    }
    let listed = params.listed.max(1);
    for (k, &(i, j)) in repeated.iter().enumerate().take(listed) {
        warnings.push(DataWarning::RepeatedStep {
            episode: ep[i],
            step: st[i],
            rows: (i + 1, j + 1),
            identical: rows_equal(data, i, j),
            more: if k + 1 == listed.min(repeated.len()) {
                repeated.len() - k - 1
            } else {
                0
            },
        });
    }
    for (k, &(i, j, v)) in broken.iter().enumerate().take(listed) {
        warnings.push(DataWarning::BrokenChain {
            episode: ep[i],
            row: i + 1,
            next: j + 1,
            variable: crate::io::clip(&names[v]).into_owned(),
            ended: after[[i, v]],
            started: before[[j, v]],
            more: if k + 1 == listed.min(broken.len()) {
                broken.len() - k - 1
            } else {
                0
            },
        });
    }
}

fn median(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    }
}

/// The median of `values` and its robust spread (1.4826 × MAD, or that of the values that
/// differ from the median when the MAD is 0); `None` for a constant variable.
fn robust_spread(sorted: &[f64]) -> Option<(f64, f64)> {
    if sorted.is_empty() {
        return None;
    }
    let med = median(sorted);
    let mut dev: Vec<f64> = sorted.iter().map(|x| (x - med).abs()).collect();
    dev.sort_unstable_by(f64::total_cmp);
    let mad = median(&dev);
    let spread = if mad > 0.0 {
        1.4826 * mad
    } else {
        let moved: Vec<f64> = dev.into_iter().filter(|&d| d > 0.0).collect();
        if moved.is_empty() {
            return None;
        }
        1.4826 * median(&moved)
    };
    (spread.is_finite() && spread > 0.0).then_some((med, spread))
}

fn outliers(data: &Dataset, params: &AuditParams, out: &mut Audit) {
    let names = data.state_space().names();
    let n = data.len();
    let mut found: Vec<(usize, usize, bool)> = Vec::new(); // (row, variable, in s′)
    for (v, name) in names.iter().enumerate() {
        let _ = name;
        let column = |after: bool| {
            if after {
                data.after().column(v).to_owned()
            } else {
                data.before().column(v).to_owned()
            }
        };
        let (b, a) = (column(false), column(true));
        let mut sorted: Vec<f64> = b.iter().chain(a.iter()).copied().collect();
        sorted.sort_unstable_by(f64::total_cmp);
        let Some((med, spread)) = robust_spread(&sorted) else {
            continue;
        };
        let reach = params.spreads * spread;
        let near = |x: f64| {
            let lo = sorted.partition_point(|&y| y < x - reach);
            let hi = sorted.partition_point(|&y| y <= x + reach);
            hi - lo
        };
        for (in_after, col) in [(false, &b), (true, &a)] {
            for (row, &x) in col.iter().enumerate() {
                if (x - med).abs() > reach && near(x) < params.neighbours {
                    found.push((row, v, in_after));
                }
            }
        }
    }
    found.sort_unstable();
    let mut rows: Vec<usize> = found.iter().map(|f| f.0).collect();
    rows.dedup();
    let listed = params.listed.max(1);
    for &(row, v, in_after) in found.iter().take(listed) {
        let col = if in_after {
            data.after()
        } else {
            data.before()
        };
        let mut sorted: Vec<f64> = data
            .before()
            .column(v)
            .iter()
            .chain(data.after().column(v).iter())
            .copied()
            .collect();
        sorted.sort_unstable_by(f64::total_cmp);
        let (median, spread) = robust_spread(&sorted).unwrap_or((0.0, 1.0));
        out.warnings.push(DataWarning::Outlier {
            row: row + 1,
            column: format!(
                "{}{}",
                if in_after { "s'." } else { "s." },
                crate::io::clip(&names[v])
            ),
            value: col[[row, v]],
            median,
            spread,
        });
    }
    if found.len() > listed {
        let shown: std::collections::BTreeSet<usize> =
            found.iter().take(listed).map(|f| f.0).collect();
        out.warnings.push(DataWarning::MoreOutliers {
            readings: found.len() - listed,
            rows: rows.iter().filter(|r| !shown.contains(r)).count(),
        });
    }
    debug_assert!(rows.iter().all(|&r| r < n));
    out.outlier_rows = rows;
}

/// The dataset without the given rows (0-based).
pub fn without_rows(data: &Dataset, rows: &[usize]) -> Dataset {
    let drop: std::collections::HashSet<usize> = rows.iter().copied().collect();
    let mut b = DatasetBuilder::new(
        data.state_space().clone(),
        data.skills().to_vec(),
        data.len().saturating_sub(drop.len()),
    );
    for i in (0..data.len()).filter(|i| !drop.contains(i)) {
        b.push_unchecked(&data.transition(i));
    }
    b.finish()
}

/// Why `data` cannot give a model, in one sentence, or `None` when it may: it has no rows, no
/// state variables, no row where a skill ran (`executed`), fewer than 2 such rows, or a value
/// beyond ±[`MAX_MAGNITUDE`].
pub fn cannot_learn(data: &Dataset) -> Option<String> {
    if data.is_empty() {
        return Some("the dataset has no rows".into());
    }
    if data.state_space().dim() == 0 {
        return Some(
            "the manifest names no state variables, so there is nothing for symbols to describe"
                .into(),
        );
    }
    let ran = data.executed().iter().filter(|&&e| e).count();
    if ran == 0 {
        return Some(format!(
            "none of the {} row(s) has executed = 1: no skill ever ran, so there is no effect \
             to learn from",
            data.len()
        ));
    }
    if ran < 2 {
        return Some(format!(
            "only {ran} of the {} row(s) has executed = 1: learning needs skills that ran \
             several times",
            data.len()
        ));
    }
    let names = data.state_space().names();
    for (which, m) in [("s", data.before()), ("s'", data.after())] {
        if let Some(((row, v), x)) = m.indexed_iter().find(|(_, x)| x.abs() > MAX_MAGNITUDE) {
            return Some(format!(
                "row {}, column {which}.{}: {x:e} is beyond ±{MAX_MAGNITUDE:e}, where squared \
                 distances overflow",
                row + 1,
                crate::io::clip(&names[v])
            ));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::{ParameterSpace, Skill, SkillId, StateSpace, Transition};

    fn data(rows: &[(u64, u32, f64, f64)]) -> Dataset {
        let space = StateSpace::new(["x"]).unwrap();
        let skills = vec![Skill::new("a", ParameterSpace::none()).unwrap()];
        let t: Vec<Transition> = rows
            .iter()
            .map(|&(episode, step, s, sp)| Transition {
                episode,
                step,
                skill: SkillId(0),
                theta: vec![],
                before: vec![s],
                after: vec![sp],
                reward: -1.0,
                executed: true,
            })
            .collect();
        Dataset::from_transitions(space, skills, &t).unwrap()
    }

    #[test]
    fn repeated_steps_and_broken_chains_are_named() {
        let d = data(&[
            (0, 0, 1.0, 2.0),
            (0, 1, 2.0, 3.0),
            (0, 1, 2.0, 3.0),
            (1, 0, 5.0, 6.0),
            (1, 0, 5.5, 6.0),
            (2, 0, 1.0, 2.0),
            (2, 1, 2.5, 3.0),
        ]);
        let a = audit(&d, &AuditParams::default());
        let text: Vec<String> = a.warnings.iter().map(ToString::to_string).collect();
        assert_eq!(
            text,
            [
                "rows 2 and 3 are both episode 0, step 1 (the same row twice); both are used",
                "rows 4 and 5 are both episode 1, step 0 (two different rows); both are used",
                "episode 2: row 7 does not start where row 6 before it ended (s'.x = 2 but \
                 s.x = 2.5); each row is used as given",
            ]
        );
        assert!(a.outlier_rows.is_empty());
    }

    #[test]
    fn a_wild_reading_is_an_outlier_and_a_rare_effect_is_not() {
        let mut rows: Vec<(u64, u32, f64, f64)> = (0..320)
            .map(|i| {
                (
                    i,
                    0,
                    5.0 + 0.001 * (i % 50) as f64,
                    6.0 + 0.001 * (i % 37) as f64,
                )
            })
            .collect();
        // A rare effect, four times, and another twice.
        for k in 0..4 {
            rows[10 + k].3 = 40.0 + 0.01 * k as f64;
        }
        rows[200].3 = -30.0;
        rows[250].3 = -30.02;
        rows[100].3 = 1e6;
        let a = audit(&data(&rows), &AuditParams::default());
        assert_eq!(a.outlier_rows, vec![100]);
        assert_eq!(a.warnings.len(), 1);
        let w = a.warnings[0].to_string();
        assert!(
            w.starts_with("row 101, column s'.x: 1000000 is an outlier (")
                && w.ends_with("the row is left out of learning"),
            "{w}"
        );
        assert_eq!(without_rows(&data(&rows), &a.outlier_rows).len(), 319);
    }

    #[test]
    fn datasets_that_cannot_give_a_model_say_why() {
        let mut d = data(&[(0, 0, 1.0, 2.0)]);
        assert_eq!(
            cannot_learn(&d).unwrap(),
            "only 1 of the 1 row(s) has executed = 1: learning needs skills that ran several \
             times"
        );
        d = data(&[(0, 0, 1.0, 2.0), (0, 1, 2.0, 1e200)]);
        assert_eq!(
            cannot_learn(&d).unwrap(),
            "row 2, column s'.x: 1e200 is beyond ±1e150, where squared distances overflow"
        );
        assert_eq!(
            cannot_learn(&data(&[(0, 0, 1.0, 2.0), (1, 0, 1.0, 2.0)])),
            None
        );
    }
}
