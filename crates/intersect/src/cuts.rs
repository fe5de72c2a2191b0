//! The skill intersection on data (§III): where a partition's image lands decides which skill
//! can run next, so its θ range is cut where Inter(o_i, θ, o_j) changes.
//!
//! Definition 3 (Eq. 1): `Inter(o_i, θ, o_j, Z) = ∫ Image(Z, o_i, θ)(s′) P(s′ ∈ I_{o_j}) ds′`,
//! the probability that o_j can run after o_i(θ). A θ-range partitioner cuts Θ where the
//! *effect* changes; a push that moves a block to x ≈ θ has one effect ("the block moved") over
//! all of Θ, yet a grasp that needs the block in one place can run after only some of those θ.
//! Theorem 2 says one θ range per pair of skills suffices: the one that maximizes the
//! intersection.
//!
//! Here the image is the partition's own data: its next states s′_k, each with the θ_k that
//! produced it. For each next skill's precondition o_j that reads a variable o_i changes,
//! `Inter(θ)` is estimated at θ by the mean of `Pre(o_j, s′_k)` over the samples nearest θ
//! ([`knn_mean`]), and sampled on a grid with [`crate::theta_grid_search`], which also estimates its
//! Lipschitz constant K and Lemma 1's bound `√d·K·Δ/2`. The maximal range whose Inter stays
//! within that bound of the maximum (at least [`CutParams::min_tolerance`]) is where o_i sets
//! o_j up ([`pair_cuts`]). When Inter inside it exceeds Inter outside it by at least
//! [`CutParams::min_gain`], the range is a [`PairCut`]: its ends are where the partition is to
//! be split (the `partition` crate's `cut_pieces` does the surgery; `parasym` composes the
//! two). [`all_cuts`] runs the search over every partition of a model's skills
//! ([`partition_cuts`] for each). With two or more θ dimensions the range is a box around Definition 4's argmax on
//! Lemma 1's grid ([`pair_boxes`], through [`crate::high_box`]). A next skill's initiation set
//! is the union of its partitions' preconditions, read in the contexts it ran in
//! ([`Initiation`]).
//!
//! The same search on the indicator of one of o_i's own outcomes gives the *outcome cuts*
//! ([`outcome_cuts`]): where a rare outcome happens only inside a window of θ, too few samples
//! for a θ-range partitioner's split to be significant, the window becomes a piece of its own,
//! so that a plan needing that outcome has an operator whose range gives it. Every cut must
//! span [`CutParams::min_width_share`] of the θ the skill's data covers: a narrower window is
//! the chaos at an outcome's edge, which nothing could aim for. For two or more θ dimensions,
//! outcome cuts are boxes grown from the samples ([`outcome_boxes`]). [`Cuts`] switches either
//! kind off.
//!
//! Everything here reads only `pamdp-core` types: a [`SkillData`], a [`Partition`] of it and
//! [`PreconditionModel`]s.
//!
//! # Example
//!
//! Pushes leave a block at x = θ; a grasp runs when the block lies in [0.4, 0.6]. The cut is
//! the grasp's window:
//!
//! ```
//! use intersect::cuts::{CutParams, pair_cuts};
//! use ndarray::{Array1, Array2, ArrayView1};
//! use pamdp_core::{Partition, PartitionOutcome, PreconditionModel, Probability, SkillData, SkillId, ThetaRange};
//!
//! #[derive(Debug)]
//! struct Zone;
//! impl PreconditionModel for Zone {
//!     fn variables(&self) -> &[usize] { &[0] }
//!     fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
//!         if (0.4..=0.6).contains(&s[0]) { 0.95 } else { 0.05 }
//!     }
//! }
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let n = 400;
//! let theta = Array2::from_shape_fn((n, 1), |(i, _)| (i as f64 + 0.5) / n as f64);
//! let data = SkillData {
//!     skill: SkillId(0),
//!     rows: (0..n).collect(),
//!     episode: vec![0; n],
//!     after: theta.clone(),
//!     theta,
//!     before: Array2::from_elem((n, 1), -1.0),
//!     reward: Array1::zeros(n),
//!     executed: vec![true; n],
//!     noise: Vec::new(),
//! };
//! let push = Partition {
//!     skill: SkillId(0),
//!     theta_range: ThetaRange::interval(0.0, 1.0)?,
//!     samples: (0..n).collect(),
//!     outcomes: vec![PartitionOutcome { samples: (0..n).collect(), mask: vec![0], probability: Probability::ONE }],
//! };
//! let cuts = pair_cuts(&data, &push, &[0], &[&Zone], &CutParams::default(), 5)?;
//! let (a, b) = cuts[0].range;
//! assert!((a - 0.4).abs() < 0.04 && (b - 0.6).abs() < 0.04);
//! assert!(cuts[0].inside > 0.9 && cuts[0].outside < 0.1);
//! # Ok(()) }
//! ```

use ndarray::Axis;
use pamdp_core::{Partition, PreconditionModel, SkillData, ThetaRange};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::region::BoxMeans;
use crate::{Error, Result};

/// Which θ cuts refine the partitions: [`CutParams::enabled`] (pair cuts) and
/// [`CutParams::outcomes`] (outcome cuts) by one name, as `parasym learn --cuts` and
/// Python's `learn(cuts=…)` give them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Cuts {
    /// Intersection and outcome cuts (the default).
    #[default]
    Both,
    /// Intersection cuts only ([`pair_cuts`]).
    Pairs,
    /// Outcome cuts only ([`outcome_cuts`]).
    Outcomes,
    /// No cut.
    None,
}

impl Cuts {
    /// Every choice, in the order of their names in messages.
    pub const ALL: [Self; 4] = [Self::Both, Self::Pairs, Self::Outcomes, Self::None];

    /// The name: `both`, `pairs`, `outcomes` or `none`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Both => "both",
            Self::Pairs => "pairs",
            Self::Outcomes => "outcomes",
            Self::None => "none",
        }
    }

    /// `params` with the cuts this choice makes switched on and the others off.
    pub fn apply(self, params: CutParams) -> CutParams {
        CutParams {
            enabled: matches!(self, Self::Both | Self::Pairs),
            outcomes: matches!(self, Self::Both | Self::Outcomes),
            ..params
        }
    }
}

impl std::fmt::Display for Cuts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Cuts {
    type Err = String;

    /// `both`, `pairs`, `outcomes` or `none`.
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| format!("unknown cuts `{s}` (both, pairs, outcomes or none)"))
    }
}

/// Settings of the intersection cuts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CutParams {
    /// Whether partitions are cut where another partition's precondition changes over their
    /// image ([`pair_cuts`]). Default `true`.
    pub enabled: bool,
    /// Whether partitions are cut where one of their own outcomes is likely
    /// ([`outcome_cuts`]). Default `true`.
    #[serde(default = "yes")]
    pub outcomes: bool,
    /// Grid points over a partition's θ range (Δ = width / points). Default 100.
    pub grid_points: usize,
    /// Inter(θ) is the mean acceptance of this many samples nearest θ (at least; a fifth of
    /// the partition's samples at most). Default 10.
    pub neighbours: usize,
    /// The mean acceptance inside the range must exceed that outside by this much. Default
    /// 0.5: a cut adds symbols and operators, so it is made only where it changes the next
    /// skill's chance by at least a half (on the catapult, cuts worth 0.3 split landing places
    /// that no plan needs apart).
    pub min_gain: f64,
    /// The least tolerance below the maximum that the range keeps (the Lemma 1 bound is used
    /// when larger). Default 0.1.
    pub min_tolerance: f64,
    /// At most this many of a partition's samples are read (evenly spaced in θ). Default 500.
    pub max_samples: usize,
    /// A cut's range must span at least this share of the θ the skill's data covers. Default
    /// 0.02: a narrower window is as narrow as the chaos at an outcome's edge, where nothing
    /// could aim θ (at 100,000 catapult shots the intersection finds windows 0.005 rad wide,
    /// 0.3 % of Θ, at the edges of wall 1's topple, and each such cut keeps the landing places
    /// on its two sides apart: 19 → 30 symbols and 277 → 1,877 operators without this rule).
    #[serde(default = "min_width_share")]
    pub min_width_share: f64,
    /// Lemma 1's ε for the boxes of two or more θ dimensions ([`pair_boxes`]): their grid is
    /// fine enough that its maximum lies within ε of Inter's ([`crate::RegionParams::epsilon`]).
    /// Default 0.01.
    #[serde(default = "epsilon")]
    pub epsilon: f64,
}

fn epsilon() -> f64 {
    crate::RegionParams::default().epsilon
}

fn min_width_share() -> f64 {
    0.02
}

fn yes() -> bool {
    true
}

impl Default for CutParams {
    fn default() -> Self {
        Self {
            enabled: true,
            outcomes: true,
            grid_points: 100,
            neighbours: 10,
            min_gain: 0.5,
            min_tolerance: 0.1,
            max_samples: 500,
            min_width_share: min_width_share(),
            epsilon: epsilon(),
        }
    }
}

impl CutParams {
    /// Validates the settings, giving the cut stage built from them.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field (`intersection.grid_points`, …).
    pub fn check(&self) -> Result<CutSearch> {
        let bad = |name: &str, value: String, reason: &str| {
            Err(Error::invalid_parameter(
                format!("intersection.{name}"),
                value,
                reason,
            ))
        };
        if self.grid_points < 2 {
            return bad(
                "grid_points",
                self.grid_points.to_string(),
                "must be at least 2",
            );
        }
        if self.neighbours == 0 {
            return bad("neighbours", "0".into(), "must be at least 1");
        }
        if !(0.0..=1.0).contains(&self.min_gain) {
            return bad("min_gain", self.min_gain.to_string(), "must lie in [0, 1]");
        }
        if !(0.0..1.0).contains(&self.min_tolerance) {
            return bad(
                "min_tolerance",
                self.min_tolerance.to_string(),
                "must lie in [0, 1)",
            );
        }
        if self.max_samples < 2 {
            return bad(
                "max_samples",
                self.max_samples.to_string(),
                "must be at least 2",
            );
        }
        if !(self.epsilon > 0.0 && self.epsilon <= 1.0) {
            return bad("epsilon", self.epsilon.to_string(), "must lie in (0, 1]");
        }
        if !(0.0..1.0).contains(&self.min_width_share) {
            return bad(
                "min_width_share",
                self.min_width_share.to_string(),
                "must lie in [0, 1)",
            );
        }
        Ok(CutSearch { params: *self })
    }
}

/// The paper's cut stage with checked settings ([`CutParams::check`]): the cuts of
/// [`all_cuts`], as the pipeline's [`ThetaCutter`](pamdp_core::ThetaCutter).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutSearch {
    params: CutParams,
}

impl CutSearch {
    /// The settings.
    pub fn params(&self) -> &CutParams {
        &self.params
    }
}

impl pamdp_core::ThetaCutter for CutSearch {
    /// [`all_cuts`] with the settings; an error of the θ search is kept as the source of a
    /// [`pamdp_core::Error::Failed`].
    fn cuts(
        &self,
        parts: &[(&SkillData, &Partition)],
        preconditions: &[&dyn PreconditionModel],
        min_side: usize,
    ) -> pamdp_core::Result<Vec<Vec<PairCut>>> {
        all_cuts(parts, preconditions, &self.params, min_side).map_err(|e| {
            pamdp_core::Error::Failed {
                stage: "intersection".into(),
                context: "intersection search".into(),
                source: Box::new(e),
            }
        })
    }

    fn min_tolerance(&self) -> f64 {
        self.params.min_tolerance
    }

    fn min_gain(&self) -> f64 {
        self.params.min_gain
    }
}

pub use pamdp_core::PairCut;

/// Whether a try (a row of its skill's data) belongs to the judging half of a box search
/// ([`PairCut::held_out`]): the odd rows. The even rows are searched. A box is the best of many
/// candidates on the tries it was grown from (a box grown to hold only one outcome holds
/// nothing else by construction, and 6 tries that all succeeded inside a box chosen to hold
/// successes say little), so its success is estimated on tries the search never saw. The
/// split is by row, the same for every partition and stage, so that a row searched once is
/// never the judge of that search.
pub fn judges(row: usize) -> bool {
    row % 2 == 1
}

/// The tries a box is searched on and those it is judged by: the two halves of a partition's
/// tries ([`judges`]) when it has at least [`SPLIT_SIDES`] × `min_side` of them; otherwise all
/// of them for both (too few to find a box on one half and judge it on the other: a window
/// that 3 of 10 tries hit would be neither).
struct Split {
    search: Vec<usize>,
    judge: Vec<usize>,
    held_out: bool,
    /// The least count of tries on each side of the searching half (and inside the box among
    /// the judging half): ⌈`min_side` / 2⌉ when split, `min_side` otherwise.
    side: usize,
}

/// A partition holds at least this many times `min_side` tries for its boxes to be searched
/// on one half of them and judged on the other ([`PairCut::held_out`]).
pub const SPLIT_SIDES: usize = 4;

impl Split {
    fn of(rows: Vec<usize>, min_side: usize) -> Self {
        if rows.len() >= SPLIT_SIDES * min_side {
            let (search, judge) = rows.iter().partition(|&&r| !judges(r));
            Self {
                search,
                judge,
                held_out: true,
                side: min_side.div_ceil(2),
            }
        } else {
            Self::whole(rows, min_side)
        }
    }

    /// All of `rows` for both searching and judging.
    fn whole(rows: Vec<usize>, min_side: usize) -> Self {
        Self {
            search: rows.clone(),
            judge: rows,
            held_out: false,
            side: min_side,
        }
    }

    /// The tries of both halves together: `searched` + `judged` when split, else `searched`.
    fn total(&self, searched: usize, judged: usize) -> usize {
        if self.held_out {
            searched + judged
        } else {
            searched
        }
    }
}

/// The intersection cuts of one partition of a skill with one θ dimension: for each candidate
/// next partition whose precondition reads a variable in `changed`, the range of θ where it
/// can run after this one, when that range tells more than `min_gain` apart.
///
/// # Errors
/// An [`Error`] of the θ search (none for finite data).
pub fn pair_cuts(
    data: &SkillData,
    part: &Partition,
    changed: &[usize],
    next: &[&dyn PreconditionModel],
    params: &CutParams,
    min_side: usize,
) -> Result<Vec<PairCut>> {
    let Some(view) = CutView::new(data, part, params, min_side) else {
        return Ok(Vec::new());
    };
    let after = data.after.select(Axis(0), &view.rows);
    let mut cuts = Vec::new();
    for (j, pre) in next.iter().enumerate() {
        if !pre.variables().iter().any(|v| changed.contains(v)) {
            continue;
        }
        let accept: Vec<f64> = after.outer_iter().map(|s| pre.probability(s)).collect();
        if let Some(cut) = view.best_cut(&accept, part, params, min_side)? {
            cuts.push(PairCut { next: j, ..cut });
        }
    }
    Ok(cuts)
}

/// The intersection cuts of one partition of a skill with two or more θ dimensions: for each
/// other skill o_j whose initiation set ([`Initiation`]) reads a variable in `changed` (given
/// with the index a cut names it by), the box of θ around Definition 4's argmax where
/// Inter(o_i, θ, o_j) stays high, estimated with a θ-conditional kernel image on Lemma 1's
/// grid ([`crate::high_box`]) from the searching half of the partition's tries ([`judges`];
/// all of them when it has fewer than [`SPLIT_SIDES`] × `min_side`). It is kept when, over the
/// judging half, o_j's mean acceptance inside the box is at least ½ and exceeds that outside
/// by `min_gain`, the box holds `min_side` tries (a half of them judging ones) and spans
/// `min_width_share` of the θ the skill's data covers in every dimension. Judging tries that
/// refute the box drop it; too few of them inside it to tell (a window a handful of tries
/// hit) leave the search to all the tries, as for a small partition ([`PairCut::held_out`]). Each becomes a piece beside the partition (the `partition` crate's
/// `cut_pieces`), so that a push whose landing spot decides whether a grasp can run gets an
/// operator whose θ box puts the block in reach.
///
/// # Errors
/// An [`Error`] of the box search (none for finite data).
pub fn pair_boxes(
    data: &SkillData,
    part: &Partition,
    changed: &[usize],
    next: &[(usize, &Initiation<'_>)],
    params: &CutParams,
    min_side: usize,
) -> Result<Vec<PairCut>> {
    let d = part.theta_range.dim();
    if d < 2 || data.theta.ncols() != d || part.samples.len() < 2 * min_side {
        return Ok(Vec::new());
    }
    let rows = evenly(&part.samples, params.max_samples);
    let split = Split::of(rows.clone(), min_side);
    let whole = split.held_out.then(|| Split::whole(rows, min_side));
    let span = theta_span(data);
    let mut cuts = Vec::new();
    for &(j, init) in next {
        if init.skill == part.skill || !init.reads(changed) {
            continue;
        }
        let accept = |rows: &[usize]| -> Vec<f64> {
            rows.iter()
                .map(|&r| init.accept(data.after.row(r), changed).clamp(0.0, 1.0))
                .collect()
        };
        let find = |split: &Split| pair_box(data, part, split, &accept, &span, params, min_side);
        if let Some(cut) = kept_or_whole(&split, whole.as_ref(), find)? {
            cuts.push(PairCut { next: j, ..cut });
        }
    }
    Ok(cuts)
}

/// The box of [`pair_boxes`] over `split`, with `accept` the next skill's acceptance of the
/// next states of rows; its cut names no next partition yet.
fn pair_box(
    data: &SkillData,
    part: &Partition,
    split: &Split,
    accept: &dyn Fn(&[usize]) -> Vec<f64>,
    span: &[f64],
    params: &CutParams,
    min_side: usize,
) -> Result<Verdict> {
    let (search, judge, side) = (&split.search, &split.judge, split.side);
    let d = part.theta_range.dim();
    let region = crate::RegionParams {
        neighbours: params.neighbours,
        min_tolerance: params.min_tolerance.max(f64::MIN_POSITIVE),
        epsilon: params.epsilon,
        ..crate::RegionParams::default()
    };
    let searched = accept(search);
    let yes = searched.iter().filter(|&&a| a >= 0.5).count();
    if yes < side || searched.len() - yes < side {
        return Ok(Verdict::Unjudged);
    }
    let theta = data.theta.select(Axis(0), search);
    let Some(found) = crate::high_box(theta.view(), &searched, &part.theta_range, &region)? else {
        return Ok(Verdict::Unjudged);
    };
    let b = &found.theta_box;
    let judged = judge_box(data, judge, b, &accept(judge));
    let wide = (0..d).all(|k| b.upper()[k] - b.lower()[k] >= params.min_width_share * span[k]);
    if !wide
        || split.total(found.tries_inside, judged.tries_inside) < min_side
        || judged.tries_inside < side
        || split.total(found.tries_outside, judged.tries_outside) < min_side
    {
        return Ok(Verdict::Unjudged);
    }
    if judged.inside < 0.5 || judged.inside - judged.outside < params.min_gain {
        return Ok(Verdict::Contradicted);
    }
    Ok(Verdict::Kept(PairCut {
        next: 0,
        range: (b.lower()[0], b.upper()[0]),
        inside: judged.inside,
        outside: judged.outside,
        m_tilde: found.m_tilde,
        bound: Some(found.bound),
        lipschitz: Some((found.lipschitz, found.delta)),
        outcome: None,
        theta_box: Some(found.theta_box),
        held_out: split.held_out,
    }))
}

/// At most `max` of `rows`, evenly spaced in their order (all of them when there are fewer).
fn evenly(rows: &[usize], max: usize) -> Vec<usize> {
    let m = rows.len();
    if m > max {
        (0..max).map(|k| rows[k * m / max]).collect()
    } else {
        rows.to_vec()
    }
}

/// A box judged by `rows` of `data` (tries it may not have been found on), with `values` one
/// per row: the means inside and outside it.
fn judge_box(data: &SkillData, rows: &[usize], theta_box: &ThetaRange, values: &[f64]) -> BoxMeans {
    BoxMeans::of(rows.iter().map(|&r| data.theta.row(r)), values, theta_box)
}

/// A box search's verdict on `split`, and when the judging half was too thin to tell, on all
/// the tries (`whole`, which is `None` when `split` was not split): the cut kept, if any.
fn kept_or_whole<E>(
    split: &Split,
    whole: Option<&Split>,
    find: impl Fn(&Split) -> std::result::Result<Verdict, E>,
) -> std::result::Result<Option<PairCut>, E> {
    let verdict = match (find(split)?, whole) {
        (Verdict::Unjudged, Some(w)) => find(w)?,
        (v, _) => v,
    };
    Ok(match verdict {
        Verdict::Kept(cut) => Some(cut),
        Verdict::Contradicted | Verdict::Unjudged => None,
    })
}

/// The θ the skill's data covers, per dimension (max − min).
fn theta_span(data: &SkillData) -> Vec<f64> {
    (0..data.theta.ncols())
        .map(|k| {
            let c = data.theta.column(k);
            let (a, b) = c
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
                    (a.min(t), b.max(t))
                });
            (b - a).max(0.0)
        })
        .collect()
}

/// A skill's initiation set I_o (Definition 3's P(s′ ∈ I_{o_j})) as the union of its
/// partitions' preconditions, read on the variables another skill changes in the contexts the
/// skill ran in: `accept(s′, changed)` is the mean, over a few of the skill's own start states
/// where it ran, of the largest precondition probability of its partitions at that start state
/// with the `changed` variables set to s′'s. A placing skill that needs the drawer open and the
/// block held then judges a drawer pull by where the drawer ends, whatever the block did
/// meanwhile in the data.
pub struct Initiation<'a> {
    /// The skill.
    pub skill: pamdp_core::SkillId,
    preconditions: Vec<&'a dyn PreconditionModel>,
    contexts: ndarray::Array2<f64>,
    variables: Vec<usize>,
}

impl std::fmt::Debug for Initiation<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Initiation")
            .field("skill", &self.skill)
            .field("partitions", &self.preconditions.len())
            .field("contexts", &self.contexts.nrows())
            .finish()
    }
}

/// How many of a skill's start states [`Initiation`] reads its preconditions in.
pub const INITIATION_CONTEXTS: usize = 8;

impl<'a> Initiation<'a> {
    /// The initiation set of the skill of `data` from its partitions' `preconditions`, in the
    /// contexts of (at most [`INITIATION_CONTEXTS`], evenly spaced) start states where it ran;
    /// `None` when it has no partition or never ran.
    pub fn new(data: &SkillData, preconditions: Vec<&'a dyn PreconditionModel>) -> Option<Self> {
        let ran: Vec<usize> = (0..data.len()).filter(|&i| data.executed[i]).collect();
        if ran.is_empty() || preconditions.is_empty() {
            return None;
        }
        let step = ran.len().div_ceil(INITIATION_CONTEXTS).max(1);
        let rows: Vec<usize> = ran.iter().step_by(step).copied().collect();
        let mut variables: Vec<usize> = preconditions
            .iter()
            .flat_map(|p| p.variables().iter().copied())
            .collect();
        variables.sort_unstable();
        variables.dedup();
        Some(Self {
            skill: data.skill,
            preconditions,
            contexts: data.before.select(Axis(0), &rows),
            variables,
        })
    }

    /// The variables its preconditions read.
    pub fn variables(&self) -> &[usize] {
        &self.variables
    }

    /// Whether it reads any of `vars`.
    pub fn reads(&self, vars: &[usize]) -> bool {
        self.variables.iter().any(|v| vars.contains(v))
    }

    /// The probability that the skill can run with the `changed` variables at `next`'s values,
    /// other things as where it ran (the struct's docs).
    pub fn accept(&self, next: ndarray::ArrayView1<'_, f64>, changed: &[usize]) -> f64 {
        let mut states = self.contexts.clone();
        for mut row in states.outer_iter_mut() {
            for &v in changed {
                if v < row.len() && v < next.len() {
                    row[v] = next[v];
                }
            }
        }
        let best: Vec<f64> = (0..states.nrows()).map(|_| 0.0).collect::<Vec<f64>>();
        let best = self.preconditions.iter().fold(best, |mut best, pre| {
            for (b, p) in best.iter_mut().zip(pre.probabilities(states.view())) {
                *b = b.max(p);
            }
            best
        });
        best.iter().sum::<f64>() / best.len().max(1) as f64
    }
}

/// The intersection cuts of every partition of a model's skills (§III, Definition 3, and
/// Theorem 2's one range per pair of skills), in parallel: partition `i` is `parts[i]` (its
/// skill's data and the partition) and its precondition `preconditions[i]`. The cuts of
/// partition `i` are those of [`partition_cuts`], against every partition's precondition
/// ([`pair_cuts`], a cut naming its next partition by its index) and every skill's initiation
/// set, the union of its partitions' preconditions ([`Initiation`]; [`pair_boxes`], a cut
/// naming the skill by the index of its first partition). A skill is its data's
/// [`SkillData::skill`]; its initiation set is read from the data of its first partition.
///
/// # Errors
/// An [`Error`] of the θ search (none for finite data).
pub fn all_cuts(
    parts: &[(&SkillData, &Partition)],
    preconditions: &[&dyn PreconditionModel],
    params: &CutParams,
    min_side: usize,
) -> Result<Vec<Vec<PairCut>>> {
    if !(params.enabled || params.outcomes) {
        return Ok(vec![Vec::new(); parts.len()]);
    }
    // Each skill's partitions, in order of the skill's first partition.
    let mut skills: Vec<(usize, Vec<&dyn PreconditionModel>)> = Vec::new();
    for (i, ((data, _), &pre)) in parts.iter().zip(preconditions).enumerate() {
        match skills
            .iter_mut()
            .find(|(first, _)| parts[*first].0.skill == data.skill)
        {
            Some((_, pres)) => pres.push(pre),
            None => skills.push((i, vec![pre])),
        }
    }
    let inits: Vec<(usize, Initiation<'_>)> = skills
        .into_iter()
        .filter_map(|(first, pres)| Some((first, Initiation::new(parts[first].0, pres)?)))
        .collect();
    let keyed: Vec<(usize, &Initiation<'_>)> = inits.iter().map(|(i, init)| (*i, init)).collect();
    (0..parts.len())
        .into_par_iter()
        .map(|i| {
            let (data, part) = parts[i];
            partition_cuts(data, part, i, preconditions, &keyed, params, min_side)
        })
        .collect()
}

/// The intersection cuts of partition `this` of a skill, whose outcomes change the variables
/// their masks name: with [`CutParams::enabled`], where another partition can run after it
/// ([`pair_cuts`] against `next`, every partition's precondition by index, and for two or more
/// θ dimensions [`pair_boxes`] against `initiations`, each skill's initiation set with the
/// index a cut names it by), a cut naming `this` itself dropped; then, with
/// [`CutParams::outcomes`], where one of its own outcomes is likely ([`outcome_cuts`],
/// [`outcome_boxes`]).
///
/// # Errors
/// An [`Error`] of the θ search (none for finite data).
pub fn partition_cuts(
    data: &SkillData,
    part: &Partition,
    this: usize,
    next: &[&dyn PreconditionModel],
    initiations: &[(usize, &Initiation<'_>)],
    params: &CutParams,
    min_side: usize,
) -> Result<Vec<PairCut>> {
    let mut changed: Vec<usize> = part
        .outcomes
        .iter()
        .flat_map(|o| o.mask.iter().copied())
        .collect();
    changed.sort_unstable();
    changed.dedup();
    let mut found = Vec::new();
    if params.enabled {
        found = pair_cuts(data, part, &changed, next, params, min_side)?;
        found.extend(pair_boxes(
            data,
            part,
            &changed,
            initiations,
            params,
            min_side,
        )?);
    }
    found.retain(|c| c.next != this);
    if params.outcomes {
        found.extend(outcome_cuts(data, part, this, params, min_side)?);
        found.extend(outcome_boxes(data, part, this, params, min_side));
    }
    Ok(found)
}

/// The outcome of each of the partition's samples (row index in its skill's data → outcome).
fn outcome_of(part: &Partition) -> std::collections::HashMap<usize, usize> {
    part.outcomes
        .iter()
        .enumerate()
        .flat_map(|(o, out)| out.samples.iter().map(move |&r| (r, o)))
        .collect()
}

/// The outcome cuts of one partition of a skill with one θ dimension: for each of its
/// outcomes, the range of θ where that outcome is likely (Inter(θ) with the outcome's
/// indicator in place of the next precondition's acceptance), when its share inside exceeds
/// its share outside by at least `min_gain`. `next` is `this`, the partition's own index.
///
/// The θ-range partitioner cuts θ only where a split is significant, which a few samples of
/// a rare outcome cannot be; then one partition holds an outcome that happens inside a window
/// of θ and another that happens outside it, and the θ search keeps the range of the likelier
/// one alone. A plan that needs the rare outcome (the goal is what comes next, and the goal is
/// not known when learning) would have no operator for it. Cut at the window, each piece
/// carries the range its outcome needs.
///
/// # Errors
/// An [`Error`] of the θ search (none for finite data).
pub fn outcome_cuts(
    data: &SkillData,
    part: &Partition,
    this: usize,
    params: &CutParams,
    min_side: usize,
) -> Result<Vec<PairCut>> {
    if part.outcomes.len() < 2 {
        return Ok(Vec::new());
    }
    let Some(view) = CutView::new(data, part, params, min_side) else {
        return Ok(Vec::new());
    };
    let outcome_of = outcome_of(part);
    let mut cuts = Vec::new();
    for o in 0..part.outcomes.len() {
        let is_o: Vec<f64> = view
            .rows
            .iter()
            .map(|r| f64::from(u8::from(outcome_of.get(r) == Some(&o))))
            .collect();
        if let Some(cut) = view.best_cut(&is_o, part, params, min_side)? {
            cuts.push(PairCut {
                next: this,
                outcome: Some(o),
                ..cut
            });
        }
    }
    Ok(cuts)
}

/// The outcome cuts of one partition of a skill with two or more θ dimensions: for each of
/// its outcomes, a box of θ where only that outcome happened among the searching half of the
/// partition's tries ([`judges`]; all of them when it has fewer than [`SPLIT_SIDES`] ×
/// `min_side`), kept when the judging half confirms it: the outcome's share
/// of the judging tries inside the box is at least ½ and exceeds its share outside by
/// `min_gain`. The box must hold `min_side` tries (a half of them judging ones) and span
/// `min_width_share` of the θ the skill's data covers in every dimension. Judging tries that
/// refute the box drop it; too few of them inside it to tell leave the search to all the
/// tries, as for a small partition ([`PairCut::held_out`]). `next` is `this`.
///
/// Without a grid in several dimensions the box is grown from the samples themselves. θ is
/// read in units of the partition's range per dimension. The seed is the outcome's sample
/// with the most of the outcome among its nearest samples (the `neighbours` rule of the
/// one-dimensional cuts; ties to the first); the outcome's other samples are then taken
/// nearest first, each one that the box can grow to hold without holding a sample of another
/// outcome. The box is the bounding box of what it took. A window that a rare outcome was seen
/// in a few times (a 2-D lift whose target a third of its tries hit) becomes an operator of
/// its own, as in one dimension; unlike a one-dimensional cut the box does not split the
/// partition: its piece is added beside it (an operator samples θ from its range, and both
/// ranges are right about what that gives). A box pure by construction says nothing of its
/// own success: on a 2-D push, a box grown around 6 tries that all left the block in reach
/// was chosen over a held-out one and its plan measured 0.60, predicted 0.91.
pub fn outcome_boxes(
    data: &SkillData,
    part: &Partition,
    this: usize,
    params: &CutParams,
    min_side: usize,
) -> Vec<PairCut> {
    let d = part.theta_range.dim();
    if d < 2 || part.outcomes.len() < 2 || data.theta.ncols() != d {
        return Vec::new();
    }
    if part.samples.len() < 2 * min_side {
        return Vec::new();
    }
    let rows = evenly(&part.samples, params.max_samples);
    let split = Split::of(rows.clone(), min_side);
    let whole = split.held_out.then(|| Split::whole(rows, min_side));
    let ctx = BoxContext {
        data,
        part,
        outcome_of: outcome_of(part),
        span: theta_span(data),
        params,
        min_side,
    };
    (0..part.outcomes.len())
        .filter_map(|o| {
            let find = |split: &Split| Ok::<_, std::convert::Infallible>(ctx.outcome_box(o, split));
            let cut = kept_or_whole(&split, whole.as_ref(), find).unwrap_or_else(|n| match n {})?;
            Some(PairCut { next: this, ..cut })
        })
        .collect()
}

/// What the judging half says of a box found on the searching half.
enum Verdict {
    /// It confirms it.
    Kept(PairCut),
    /// It holds enough tries inside the box to judge, and they refute it.
    Contradicted,
    /// No box was found, or too few judging tries lie inside it to tell.
    Unjudged,
}

/// What an outcome box search reads.
struct BoxContext<'a> {
    data: &'a SkillData,
    part: &'a Partition,
    outcome_of: std::collections::HashMap<usize, usize>,
    span: Vec<f64>,
    params: &'a CutParams,
    min_side: usize,
}

impl BoxContext<'_> {
    /// The box of outcome `o` over `split` ([`outcome_boxes`]); its cut names no next
    /// partition yet.
    fn outcome_box(&self, o: usize, split: &Split) -> Verdict {
        let (data, params, min_side) = (self.data, self.params, self.min_side);
        let (search, judge, side) = (&split.search, &split.judge, split.side);
        let d = self.part.theta_range.dim();
        let n = search.len();
        let (lo, hi) = (self.part.theta_range.lower(), self.part.theta_range.upper());
        let unit: Vec<Vec<f64>> = search
            .iter()
            .map(|&r| {
                (0..d)
                    .map(|k| {
                        let w = hi[k] - lo[k];
                        if w > 0.0 {
                            (data.theta[[r, k]] - lo[k]) / w
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect();
        let is_o: Vec<bool> = search
            .iter()
            .map(|r| self.outcome_of.get(r) == Some(&o))
            .collect();
        let positives = is_o.iter().filter(|&&b| b).count();
        if positives < side || n - positives < side {
            return Verdict::Unjudged;
        }
        let neighbours = params.neighbours.max(1).min((n / 5).max(1));
        let Some((lower, upper)) = pure_box(&unit, &is_o, neighbours) else {
            return Verdict::Unjudged;
        };
        let inside: Vec<usize> = (0..n)
            .filter(|&j| (0..d).all(|k| lower[k] <= unit[j][k] && unit[j][k] <= upper[k]))
            .collect();
        let (bl, bu): (Vec<f64>, Vec<f64>) = (0..d)
            .map(|k| {
                let th = inside.iter().map(|&j| data.theta[[search[j], k]]);
                let a = th.clone().fold(f64::INFINITY, f64::min);
                (a, th.fold(f64::NEG_INFINITY, f64::max))
            })
            .unzip();
        if (0..d).any(|k| bu[k] - bl[k] < params.min_width_share * self.span[k]) {
            return Verdict::Unjudged;
        }
        let Ok(theta_box) = ThetaRange::new(bl.clone(), bu.clone()) else {
            return Verdict::Unjudged;
        };
        let is_o_judged: Vec<f64> = judge
            .iter()
            .map(|r| f64::from(u8::from(self.outcome_of.get(r) == Some(&o))))
            .collect();
        let judged = judge_box(data, judge, &theta_box, &is_o_judged);
        if split.total(inside.len(), judged.tries_inside) < min_side
            || judged.tries_inside < side
            || split.total(n - inside.len(), judged.tries_outside) < min_side
        {
            return Verdict::Unjudged;
        }
        if judged.inside < 0.5 || judged.inside - judged.outside < params.min_gain {
            return Verdict::Contradicted;
        }
        Verdict::Kept(PairCut {
            next: 0,
            range: (bl[0], bu[0]),
            inside: judged.inside,
            outside: judged.outside,
            m_tilde: 1.0,
            bound: None,
            lipschitz: None,
            outcome: Some(o),
            theta_box: Some(theta_box),
            held_out: split.held_out,
        })
    }
}

/// The box grown from the samples at `unit` (θ in units of the range) that holds only
/// samples with `is_o`: seeded at the one with the most of them among its `neighbours`
/// nearest, then taking the others nearest first whenever the grown box stays pure
/// ([`outcome_boxes`]). Its lower and upper corners; `None` when no sample has `is_o`.
fn pure_box(unit: &[Vec<f64>], is_o: &[bool], neighbours: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = unit.len();
    let d = unit.first()?.len();
    let dist =
        |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum() };
    let positives: Vec<usize> = (0..n).filter(|&i| is_o[i]).collect();
    // The seed: most of the outcome among its nearest samples.
    let mut order: Vec<usize> = (0..n).collect();
    let mut best = (0usize, usize::MAX);
    for &i in &positives {
        order.sort_by(|&a, &b| {
            dist(&unit[i], &unit[a])
                .total_cmp(&dist(&unit[i], &unit[b]))
                .then(a.cmp(&b))
        });
        let hits = order
            .iter()
            .take(neighbours + 1)
            .filter(|&&j| is_o[j])
            .count();
        if best.1 == usize::MAX || hits > best.0 {
            best = (hits, i);
        }
    }
    if best.1 == usize::MAX {
        return None;
    }
    let seed = best.1;
    let mut lower = unit[seed].clone();
    let mut upper = unit[seed].clone();
    let mut candidates: Vec<usize> = positives.iter().copied().filter(|&i| i != seed).collect();
    candidates.sort_by(|&a, &b| {
        dist(&unit[seed], &unit[a])
            .total_cmp(&dist(&unit[seed], &unit[b]))
            .then(a.cmp(&b))
    });
    for c in candidates {
        let (l, u): (Vec<f64>, Vec<f64>) = (0..d)
            .map(|k| (lower[k].min(unit[c][k]), upper[k].max(unit[c][k])))
            .unzip();
        let holds_other =
            (0..n).any(|j| !is_o[j] && (0..d).all(|k| l[k] <= unit[j][k] && unit[j][k] <= u[k]));
        if !holds_other {
            lower = l;
            upper = u;
        }
    }
    Some((lower, upper))
}

/// A partition's samples sorted by θ (at most `max_samples`, evenly spaced), with the
/// neighbourhood size and grid spacing of its Inter(θ) searches.
struct CutView {
    rows: Vec<usize>,
    theta: Vec<f64>,
    neighbours: usize,
    delta: f64,
    /// The narrowest range a cut may have: `min_width_share` of the θ the skill's data spans.
    min_width: f64,
}

impl CutView {
    /// `None` when the partition cannot be cut: several θ dimensions, an empty range, or
    /// fewer than two sides' worth of samples.
    fn new(
        data: &SkillData,
        part: &Partition,
        params: &CutParams,
        min_side: usize,
    ) -> Option<Self> {
        if data.theta.ncols() != 1
            || part.theta_range.dim() != 1
            || part.samples.len() < 2 * min_side
        {
            return None;
        }
        let (lo, hi) = (part.theta_range.lower()[0], part.theta_range.upper()[0]);
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let mut rows = part.samples.clone();
        rows.sort_by(|&a, &b| {
            data.theta[[a, 0]]
                .total_cmp(&data.theta[[b, 0]])
                .then(a.cmp(&b))
        });
        if rows.len() > params.max_samples {
            let n = rows.len();
            rows = (0..params.max_samples)
                .map(|k| rows[k * n / params.max_samples])
                .collect();
        }
        let theta: Vec<f64> = rows.iter().map(|&r| data.theta[[r, 0]]).collect();
        let neighbours = params.neighbours.max(1).min((rows.len() / 5).max(1));
        Some(Self {
            min_width: params.min_width_share * theta_span(data)[0],
            delta: (hi - lo) / params.grid_points as f64,
            rows,
            theta,
            neighbours,
        })
    }

    /// The range where the k-nearest mean of `values` (one per row, in [0, 1]) stays within
    /// Lemma 1's bound of its maximum, as a cut (with `next` 0), when it holds `min_side`
    /// samples on each side, its mean inside is at least 0.5 and exceeds the mean outside by
    /// `min_gain`.
    fn best_cut(
        &self,
        values: &[f64],
        part: &Partition,
        params: &CutParams,
        min_side: usize,
    ) -> Result<Option<PairCut>> {
        let yes = values.iter().filter(|&&a| a >= 0.5).count();
        if yes < min_side || values.len() - yes < min_side {
            return Ok(None);
        }
        let inter = |t: &[f64]| knn_mean(&self.theta, values, t[0], self.neighbours);
        let search = crate::theta_grid_search(
            &inter,
            &part.theta_range,
            &crate::SearchParams {
                delta: self.delta,
                bootstrap: 0,
                ..crate::SearchParams::default()
            },
        )?;
        let tolerance = search
            .bound
            .unwrap_or(0.0)
            .max(params.min_tolerance)
            .min(0.5);
        let ranges = search.ranges(tolerance)?;
        let Some(best) = ranges.first() else {
            return Ok(None);
        };
        let (a, b) = self.supported(best.range.lower()[0], best.range.upper()[0], values, part);
        if b - a < self.min_width {
            return Ok(None);
        }
        let (mut sin, mut nin, mut sout, mut nout) = (0.0, 0usize, 0.0, 0usize);
        for (&t, &p) in self.theta.iter().zip(values) {
            if a <= t && t <= b {
                sin += p;
                nin += 1;
            } else {
                sout += p;
                nout += 1;
            }
        }
        if nin < min_side || nout < min_side {
            return Ok(None);
        }
        let (inside, outside) = (sin / nin as f64, sout / nout as f64);
        Ok(
            (inside >= 0.5 && inside - outside >= params.min_gain).then(|| PairCut {
                next: 0,
                range: (a, b),
                inside,
                outside,
                m_tilde: search.m_tilde,
                bound: search.bound,
                lipschitz: search.lipschitz_constant.map(|k| (k, search.delta)),
                outcome: None,
                theta_box: None,
                held_out: false,
            }),
        )
    }
}

impl CutView {
    /// The range `[a, b]` the curve chose, grown to hold the samples that support it: the run
    /// of samples with value at least ½ that meets the range (or, when no sample lies inside
    /// it, that holds a sample next to its middle), extended over its neighbours while they are
    /// at least ½ too, with its ends halfway to the next samples (the partition's bounds at the
    /// ends), so that the cut puts the run's samples in its piece and the others outside. With
    /// few samples the k-nearest curve peaks between them: three tries that hit a window, each
    /// with an outside try among its four nearest, give a curve whose best range holds none of
    /// them; grown, the range holds the three. (The θ search then keeps the operator's range
    /// to the θ its piece's tries span: see [`crate::BoostedThetaSearch`].)
    fn supported(&self, a: f64, b: f64, values: &[f64], part: &Partition) -> (f64, f64) {
        let n = self.theta.len();
        let yes = |i: usize| values[i] >= 0.5;
        let first_in = self.theta.partition_point(|&t| t < a);
        let past_in = self.theta.partition_point(|&t| t <= b);
        let seed = (first_in..past_in).find(|&i| yes(i)).or_else(|| {
            let mid = self.theta.partition_point(|&t| t < 0.5 * (a + b));
            [mid.checked_sub(1), (mid < n).then_some(mid)]
                .into_iter()
                .flatten()
                .find(|&i| yes(i))
        });
        let Some(seed) = seed else {
            return (a, b);
        };
        let last_in = (first_in..past_in).rev().find(|&i| yes(i)).unwrap_or(seed);
        let (mut l, mut r) = (seed.min(last_in), seed.max(last_in));
        while l > 0 && yes(l - 1) {
            l -= 1;
        }
        while r + 1 < n && yes(r + 1) {
            r += 1;
        }
        let lo = if l == 0 {
            part.theta_range.lower()[0]
        } else {
            0.5 * (self.theta[l - 1] + self.theta[l])
        };
        let hi = if r + 1 == n {
            part.theta_range.upper()[0]
        } else {
            0.5 * (self.theta[r] + self.theta[r + 1])
        };
        (a.min(lo), b.max(hi))
    }
}

/// The mean of `values` over the `k` samples whose θ is nearest `t` (`theta` sorted; ties to
/// the lower index): the estimate of Inter(θ) the cuts search, and of the curves
/// `cargo xtask reproduce` draws along a plan. 0 when `k` or the data is empty.
pub fn knn_mean(theta: &[f64], values: &[f64], t: f64, k: usize) -> f64 {
    let n = theta.len();
    let k = k.min(n);
    if k == 0 {
        return 0.0;
    }
    let mut right = theta.partition_point(|&x| x < t);
    let mut left = right;
    let mut sum = 0.0;
    for _ in 0..k {
        let take_left = match (left > 0, right < n) {
            (true, true) => t - theta[left - 1] <= theta[right] - t,
            (true, false) => true,
            _ => false,
        };
        if take_left {
            left -= 1;
            sum += values[left];
        } else {
            sum += values[right];
            right += 1;
        }
    }
    sum / k as f64
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use ndarray::{Array2, ArrayView1};
    use pamdp_core::{PartitionOutcome, Probability, SkillId};

    /// Grasp runs when the block (variable 0) lies in [0.4, 0.6].
    #[derive(Debug)]
    struct Zone;
    impl PreconditionModel for Zone {
        fn variables(&self) -> &[usize] {
            &[0]
        }
        fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
            if (0.4..=0.6).contains(&s[0]) {
                0.95
            } else {
                0.05
            }
        }
    }

    /// A push that leaves the block at x = θ, for θ on an even grid over [0, 1].
    fn pushes(n: usize) -> (SkillData, Partition) {
        let theta = Array2::from_shape_fn((n, 1), |(i, _)| (i as f64 + 0.5) / n as f64);
        let before = Array2::from_elem((n, 1), -1.0);
        let after = theta.clone();
        let data = SkillData {
            skill: SkillId(0),
            rows: (0..n).collect(),
            episode: vec![0; n],
            theta,
            before,
            after,
            reward: ndarray::Array1::zeros(n),
            executed: vec![true; n],
            noise: Vec::new(),
        };
        let part = Partition {
            skill: SkillId(0),
            theta_range: ThetaRange::interval(0.0, 1.0).unwrap(),
            samples: (0..n).collect(),
            outcomes: vec![PartitionOutcome {
                samples: (0..n).collect(),
                mask: vec![0],
                probability: Probability::ONE,
            }],
        };
        (data, part)
    }

    #[test]
    fn the_range_that_sets_the_next_skill_up_is_found() {
        let (data, part) = pushes(400);
        let cuts = pair_cuts(&data, &part, &[0], &[&Zone], &CutParams::default(), 5).unwrap();
        assert_eq!(cuts.len(), 1, "{cuts:?}");
        let (a, b) = cuts[0].range;
        // The zone is [0.4, 0.6]; the range lies inside it up to the smoothing of 10
        // neighbours (0.025 here) and a grid cell (0.01).
        assert!((a - 0.4).abs() < 0.04 && (b - 0.6).abs() < 0.04, "{a} {b}");
        assert!(cuts[0].inside > 0.9 && cuts[0].outside < 0.1, "{cuts:?}");
    }

    /// A lift of 18 tries on an even θ grid over [0, 3]: inside [0.9, 1.6] the object lands
    /// at 2.4 (the rare outcome, 5 tries), elsewhere at 0.26 (13 tries). One partition holds
    /// both, as the θ-range partitioner leaves it when 18 samples are too few to cut.
    fn lifts() -> (SkillData, Partition) {
        let n = 18;
        let theta: Vec<f64> = (0..n).map(|i| 3.0 * (i as f64 + 0.5) / n as f64).collect();
        window_tries(&theta, (0.9, 1.6), (0.0, 3.0), (2.4, 0.26))
    }

    /// Tries at `theta` of one partition over `range`: those inside `window` land at
    /// `landing.0` (outcome 1, the rare one), the others at `landing.1` (outcome 0).
    fn window_tries(
        theta: &[f64],
        window: (f64, f64),
        range: (f64, f64),
        landing: (f64, f64),
    ) -> (SkillData, Partition) {
        let n = theta.len();
        let hit = |i: usize| (window.0..=window.1).contains(&theta[i]);
        let (rare, common): (Vec<usize>, Vec<usize>) = (0..n).partition(|&i| hit(i));
        let share = |v: &Vec<usize>| Probability::new(v.len() as f64 / n as f64).unwrap();
        let part = Partition {
            skill: SkillId(0),
            theta_range: ThetaRange::interval(range.0, range.1).unwrap(),
            samples: (0..n).collect(),
            outcomes: vec![
                PartitionOutcome {
                    probability: share(&common),
                    samples: common,
                    mask: vec![0],
                },
                PartitionOutcome {
                    probability: share(&rare),
                    samples: rare,
                    mask: vec![0],
                },
            ],
        };
        let data = SkillData {
            skill: SkillId(0),
            rows: (0..n).collect(),
            episode: vec![0; n],
            theta: Array2::from_shape_fn((n, 1), |(i, _)| theta[i]),
            before: Array2::zeros((n, 1)),
            after: Array2::from_shape_fn(
                (n, 1),
                |(i, _)| {
                    if hit(i) { landing.0 } else { landing.1 }
                },
            ),
            reward: ndarray::Array1::zeros(n),
            executed: vec![true; n],
            noise: Vec::new(),
        };
        (data, part)
    }

    #[test]
    fn a_rare_outcomes_window_is_cut_out() {
        let (data, part) = lifts();
        assert_eq!(part.outcomes[1].samples.len(), 5);
        let cuts = outcome_cuts(&data, &part, 7, &CutParams::default(), 3).unwrap();
        // Outcome 1's window, and outcome 0's range (everything but it) both qualify; each
        // cut names the partition itself and its outcome.
        assert!(
            cuts.iter().all(|c| c.next == 7 && c.outcome.is_some()),
            "{cuts:?}"
        );
        let rare = cuts.iter().find(|c| c.outcome == Some(1)).unwrap();
        let (a, b) = rare.range;
        // The tries sit 1/6 apart, at 0.083, 0.25, …; the five in the window, 0.917 to 1.583,
        // all support the cut, whose ends lie halfway to the tries that missed (0.75 and 1.75).
        assert!(
            (a - 0.8333).abs() < 1e-3 && (b - 1.6667).abs() < 1e-3,
            "{a} {b}"
        );
        // Inside: the five rare tries; outside none.
        assert!(rare.inside > 0.9 && rare.outside < 0.2, "{rare:?}");
        // Split there (`partition::pieces::split`, as the θ cut stage of `parasym`'s `learn`
        // applies the cuts), the window's piece has the rare outcome alone.
        let ends: Vec<f64> = cuts.iter().flat_map(|c| [c.range.0, c.range.1]).collect();
        let pieces = partition::pieces::split(&data, &part, &ends, 3);
        let window = pieces
            .iter()
            .find(|p| {
                p.samples
                    .iter()
                    .all(|&r| (0.9..=1.6).contains(&data.theta[[r, 0]]))
            })
            .unwrap();
        assert_eq!(window.outcomes.len(), 1);
        assert!(window.outcomes[0].samples.len() >= 3, "{window:?}");
        assert!(
            window.outcomes[0]
                .samples
                .iter()
                .all(|r| (5..=9).contains(r))
        );
        assert_eq!(window.outcomes[0].probability, Probability::ONE);
    }

    /// The pieces `found` leave, as `parasym`'s θ cut stage reads them.
    fn piece_cuts(found: &[PairCut]) -> Vec<partition::PieceCut> {
        found.iter().map(partition::PieceCut::from).collect()
    }

    /// Eight tries from one state (chain world 11's last push): four hit the window
    /// [0.084, 0.363], two miss on either side. Split there, both outside pieces would hold 2
    /// tries, too few, so the split keeps the partition whole; the window becomes a piece
    /// beside it (`partition::cut_pieces`).
    #[test]
    fn a_window_the_split_must_drop_is_a_piece_beside() {
        use partition::cut_pieces;
        use partition::pieces::split;
        let theta = [0.074, 0.077, 0.139, 0.187, 0.289, 0.316, 0.751, 0.825];
        let (data, part) = window_tries(&theta, (0.084, 0.363), (0.0457, 0.8873), (-2.8, -0.96));
        let params = CutParams::default();
        let cuts = outcome_cuts(&data, &part, 0, &params, 3).unwrap();
        let window = cuts.iter().find(|c| c.outcome == Some(1)).unwrap();
        // Between the misses and the hits on either side.
        let (a, b) = window.range;
        assert!(
            (0.077..0.139).contains(&a) && (0.316..0.751).contains(&b),
            "{a} {b}"
        );
        assert_eq!(
            split(&data, &part, &[window.range.0, window.range.1], 3).len(),
            1
        );
        let got = cut_pieces(&data, &part, &piece_cuts(&cuts), 3, params.min_tolerance);
        assert_eq!(got[0], part, "the partition stays whole");
        let beside: Vec<&Partition> = got[1..]
            .iter()
            .filter(|p| p.outcomes.len() == 1 && p.samples == vec![2, 3, 4, 5])
            .collect();
        assert_eq!(beside.len(), 1, "{got:?}");
        // A range the split kept gets no piece beside it.
        let (data, part) = lifts();
        let cuts = outcome_cuts(&data, &part, 0, &params, 3).unwrap();
        let got = cut_pieces(&data, &part, &piece_cuts(&cuts), 3, params.min_tolerance);
        let ends: Vec<f64> = cuts.iter().flat_map(|c| [c.range.0, c.range.1]).collect();
        assert_eq!(got, split(&data, &part, &ends, 3));
    }

    /// 24 tries of a lift on [0, 1.28] whose window [0.553, 0.746] three of them hit, with a
    /// miss among each hit's four nearest tries: the k-nearest curve peaks at 0.75 between
    /// the hits, where no try lies, and the cut grows to hold the three.
    #[test]
    fn a_window_marked_by_three_tries_is_cut_around_them() {
        let theta: Vec<f64> = vec![
            0.119, 0.182, 0.206, 0.277, 0.461, 0.485, 0.496, 0.517, 0.595, 0.611, 0.743, 0.766,
            0.775, 0.895, 0.956, 1.059, 1.149, 1.157, 1.213, 1.225, 1.24, 1.264, 1.265, 1.2651,
        ];
        let (data, part) = window_tries(&theta, (0.553, 0.746), (0.1186, 1.2653), (3.2, 1.9));
        assert_eq!(part.outcomes[1].samples, vec![8, 9, 10]);
        let cuts = outcome_cuts(&data, &part, 0, &CutParams::default(), 3).unwrap();
        let rare = cuts.iter().find(|c| c.outcome == Some(1)).unwrap();
        // Halfway to the misses at 0.517 and 0.766.
        let (a, b) = rare.range;
        assert!(
            (a - 0.556).abs() < 1e-9 && (b - 0.7545).abs() < 1e-9,
            "{a} {b}"
        );
        assert_eq!((rare.inside, rare.outside), (1.0, 0.0));
    }

    /// A partition of a skill with θ of two dimensions from its tries and outcome labels.
    fn tries_2d(
        theta: &[[f64; 2]],
        outcome: &[usize],
        range: ([f64; 2], [f64; 2]),
    ) -> (SkillData, Partition) {
        let n = theta.len();
        let k = outcome.iter().max().map_or(0, |m| m + 1);
        let outcomes = (0..k)
            .map(|o| {
                let samples: Vec<usize> = (0..n).filter(|&i| outcome[i] == o).collect();
                PartitionOutcome {
                    probability: Probability::new(samples.len() as f64 / n as f64).unwrap(),
                    samples,
                    mask: vec![0],
                }
            })
            .collect();
        let part = Partition {
            skill: SkillId(0),
            theta_range: ThetaRange::new(range.0.to_vec(), range.1.to_vec()).unwrap(),
            samples: (0..n).collect(),
            outcomes,
        };
        let data = SkillData {
            skill: SkillId(0),
            rows: (0..n).collect(),
            episode: vec![0; n],
            theta: Array2::from_shape_fn((n, 2), |(i, j)| theta[i][j]),
            before: Array2::zeros((n, 1)),
            after: Array2::from_shape_fn((n, 1), |(i, _)| outcome[i] as f64),
            reward: ndarray::Array1::zeros(n),
            executed: vec![true; n],
            noise: Vec::new(),
        };
        (data, part)
    }

    /// A 12 × 12 grid of tries of a 2-D lift over [0, 2]², whose target the tries inside
    /// [1.0, 1.6] × [0.8, 1.4] hit.
    fn lift_grid(hit: impl Fn(usize, [f64; 2]) -> bool) -> (SkillData, Partition) {
        let theta: Vec<[f64; 2]> = (0..144)
            .map(|i| [(i % 12) as f64 / 11.0 * 2.0, (i / 12) as f64 / 11.0 * 2.0])
            .collect();
        let outcome: Vec<usize> = theta
            .iter()
            .enumerate()
            .map(|(i, &t)| usize::from(hit(i, t)))
            .collect();
        tries_2d(&theta, &outcome, ([0.0, 0.0], [2.0, 2.0]))
    }

    fn in_window(t: [f64; 2]) -> bool {
        (1.0..=1.6).contains(&t[0]) && (0.8..=1.4).contains(&t[1])
    }

    /// The window's box is grown from the even tries and confirmed by the odd ones: every
    /// judging try inside it hit, none outside.
    #[test]
    fn a_2d_window_becomes_a_box_the_other_half_confirms() {
        let (data, part) = lift_grid(|_, t| in_window(t));
        let cuts = outcome_boxes(&data, &part, 4, &CutParams::default(), 3);
        assert!(
            cuts.iter()
                .all(|c| c.next == 4 && c.theta_box.is_some() && c.held_out),
            "{cuts:?}"
        );
        let hit = cuts.iter().find(|c| c.outcome == Some(1)).unwrap();
        let b = hit.theta_box.as_ref().unwrap();
        assert!(b.lower()[0] >= 1.0 && b.upper()[0] <= 1.6, "{b:?}");
        assert!(b.lower()[1] >= 0.8 && b.upper()[1] <= 1.4, "{b:?}");
        assert_eq!((hit.inside, hit.outside), (1.0, 0.0));
        // One θ dimension: no boxes (the one-dimensional cuts serve it).
        let (data1, part1) = lifts();
        assert!(outcome_boxes(&data1, &part1, 0, &CutParams::default(), 3).is_empty());
    }

    /// A box that is pure on the searching half but that the judging half contradicts (inside
    /// the window only the even tries hit) is no cut. Ten tries (chain world 105's last lift,
    /// 3 of which hit its window [1.486, 2.594] × [1.024, 1.954]) are too few to split: the box
    /// of the three is grown and judged on all ten, and says so.
    #[test]
    fn a_box_the_judging_half_contradicts_is_no_cut() {
        let (data, part) = lift_grid(|i, t| in_window(t) && !judges(i));
        let cuts = outcome_boxes(&data, &part, 0, &CutParams::default(), 3);
        assert!(cuts.iter().all(|c| c.outcome != Some(1)), "{cuts:?}");
        let theta = [
            [0.084, 0.957],
            [0.355, 1.206],
            [0.459, 1.705],
            [0.501, 1.386],
            [0.562, 1.635],
            [0.714, 1.003],
            [1.727, 1.898],
            [1.832, 1.226],
            [1.955, 0.851],
            [2.043, 1.28],
        ];
        let outcome = [0, 0, 0, 0, 0, 0, 1, 1, 0, 1];
        let (data, part) = tries_2d(&theta, &outcome, ([0.0842, 0.8506], [2.0434, 1.8980]));
        let cuts = outcome_boxes(&data, &part, 4, &CutParams::default(), 3);
        let hit = cuts.iter().find(|c| c.outcome == Some(1)).unwrap();
        let b = hit.theta_box.as_ref().unwrap();
        assert_eq!(b.lower(), &[1.727, 1.226]);
        assert_eq!(b.upper(), &[2.043, 1.898]);
        assert_eq!((hit.inside, hit.outside, hit.held_out), (1.0, 0.0, false));
    }

    /// On random tries with random labels, every box holds only its own outcome's searching
    /// tries, at least a half of `min_side` judging ones and `min_side` in all; its bounds are
    /// those of the searching tries inside; its outcome's share among the judging tries inside
    /// is at least ½ and what it reports. A box not held out was searched and judged on all.
    #[test]
    fn boxes_hold_only_their_own_outcome() {
        use rand::RngExt;
        let mut r = pamdp_core::rng::rng(3);
        let (mut made, mut held_out) = (0, 0);
        for case in 0..60 {
            // From 24 tries the halves are searched and judged apart (`SPLIT_SIDES` × 3).
            let n = r.random_range(24..160);
            let theta: Vec<[f64; 2]> = (0..n)
                .map(|_| [r.random_range(0.0..1.0), r.random_range(0.0..2.0)])
                .collect();
            // Outcome 1 inside a random window, with a little label noise.
            let (a, b) = (r.random_range(0.0..0.6), r.random_range(0.0..1.2));
            let outcome: Vec<usize> = theta
                .iter()
                .map(|t| {
                    let inside = (a..a + 0.4).contains(&t[0]) && (b..b + 0.8).contains(&t[1]);
                    usize::from(inside != r.random_bool(0.05))
                })
                .collect();
            if outcome.iter().all(|&o| o == outcome[0]) {
                continue;
            }
            let (data, part) = tries_2d(&theta, &outcome, ([0.0, 0.0], [1.0, 2.0]));
            for c in outcome_boxes(&data, &part, 0, &CutParams::default(), 3) {
                made += 1;
                held_out += usize::from(c.held_out);
                let o = c.outcome.unwrap();
                let bx = c.theta_box.unwrap();
                let held: Vec<usize> = (0..n).filter(|&i| bx.contains(&theta[i])).collect();
                // Unless held out, the box was searched and judged on every try.
                let (judging, searched): (Vec<usize>, Vec<usize>) =
                    held.iter().partition(|&&i| judges(i) || !c.held_out);
                let searched = if c.held_out {
                    searched
                } else {
                    judging.clone()
                };
                assert!(
                    held.len() >= 3 && judging.len() >= 2,
                    "case {case}: {held:?}"
                );
                assert!(
                    searched.iter().all(|&i| outcome[i] == o),
                    "case {case}: {bx:?}"
                );
                let share = judging.iter().filter(|&&i| outcome[i] == o).count() as f64
                    / judging.len() as f64;
                assert!(
                    share >= 0.5 && (share - c.inside).abs() < 1e-12,
                    "case {case}"
                );
                for (k, (&l, &u)) in bx.lower().iter().zip(bx.upper()).enumerate() {
                    let lo = searched
                        .iter()
                        .map(|&i| theta[i][k])
                        .fold(f64::INFINITY, f64::min);
                    let hi = searched
                        .iter()
                        .map(|&i| theta[i][k])
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert_eq!((l, u), (lo, hi), "case {case}");
                }
            }
        }
        assert!(
            made > 20 && held_out > 10,
            "only {made} boxes, {held_out} held out"
        );
    }

    #[test]
    fn one_outcome_a_well_mixed_one_or_too_few_samples_give_no_outcome_cut() {
        let params = CutParams::default();
        // One outcome: nothing to tell apart.
        let (data, part) = pushes(400);
        assert!(
            outcome_cuts(&data, &part, 0, &params, 5)
                .unwrap()
                .is_empty()
        );
        // Two outcomes alternating over θ: no range where one is likelier.
        let (data, mut part) = lifts();
        let (even, odd): (Vec<usize>, Vec<usize>) = (0..18).partition(|i| i % 2 == 0);
        part.outcomes[0].samples = even;
        part.outcomes[1].samples = odd;
        assert!(
            outcome_cuts(&data, &part, 0, &params, 3)
                .unwrap()
                .is_empty()
        );
        // Fewer samples than two sides of `min_side`.
        let (data, part) = lifts();
        assert!(
            outcome_cuts(&data, &part, 0, &params, 10)
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn a_precondition_that_reads_nothing_changed_or_never_varies_cuts_nothing() {
        let (data, part) = pushes(400);
        let params = CutParams::default();
        // Reads variable 0, but o_i changes variable 1 only.
        assert!(
            pair_cuts(&data, &part, &[1], &[&Zone], &params, 5)
                .unwrap()
                .is_empty()
        );
        // Accepts everywhere: no θ is better than another.
        #[derive(Debug)]
        struct Always;
        impl PreconditionModel for Always {
            fn variables(&self) -> &[usize] {
                &[0]
            }
            fn probability(&self, _: ArrayView1<'_, f64>) -> f64 {
                0.9
            }
        }
        assert!(
            pair_cuts(&data, &part, &[0], &[&Always], &params, 5)
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn a_window_narrower_than_the_width_share_is_not_cut() {
        // The zone [0.4, 0.6] is a fifth of the θ the pushes span, and the range found a
        // little narrower (the ten nearest pushes blur its edges): cut at a share of 0.1,
        // not at 0.25.
        let (data, part) = pushes(400);
        let at = |share: f64| {
            let params = CutParams {
                min_width_share: share,
                ..Default::default()
            };
            pair_cuts(&data, &part, &[0], &[&Zone], &params, 5).unwrap()
        };
        assert_eq!(at(0.1).len(), 1);
        assert!(at(0.25).is_empty());
    }

    #[test]
    fn cuts_read_back_and_switch_the_kinds() {
        for c in Cuts::ALL {
            assert_eq!(c.to_string().parse::<Cuts>(), Ok(c));
        }
        assert_eq!(
            "Both".parse::<Cuts>(),
            Err("unknown cuts `Both` (both, pairs, outcomes or none)".to_string())
        );
        let d = CutParams::default();
        let on = |c: Cuts| (c.apply(d).enabled, c.apply(d).outcomes);
        assert_eq!(on(Cuts::Both), (true, true));
        assert_eq!(on(Cuts::Pairs), (true, false));
        assert_eq!(on(Cuts::Outcomes), (false, true));
        assert_eq!(on(Cuts::None), (false, false));
        assert_eq!(Cuts::default(), Cuts::Both);
    }

    /// `pushes` as a grasp's data: skill 1, and a partition whose outcome changes nothing.
    fn grasps(n: usize) -> (SkillData, Partition) {
        let (mut data, mut part) = pushes(n);
        data.skill = SkillId(1);
        part.skill = SkillId(1);
        part.outcomes[0].mask = Vec::new();
        (data, part)
    }

    #[test]
    fn every_partition_is_cut_against_the_others() {
        let ((push, pushed), (grasp, grasped)) = (pushes(400), grasps(400));
        let parts = [(&push, &pushed), (&grasp, &grasped)];
        let params = CutParams::default();
        let found = all_cuts(&parts, &[&Zone, &Zone], &params, 5).unwrap();
        // The push is cut where the grasp can run after it; its cut naming itself is dropped.
        let both = pair_cuts(&push, &pushed, &[0], &[&Zone, &Zone], &params, 5).unwrap();
        assert_eq!(both.len(), 2, "{both:?}");
        assert_eq!(found[0], vec![both[1].clone()]);
        assert_eq!(found[0][0].next, 1);
        // The grasp changes nothing and has one outcome: no cut.
        assert!(found[1].is_empty(), "{found:?}");
        // Switched off, nothing is cut.
        let off = CutParams {
            enabled: false,
            outcomes: false,
            ..params
        };
        assert_eq!(
            all_cuts(&parts, &[&Zone, &Zone], &off, 5).unwrap(),
            vec![Vec::<PairCut>::new(); 2]
        );
    }

    #[test]
    fn a_partition_gets_its_outcome_cuts_after_its_pair_cuts() {
        let (data, part) = lifts();
        let params = CutParams::default();
        let got = partition_cuts(&data, &part, 0, &[&Zone], &[], &params, 3).unwrap();
        assert_eq!(got, outcome_cuts(&data, &part, 0, &params, 3).unwrap());
        let pairs_only = CutParams {
            outcomes: false,
            ..params
        };
        let got = partition_cuts(&data, &part, 1, &[&Zone, &Zone], &[], &pairs_only, 3).unwrap();
        let pairs = pair_cuts(&data, &part, &[0], &[&Zone, &Zone], &params, 3).unwrap();
        let expected: Vec<PairCut> = pairs.into_iter().filter(|c| c.next != 1).collect();
        assert_eq!(got, expected);
    }

    #[test]
    fn knn_mean_reads_the_nearest() {
        let theta = [0.0, 1.0, 2.0, 3.0];
        let values = [1.0, 0.0, 0.0, 1.0];
        assert_eq!(knn_mean(&theta, &values, 0.1, 1), 1.0);
        assert_eq!(knn_mean(&theta, &values, 1.4, 2), 0.0);
        assert_eq!(knn_mean(&theta, &values, 10.0, 2), 0.5);
    }

    #[test]
    fn bad_settings_are_named() {
        for p in [
            CutParams {
                grid_points: 1,
                ..Default::default()
            },
            CutParams {
                neighbours: 0,
                ..Default::default()
            },
            CutParams {
                min_gain: 1.5,
                ..Default::default()
            },
            CutParams {
                min_tolerance: f64::NAN,
                ..Default::default()
            },
            CutParams {
                max_samples: 1,
                ..Default::default()
            },
            CutParams {
                min_width_share: 1.0,
                ..Default::default()
            },
            CutParams {
                min_width_share: -0.1,
                ..Default::default()
            },
        ] {
            match p.check() {
                Err(Error::InvalidParameter { name, .. }) => {
                    assert!(name.starts_with("intersection."), "{name}");
                }
                other => panic!("{p:?}: {other:?}"),
            }
        }
        assert!(CutParams::default().check().is_ok());
    }
}
