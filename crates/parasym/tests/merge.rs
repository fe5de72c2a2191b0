//! One situation, one symbol: the default symbol merger at 10,000 samples.
#![allow(clippy::unwrap_used)]

use ndarray::Array2;
use parasym::pipeline::{KsMerger, SituationMerger, SymbolMerger, situation_merger};

/// `n` samples of a wall lying at (y, φ) = (0.3, 1.571) with a jitter of about a pixel (±1 mm,
/// ±1 mrad, a low-discrepancy sequence), shifted by `dy` in y.
fn lying(n: usize, dy: f64, phase: f64) -> Array2<f64> {
    Array2::from_shape_fn((n, 2), |(i, c)| {
        let u = (i as f64 * 0.618_033_988_75 + phase + c as f64 * 0.3).fract() - 0.5;
        if c == 0 {
            0.3 + dy + 0.002 * u
        } else {
            1.571 + 0.002 * u
        }
    })
}

#[test]
fn pixel_jitter_at_ten_thousand_samples_is_one_symbol_for_the_merger_not_for_ks() {
    // Two sets of the same situation, offset by half a pixel: the KS test on 10,000 samples
    // each calls that significant; the situation merger at ε = 0.32 does not.
    let a = lying(10_000, 0.0, 0.0);
    let b = lying(10_000, 0.0005, 0.37);
    let sets = [a.view(), b.view()];
    let merger = SituationMerger::new(0.32).unwrap();
    assert_eq!(merger.groups(&sets).unwrap(), vec![vec![0, 1]]);
    assert_eq!(
        KsMerger::default().groups(&sets).unwrap(),
        vec![vec![0], vec![1]],
        "the literal KS test over-splits"
    );
}

#[test]
fn two_places_one_clustering_scale_apart_are_two_symbols() {
    let merger = SituationMerger::new(0.32).unwrap();
    let here = lying(10_000, 0.0, 0.0);
    let there = lying(10_000, 0.32, 0.5);
    let near = lying(50, 0.1, 0.2);
    let groups = merger
        .groups(&[here.view(), there.view(), near.view()])
        .unwrap();
    // `near` is 0.1 from `here` (under ε/2) and 0.22 from `there`: it joins `here` only.
    assert_eq!(groups, vec![vec![0, 2], vec![1]]);
}

#[test]
fn complete_linkage_does_not_chain() {
    // A at 0, B at 0.15, C at 0.30: A ~ B and B ~ C at ε/2 = 0.16, but A and C differ.
    let merger = SituationMerger::new(0.32).unwrap();
    let at = |y: f64| lying(200, y, 0.1);
    let (a, b, c) = (at(0.0), at(0.15), at(0.30));
    let groups = merger.groups(&[a.view(), b.view(), c.view()]).unwrap();
    assert_eq!(groups, vec![vec![0, 1], vec![2]]);
}

#[test]
fn a_bad_resolution_is_refused() {
    for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(SituationMerger::new(r).is_err(), "{r}");
    }
}

/// `n` samples spread evenly over [a, b) in y, lying (φ = 1.571).
fn strip(n: usize, a: f64, b: f64) -> Array2<f64> {
    Array2::from_shape_fn((n, 2), |(i, c)| {
        if c == 0 {
            a + (b - a) * (i as f64 + 0.5) / n as f64
        } else {
            1.571
        }
    })
}

#[test]
fn a_chain_of_landing_places_is_one_symbol() {
    // A strip of landing places from 4.9 to 5.7, cut into eight sets of 0.1 each (one per θ
    // range): 100 samples per set, so a radius ε/2 = 0.16 holds about 300.
    let sets: Vec<Array2<f64>> = (0..8)
        .map(|k| strip(100, 4.9 + 0.1 * k as f64, 5.0 + 0.1 * k as f64))
        .collect();
    let views: Vec<_> = sets.iter().map(|s| s.view()).collect();
    let chained = situation_merger(0.32, 100).unwrap();
    assert_eq!(
        chained.groups(&views).unwrap(),
        vec![(0..8).collect::<Vec<_>>()]
    );
    // By distance alone the strip splits: the first set is within ε/2 of the next one only.
    let apart = SituationMerger::new(0.32).unwrap().groups(&views).unwrap();
    assert!(apart.len() >= 3, "{apart:?}");
}

#[test]
fn the_chain_needs_density_and_keeps_places_a_scale_apart() {
    let chained = situation_merger(0.32, 10).unwrap();
    // Two places one ε apart, nothing between them: two symbols.
    let here = lying(1_000, 0.0, 0.0);
    let there = lying(1_000, 0.32, 0.5);
    assert_eq!(
        chained.groups(&[here.view(), there.view()]).unwrap(),
        vec![vec![0], vec![1]]
    );
    // Two places 0.6 apart (y = 0.3 and 0.9) with three stray samples between them, 0.15
    // apart: the middle stray has three neighbours, no core point, so it bridges nothing (the
    // strays near each place are that place's edge).
    let far = lying(1_000, 0.6, 0.5);
    let strays = Array2::from_shape_fn((3, 2), |(i, c)| {
        if c == 0 {
            0.3 + 0.15 * (i as f64 + 1.0)
        } else {
            1.571
        }
    });
    let groups = chained
        .groups(&[here.view(), strays.view(), far.view()])
        .unwrap();
    assert_eq!(groups.len(), 2, "{groups:?}");
    assert!(
        groups.iter().all(|g| !(g.contains(&0) && g.contains(&2))),
        "{groups:?}"
    );
}

#[test]
fn a_chain_without_samples_is_refused() {
    assert!(situation_merger(0.32, 0).is_err());
    assert!(situation_merger(f64::NAN, 5).is_err());
}

#[test]
fn one_situation_split_by_complete_linkage_is_joined_by_its_pooled_samples() {
    // A at 0 and B at 0.15 are one group (W₁ 0.15 ≤ ε/2 = 0.16). C at −0.05 is 0.05 from A
    // but 0.20 from B, so complete linkage starts a second group for it; its samples lie
    // 0.125 from the first group's pooled ones (half 0.05 away, half 0.20): one situation.
    let merger = SituationMerger::new(0.32).unwrap();
    let (a, b, c) = (
        lying(100, 0.0, 0.1),
        lying(100, 0.15, 0.1),
        lying(10, -0.05, 0.1),
    );
    let groups = merger.groups(&[a.view(), b.view(), c.view()]).unwrap();
    assert_eq!(groups, vec![vec![0, 1, 2]]);
    // Moved to −0.10 it is 0.175 from the pooled group (0.10 and 0.25 away): two symbols.
    let far = lying(10, -0.10, 0.1);
    let groups = merger.groups(&[a.view(), b.view(), far.view()]).unwrap();
    assert_eq!(groups, vec![vec![0, 1], vec![2]]);
}
