//! Step 2b of `learn`, the skill intersection (§III, Definition 3): each partition is cut where
//! another skill's chance to run after it changes with θ, or where one of its own outcomes is
//! likely. The pipeline's [`ThetaCutter`] (by default `intersect`'s cuts on the partition's
//! data) finds the cuts, `partition::cut_pieces` cuts the partition there; this stage composes
//! the two over every partition and keeps, for each piece, the cuts behind it
//! (`LearnedPartition::cut_by`).

use pamdp_core::{PairCut, Partition, PreconditionModel, ThetaCutter};
use partition::PieceCut;

use super::partition::{Partitioned, Setup};
use super::preconditions::Preconditioned;
use crate::pipeline::{Error, Pipeline, Stage};

/// A partition's cuts as the pieces they leave: a one-dimensional range splits at its ends (an
/// outcome cut's range, with the outcome's share there, may become a piece beside when the
/// split cannot keep it), a box is a piece beside. It reads `intersect`'s cuts into
/// `partition`'s, so it lives here: neither crate depends on the other.
pub(crate) fn piece_cuts(found: &[PairCut]) -> Vec<PieceCut> {
    found
        .iter()
        .map(|c| match &c.theta_box {
            Some(b) => PieceCut::Box(b.clone()),
            None => PieceCut::Range {
                range: c.range,
                outcome: c.outcome.map(|o| (o, c.inside)),
            },
        })
        .collect()
}

/// What the intersection cuts leave: the partitions, each partition's precondition (a piece
/// shares its parent's) and the cuts behind each piece.
pub(crate) struct CutPartitions {
    pub(crate) parts: Partitioned,
    pub(crate) preconditions: Vec<std::sync::Arc<dyn PreconditionModel>>,
    pub(crate) cut_by: Vec<Vec<PairCut>>,
    /// The cutter's [`ThetaCutter::min_gain`]: effect sets across a cut that its next
    /// precondition accepts this differently stay apart.
    pub(crate) min_gain: f64,
}

/// Step 2b: for every partition, the ranges of θ after which another partition's precondition
/// accepts its image and where one of its outcomes is likely (the setup's [`ThetaCutter`]); the
/// partition is cut into pieces there ([`partition::cut_pieces`]). Pieces keep their parent's
/// precondition: they start where it started.
pub(super) fn intersection_cuts(
    pipe: &Pipeline,
    setup: &Setup<'_>,
    pre: Preconditioned,
) -> Result<CutPartitions, Error> {
    let _s = tracing::info_span!("intersection").entered();
    let cutter = setup.cutter();
    let found = find_cuts(pipe, cutter, &pre)?;
    if found.iter().all(Vec::is_empty) {
        let cut_by = vec![Vec::new(); pre.parts.len()];
        return Ok(CutPartitions {
            parts: pre.parts,
            preconditions: pre.preconditions,
            cut_by,
            min_gain: cutter.min_gain(),
        });
    }
    Ok(apply_cuts(pipe, cutter, pre, &found))
}

/// The cuts of each partition ([`ThetaCutter::cuts`]), on pieces of at least the pipeline's
/// least partition size (3 at the least).
fn find_cuts(
    pipe: &Pipeline,
    cutter: &dyn ThetaCutter,
    pre: &Preconditioned,
) -> Result<Vec<Vec<PairCut>>, Error> {
    let parts = &pre.parts;
    let min_side = pipe.min_partition_samples.max(3);
    let flat: Vec<_> = (0..parts.len())
        .map(|i| (parts.data(i), parts.part(i)))
        .collect();
    let next: Vec<&dyn PreconditionModel> = pre.preconditions.iter().map(|m| m.as_ref()).collect();
    cutter
        .cuts(&flat, &next, min_side)
        .map_err(|e| Error::stage_failed(Stage::ThetaCuts, "intersection search", e))
}

/// Every partition cut into its pieces at its cuts `found`. Each piece keeps its parent's
/// precondition and, when the parent was cut, its cuts, each naming its next partition by that
/// partition's first piece.
fn apply_cuts(
    pipe: &Pipeline,
    cutter: &dyn ThetaCutter,
    pre: Preconditioned,
    found: &[Vec<PairCut>],
) -> CutPartitions {
    let Preconditioned {
        parts,
        preconditions,
    } = pre;
    let pieces_of: Vec<Vec<Partition>> = (0..parts.len())
        .map(|i| {
            partition::cut_pieces(
                parts.data(i),
                parts.part(i),
                &piece_cuts(&found[i]),
                pipe.min_partition_samples,
                cutter.min_tolerance(),
            )
        })
        .collect();
    // The first piece of each old partition, to name the next partition in `cut_by`.
    let first_piece: Vec<usize> = pieces_of
        .iter()
        .scan(0, |next, pieces| {
            let first = *next;
            *next += pieces.len();
            Some(first)
        })
        .collect();
    let (mut new_pre, mut new_cut_by) = (Vec::new(), Vec::new());
    let mut per_skill_parts: Vec<Vec<Partition>> = vec![Vec::new(); parts.skills.len()];
    for (i, pieces) in pieces_of.into_iter().enumerate() {
        let cut_by: Vec<PairCut> = if pieces.len() > 1 {
            tracing::debug!(
                partition = i,
                pieces = pieces.len(),
                "cut by the intersection"
            );
            found[i]
                .iter()
                .map(|c| PairCut {
                    next: first_piece[c.next],
                    ..c.clone()
                })
                .collect()
        } else {
            Vec::new()
        };
        for piece in pieces {
            per_skill_parts[parts.place(i).0].push(piece);
            new_pre.push(preconditions[i].clone());
            new_cut_by.push(cut_by.clone());
        }
    }
    let Partitioned {
        skills: mut per_skill,
        warnings,
        cells,
        ..
    } = parts;
    for (sp, pieces) in per_skill.iter_mut().zip(per_skill_parts) {
        sp.partitions = pieces;
    }
    // Pieces follow their parents in skill order, so the numbering of `Partitioned::new` is
    // the order they were pushed in.
    let mut parts = Partitioned::new(per_skill, warnings);
    parts.cells = cells;
    CutPartitions {
        parts,
        preconditions: new_pre,
        cut_by: new_cut_by,
        min_gain: cutter.min_gain(),
    }
}

#[cfg(test)]
mod tests {
    //! The cuts of `intersect::cuts` applied by `partition::cut_pieces`, as the stage composes
    //! them.
    #![allow(clippy::unwrap_used)]
    use super::*;
    use intersect::cuts::{self, CutParams};
    use ndarray::Array2;
    use pamdp_core::{PartitionOutcome, Probability, SkillData, SkillId, ThetaRange};
    use partition::cut_pieces;
    use partition::pieces::split;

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
        let cuts = cuts::outcome_cuts(&data, &part, 7, &CutParams::default(), 3).unwrap();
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
        // Split there, the window's piece has the rare outcome alone.
        let ends: Vec<f64> = cuts.iter().flat_map(|c| [c.range.0, c.range.1]).collect();
        let pieces = split(&data, &part, &ends, 3);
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

    /// Eight tries from one state (chain world 11's last push): four hit the window
    /// [0.084, 0.363], two miss on either side. Split there, both outside pieces would hold 2
    /// tries, too few, so the split keeps the partition whole; the window becomes a piece
    /// beside it.
    #[test]
    fn a_window_the_split_must_drop_is_a_piece_beside() {
        let theta = [0.074, 0.077, 0.139, 0.187, 0.289, 0.316, 0.751, 0.825];
        let (data, part) = window_tries(&theta, (0.084, 0.363), (0.0457, 0.8873), (-2.8, -0.96));
        let params = CutParams::default();
        let cuts = cuts::outcome_cuts(&data, &part, 0, &params, 3).unwrap();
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
        let cuts = cuts::outcome_cuts(&data, &part, 0, &params, 3).unwrap();
        let got = cut_pieces(&data, &part, &piece_cuts(&cuts), 3, params.min_tolerance);
        assert_eq!(
            got,
            split(
                &data,
                &part,
                &cuts
                    .iter()
                    .flat_map(|c| [c.range.0, c.range.1])
                    .collect::<Vec<_>>(),
                3
            )
        );
    }
}
