//! Step 2b of `learn`, the skill intersection (§III, Definition 3): each partition is cut where
//! another skill's chance to run after it changes with θ, or where one of its own outcomes is
//! likely. The pipeline's [`ThetaCutter`] (by default `intersect`'s cuts on the partition's
//! data) finds the cuts, `partition::cut_pieces` cuts the partition there (each cut read as a
//! `partition::PieceCut`); this stage composes the two over every partition and keeps, for each
//! piece, the cuts behind it (`LearnedPartition::cut_by`). `intersect`'s unit tests of the
//! window cuts test the two crates composed (`partition` is a dev-dependency there).

use pamdp_core::{PairCut, Partition, PreconditionModel, ThetaCutter};
use partition::PieceCut;

use super::partition::{Partitioned, Setup};
use super::preconditions::Preconditioned;
use crate::pipeline::{Error, Pipeline, Stage};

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
    let flat = parts.pairs();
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
                &found[i].iter().map(PieceCut::from).collect::<Vec<_>>(),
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
