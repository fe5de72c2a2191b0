//! Cells of the state space where a skill's initiation set changes, and partition outcomes
//! split along them.
//!
//! A distributional symbol (§II-B) is a set of next states; the paper's operators test a next
//! skill's precondition against those sets, Pre(o_j, s) for s ∼ Effect(o_i) (the skill
//! intersection of Definition 3). When a skill's effect is a continuous spread (a push that
//! leaves the block anywhere on the table, a drawer pulled part way), one outcome's next states
//! lie partly where the next skill can run and partly where it cannot, and a symbol made of
//! them cannot say which. The cure is to cut the spread where the next skill's initiation set
//! ends: on each variable, at the bounds of the states where the skill ran, when runs beyond a
//! bound failed though every other variable lay within the bounds
//! ([`initiation_thresholds`]). The thresholds of every skill make [`Cells`], and
//! [`refine_outcomes`] splits a partition's outcome whose next states fall into several cells
//! into one outcome per cell. A grounding set made of a refined outcome then lies in one cell,
//! and sets in different cells of a factor are never one symbol.
//!
//! The rule reads only the data: the states where each skill ran (`executed`) and where it did
//! not. A bound is the least or greatest value of the runs' start states, widened by
//! [`CellParams::noise_sigmas`] times the variable's measurement noise (so a reading error
//! does not move a state across it). A variable on which the runs span everything the
//! failures reach gives no bound: a skill whose initiation set does not depend on it never
//! cuts it.

use ndarray::ArrayView1;
use pamdp_core::{Partition, PartitionOutcome, Probability, SkillData};

use crate::{PartitionError, Result};

/// Settings of [`initiation_thresholds`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellParams {
    /// A bound on a variable is kept when at least this many tries of the skill failed
    /// beyond it with every other variable inside the runs' bounds (default 5).
    pub min_misses: usize,
    /// The bounds are widened by this many σ of the variable's measurement noise
    /// ([`SkillData::noise`]), default 3.
    pub noise_sigmas: f64,
}

impl Default for CellParams {
    fn default() -> Self {
        Self {
            min_misses: 5,
            noise_sigmas: 3.0,
        }
    }
}

impl CellParams {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`PartitionError::InvalidParameter`] for `min_misses` = 0 or a negative or non-finite
    /// `noise_sigmas`.
    pub fn check(&self) -> Result<CellRule> {
        if self.min_misses == 0 {
            return Err(invalid("min_misses", "0", "must be at least 1"));
        }
        if !(self.noise_sigmas.is_finite() && self.noise_sigmas >= 0.0) {
            return Err(invalid(
                "noise_sigmas",
                &self.noise_sigmas.to_string(),
                "must be finite and at least 0",
            ));
        }
        Ok(CellRule { params: *self })
    }
}

/// The initiation-cell rule with checked settings ([`CellParams::check`]): what
/// [`Cells::of_skills`] and [`RunRegion::of_skill`] read, so they need not check it again.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellRule {
    params: CellParams,
}

impl CellRule {
    /// The settings.
    pub fn params(&self) -> &CellParams {
        &self.params
    }
}

fn invalid(name: &str, value: &str, reason: &str) -> PartitionError {
    PartitionError::InvalidParameter {
        name: name.into(),
        value: value.into(),
        reason: reason.into(),
    }
}

/// Per state variable, sorted thresholds: a value's cell on the variable is the number of
/// thresholds at or below it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cells {
    thresholds: Vec<Vec<f64>>,
}

impl Cells {
    /// No cut on any of `dim` variables.
    pub fn none(dim: usize) -> Self {
        Self {
            thresholds: vec![Vec::new(); dim],
        }
    }

    /// The cells of several skills' initiation sets: the union of each skill's
    /// [`initiation_thresholds`], with a threshold within the widening of one already kept
    /// (`noise_sigmas`·σ, or 10⁻⁹ of its magnitude without noise) left out, so two skills that
    /// start on one spot make one cut, not a sliver.
    ///
    /// # Errors
    /// Skills whose state dimensions differ from `dim`.
    pub fn of_skills<'a>(
        dim: usize,
        skills: impl IntoIterator<Item = &'a SkillData>,
        rule: &CellRule,
    ) -> Result<Self> {
        let params = rule.params;
        let mut all: Vec<Vec<f64>> = vec![Vec::new(); dim];
        let mut noise = vec![0.0; dim];
        for data in skills {
            if data.before.ncols() != dim {
                return Err(PartitionError::DimensionMismatch {
                    what: format!(
                        "skill {}'s state variables, for the initiation cells",
                        data.skill.0
                    ),
                    expected: dim,
                    got: data.before.ncols(),
                });
            }
            for (v, t) in initiation_thresholds(data, rule).into_iter().enumerate() {
                all[v].extend(t);
                noise[v] = f64::max(noise[v], data.noise.get(v).copied().unwrap_or(0.0));
            }
        }
        let thresholds = all
            .into_iter()
            .zip(noise)
            .map(|(mut t, sigma)| {
                t.sort_by(f64::total_cmp);
                let mut kept: Vec<f64> = Vec::new();
                for x in t {
                    if kept
                        .last()
                        .is_none_or(|&k| x - k > widening(params.noise_sigmas, sigma, k))
                    {
                        kept.push(x);
                    }
                }
                kept
            })
            .collect();
        Ok(Self { thresholds })
    }

    /// Cells from thresholds given per variable (sorted here).
    pub fn from_thresholds(mut thresholds: Vec<Vec<f64>>) -> Self {
        for t in &mut thresholds {
            t.sort_by(f64::total_cmp);
            t.dedup();
        }
        Self { thresholds }
    }

    /// Whether no variable is cut.
    pub fn is_empty(&self) -> bool {
        self.thresholds.iter().all(Vec::is_empty)
    }

    /// The thresholds of variable `v` (empty for a variable out of range).
    pub fn thresholds(&self, v: usize) -> &[f64] {
        self.thresholds.get(v).map_or(&[], Vec::as_slice)
    }

    /// The cell of value `x` on variable `v`: how many of its thresholds are at or below `x`.
    pub fn cell(&self, v: usize, x: f64) -> usize {
        self.thresholds(v).partition_point(|&t| t <= x)
    }

    /// The cells of `state` on `variables`, in their order.
    pub fn key(&self, variables: &[usize], state: ArrayView1<'_, f64>) -> Vec<usize> {
        variables.iter().map(|&v| self.cell(v, state[v])).collect()
    }

    /// Those of `variables` that have a threshold.
    pub fn cut_variables(&self, variables: &[usize]) -> Vec<usize> {
        variables
            .iter()
            .copied()
            .filter(|&v| !self.thresholds(v).is_empty())
            .collect()
    }
}

/// How far a bound is widened: `sigmas`·σ, and at least 10⁻⁹ of the bound's magnitude (at
/// least 10⁻⁹), so that a bound on noiseless data still has its runs' values on its inner side.
fn widening(sigmas: f64, sigma: f64, at: f64) -> f64 {
    (sigmas * sigma).max(1e-9 * at.abs().max(1.0))
}

/// Where a skill's initiation set ends, per state variable, as thresholds of [`Cells`]: the
/// bounds of [`RunRegion::of_skill`], a lower bound as the least value inside, an upper one as
/// the least value beyond.
pub fn initiation_thresholds(data: &SkillData, rule: &CellRule) -> Vec<Vec<f64>> {
    RunRegion::of_skill(data, rule)
        .bounds
        .into_iter()
        .map(|(lo, hi)| lo.into_iter().chain(hi).collect())
        .collect()
}

/// The box of states where a skill was seen to run, on the variables its failures say it
/// depends on: per state variable, a lower bound (a value at or above it lies inside) and an
/// upper bound (a value at or above it lies beyond), each `None` where nothing bounds it.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRegion {
    /// Per state variable, (lower, upper).
    pub bounds: Vec<(Option<f64>, Option<f64>)>,
}

impl RunRegion {
    /// The region of the skill whose tries are `data`: for variable v, the least value of v
    /// over the start states where the skill ran, minus the widening, and the greatest plus
    /// the widening (`noise_sigmas`·σ, at least 10⁻⁹ of the bound's magnitude), each kept only
    /// when at least `min_misses` tries that failed lie beyond it on v and within the runs'
    /// widened bounds on every other variable: the failures that v alone explains. A disk of
    /// reach gives the bounds of its enclosing box on both of its variables; a skill that runs
    /// anywhere gives none.
    pub fn of_skill(data: &SkillData, rule: &CellRule) -> Self {
        let params = rule.params;
        let dim = data.before.ncols();
        let mut out = vec![(None, None); dim];
        let runs: Vec<usize> = (0..data.len()).filter(|&i| data.executed[i]).collect();
        let fails: Vec<usize> = (0..data.len()).filter(|&i| !data.executed[i]).collect();
        if runs.len() < params.min_misses || fails.len() < params.min_misses {
            return Self { bounds: out };
        }
        let bounds: Vec<(f64, f64)> = (0..dim)
            .map(|v| {
                let (lo, hi) = value_range(runs.iter().map(|&i| data.before[[i, v]]));
                let sigma = data.noise.get(v).copied().unwrap_or(0.0);
                (
                    lo - widening(params.noise_sigmas, sigma, lo),
                    hi + widening(params.noise_sigmas, sigma, hi),
                )
            })
            .collect();
        // Per variable, the failures beyond each bound that no other variable explains.
        let mut below = vec![0usize; dim];
        let mut above = vec![0usize; dim];
        for &i in &fails {
            let mut outside = None;
            let mut count = 0;
            for (v, &(lo, hi)) in bounds.iter().enumerate() {
                let x = data.before[[i, v]];
                if x < lo || x >= hi {
                    count += 1;
                    outside = Some((v, x < lo));
                }
            }
            if let (1, Some((v, low))) = (count, outside) {
                if low {
                    below[v] += 1;
                } else {
                    above[v] += 1;
                }
            }
        }
        for v in 0..dim {
            if below[v] >= params.min_misses {
                out[v].0 = Some(bounds[v].0);
            }
            if above[v] >= params.min_misses {
                out[v].1 = Some(bounds[v].1);
            }
        }
        Self { bounds: out }
    }

    /// Whether no variable is bounded (the skill runs anywhere the data went).
    pub fn is_unbounded(&self) -> bool {
        self.bounds.iter().all(|b| b.0.is_none() && b.1.is_none())
    }

    /// Whether `state` lies inside every bound.
    pub fn contains(&self, state: &[f64]) -> bool {
        self.bounds
            .iter()
            .zip(state)
            .all(|(&(lo, hi), &x)| lo.is_none_or(|l| x >= l) && hi.is_none_or(|h| x < h))
    }
}

/// `part` with each outcome whose next states fall into more than one cell of `cells` (on the
/// variables the outcome changes) split into one outcome per cell, when at least two of those
/// cells hold `min_samples` of its samples; the new outcomes keep the effect mask, take the
/// place of the old one in order of their first sample, and each has its share of the
/// partition's samples. An outcome with fewer than two such cells is kept whole: its next
/// states lie, but for a few strays, on one side of every cut. Only the variables on which
/// the outcome's next states spread wider than `min_spread` are read: a bound inside a spread
/// the clustering calls one situation (a player who stops a few thousandths left or right of
/// a ladder's runs) cuts nothing. `data` is the skill's data the partition's samples index.
pub fn refine_outcomes(
    data: &SkillData,
    part: &Partition,
    cells: &Cells,
    min_samples: usize,
    min_spread: f64,
) -> Partition {
    let total = part.samples.len().max(1) as f64;
    let mut outcomes = Vec::with_capacity(part.outcomes.len());
    for o in &part.outcomes {
        let vars: Vec<usize> = cells
            .cut_variables(&o.mask)
            .into_iter()
            .filter(|&v| spread(o.samples.iter().map(|&s| data.after[[s, v]])) > min_spread)
            .collect();
        if vars.is_empty() {
            outcomes.push(o.clone());
            continue;
        }
        let mut groups: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
        for &s in &o.samples {
            let key = cells.key(&vars, data.after.row(s));
            match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, members)) => members.push(s),
                None => groups.push((key, vec![s])),
            }
        }
        let large = groups
            .iter()
            .filter(|(_, m)| m.len() >= min_samples.max(1))
            .count();
        if large < 2 {
            outcomes.push(o.clone());
            continue;
        }
        outcomes.extend(groups.into_iter().map(|(_, samples)| PartitionOutcome {
            probability: Probability::clamped(samples.len() as f64 / total),
            mask: o.mask.clone(),
            samples,
        }));
    }
    Partition {
        outcomes,
        ..part.clone()
    }
}

/// The least and greatest of `values`: (∞, −∞) for none.
pub fn value_range(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
            (l.min(x), h.max(x))
        })
}

/// The width of the range of `values` (0 for none).
pub fn spread(values: impl IntoIterator<Item = f64>) -> f64 {
    let (lo, hi) = value_range(values);
    if hi >= lo { hi - lo } else { 0.0 }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use ndarray::{Array1, Array2};
    use pamdp_core::{SkillId, ThetaRange};

    /// One skill's tries (no θ) from `before` to `after`.
    fn skill_data(
        before: Array2<f64>,
        after: Array2<f64>,
        executed: Vec<bool>,
        noise: Vec<f64>,
    ) -> SkillData {
        let n = before.nrows();
        SkillData {
            skill: SkillId(0),
            rows: (0..n).collect(),
            episode: vec![0; n],
            theta: Array2::zeros((n, 0)),
            before,
            after,
            reward: Array1::zeros(n),
            executed,
            noise,
        }
    }

    /// A skill over (x, y) that runs inside the disk of radius 0.08 around (0.22, 0.12),
    /// tried on a grid over the table.
    fn reach() -> SkillData {
        let mut before = Vec::new();
        let mut executed = Vec::new();
        for i in 0..60 {
            for j in 0..50 {
                let (x, y) = (-0.25 + 0.65 * i as f64 / 59.0, -0.2 + 0.5 * j as f64 / 49.0);
                before.extend([x, y, 0.5]);
                executed.push((x - 0.22).hypot(y - 0.12) <= 0.08);
            }
        }
        let n = executed.len();
        let before = Array2::from_shape_vec((n, 3), before).unwrap();
        skill_data(before.clone(), before, executed, vec![0.001, 0.001, 0.0])
    }

    #[test]
    fn a_disk_of_reach_cuts_both_of_its_variables_at_its_box_and_nothing_else() {
        let data = reach();
        let t = initiation_thresholds(&data, &CellParams::default().check().unwrap());
        assert_eq!(t[0].len(), 2);
        assert_eq!(t[1].len(), 2);
        // The box of the grid points inside the disk, widened by 3 mm.
        assert!((t[0][0] - 0.14).abs() < 0.012 + 0.003, "{:?}", t[0]);
        assert!((t[0][1] - 0.30).abs() < 0.012 + 0.003, "{:?}", t[0]);
        assert!((t[1][0] - 0.04).abs() < 0.011 + 0.003, "{:?}", t[1]);
        assert!((t[1][1] - 0.20).abs() < 0.011 + 0.003, "{:?}", t[1]);
        // A variable the skill does not depend on (constant here) is not cut.
        assert!(t[2].is_empty());
        let region = RunRegion::of_skill(&data, &CellParams::default().check().unwrap());
        assert!(region.contains(&[0.22, 0.12, 0.5]));
        assert!(
            region.contains(&[0.16, 0.06, 9.0]),
            "a corner of the box, any third value"
        );
        assert!(!region.contains(&[0.10, 0.12, 0.5]));
        assert!(!region.contains(&[0.22, 0.25, 0.5]));
        let cells = Cells::of_skills(3, [&data], &CellParams::default().check().unwrap()).unwrap();
        assert_eq!(cells.cell(0, 0.0), 0);
        assert_eq!(cells.cell(0, 0.22), 1);
        assert_eq!(cells.cell(0, 0.35), 2);
        assert_eq!(
            cells.key(&[0, 1, 2], ndarray::aview1(&[0.22, 0.12, 0.5])),
            vec![1, 1, 0]
        );
    }

    #[test]
    fn a_skill_that_runs_everywhere_or_never_fails_gives_no_cut() {
        let mut data = reach();
        data.executed.iter_mut().for_each(|e| *e = true);
        let t = initiation_thresholds(&data, &CellParams::default().check().unwrap());
        assert!(t.iter().all(Vec::is_empty));
        // Failing at random, wherever it is tried: the runs span the table.
        let mut data = reach();
        for (i, e) in data.executed.iter_mut().enumerate() {
            *e = i % 3 != 0;
        }
        let t = initiation_thresholds(&data, &CellParams::default().check().unwrap());
        assert!(t.iter().all(Vec::is_empty), "{t:?}");
    }

    #[test]
    fn a_spot_on_noiseless_data_keeps_its_runs_inside() {
        // Runs only at x = 1 exactly; tries elsewhere fail.
        let xs: Vec<f64> = (0..40)
            .map(|i| if i % 2 == 0 { 1.0 } else { i as f64 * 0.1 })
            .collect();
        let n = xs.len();
        let before = Array2::from_shape_vec((n, 1), xs.clone()).unwrap();
        let executed = xs.iter().map(|&x| x == 1.0).collect();
        let data = skill_data(before.clone(), before, executed, Vec::new());
        let cells = Cells::of_skills(1, [&data], &CellParams::default().check().unwrap()).unwrap();
        assert_eq!(cells.thresholds(0).len(), 2);
        assert_eq!(cells.cell(0, 1.0), 1);
        assert_eq!(cells.cell(0, 0.999_999), 0);
        assert_eq!(cells.cell(0, 1.000_001), 2);
    }

    #[test]
    fn an_outcome_across_a_cut_becomes_one_outcome_per_cell() {
        let n = 30;
        let after = Array2::from_shape_fn((n, 2), |(i, c)| if c == 0 { i as f64 } else { 7.0 });
        let data = skill_data(Array2::zeros((n, 2)), after, vec![true; n], Vec::new());
        let part = Partition {
            skill: SkillId(0),
            theta_range: ThetaRange::interval(0.0, 1.0).unwrap(),
            samples: (0..n).collect(),
            outcomes: vec![
                PartitionOutcome {
                    samples: (0..25).collect(),
                    mask: vec![0],
                    probability: Probability::clamped(25.0 / 30.0),
                },
                PartitionOutcome {
                    samples: (25..30).collect(),
                    mask: vec![1],
                    probability: Probability::clamped(5.0 / 30.0),
                },
            ],
        };
        let cells = Cells::from_thresholds(vec![vec![10.0, 22.5], vec![0.0]]);
        let refined = refine_outcomes(&data, &part, &cells, 3, 1.0);
        let got: Vec<(Vec<usize>, Vec<usize>, f64)> = refined
            .outcomes
            .iter()
            .map(|o| (o.samples.clone(), o.mask.clone(), o.probability.get()))
            .collect();
        assert_eq!(
            got,
            vec![
                ((0..10).collect(), vec![0], 10.0 / 30.0),
                ((10..23).collect(), vec![0], 13.0 / 30.0),
                ((23..25).collect(), vec![0], 2.0 / 30.0),
                // Variable 1 is cut, but all its next states lie on one side.
                ((25..30).collect(), vec![1], 5.0 / 30.0),
            ]
        );
        // With 12 as the least cell size only one cell is large: the outcome stays whole.
        assert_eq!(refine_outcomes(&data, &part, &cells, 12, 1.0), part);
        // A spread no wider than 24 is one situation at that scale: nothing is split.
        assert_eq!(refine_outcomes(&data, &part, &cells, 3, 24.0), part);
    }

    #[test]
    fn bad_settings_are_refused_by_name() {
        let e = CellParams {
            min_misses: 0,
            ..Default::default()
        }
        .check()
        .unwrap_err();
        assert!(e.to_string().contains("min_misses"), "{e}");
        let e = CellParams {
            noise_sigmas: f64::NAN,
            ..Default::default()
        }
        .check()
        .unwrap_err();
        assert!(e.to_string().contains("noise_sigmas"), "{e}");
    }
}
