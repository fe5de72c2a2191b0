//! Partition surgery: a partition cut into pieces along θ, each piece a partition of its own
//! with its outcomes restricted to its samples.
//!
//! The θ-range partitioner ([`crate::ThetaPartitioner`]) cuts Θ where the *effect* changes.
//! Where the next skill's chance changes with θ although the effect does not (a push whose
//! landing spot decides whether a grasp can run: the paper's Definitions 3–4), or where a rare
//! outcome happens only inside a window of θ, a cut found elsewhere (in `intersect`, from
//! Inter(o_i, θ, o_j)) is applied here: [`split`] at one-dimensional cut ends, [`box_piece`]
//! for a box of θ, and [`cut_pieces`] for a partition's whole list of [`PieceCut`]s. Every piece
//! keeps its outcomes' effect masks; their samples are restricted to the piece and their
//! probabilities recomputed from the counts, and an outcome with no sample left is dropped.

use pamdp_core::{PairCut, Partition, PartitionOutcome, Probability, SkillData, ThetaRange};

/// One cut of a partition's θ, as [`cut_pieces`] applies it.
#[derive(Clone, Debug, PartialEq)]
pub enum PieceCut {
    /// A range of a one-dimensional θ whose ends split the partition.
    Range {
        /// The range's ends.
        range: (f64, f64),
        /// `Some((o, share))` when the range is where the partition's outcome `o` is likely,
        /// with `share` its share of the range's samples: when the split cannot keep the range
        /// (a piece beside it would be too small) the range becomes a piece beside the
        /// partition.
        outcome: Option<(usize, f64)>,
    },
    /// A box of θ (two or more dimensions): a piece beside the partition.
    Box(ThetaRange),
}

impl From<&PairCut> for PieceCut {
    /// A cut of the intersection ([`pamdp_core::ThetaCutter`]) as the piece it leaves: a
    /// one-dimensional range splits at its ends (an outcome cut's range, with the outcome's
    /// share there, may become a piece beside when the split cannot keep it), a box is a piece
    /// beside.
    fn from(c: &PairCut) -> Self {
        match &c.theta_box {
            Some(b) => Self::Box(b.clone()),
            None => Self::Range {
                range: c.range,
                outcome: c.outcome.map(|o| (o, c.inside)),
            },
        }
    }
}

/// The pieces `cuts` leave of `part`: split at the one-dimensional ranges' ends ([`split`]),
/// then a piece beside the partition for each box and for each outcome range the split had to
/// drop: the piece that holds the range's middle has the outcome less often than the range
/// did, by more than `min_tolerance` (a window hit 4 times in 8 tries, with 2 misses on either
/// side, leaves pieces too small on both sides). Pieces beside hold at least `min_samples`
/// samples. The first piece is `part` itself when no cut split it.
pub fn cut_pieces(
    data: &SkillData,
    part: &Partition,
    cuts: &[PieceCut],
    min_samples: usize,
    min_tolerance: f64,
) -> Vec<Partition> {
    let ends: Vec<f64> = cuts
        .iter()
        .filter_map(|c| match c {
            PieceCut::Range { range, .. } => Some([range.0, range.1]),
            PieceCut::Box(_) => None,
        })
        .flatten()
        .collect();
    let mut pieces = if ends.is_empty() {
        vec![part.clone()]
    } else {
        split(data, part, &ends, min_samples)
    };
    let share_at = |range: (f64, f64), o: usize| {
        let mid = 0.5 * (range.0 + range.1);
        pieces
            .iter()
            .find(|p| p.theta_range.dim() == 1 && p.theta_range.contains(&[mid]))
            .map_or(0.0, |p| {
                let own: std::collections::HashSet<usize> =
                    part.outcomes[o].samples.iter().copied().collect();
                let hits = p.samples.iter().filter(|r| own.contains(r)).count();
                hits as f64 / p.samples.len().max(1) as f64
            })
    };
    let beside: Vec<Partition> = cuts
        .iter()
        .filter_map(|c| {
            let b = match c {
                PieceCut::Box(b) => b.clone(),
                PieceCut::Range {
                    range,
                    outcome: Some((o, share)),
                } if share_at(*range, *o) + min_tolerance < *share => {
                    ThetaRange::interval(range.0, range.1).ok()?
                }
                PieceCut::Range { .. } => return None,
            };
            box_piece(data, part, &b).filter(|piece| piece.samples.len() >= min_samples)
        })
        .collect();
    pieces.extend(beside);
    pieces
}

/// The piece of `part` inside `theta_box`: its samples there, the outcomes restricted to them
/// with their shares recomputed, the box as its range. `None` when no sample lies inside.
pub fn box_piece(data: &SkillData, part: &Partition, theta_box: &ThetaRange) -> Option<Partition> {
    restrict(part, theta_box.clone(), |r| {
        theta_box.contains_row(data.theta.row(r))
    })
}

/// The piece of `part` with range `range` holding the samples `inside` accepts: the outcomes
/// keep their masks, with their samples restricted and their shares recomputed; outcomes with
/// no sample left are dropped. `None` when no sample is inside.
fn restrict(
    part: &Partition,
    range: ThetaRange,
    inside: impl Fn(usize) -> bool,
) -> Option<Partition> {
    let samples: Vec<usize> = part
        .samples
        .iter()
        .copied()
        .filter(|&r| inside(r))
        .collect();
    if samples.is_empty() {
        return None;
    }
    let n = samples.len() as f64;
    let outcomes = part
        .outcomes
        .iter()
        .filter_map(|o| {
            let s: Vec<usize> = o.samples.iter().copied().filter(|&r| inside(r)).collect();
            (!s.is_empty()).then(|| PartitionOutcome {
                probability: Probability::clamped(s.len() as f64 / n),
                samples: s,
                mask: o.mask.clone(),
            })
        })
        .collect();
    Some(Partition {
        skill: part.skill,
        theta_range: range,
        samples,
        outcomes,
    })
}

/// Splits `part` (one θ dimension) at `cuts` (θ values strictly inside its range), dropping
/// cuts as the θ-range partitioner does ([`crate::join_small_ranges`]) until every piece holds
/// at least `min_samples` samples. Each piece keeps the outcomes' masks, with their samples
/// restricted and their shares recomputed; outcomes with no sample left are dropped. Returns
/// the part unchanged when no cut survives.
pub fn split(
    data: &SkillData,
    part: &Partition,
    cuts: &[f64],
    min_samples: usize,
) -> Vec<Partition> {
    let (lo, hi) = (part.theta_range.lower()[0], part.theta_range.upper()[0]);
    let mut cuts: Vec<f64> = cuts.iter().copied().filter(|&c| c > lo && c < hi).collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let theta = |r: usize| data.theta[[r, 0]];
    let piece_of = |cuts: &[f64], t: f64| cuts.partition_point(|&c| c <= t);
    let thetas: Vec<f64> = part.samples.iter().map(|&r| theta(r)).collect();
    let cuts = crate::join_small_ranges(cuts, &thetas, min_samples);
    if cuts.is_empty() {
        return vec![part.clone()];
    }
    let mut edges = vec![lo];
    edges.extend(&cuts);
    edges.push(hi);
    (0..edges.len() - 1)
        .filter_map(|k| {
            let range = ThetaRange::interval(edges[k], edges[k + 1]).ok()?;
            restrict(part, range, |r| piece_of(&cuts, theta(r)) == k)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use ndarray::Array2;
    use pamdp_core::SkillId;

    /// `n` tries at θ on an even grid over [0, 1], those with θ in `window` outcome 1, the
    /// others outcome 0 (outcome 1 absent when no try lies in the window).
    fn tries(theta: &[f64], window: (f64, f64)) -> (SkillData, Partition) {
        let n = theta.len();
        let (rare, common): (Vec<usize>, Vec<usize>) =
            (0..n).partition(|&i| (window.0..=window.1).contains(&theta[i]));
        let share = |v: &Vec<usize>| Probability::new(v.len() as f64 / n as f64).unwrap();
        let outcomes = [common, rare]
            .into_iter()
            .filter(|s| !s.is_empty())
            .map(|s| PartitionOutcome {
                probability: share(&s),
                samples: s,
                mask: vec![0],
            })
            .collect();
        let data = SkillData {
            skill: SkillId(0),
            rows: (0..n).collect(),
            episode: vec![0; n],
            theta: Array2::from_shape_fn((n, 1), |(i, _)| theta[i]),
            before: Array2::zeros((n, 1)),
            after: Array2::zeros((n, 1)),
            reward: ndarray::Array1::zeros(n),
            executed: vec![true; n],
            noise: Vec::new(),
        };
        let part = Partition {
            skill: SkillId(0),
            theta_range: ThetaRange::interval(0.0, 1.0).unwrap(),
            samples: (0..n).collect(),
            outcomes,
        };
        (data, part)
    }

    fn grid(n: usize) -> Vec<f64> {
        (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect()
    }

    #[test]
    fn a_split_keeps_every_sample_once_and_recounts_the_outcomes() {
        let (data, part) = tries(&grid(100), (0.4, 0.6));
        let got = split(&data, &part, &[0.6, 0.4], 10);
        assert_eq!(got.len(), 3);
        assert_eq!(
            (got[1].theta_range.lower()[0], got[1].theta_range.upper()[0]),
            (0.4, 0.6)
        );
        assert_eq!(got.iter().map(|p| p.samples.len()).sum::<usize>(), 100);
        // The middle piece holds the window's 20 tries, all outcome 1: its only outcome.
        assert_eq!(got[1].samples, (40..60).collect::<Vec<_>>());
        assert_eq!(got[1].outcomes.len(), 1);
        assert_eq!(got[1].outcomes[0].probability, Probability::ONE);
        // The outer pieces hold outcome 0 alone.
        assert!(got[0].outcomes.len() == 1 && got[2].outcomes.len() == 1);
    }

    #[test]
    fn small_pieces_are_joined() {
        let (data, part) = tries(&grid(100), (2.0, 3.0));
        // A cut leaving 3 samples on the left is dropped; the other stays.
        let got = split(&data, &part, &[0.03, 0.5], 20);
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].samples.len(), 50);
        // No cut inside the range: the part as it was.
        assert_eq!(split(&data, &part, &[1.5], 20), vec![part.clone()]);
    }

    /// Eight tries: four hit the window [0.084, 0.363], two miss on either side. Split there,
    /// both outside pieces would hold 2 tries, too few, so the split keeps the partition
    /// whole; the window becomes a piece beside it.
    #[test]
    fn a_window_the_split_must_drop_is_a_piece_beside() {
        let theta = [0.074, 0.077, 0.139, 0.187, 0.289, 0.316, 0.751, 0.825];
        let (data, part) = tries(&theta, (0.084, 0.363));
        let window = PieceCut::Range {
            range: (0.108, 0.5335),
            outcome: Some((1, 1.0)),
        };
        assert_eq!(split(&data, &part, &[0.108, 0.5335], 3).len(), 1);
        let got = cut_pieces(&data, &part, std::slice::from_ref(&window), 3, 0.1);
        assert_eq!(got.len(), 2);
        assert_eq!(got[0], part, "the partition stays whole");
        assert_eq!(got[1].samples, vec![2, 3, 4, 5]);
        assert_eq!(got[1].outcomes.len(), 1);
        // The same range without an outcome (a pair cut) gives no piece beside.
        let pair = PieceCut::Range {
            range: (0.108, 0.5335),
            outcome: None,
        };
        assert_eq!(
            cut_pieces(&data, &part, &[pair], 3, 0.1),
            vec![part.clone()]
        );
        // Nor does an outcome range the split kept: the piece holding its middle has the
        // outcome as often as the range did.
        let (data, part) = tries(&grid(40), (0.4, 0.6));
        let kept = PieceCut::Range {
            range: (0.4, 0.6),
            outcome: Some((1, 1.0)),
        };
        assert_eq!(
            cut_pieces(&data, &part, &[kept], 3, 0.1),
            split(&data, &part, &[0.4, 0.6], 3)
        );
    }

    #[test]
    fn a_box_is_a_piece_beside_when_it_holds_enough_samples() {
        let (data, part) = tries(&grid(20), (0.5, 1.0));
        let b = ThetaRange::interval(0.5, 1.0).unwrap();
        let got = cut_pieces(&data, &part, &[PieceCut::Box(b.clone())], 3, 0.1);
        assert_eq!(got.len(), 2);
        assert_eq!(got[0], part);
        assert_eq!(got[1].samples, (10..20).collect::<Vec<_>>());
        assert_eq!(got[1].theta_range, b);
        // Too few samples inside: no piece.
        let got = cut_pieces(&data, &part, &[PieceCut::Box(b)], 11, 0.1);
        assert_eq!(got, vec![part.clone()]);
        // Nothing inside at all.
        let empty = ThetaRange::interval(2.0, 3.0).unwrap();
        assert_eq!(box_piece(&data, &part, &empty), None);
    }
}
