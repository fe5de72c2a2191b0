//! The cuts of `intersect::cuts` applied by `partition::cut_pieces`, as the θ cut stage of
//! `learn` composes them (each cut read as a `partition::PieceCut`).

#![allow(clippy::unwrap_used)]

use intersect::cuts::{self, CutParams};
use ndarray::Array2;
use pamdp_core::PairCut;
use pamdp_core::{Partition, PartitionOutcome, Probability, SkillData, SkillId, ThetaRange};
use partition::PieceCut;
use partition::cut_pieces;
use partition::pieces::split;

/// The pieces `found` leave, as the stage reads them.
fn piece_cuts(found: &[PairCut]) -> Vec<PieceCut> {
    found.iter().map(PieceCut::from).collect()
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
        after: Array2::from_shape_fn((n, 1), |(i, _)| if hit(i) { landing.0 } else { landing.1 }),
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
