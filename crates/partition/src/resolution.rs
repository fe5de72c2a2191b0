//! The clustering scale of each state variable, read off the data: the rule `parasym learn`
//! uses when no ε is given.
//!
//! Skills that reach subgoals leave each variable at a few values — a wall standing or lying,
//! a door open or shut, a cup on the shelf or in the machine — each spread by a little noise.
//! Sorted, a variable's values then show two kinds of gaps: small ones between neighbours of
//! one situation, and large ones between situations. The rule finds where the kinds meet:
//!
//! 1. take the variable's values (`parasym` gives every next state of an execution and every
//!    episode's first state) and sort them;
//! 2. keep the gaps between consecutive values that have at least `min_side` values on each
//!    side (so a handful of stray values at either end cannot make a situation of their own);
//! 3. sort those gaps from the largest down, G₁ ≥ G₂ ≥ …, and find the largest jump
//!    Gₖ / Gₖ₊₁ among the first [`ResolutionParams::max_situations`]; gaps that are exactly
//!    zero (repeated values, as a deterministic simulator gives) count as the smallest, and so
//!    do gaps under [`ResolutionParams::min_fraction`] of the variable's range (0 by default:
//!    set it to make a pixel of jitter in a game rendered on a pixel grid no situation);
//!    a jump down to exactly zero, Gₖ₊₁ = 0, counts only when Gₖ is at least
//!    [`ResolutionParams::grid_fraction`] of the range: values that repeat exactly on a finer
//!    grid than that are a measurement grid (pixels, encoder ticks), each situation spread over
//!    a few grid steps, and the other jumps decide;
//! 4. when that jump is at least [`ResolutionParams::min_ratio`], the variable has situations,
//!    and its resolution is Gₖ / 2: half the narrowest gap between two situations, well above
//!    the widest gap within one. Otherwise the variable varies continuously (or not at all) and
//!    has no situations of its own: its resolution is `None`.
//!
//! 5. a robot's data breaks step 4's premise: a skill that misses leaves its object anywhere
//!    along the way, so between a start spot and a goal spot lies a continuous spread whose
//!    many small gaps hide the jump. When step 4 finds no situations, the gaps are read
//!    against their neighbourhood instead ([`density_gaps`]): a gap counts as a boundary
//!    between situations when it is at least [`ResolutionParams::local_ratio`] times the mean
//!    spacing of the [`ResolutionParams::local_window`] values beside it, on its sparser side,
//!    and at least [`ResolutionParams::min_boundary_fraction`] of the range, with
//!    [`ResolutionParams::min_boundary_side`] values on each side. The resolution is half the
//!    narrowest such boundary: a dense spot (a start spot, a goal reached) is its own
//!    situation, and the spread beside it, whose spacing lies far below the resolution, holds
//!    together as another.
//!
//! Scaling each variable by its resolution and clustering with ε = 1 then separates exactly
//! the situations the gaps show, whatever the variables' units.

use serde::{Deserialize, Serialize};

use crate::{PartitionError, Result};

/// Settings of the resolution rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResolutionParams {
    /// A gap counts only with at least this many values on each side (the DBSCAN
    /// `min_samples` of the clustering the resolution feeds is a good choice).
    pub min_side: usize,
    /// The jump Gₖ / Gₖ₊₁ that marks the boundary between gaps between situations and gaps
    /// within one. For values drawn uniformly at random the jump among the largest spacings
    /// stays far below 4.
    pub min_ratio: f64,
    /// At most this many situations per variable are looked for (the first jumps examined).
    pub max_situations: usize,
    /// Gaps under this fraction of the variable's range count as no gap: two values that
    /// close are one situation. Default 0 (off): on the random chain worlds of the test tools
    /// a floor of 0.005 merged situations whose modes lie a few percent of the range apart,
    /// and four of ten plans that worked without it failed.
    pub min_fraction: f64,
    /// A jump from a gap down to exact repeats (Gₖ₊₁ = 0) marks situations only when Gₖ is at
    /// least this fraction of the variable's range. Default 0.005 (1/200). A game rendered on a
    /// pixel grid repeats each pixel row exactly, and a situation's jitter of a pixel or two
    /// then looks like the narrowest gap between exact situations (the Treasure Game's
    /// `playery`: 1 pixel in a range of 533); a grid world whose cells lie a few percent of
    /// the range apart keeps them. Unlike `min_fraction` it leaves every other gap alone, so
    /// data without exact repeats (the catapult, the chain worlds) is not touched.
    pub grid_fraction: f64,
    /// Step 5: a gap is a boundary when it is at least this many times the mean spacing of the
    /// values beside it (on its sparser side). Default 8: in a uniform spread a gap is that
    /// much above the mean spacing about once in 3,000 gaps.
    #[serde(default = "defaults::local_ratio")]
    pub local_ratio: f64,
    /// Step 5: how many values on each side of a gap give its neighbourhood's spacing.
    /// Default 10.
    #[serde(default = "defaults::local_window")]
    pub local_window: usize,
    /// Step 5: a boundary is at least this fraction of the variable's range. Default 0.02.
    #[serde(default = "defaults::min_boundary_fraction")]
    pub min_boundary_fraction: f64,
    /// Step 5: the fewest values on each side of a boundary. Default 3, so that a goal spot
    /// reached three times in the data is a situation (step 4's `min_side` applies to step 4).
    #[serde(default = "defaults::min_boundary_side")]
    pub min_boundary_side: usize,
}

mod defaults {
    pub(super) fn local_ratio() -> f64 {
        8.0
    }
    pub(super) fn local_window() -> usize {
        10
    }
    pub(super) fn min_boundary_fraction() -> f64 {
        0.02
    }
    pub(super) fn min_boundary_side() -> usize {
        3
    }
}

impl Default for ResolutionParams {
    fn default() -> Self {
        Self {
            min_side: 5,
            min_ratio: 4.0,
            max_situations: 64,
            min_fraction: 0.0,
            grid_fraction: 0.005,
            local_ratio: defaults::local_ratio(),
            local_window: defaults::local_window(),
            min_boundary_fraction: defaults::min_boundary_fraction(),
            min_boundary_side: defaults::min_boundary_side(),
        }
    }
}

impl ResolutionParams {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`PartitionError::InvalidParameter`] for `min_side` or `max_situations` of 0, or a
    /// `min_ratio` that is not finite and above 1.
    pub fn check(&self) -> Result<()> {
        if self.min_side == 0 {
            return Err(PartitionError::invalid("min_side", 0, "must be at least 1"));
        }
        if self.max_situations == 0 {
            return Err(PartitionError::invalid(
                "max_situations",
                0,
                "must be at least 1",
            ));
        }
        if !(0.0..1.0).contains(&self.min_fraction) {
            return Err(PartitionError::invalid(
                "min_fraction",
                self.min_fraction,
                "must be in [0, 1)",
            ));
        }
        if !(0.0..1.0).contains(&self.grid_fraction) {
            return Err(PartitionError::invalid(
                "grid_fraction",
                self.grid_fraction,
                "must be in [0, 1)",
            ));
        }
        for (name, value) in [
            ("min_ratio", self.min_ratio),
            ("local_ratio", self.local_ratio),
        ] {
            if !(value.is_finite() && value > 1.0) {
                return Err(PartitionError::invalid(
                    name,
                    value,
                    "must be finite and above 1",
                ));
            }
        }
        for (name, value) in [
            ("local_window", self.local_window),
            ("min_boundary_side", self.min_boundary_side),
        ] {
            if value == 0 {
                return Err(PartitionError::invalid(name, 0, "must be at least 1"));
            }
        }
        if !(0.0..1.0).contains(&self.min_boundary_fraction) {
            return Err(PartitionError::invalid(
                "min_boundary_fraction",
                self.min_boundary_fraction,
                "must be in [0, 1)",
            ));
        }
        Ok(())
    }
}

/// The resolution of one variable from its values (steps 1–4 of the module docs): `Some(r)`
/// when the values fall into separate situations, `None` when they vary continuously or not
/// at all.
///
/// # Errors
/// Bad `params`; [`PartitionError::NonFinite`] for a NaN or infinite value (row = its index).
///
/// ```
/// use partition::{resolution, ResolutionParams};
/// // Three situations (0, 1 and 3), each with a little jitter.
/// let values: Vec<f64> = (0..300)
///     .map(|i| [0.0, 1.0, 3.0][i % 3] + 0.01 * ((i as f64 * 0.618).fract() - 0.5))
///     .collect();
/// let r = resolution(&values, &ResolutionParams::default())?.unwrap();
/// assert!(r > 0.3 && r < 0.55, "half the narrowest gap between situations: {r}");
/// // Values spread evenly have no situations.
/// let even: Vec<f64> = (0..300).map(|i| (i as f64 * 0.618).fract()).collect();
/// assert_eq!(resolution(&even, &ResolutionParams::default())?, None);
/// # Ok::<(), partition::PartitionError>(())
/// ```
pub fn resolution(values: &[f64], params: &ResolutionParams) -> Result<Option<f64>> {
    params.check()?;
    if let Some(row) = values.iter().position(|v| !v.is_finite()) {
        return Err(PartitionError::NonFinite {
            what: "values of a state variable".into(),
            row,
            column: 0,
            value: values[row],
        });
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let m = params.min_side;
    if n < 2 * m {
        return Ok(None);
    }
    // The gap after position i has i + 1 values below and n − i − 1 above.
    let range = v[n - 1] - v[0];
    let floor = params.min_fraction * range;
    let grid = params.grid_fraction * range;
    let mut gaps: Vec<f64> = (m - 1..n - m)
        .map(|i| v[i + 1] - v[i])
        .map(|g| if g < floor { 0.0 } else { g })
        .collect();
    gaps.sort_by(|a, b| b.total_cmp(a));
    let k_max = params.max_situations.min(gaps.len().saturating_sub(1));
    let mut best: Option<(usize, f64)> = None;
    for k in 0..k_max {
        let (big, small) = (gaps[k], gaps[k + 1]);
        if big <= 0.0 {
            break;
        }
        let ratio = if small > 0.0 {
            big / small
        } else if big >= grid {
            f64::INFINITY
        } else {
            // A measurement grid's step, not a gap between situations.
            break;
        };
        if best.is_none_or(|(_, r)| ratio > r) {
            best = Some((k, ratio));
        }
        if small <= 0.0 {
            break;
        }
    }
    Ok(best
        .filter(|&(_, ratio)| ratio >= params.min_ratio)
        .map(|(k, _)| gaps[k] / 2.0)
        .or_else(|| density_gaps(&v, params)))
}

/// Step 5 of the module docs on sorted values `v`: half the narrowest gap that stands out of
/// its neighbourhood, or `None` when no gap does.
///
/// ```
/// use partition::{ResolutionParams, resolution::density_gaps};
/// // A start spot at 0 (40 values); misses spread over [1, 2], dense near 2 and sparse near
/// // 1 (gaps from 0.0025 up to 0.0975); a goal spot at 2.3 (5 values). The gaps sorted are
/// // 0.96, 0.3, 0.0975, 0.0925, … in small steps: no jump of 4 for step 4, but both
/// // boundaries stand far out of their neighbourhoods.
/// let mut v: Vec<f64> = (0..40).map(|i| 0.001 * f64::from(i)).collect();
/// v.extend((0..=20).rev().map(|i| 2.0 - (f64::from(i) / 20.0).powi(2)));
/// v.extend((0..5).map(|i| 2.3 + 0.001 * f64::from(i)));
/// let r = density_gaps(&v, &ResolutionParams::default()).unwrap();
/// assert!((r - 0.15).abs() < 1e-9, "half the narrower boundary: {r}");
/// assert_eq!(partition::resolution(&v, &ResolutionParams::default())?, Some(r));
/// # Ok::<(), partition::PartitionError>(())
/// ```
pub fn density_gaps(v: &[f64], params: &ResolutionParams) -> Option<f64> {
    let n = v.len();
    let (m, w) = (params.min_boundary_side, params.local_window.max(2));
    if n < 2 * m || m == 0 {
        return None;
    }
    let range = v[n - 1] - v[0];
    let floor = params.min_boundary_fraction * range;
    // The gap after position i has i + 1 values below and n − i − 1 above.
    (m - 1..n - m)
        .filter_map(|i| {
            let gap = v[i + 1] - v[i];
            if gap <= 0.0 || gap < floor {
                return None;
            }
            let lo = (i + 1).saturating_sub(w);
            let hi = (i + w).min(n - 1);
            let left = (v[i] - v[lo]) / (i - lo).max(1) as f64;
            let right = (v[hi] - v[i + 1]) / (hi - i - 1).max(1) as f64;
            (gap >= params.local_ratio * left.max(right)).then_some(gap)
        })
        .reduce(f64::min)
        .map(|g| g / 2.0)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn jittered(centres: &[f64], per: usize, jitter: f64) -> Vec<f64> {
        (0..centres.len() * per)
            .map(|i| centres[i % centres.len()] + jitter * ((i as f64 * 0.618_034).fract() - 0.5))
            .collect()
    }

    #[test]
    fn the_same_situations_in_other_units_give_the_same_resolution_in_those_units() {
        let p = ResolutionParams::default();
        let metres = jittered(&[4.0, 4.3, 5.5], 400, 0.02);
        let km: Vec<f64> = metres.iter().map(|x| x / 1000.0).collect();
        let r_m = resolution(&metres, &p).unwrap().unwrap();
        let r_km = resolution(&km, &p).unwrap().unwrap();
        assert!((r_m / 1000.0 - r_km).abs() < 1e-12, "{r_m} m vs {r_km} km");
        // Half the narrowest gap between situations (4.3 − 4.0 less the jitter).
        assert!((0.13..=0.15).contains(&r_m), "{r_m}");
    }

    #[test]
    fn exact_repeats_are_situations_and_the_narrowest_gap_sets_the_scale() {
        // A grid world's cells: exact values 0.1 apart, except two 0.05 apart.
        let cells = [0.0, 0.1, 0.2, 0.25, 0.5];
        let v = jittered(&cells, 50, 0.0);
        let r = resolution(&v, &ResolutionParams::default())
            .unwrap()
            .unwrap();
        assert!((r - 0.025).abs() < 1e-12, "{r}");
    }

    #[test]
    fn pixel_jitter_is_no_situation() {
        // Three rows of a game 0.3 apart, each rendered at a pixel (1/625) or two off: every
        // value repeats exactly, on a grid of 0.0016.
        let v: Vec<f64> = (0..600)
            .map(|i| [0.0, 0.3, 0.6][i % 3] + [0.0, 0.0016, 0.0032, -0.0016][i % 4])
            .collect();
        let r = resolution(&v, &ResolutionParams::default())
            .unwrap()
            .unwrap();
        assert!((0.14..0.15).contains(&r), "{r}");
        // The range floor, which zeroes every gap under it, reads the same.
        let floor = ResolutionParams {
            min_fraction: 0.005,
            ..ResolutionParams::default()
        };
        let r = resolution(&v, &floor).unwrap().unwrap();
        assert!((0.14..0.15).contains(&r), "{r}");
        // Without the grid rule, each pixel is a situation of its own.
        let no_grid = ResolutionParams {
            grid_fraction: 0.0,
            ..ResolutionParams::default()
        };
        let r = resolution(&v, &no_grid).unwrap().unwrap();
        assert!(r < 0.001, "{r}");
    }

    #[test]
    fn a_grid_world_keeps_cells_a_few_percent_of_the_range_apart() {
        // Exact cells 0.05 apart in a range of 1.0 (5 %): each is a situation.
        let cells = [0.0, 0.05, 0.4, 0.45, 1.0];
        let v = jittered(&cells, 40, 0.0);
        let r = resolution(&v, &ResolutionParams::default())
            .unwrap()
            .unwrap();
        assert!((r - 0.025).abs() < 1e-12, "{r}");
    }

    #[test]
    fn the_treasure_games_pixel_rows_are_its_floors() {
        // The Treasure Game's `playery` in pixels (of 624): each floor a run of adjacent pixel
        // rows (the executed options' end rows of a random walk), floors 43 px or more apart.
        let rows: &[(i32, usize)] = &[
            (-2, 106),
            (-1, 324),
            (0, 471),
            (1, 430),
            (48, 2249),
            (49, 2585),
            (50, 2315),
            (51, 1363),
            (192, 1283),
            (193, 1129),
            (194, 2842),
            (195, 268),
            (238, 1666),
            (286, 5056),
            (288, 277),
            (289, 773),
            (290, 956),
            (291, 1100),
            (386, 1727),
            (430, 1512),
            (478, 1870),
            (526, 2002),
            (528, 1207),
            (529, 1452),
            (530, 881),
            (531, 206),
        ];
        let v: Vec<f64> = rows
            .iter()
            .flat_map(|&(px, n)| std::iter::repeat_n(f64::from(px) / 624.0, n))
            .collect();
        let r = resolution(&v, &ResolutionParams::default())
            .unwrap()
            .unwrap();
        // Half of the narrowest gap between floors (195 to 238 px), not half a pixel.
        assert!((r * 624.0 - 21.5).abs() < 1e-9, "{} px", r * 624.0);
    }

    #[test]
    fn a_few_stray_values_at_an_end_make_no_situation() {
        let mut v = jittered(&[0.0], 500, 0.01);
        v.extend([7.0, 7.0]);
        assert_eq!(resolution(&v, &ResolutionParams::default()).unwrap(), None);
        // Three together are a spot of their own for step 5 (a goal reached three times),
        // half the gap away, which leaves the big situation whole.
        v.push(7.0);
        let strict = ResolutionParams {
            min_boundary_side: 4,
            ..ResolutionParams::default()
        };
        assert_eq!(resolution(&v, &strict).unwrap(), None);
        let r = resolution(&v, &ResolutionParams::default())
            .unwrap()
            .unwrap();
        assert!((r - 3.5).abs() < 0.01, "{r}");
    }

    #[test]
    fn bad_input_is_refused() {
        assert!(matches!(
            resolution(&[0.0, f64::NAN], &ResolutionParams::default()),
            Err(PartitionError::NonFinite { row: 1, .. })
        ));
        let bad = ResolutionParams {
            local_ratio: 0.5,
            ..ResolutionParams::default()
        };
        assert!(matches!(
            resolution(&[0.0], &bad),
            Err(PartitionError::InvalidParameter { ref name, .. }) if name == "local_ratio"
        ));
        let bad = ResolutionParams {
            min_ratio: 1.0,
            ..ResolutionParams::default()
        };
        assert!(matches!(
            resolution(&[0.0], &bad),
            Err(PartitionError::InvalidParameter { ref name, .. }) if name == "min_ratio"
        ));
        for grid_fraction in [-0.1, 1.0, f64::NAN] {
            let bad = ResolutionParams {
                grid_fraction,
                ..ResolutionParams::default()
            };
            assert!(matches!(
                resolution(&[0.0], &bad),
                Err(PartitionError::InvalidParameter { ref name, .. }) if name == "grid_fraction"
            ));
        }
    }
}
