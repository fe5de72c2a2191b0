//! State spaces S ⊆ ℝⁿ and parameter spaces Θ_o ⊂ ℝᵐ (paper §II-A).

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// The state space S ⊆ ℝⁿ: an ordered list of named real variables.
///
/// Variable `i` of a [`State`] is the one named `names()[i]`. Names are unique.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StateSpace {
    names: Vec<String>,
}

impl StateSpace {
    /// A state space with the given variable names, in order.
    ///
    /// A name must be one a goal expression can write (`wall1.phi > 1.2`, `|wall1.phi| > 1`)
    /// and a CSV header can hold (`s.wall1.phi`): non-empty, without white space at either
    /// end, control characters, or any of `<`, `>`, `=`, `!`, `|`, `,` and `"`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] when a name is empty, holds such a character, or is
    /// repeated.
    pub fn new<S: Into<String>>(names: impl IntoIterator<Item = S>) -> Result<Self> {
        let names: Vec<String> = names.into_iter().map(Into::into).collect();
        let mut seen = std::collections::HashSet::with_capacity(names.len());
        for (i, n) in names.iter().enumerate() {
            if n.trim().is_empty() {
                return Err(Error::invalid_parameter(
                    "state variable",
                    i + 1,
                    "the name is empty",
                ));
            }
            if let Some(why) = unfit_name(n) {
                return Err(Error::invalid_parameter(
                    format!("state variable {}", i + 1),
                    format!("`{}`", crate::io::clip(n)),
                    why,
                ));
            }
            if !seen.insert(n.as_str()) {
                return Err(Error::invalid_parameter(
                    "state variable",
                    format!("`{}`", crate::io::clip(n)),
                    "the name is repeated",
                ));
            }
        }
        Ok(Self { names })
    }

    /// The number of variables n.
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// The variable names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The index of the variable called `name`.
    ///
    /// # Errors
    /// [`Error::UnknownVariable`] when there is none.
    pub fn index(&self, name: &str) -> Result<usize> {
        self.names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| Error::UnknownVariable(name.into()))
    }

    /// Checks that `state` has one finite value per variable.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::NonFinite`].
    pub fn check(&self, state: &[f64]) -> Result<()> {
        if state.len() != self.dim() {
            return Err(Error::DimensionMismatch {
                what: "state".into(),
                expected: self.dim(),
                got: state.len(),
            });
        }
        for (v, n) in state.iter().zip(&self.names) {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: format!("state variable `{n}`"),
                    value: *v,
                });
            }
        }
        Ok(())
    }
}

/// Why a state variable's name is no name a goal expression can write, if it is not.
fn unfit_name(name: &str) -> Option<String> {
    if name.trim() != name {
        return Some("the name begins or ends with white space, which goals cannot write".into());
    }
    if let Some(c) = name.chars().find(|c| c.is_control()) {
        return Some(format!(
            "the name holds the control character {c:?}; goals and CSV headers cannot write it"
        ));
    }
    name.chars()
        .find(|c| matches!(c, '<' | '>' | '=' | '!' | '|' | ',' | '"'))
        .map(|c| {
            format!(
                "the name holds `{c}`, which goals (`name > 1`, `|name| < 2`) or CSV headers \
                 cannot write; use letters, digits, `.`, `_` or `-`"
            )
        })
}

/// A state s ∈ S: one value per variable of a [`StateSpace`].
pub type State = Vec<f64>;

/// The parameter space Θ_o ⊂ ℝᵐ of a skill: a bounded box with named dimensions.
///
/// `m = 0` is an ordinary, unparameterized skill: Θ_o holds exactly one (empty) θ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParameterSpace {
    names: Vec<String>,
    bounds: ThetaRange,
}

impl ParameterSpace {
    /// The unparameterized space (m = 0).
    pub fn none() -> Self {
        Self {
            names: Vec::new(),
            bounds: ThetaRange {
                lower: Vec::new(),
                upper: Vec::new(),
            },
        }
    }

    /// A box with one `(name, lower, upper)` per dimension.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty or repeated name, a non-finite bound or
    /// `lower > upper`.
    pub fn new<S: Into<String>>(dims: impl IntoIterator<Item = (S, f64, f64)>) -> Result<Self> {
        let mut names = Vec::new();
        let mut lower = Vec::new();
        let mut upper = Vec::new();
        for (name, lo, hi) in dims {
            let name: String = name.into();
            if name.trim().is_empty() || names.contains(&name) {
                return Err(Error::invalid_parameter(
                    "parameter dimension",
                    &name,
                    "names must be non-empty and distinct",
                ));
            }
            names.push(name);
            lower.push(lo);
            upper.push(hi);
        }
        let bounds = ThetaRange::new(lower, upper)?;
        Ok(Self { names, bounds })
    }

    /// The number of dimensions m.
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// The dimension names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The bounds of Θ_o as a [`ThetaRange`].
    pub fn bounds(&self) -> &ThetaRange {
        &self.bounds
    }

    /// Whether θ ∈ Θ_o (right length, each coordinate within its bounds).
    pub fn contains(&self, theta: &[f64]) -> bool {
        self.bounds.contains(theta)
    }

    /// Draws θ uniformly from Θ_o.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Vec<f64> {
        self.bounds.sample(rng)
    }

    /// The cell-centred grid of spacing at most `delta` over Θ_o (see [`Grid`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `delta` is finite and positive.
    pub fn grid(&self, delta: f64) -> Result<Grid> {
        self.bounds.grid(delta)
    }
}

/// A θ range: the sub-box `[lower, upper]` of a parameter space (bounds included).
///
/// The plan of Definition 1 carries one per skill; a skill with m = 0 has the empty range, which
/// holds the one empty θ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThetaRange {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl ThetaRange {
    /// The box `[lower, upper]`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] if the lengths differ; [`Error::InvalidParameter`] for a
    /// non-finite bound or `lower > upper`.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self> {
        if lower.len() != upper.len() {
            return Err(Error::DimensionMismatch {
                what: "θ range upper bounds".into(),
                expected: lower.len(),
                got: upper.len(),
            });
        }
        for (d, (lo, hi)) in lower.iter().zip(&upper).enumerate() {
            if !lo.is_finite() || !hi.is_finite() || lo > hi {
                return Err(Error::invalid_parameter(
                    format!("θ range dimension {d}"),
                    format!("[{lo}, {hi}]"),
                    "bounds must be finite with lower ≤ upper",
                ));
            }
        }
        Ok(Self { lower, upper })
    }

    /// The empty range of an unparameterized skill.
    pub fn empty() -> Self {
        Self {
            lower: Vec::new(),
            upper: Vec::new(),
        }
    }

    /// A one-dimensional range `[lower, upper]`.
    ///
    /// # Errors
    /// As [`ThetaRange::new`].
    pub fn interval(lower: f64, upper: f64) -> Result<Self> {
        Self::new(vec![lower], vec![upper])
    }

    /// The number of dimensions.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Lower bounds.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bounds.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Whether θ lies in the box.
    pub fn contains(&self, theta: &[f64]) -> bool {
        self.contains_row(ndarray::ArrayView1::from(theta))
    }

    /// [`ThetaRange::contains`] for a row of a θ matrix (`SkillData::theta.row(i)`), read in
    /// place whatever its layout.
    pub fn contains_row(&self, theta: ndarray::ArrayView1<'_, f64>) -> bool {
        theta.len() == self.dim()
            && theta
                .iter()
                .zip(&self.lower)
                .zip(&self.upper)
                .all(|((t, lo), hi)| lo <= t && t <= hi)
    }

    /// Whether `other` lies inside this box.
    pub fn contains_range(&self, other: &ThetaRange) -> bool {
        other.dim() == self.dim() && self.contains(&other.lower) && self.contains(&other.upper)
    }

    /// The centre of the box.
    pub fn midpoint(&self) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(l, u)| 0.5 * (l + u))
            .collect()
    }

    /// The box's volume (1 for the empty range).
    pub fn volume(&self) -> f64 {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(l, u)| u - l)
            .product()
    }

    /// Draws θ uniformly from the box (the paper draws plan parameters this way).
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(&l, &u)| if u > l { rng.random_range(l..=u) } else { l })
            .collect()
    }

    /// The cell-centred grid of spacing at most `delta` over the box (see [`Grid`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `delta` is finite and positive.
    pub fn grid(&self, delta: f64) -> Result<Grid> {
        if !(delta.is_finite() && delta > 0.0) {
            return Err(Error::invalid_parameter(
                "Δ",
                delta,
                "grid spacing must be positive",
            ));
        }
        let counts = self
            .lower
            .iter()
            .zip(&self.upper)
            .map(|(l, u)| (((u - l) / delta).ceil() as usize).max(1))
            .collect();
        Ok(Grid {
            range: self.clone(),
            counts,
        })
    }

    /// The cell-centred grid of `cells` cells on every dimension of the box (see [`Grid`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `cells` = 0.
    pub fn grid_of(&self, cells: usize) -> Result<Grid> {
        if cells == 0 {
            return Err(Error::invalid_parameter(
                "cells",
                cells,
                "a grid has at least one cell per dimension",
            ));
        }
        Ok(Grid {
            range: self.clone(),
            counts: vec![cells; self.dim()],
        })
    }
}

impl std::fmt::Display for ThetaRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.dim() == 0 {
            return write!(f, "()");
        }
        let parts: Vec<String> = self
            .lower
            .iter()
            .zip(&self.upper)
            .map(|(l, u)| format!("[{l:.4}, {u:.4}]"))
            .collect();
        write!(f, "{}", parts.join(" × "))
    }
}

/// A cell-centred grid over a box: each dimension of width w is cut into `c = ⌈w/Δ⌉` cells of
/// width `w/c ≤ Δ`, and the grid points are the cell centres.
///
/// Every θ in the box then lies within `Δ/2` of a grid point in each coordinate, so within
/// `√d·Δ/2` in Euclidean distance: the covering radius that Lemma 1 of the paper needs for its
/// bound `|m̃ − m| ≤ √d·K·Δ/2`. A zero-width dimension has one point; the empty box (m = 0) has one
/// empty point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    range: ThetaRange,
    counts: Vec<usize>,
}

impl Grid {
    /// Points per dimension.
    pub fn counts(&self) -> &[usize] {
        &self.counts
    }

    /// The number of grid points.
    pub fn len(&self) -> usize {
        self.counts.iter().product()
    }

    /// Whether the grid has no points (never: a grid has at least one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell width per dimension (at most Δ).
    pub fn spacing(&self) -> Vec<f64> {
        self.range
            .lower
            .iter()
            .zip(&self.range.upper)
            .zip(&self.counts)
            .map(|((l, u), &c)| (u - l) / c as f64)
            .collect()
    }

    /// The `index`-th grid point, the last dimension varying fastest.
    pub fn point(&self, mut index: usize) -> Vec<f64> {
        let mut theta = vec![0.0; self.counts.len()];
        for d in (0..self.counts.len()).rev() {
            let c = self.counts[d];
            let k = index % c;
            index /= c;
            let (l, u) = (self.range.lower[d], self.range.upper[d]);
            theta[d] = l + (k as f64 + 0.5) * (u - l) / c as f64;
        }
        theta
    }

    /// All grid points in index order.
    pub fn points(&self) -> impl ExactSizeIterator<Item = Vec<f64>> + '_ {
        (0..self.len()).map(|i| self.point(i))
    }
}

/// A probability: a finite number in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(try_from = "f64", into = "f64")]
pub struct Probability(f64);

impl Probability {
    /// Certainty.
    pub const ONE: Self = Self(1.0);
    /// Impossibility.
    pub const ZERO: Self = Self(0.0);

    /// `p` as a probability.
    ///
    /// # Errors
    /// [`Error::InvalidProbability`] unless `0 ≤ p ≤ 1`.
    pub fn new(p: f64) -> Result<Self> {
        if (0.0..=1.0).contains(&p) {
            Ok(Self(p))
        } else {
            Err(Error::InvalidProbability {
                what: "probability".into(),
                value: p,
            })
        }
    }

    /// `p` clamped into [0, 1] (NaN becomes 0): for estimates that may overshoot by rounding.
    pub fn clamped(p: f64) -> Self {
        if p.is_nan() {
            Self(0.0)
        } else {
            Self(p.clamp(0.0, 1.0))
        }
    }

    /// The value.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl TryFrom<f64> for Probability {
    type Error = Error;
    fn try_from(p: f64) -> Result<Self> {
        Self::new(p)
    }
}

impl From<Probability> for f64 {
    fn from(p: Probability) -> f64 {
        p.0
    }
}

impl std::fmt::Display for Probability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn bad_spaces_are_refused() {
        assert!(StateSpace::new(["a", "a"]).is_err());
        assert!(StateSpace::new([""]).is_err());
        assert!(matches!(
            ParameterSpace::new([("t", 1.0, 0.0)]),
            Err(Error::InvalidParameter { .. })
        ));
        assert!(ParameterSpace::new([("t", 0.0, f64::INFINITY)]).is_err());
        assert!(ParameterSpace::new([("t", 0.0, 1.0), ("t", 0.0, 1.0)]).is_err());
        assert!(ThetaRange::new(vec![0.0], vec![]).is_err());
        assert!(Probability::new(1.5).is_err());
        assert!(Probability::new(f64::NAN).is_err());
        assert_eq!(Probability::clamped(1.2).get(), 1.0);
        let g = ThetaRange::interval(0.0, 1.0).unwrap();
        assert!(g.grid(0.0).is_err());
        assert!(g.grid(f64::NAN).is_err());
    }

    #[test]
    fn grid_of_the_unit_interval() {
        let g = ThetaRange::interval(0.0, 1.0).unwrap().grid(0.25).unwrap();
        assert_eq!(g.len(), 4);
        let pts: Vec<f64> = g.points().map(|p| p[0]).collect();
        assert_eq!(pts, vec![0.125, 0.375, 0.625, 0.875]);
        assert_eq!(g.spacing(), vec![0.25]);
        // An unparameterized skill's grid is the one empty θ.
        let none = ParameterSpace::none().grid(0.1).unwrap();
        assert_eq!(none.len(), 1);
        assert_eq!(none.point(0), Vec::<f64>::new());
    }

    #[test]
    fn grid_of_a_cell_count_per_dimension() {
        let b = ThetaRange::new(vec![0.0, 1.0], vec![3.0, 2.0]).unwrap();
        let g = b.grid_of(3).unwrap();
        assert_eq!(g.counts(), &[3, 3]);
        // The last dimension varies fastest.
        assert_eq!(g.point(0), vec![0.5, 1.0 + 1.0 / 6.0]);
        assert_eq!(g.point(1), vec![0.5, 1.5]);
        assert_eq!(g.point(3), vec![1.5, 1.0 + 1.0 / 6.0]);
        assert_eq!(g.len(), 9);
        assert_eq!(ThetaRange::empty().grid_of(5).unwrap().len(), 1);
        assert!(matches!(
            b.grid_of(0),
            Err(Error::InvalidParameter { name, .. }) if name == "cells"
        ));
    }

    proptest! {
        /// Every θ of the box lies within √d·Δ/2 of some grid point: the covering radius Lemma 1
        /// assumes.
        #[test]
        fn grid_covers_the_box_within_half_a_diagonal(
            dims in prop::collection::vec((-5.0f64..5.0, 0.0f64..3.0), 1..4),
            delta in 0.05f64..1.0,
            u in prop::collection::vec(0.0f64..=1.0, 3),
        ) {
            let lower: Vec<f64> = dims.iter().map(|d| d.0).collect();
            let upper: Vec<f64> = dims.iter().map(|d| d.0 + d.1).collect();
            let range = ThetaRange::new(lower.clone(), upper.clone()).unwrap();
            let grid = range.grid(delta).unwrap();
            prop_assert!(grid.spacing().iter().all(|&s| s <= delta + 1e-12));
            let theta: Vec<f64> = (0..dims.len()).map(|d| lower[d] + u[d] * (upper[d] - lower[d])).collect();
            let nearest = grid
                .points()
                .map(|p| p.iter().zip(&theta).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt())
                .fold(f64::INFINITY, f64::min);
            let d = dims.len() as f64;
            prop_assert!(nearest <= d.sqrt() * delta / 2.0 + 1e-9, "nearest {nearest}");
            prop_assert!(grid.points().all(|p| range.contains(&p)));
        }
    }
}
