//! An operator's θ range narrowed to where its tries had the partition's outcomes.
//!
//! A partition's θ range is cut where the skill's tries change outcome over all its start
//! states, and the θ search reads only the partition's own samples. An operator stands for
//! some of those start states (a symbol combination), and from there the effect may stop a
//! little inside the range: on the catapult at 10⁶ shots, the third shot's range for "knock
//! down wall 3" began at θ = 0.9955 while, with walls 1 and 2 down, the wall falls only from
//! θ ≈ 0.9958; the tries from those states in the sliver between did nothing (they belong to
//! another partition), the operator was right to say 0.997, and a plan run with θ drawn from
//! the whole range failed 3 times in 1,000.
//!
//! [`narrow_to_tries`] moves a face of the range inward when the tries it leaves out had one
//! of the partition's outcomes significantly less often than the tries it keeps: the Wilson
//! upper confidence bound (z = [`Z`]) of the share left out lies below the Wilson lower bound
//! of the share kept. Of such cuts, the one whose kept share has the highest lower bound is
//! taken. A run of failures at an edge is cut off; scattered failures inside the range are
//! not, and neither is a narrow lucky window (two successes of two beside 7 of 22 do not
//! differ at this confidence). The new face is the θ of the outermost try kept, as the θ
//! search's own trim does (`intersect::BoostedThetaSearch::trim_to_samples`). With every try
//! a success nothing moves.
//!
//! # Example
//!
//! Tries at θ = 0, 0.01, …, 0.99; the first five did something else:
//!
//! ```
//! use density::narrow::narrow_to_tries;
//! use pamdp_core::ThetaRange;
//!
//! let range = ThetaRange::interval(0.0, 1.0).unwrap();
//! let tries: Vec<(Vec<f64>, bool)> = (0..100).map(|i| (vec![i as f64 / 100.0], i >= 5)).collect();
//! let narrowed = narrow_to_tries(&range, &tries).expect("the failing edge is cut off");
//! assert_eq!(narrowed.lower(), &[0.05]);
//! assert_eq!(narrowed.upper(), &[1.0]);
//! // Scattered failures stay inside.
//! let scattered: Vec<(Vec<f64>, bool)> =
//!     (0..100).map(|i| (vec![i as f64 / 100.0], i % 10 != 3)).collect();
//! assert!(narrow_to_tries(&range, &scattered).is_none());
//! ```

use pamdp_core::ThetaRange;

/// The normal quantile of the one-sided 99.5 % Wilson bound.
pub const Z: f64 = 2.576;

/// The Wilson score lower bound of a share `hits / n` at z = [`Z`] (0 for n = 0).
pub fn wilson_lower(hits: usize, n: usize) -> f64 {
    wilson(hits, n).0
}

/// The Wilson score upper bound of a share `hits / n` at z = [`Z`] (1 for n = 0).
pub fn wilson_upper(hits: usize, n: usize) -> f64 {
    wilson(hits, n).1
}

fn wilson(hits: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let n = n as f64;
    let p = hits as f64 / n;
    let z2 = Z * Z;
    let centre = p + z2 / (2.0 * n);
    let spread = Z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let scale = 1.0 + z2 / n;
    (
        ((centre - spread) / scale).max(0.0),
        ((centre + spread) / scale).min(1.0),
    )
}

/// `range` with faces moved inward to where the tries (θ, whether one of the partition's
/// outcomes followed) succeeded, or `None` when no face moves (see the module docs). Tries
/// outside `range` are not read; a try's θ must have the range's dimension (others are not
/// read). Greedy: each round moves the one face whose kept tries' share has the highest lower
/// bound among the cuts that pass the test (and raise that bound), until none does; at least
/// two distinct θ values stay on every dimension.
pub fn narrow_to_tries(range: &ThetaRange, tries: &[(Vec<f64>, bool)]) -> Option<ThetaRange> {
    let d = range.dim();
    if d == 0 {
        return None;
    }
    let mut lower = range.lower().to_vec();
    let mut upper = range.upper().to_vec();
    let inside = |t: &[f64], lo: &[f64], hi: &[f64]| {
        t.len() == d
            && t.iter()
                .zip(lo.iter().zip(hi))
                .all(|(&v, (&l, &h))| l <= v && v <= h)
    };
    let mut moved = false;
    loop {
        let kept: Vec<&(Vec<f64>, bool)> = tries
            .iter()
            .filter(|(t, _)| inside(t, &lower, &upper))
            .collect();
        let hits = kept.iter().filter(|(_, ok)| *ok).count();
        let mut best = (wilson_lower(hits, kept.len()), None);
        for k in 0..d {
            let mut order: Vec<(f64, bool)> = kept.iter().map(|(t, ok)| (t[k], *ok)).collect();
            order.sort_by(|a, b| a.0.total_cmp(&b.0));
            for side in [Side::Lower, Side::Upper] {
                if let Some((score, at)) = best_cut(&order, hits, side)
                    && score > best.0
                {
                    best = (score, Some((k, side, at)));
                }
            }
        }
        let Some((k, side, at)) = best.1 else {
            break;
        };
        match side {
            Side::Lower => lower[k] = at,
            Side::Upper => upper[k] = at,
        }
        moved = true;
    }
    if !moved {
        return None;
    }
    ThetaRange::new(lower, upper).ok()
}

#[derive(Clone, Copy)]
enum Side {
    Lower,
    Upper,
}

/// The best cut of one face over tries sorted by θ on that dimension: the lower bound of the
/// kept tries' share and the θ of the outermost kept one. A cut falls between distinct θ
/// values, keeps at least two distinct values, and leaves out tries whose share's upper bound
/// lies below the kept share's lower bound.
fn best_cut(order: &[(f64, bool)], hits: usize, side: Side) -> Option<(f64, f64)> {
    let n = order.len();
    let at = |i: usize| match side {
        Side::Lower => order[i],
        Side::Upper => order[n - 1 - i],
    };
    let mut best: Option<(f64, f64)> = None;
    let mut out_hits = 0;
    for m in 1..n {
        out_hits += usize::from(at(m - 1).1);
        // Between distinct values only, and two distinct values left.
        if at(m).0 == at(m - 1).0 || at(m).0 == at(n - 1).0 {
            continue;
        }
        let score = wilson_lower(hits - out_hits, n - m);
        if wilson_upper(out_hits, m) >= score {
            continue;
        }
        if best.is_none_or(|(b, _)| score > b) {
            best = Some((score, at(m).0));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn line(n: usize, ok: impl Fn(usize) -> bool) -> Vec<(Vec<f64>, bool)> {
        (0..n).map(|i| (vec![i as f64 / n as f64], ok(i))).collect()
    }

    /// Wilson (1927, "Probable inference, the law of succession, and statistical inference",
    /// JASA 22): (p + z²/2n − z·√(p(1−p)/n + z²/4n²)) / (1 + z²/n), the values computed by
    /// hand from it (Python's `math` module, z = 2.576).
    #[test]
    fn wilson_bound_matches_the_closed_form() {
        assert_eq!(wilson_lower(0, 0), 0.0);
        assert!(wilson_lower(0, 10) < 1e-12);
        assert!((wilson_lower(50, 100) - 0.375_271_874_311_742_4).abs() < 1e-12);
        assert!((wilson_lower(2608, 2616) - 0.992_635_785_568_212_1).abs() < 1e-12);
        // p = 1: n / (n + z²).
        let n = 2600.0;
        assert!((wilson_lower(2600, 2600) - n / (n + Z * Z)).abs() < 1e-12);
        // The upper bound mirrors the lower one.
        assert!((wilson_upper(50, 100) - (1.0 - wilson_lower(50, 100))).abs() < 1e-12);
        assert!((wilson_upper(8, 2616) - (1.0 - wilson_lower(2608, 2616))).abs() < 1e-12);
        assert_eq!(wilson_upper(0, 0), 1.0);
        // Rises with n at a fixed share, and with the share at a fixed n.
        assert!(wilson_lower(90, 100) < wilson_lower(900, 1000));
        assert!(wilson_lower(80, 100) < wilson_lower(90, 100));
    }

    #[test]
    fn failing_edges_are_cut_off_on_both_sides() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let tries = line(200, |i| (10..190).contains(&i));
        let r = narrow_to_tries(&range, &tries).unwrap();
        assert_eq!(r.lower(), &[10.0 / 200.0]);
        assert_eq!(r.upper(), &[189.0 / 200.0]);
    }

    #[test]
    fn nothing_moves_when_every_try_succeeded_or_failures_are_scattered() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        assert!(narrow_to_tries(&range, &line(50, |_| true)).is_none());
        assert!(narrow_to_tries(&range, &line(300, |i| i % 5 != 2)).is_none());
        assert!(narrow_to_tries(&range, &[]).is_none());
        assert!(narrow_to_tries(&ThetaRange::empty(), &line(10, |_| true)).is_none());
    }

    /// An edge whose share does not differ from the inside's at this confidence stays: 16 of
    /// 20 beside a 90 % inside. Against an inside that never failed, 10 of 20 goes.
    #[test]
    fn an_edge_moves_only_where_it_is_significantly_worse() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let tries = line(200, |i| if i < 20 { i % 5 != 1 } else { i % 10 != 3 });
        assert!(narrow_to_tries(&range, &tries).is_none());
        let tries = line(200, |i| i >= 20 || i % 2 == 0);
        let r = narrow_to_tries(&range, &tries).unwrap();
        assert!(r.lower()[0] > 0.0 && r.lower()[0] <= 20.0 / 200.0);
    }

    /// Two successes of two at the edge beside 7 of 22 (the lucky window of a noisy world)
    /// are not evidence enough to narrow the range to them.
    #[test]
    fn a_narrow_lucky_window_is_not_taken() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        let tries = line(24, |i| i < 2 || (i % 3 == 0 && i < 23));
        assert!(narrow_to_tries(&range, &tries).is_none());
    }

    #[test]
    fn two_distinct_values_always_stay() {
        let range = ThetaRange::interval(0.0, 1.0).unwrap();
        // One success among failures: the range does not shrink to a point.
        let tries = line(6, |i| i == 5);
        let r = narrow_to_tries(&range, &tries).unwrap_or(range);
        assert!(r.upper()[0] > r.lower()[0]);
    }

    #[test]
    fn each_dimension_is_narrowed_on_its_own() {
        let range = ThetaRange::new(vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
        let mut tries = Vec::new();
        for i in 0..40 {
            for j in 0..40 {
                let (a, b) = (i as f64 / 40.0, j as f64 / 40.0);
                tries.push((vec![a, b], b < 0.9));
            }
        }
        let r = narrow_to_tries(&range, &tries).unwrap();
        assert_eq!(r.lower(), &[0.0, 0.0]);
        assert_eq!(r.upper(), &[1.0, 35.0 / 40.0]);
    }

    #[test]
    fn tries_outside_the_range_or_of_another_dimension_are_not_read() {
        let range = ThetaRange::interval(0.2, 0.8).unwrap();
        let mut tries = line(100, |i| (20..=80).contains(&i));
        tries.push((vec![0.5, 0.5], false));
        assert!(narrow_to_tries(&range, &tries).is_none());
    }
}
