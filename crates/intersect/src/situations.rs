//! Inter(o_i, θ, o_j, Z) per situation Z, estimated from a skill's own tries, and the θ box
//! around Definition 4's argmax for each situation where it reaches a target.
//!
//! A skill o_i was tried many times, each try at a θ, from a start state, and each try either
//! reached a *target* or not: the goal region of a plan, or the run region of a next skill o_j
//! (a *hit*). The tries are grouped into *situations* by the caller (start states in one
//! combination of symbols, say): each situation is a start distribution Z of Definition 2, and
//! the share of its tries that hit, as a function of θ, is the paper's
//! `Inter(o_i, θ, o_j, Z)` (Definition 3, Eq. 1) on data. For each situation:
//!
//! 1. a situation needs at least [`SituationParams::min_hits`] tries that hit;
//! 2. for a skill with θ, the situation's tries are split in two folds, alternately (every other
//!    try); on one fold, Inter(θ) is the kernel mean of the hits and the box around its argmax
//!    (Definition 4's θ) where it stays high is found on Lemma 1's grid ([`high_box`]), so that
//!    the grid maximum is within ε of the curve's; the box is then judged by the other fold's
//!    tries inside it, which took no part in choosing it. Both ways round, and the box whose
//!    held-out tries give the higher [`lower_bound`] is kept ([`reach_in`]). A box chosen where
//!    a few tries happened to succeed would otherwise be judged by the very tries that chose it;
//! 3. for a skill without θ nothing is chosen, and the share of all the situation's tries is an
//!    honest estimate ([`unparameterized`]);
//! 4. the probability is the posterior mean of the judging tries under Jeffreys' prior,
//!    `(hits + ½)/(tries + 1)`, each try weighted for the tries it stands for ([`estimate`]);
//!    a box whose lower bound (mean less two standard errors, [`lower_bound`]) is under
//!    [`SituationParams::min_probability`] is left out ([`situation_boxes`]).
//!
//! The result per situation is a [`Reached`]: the box, the tries inside it (of both folds), the
//! weight and probability it rests on, its lower bound, and Lemma 1's K̂ and Δ of the search.
//! What an operator then makes of it (its symbols and outcomes) is the caller's.
//!
//! # Example
//!
//! A skill with θ ∈ [0, 1] is tried from two situations. From situation `"near"`, a try reaches
//! the target when θ lies in [0.4, 0.6]; from `"far"`, no try does.
//!
//! ```
//! use intersect::situations::{SituationParams, Tries, situation_boxes};
//! use pamdp_core::ParameterSpace;
//!
//! # fn main() -> intersect::Result<()> {
//! let space = ParameterSpace::new([("theta", 0.0, 1.0)])?;
//! // 400 tries: the even ones from "near", the odd ones from "far", θ spread over [0, 1].
//! let theta: Vec<Vec<f64>> = (0..400).map(|k| vec![((k / 2) as f64 + 0.5) / 200.0]).collect();
//! let rows: Vec<&[f64]> = theta.iter().map(Vec::as_slice).collect();
//! let weight = vec![1.0; 400];
//! let hit: Vec<bool> = (0..400)
//!     .map(|k| k % 2 == 0 && (0.4..=0.6).contains(&theta[k][0]))
//!     .collect();
//! let tries = Tries::new(&rows, &weight, &hit)?;
//! let situations = vec![
//!     ("far", (0..400).filter(|k| k % 2 == 1).collect::<Vec<usize>>()),
//!     ("near", (0..400).filter(|k| k % 2 == 0).collect()),
//! ];
//! let found = situation_boxes(&tries, situations, &space, &SituationParams::default())?;
//!
//! // Only "near" reaches the target, in a box inside the window around its middle.
//! assert_eq!(found.len(), 1);
//! let (situation, reached) = &found[0];
//! assert_eq!(*situation, "near");
//! assert!(reached.range.lower()[0] >= 0.35 && reached.range.upper()[0] <= 0.65);
//! assert!(reached.range.contains(&[0.5]));
//! // Almost every held-out try inside the box hit, and the bound lies below the mean.
//! assert!(reached.probability > 0.8);
//! assert!(reached.lower < reached.probability && reached.lower >= 0.25);
//! assert!(reached.lipschitz.is_some());
//! # Ok(()) }
//! ```

use ndarray::Array2;
use pamdp_core::{ParameterSpace, ThetaRange};
use serde::{Deserialize, Serialize};

use crate::region::{RegionParams, high_box};
use crate::{Error, Result};

/// A skill's tries as the estimator reads them: per try, its θ, the weight (how many tries of
/// the data it stands for) and whether it hit the target.
#[derive(Clone, Copy, Debug)]
pub struct Tries<'a> {
    theta: &'a [&'a [f64]],
    weight: &'a [f64],
    hit: &'a [bool],
}

impl<'a> Tries<'a> {
    /// The tries whose θs are `theta`, weights `weight` and hits `hit` (one entry per try each).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless the three have one length.
    pub fn new(theta: &'a [&'a [f64]], weight: &'a [f64], hit: &'a [bool]) -> Result<Self> {
        for (what, got) in [("try weights", weight.len()), ("try hits", hit.len())] {
            if got != theta.len() {
                return Err(Error::DimensionMismatch {
                    what: what.into(),
                    expected: theta.len(),
                    got,
                });
            }
        }
        Ok(Self { theta, weight, hit })
    }

    /// The number of tries.
    pub fn len(&self) -> usize {
        self.theta.len()
    }

    /// Whether there are no tries.
    pub fn is_empty(&self) -> bool {
        self.theta.is_empty()
    }

    /// The number of tries that hit.
    pub fn hits(&self) -> usize {
        self.hit.iter().filter(|&&h| h).count()
    }

    /// Try `i`'s θ.
    pub fn theta(&self, i: usize) -> &'a [f64] {
        self.theta[i]
    }

    /// Try `i`'s weight.
    pub fn weight(&self, i: usize) -> f64 {
        self.weight[i]
    }

    /// Whether try `i` hit.
    pub fn hit(&self, i: usize) -> bool {
        self.hit[i]
    }
}

/// Settings of [`situation_boxes`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SituationParams {
    /// The θ box search ([`high_box`]; its ε is Lemma 1's target).
    pub region: RegionParams,
    /// A situation needs at least this many tries that hit. Default 2.
    pub min_hits: usize,
    /// A box whose lower bound ([`lower_bound`]) is below this is left out. Default 0.25 (the
    /// paper's least probability of an operator worth planning with).
    pub min_probability: f64,
}

impl Default for SituationParams {
    fn default() -> Self {
        Self {
            region: RegionParams::default(),
            min_hits: 2,
            min_probability: 0.25,
        }
    }
}

/// Where a situation's tries reach the target.
#[derive(Clone, Debug, PartialEq)]
pub struct Reached {
    /// The θ box (the empty range for a skill without θ).
    pub range: ThetaRange,
    /// The situation's tries inside the box (of both folds), ascending.
    pub rows: Vec<usize>,
    /// The weight of the tries the probability rests on (the judging fold's inside the box,
    /// for a skill with θ).
    pub tries: f64,
    /// The posterior mean of a hit ([`estimate`]).
    pub probability: f64,
    /// [`lower_bound`] of `probability` over `tries`.
    pub lower: f64,
    /// Lemma 1's K̂ and Δ (in units of the range's width) of the θ search; `None` without θ.
    pub lipschitz: Option<(f64, f64)>,
}

/// For each situation (a key and its tries' rows, in the caller's order) with at least
/// [`SituationParams::min_hits`] tries that hit, the box [`reach_in`] finds, when its lower
/// bound reaches [`SituationParams::min_probability`] (the bound never exceeds the mean), in
/// the situations' order. Empty when fewer tries hit in all.
///
/// # Errors
/// The errors of [`high_box`] (settings out of their domain, non-finite θ).
pub fn situation_boxes<K>(
    tries: &Tries<'_>,
    situations: impl IntoIterator<Item = (K, Vec<usize>)>,
    space: &ParameterSpace,
    params: &SituationParams,
) -> Result<Vec<(K, Reached)>> {
    let mut out = Vec::new();
    if tries.hits() < params.min_hits {
        return Ok(out);
    }
    for (situation, rows) in situations {
        if rows.iter().filter(|&&i| tries.hit(i)).count() < params.min_hits {
            continue;
        }
        let Some(reached) = reach_in(tries, &rows, space, &params.region)? else {
            continue;
        };
        if reached.lower < params.min_probability {
            continue;
        }
        out.push((situation, reached));
    }
    Ok(out)
}

/// The box of Θ (`space`) where the tries `rows` of one situation reach the target (module
/// docs, steps 2–4): found on one fold and judged by the other, both ways round, the one with
/// the higher held-out lower bound kept. For a skill without θ, [`unparameterized`]. `None`
/// when no fold finds a box its other fold has weight in.
///
/// # Errors
/// The errors of [`high_box`].
pub fn reach_in(
    tries: &Tries<'_>,
    rows: &[usize],
    space: &ParameterSpace,
    region: &RegionParams,
) -> Result<Option<Reached>> {
    let d = space.dim();
    if d == 0 {
        return Ok(unparameterized(tries, rows));
    }
    // Two folds of the situation's tries, alternately: the box found on one is judged by the
    // other, whose tries took no part in choosing it.
    let folds: [Vec<usize>; 2] = [
        rows.iter().copied().step_by(2).collect(),
        rows.iter().copied().skip(1).step_by(2).collect(),
    ];
    let mut best: Option<(f64, Reached)> = None;
    for (chosen, judge) in [(&folds[0], &folds[1]), (&folds[1], &folds[0])] {
        if chosen.is_empty() || judge.is_empty() {
            continue;
        }
        let theta = Array2::from_shape_fn((chosen.len(), d), |(r, k)| {
            tries.theta(chosen[r]).get(k).copied().unwrap_or(0.0)
        });
        let values: Vec<f64> = chosen
            .iter()
            .map(|&i| f64::from(u8::from(tries.hit(i))))
            .collect();
        let Some(found) = high_box(theta.view(), &values, space.bounds(), region)? else {
            continue;
        };
        let in_box = |fold: &[usize]| -> Vec<usize> {
            fold.iter()
                .copied()
                .filter(|&i| found.theta_box.contains(tries.theta(i)))
                .collect()
        };
        let judged = in_box(judge);
        let Some((probability, weight)) = estimate(tries, &judged) else {
            continue;
        };
        // The fold whose box the other fold judges best, by a lower confidence bound: a box
        // that few held-out tries support is not preferred for its luck.
        let lower = lower_bound(probability, weight);
        if best.as_ref().is_none_or(|(b, _)| lower > *b) {
            let mut inside = in_box(rows);
            inside.sort_unstable();
            best = Some((
                lower,
                Reached {
                    range: found.theta_box.clone(),
                    rows: inside,
                    tries: weight,
                    probability,
                    lower,
                    lipschitz: Some((found.lipschitz, found.delta)),
                },
            ));
        }
    }
    Ok(best.map(|(_, r)| r))
}

/// What a skill without θ reaches from the tries `rows`: nothing is chosen, so the tries' own
/// share is an honest estimate; the range is empty and all of `rows` are inside. `None` for no
/// weight.
pub fn unparameterized(tries: &Tries<'_>, rows: &[usize]) -> Option<Reached> {
    estimate(tries, rows).map(|(probability, weight)| Reached {
        range: ThetaRange::empty(),
        rows: rows.to_vec(),
        tries: weight,
        probability,
        lower: lower_bound(probability, weight),
        lipschitz: None,
    })
}

/// A lower confidence bound of a posterior mean `p` over `weight` tries:
/// `p − 2·√(p(1 − p)/(weight + 1))`.
pub fn lower_bound(p: f64, weight: f64) -> f64 {
    p - 2.0 * (p * (1.0 - p) / (weight + 1.0)).sqrt()
}

/// The posterior mean of a hit over the tries `rows` (each counted for its weight) under
/// Jeffreys' prior, `(hits + ½)/(weight + 1)`, and the tries' weight; `None` for no weight.
pub fn estimate(tries: &Tries<'_>, rows: &[usize]) -> Option<(f64, f64)> {
    let weight: f64 = rows.iter().map(|&i| tries.weight(i)).sum();
    let hits: f64 = rows
        .iter()
        .filter(|&&i| tries.hit(i))
        .map(|&i| tries.weight(i))
        .sum();
    (weight > 0.0).then(|| ((hits + 0.5) / (weight + 1.0), weight))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    fn space1() -> ParameterSpace {
        ParameterSpace::new([("theta", 0.0, 1.0)]).unwrap()
    }

    #[test]
    fn tries_of_unequal_lengths_are_refused() {
        let theta = [[0.5].as_slice()];
        assert!(matches!(
            Tries::new(&theta, &[1.0, 1.0], &[true]),
            Err(Error::DimensionMismatch {
                expected: 1,
                got: 2,
                ..
            })
        ));
        assert!(Tries::new(&theta, &[1.0], &[]).is_err());
        let tries = Tries::new(&theta, &[2.0], &[true]).unwrap();
        assert_eq!((tries.len(), tries.hits(), tries.weight(0)), (1, 1, 2.0));
    }

    #[test]
    fn the_estimate_is_jeffreys_posterior_mean_over_weights() {
        let theta = [[].as_slice(); 4];
        let tries = Tries::new(&theta, &[1.0, 3.0, 2.0, 0.0], &[true, false, true, true]).unwrap();
        // Hits weigh 1 + 2 = 3 of 6: (3 + ½)/(6 + 1) = 0.5.
        assert_eq!(estimate(&tries, &[0, 1, 2]), Some((0.5, 6.0)));
        // One try of weight 1 that hit: (1 + ½)/(1 + 1) = 0.75.
        assert_eq!(estimate(&tries, &[0]), Some((0.75, 1.0)));
        // No weight, no estimate.
        assert_eq!(estimate(&tries, &[3]), None);
        assert_eq!(estimate(&tries, &[]), None);
    }

    #[test]
    fn the_lower_bound_is_two_standard_errors_below() {
        // p = 0.75 over one try: 0.75 − 2·√(0.1875/2) = 0.1376…
        let l = lower_bound(0.75, 1.0);
        assert!((l - (0.75 - 2.0 * (0.1875f64 / 2.0).sqrt())).abs() < 1e-15);
        assert!((l - 0.137_627).abs() < 1e-6);
        // Certain outcomes have no spread; more tries bring the bound up to the mean.
        assert_eq!(lower_bound(1.0, 5.0), 1.0);
        assert_eq!(lower_bound(0.0, 5.0), 0.0);
        assert!(lower_bound(0.5, 10.0) < lower_bound(0.5, 1000.0));
        assert!(lower_bound(0.5, 1000.0) < 0.5);
    }

    #[test]
    fn without_theta_all_the_situation_s_tries_count() {
        let theta = [[].as_slice(); 5];
        let hit = [true, true, false, true, false];
        let tries = Tries::new(&theta, &[1.0; 5], &hit).unwrap();
        let space = ParameterSpace::none();
        let r = reach_in(&tries, &[0, 1, 2], &space, &RegionParams::default())
            .unwrap()
            .unwrap();
        assert_eq!(r.range, ThetaRange::empty());
        assert_eq!(r.rows, vec![0, 1, 2]);
        // (2 + ½)/(3 + 1) = 0.625.
        assert_eq!((r.probability, r.tries), (0.625, 3.0));
        assert_eq!(r.lower, lower_bound(0.625, 3.0));
        assert_eq!(r.lipschitz, None);
        assert_eq!(unparameterized(&tries, &[0, 1, 2]), Some(r));
    }

    #[test]
    fn too_few_hits_give_no_box() {
        let theta = [[].as_slice(); 3];
        let tries = Tries::new(&theta, &[1.0; 3], &[true, false, false]).unwrap();
        let space = ParameterSpace::none();
        let params = SituationParams::default();
        // One hit in all, under min_hits = 2.
        let found = situation_boxes(&tries, [((), vec![0, 1, 2])], &space, &params).unwrap();
        assert!(found.is_empty());
        // With min_hits 1 the situation is a candidate, but (1 + ½)/4 = 0.375 has a lower
        // bound of 0.375 − 2·√(0.234375/4) < 0.25.
        let params = SituationParams {
            min_hits: 1,
            ..params
        };
        let found = situation_boxes(&tries, [((), vec![0, 1, 2])], &space, &params).unwrap();
        assert!(found.is_empty());
    }

    #[test]
    fn situations_keep_their_order_and_keys() {
        // Skill without θ: situation "a" hits 4 of 4, "b" 0 of 4, "c" 3 of 4.
        let theta = [[].as_slice(); 12];
        let hit: Vec<bool> = (0..12).map(|k| k < 4 || (8..11).contains(&k)).collect();
        let tries = Tries::new(&theta, &[1.0; 12], &hit).unwrap();
        let situations = vec![
            ("c", (8..12).collect::<Vec<_>>()),
            ("b", (4..8).collect()),
            ("a", (0..4).collect()),
        ];
        let space = ParameterSpace::none();
        let found =
            situation_boxes(&tries, situations, &space, &SituationParams::default()).unwrap();
        let keys: Vec<&str> = found.iter().map(|(k, _)| *k).collect();
        assert_eq!(keys, ["c", "a"]);
        // "c": (3 + ½)/5 = 0.7; "a": (4 + ½)/5 = 0.9.
        assert!((found[0].1.probability - 0.7).abs() < 1e-15);
        assert!((found[1].1.probability - 0.9).abs() < 1e-15);
    }

    #[test]
    fn the_box_lies_where_the_tries_hit_and_is_judged_on_held_out_tries() {
        // 200 tries over θ ∈ [0, 1]; those in [0.2, 0.4] hit.
        let theta: Vec<Vec<f64>> = (0..200).map(|k| vec![(k as f64 + 0.5) / 200.0]).collect();
        let rows: Vec<&[f64]> = theta.iter().map(Vec::as_slice).collect();
        let hit: Vec<bool> = theta.iter().map(|t| (0.2..=0.4).contains(&t[0])).collect();
        let tries = Tries::new(&rows, &[1.0; 200], &hit).unwrap();
        let all: Vec<usize> = (0..200).collect();
        let r = reach_in(&tries, &all, &space1(), &RegionParams::default())
            .unwrap()
            .unwrap();
        assert!(r.range.contains(&[0.3]), "{:?}", r.range);
        assert!(
            r.range.lower()[0] >= 0.15 && r.range.upper()[0] <= 0.45,
            "{:?}",
            r.range
        );
        // The rows are every try inside the box, ascending.
        let inside: Vec<usize> = all
            .iter()
            .copied()
            .filter(|&i| r.range.contains(&theta[i]))
            .collect();
        assert_eq!(r.rows, inside);
        // The weight judged is one fold's share of the box: about half its tries.
        let half = r.rows.len() as f64 / 2.0;
        assert!((r.tries - half).abs() <= 1.0, "{} vs {}", r.tries, half);
        // And the estimate is the judging fold's.
        let judging: Vec<usize> = [0usize, 1]
            .iter()
            .map(|&start| {
                r.rows
                    .iter()
                    .copied()
                    .filter(|i| i % 2 == start)
                    .collect::<Vec<_>>()
            })
            .find(|f| estimate(&tries, f).map(|e| e.0) == Some(r.probability))
            .expect("one fold gives the probability");
        assert_eq!(estimate(&tries, &judging).unwrap().1, r.tries);
        assert_eq!(r.lower, lower_bound(r.probability, r.tries));
        let (k, delta) = r.lipschitz.unwrap();
        assert!(k > 0.0 && delta > 0.0);
    }
}
