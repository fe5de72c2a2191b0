//! One situation, one symbol: the default symbol merger at 10,000 samples.
#![allow(clippy::unwrap_used)]

use ndarray::Array2;
use parasym::pipeline::{KsMerger, SituationMerger, SymbolMerger};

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
