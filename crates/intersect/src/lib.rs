//! Skill intersection and the Lipschitz-bounded θ search of Ames, Thackston & Konidaris,
//! "Learning Symbolic Representations for Planning with Parameterized Skills" (IROS 2018, §III).
//!
//! A plan with parameterized skills (Definition 1) is a sequence `o_1(θ_1) … o_n(θ_n)`. Its
//! success probability multiplies, skill by skill, the chance that the next skill can run where
//! the last one left the world; the skill-optimal plan (Definition 4, Eq. 2) picks each θ to
//! maximize that chance. This crate computes it and finds the best θ, with error bounds, so that
//! a symbolic model needs only one θ range per pair of skills (Theorem 2). It depends on
//! nothing of parasym but the [`pamdp_core`] traits, and works on any curve of θ as well.
//!
//! # The quantities
//!
//! - **Image** (Definition 2): the distribution of next states after running o_i with θ from a
//!   start drawn from Z restricted to where o_i can run,
//!   `Image(Z, o_i, θ)(s′) = ∫ P(s′ | s, o_i, θ) Z(s) P(s ∈ I_{o_i}) ds / ∫ Z(s) P(s ∈ I_{o_i}) ds`.
//!   Here it is an [`ImageModel`](pamdp_core::ImageModel) that samples s′ given s and θ, a
//!   [`StateDistribution`](pamdp_core::StateDistribution) Z, and optionally the
//!   [`PreconditionModel`](pamdp_core::PreconditionModel) of o_i.
//! - **Inter** (Definition 3, Eq. 1): the probability that o_j can run after o_i(θ),
//!   `Inter(o_i, θ, o_j, Z) = ∫ Image(Z, o_i, θ)(s′) P(s′ ∈ I_{o_j}) ds′`, estimated by
//!   [`Intersection`] by Monte Carlo with its standard error and sample count ([`Estimate`]).
//! - **Δ**: the spacing of the grid over Θ on which Inter is sampled. The grid
//!   ([`pamdp_core::Grid`]) is cell-centred: every θ of the box lies within `√d·Δ/2` of a grid
//!   point ([`covering_radius`]).
//! - **K**: a Lipschitz constant of θ ↦ Inter, `|Inter(θ) − Inter(θ′)| ≤ K‖θ − θ′‖`.
//!   [`estimate_lipschitz`] estimates it from the sampled curve, with its bootstrap standard
//!   error; a known K can be given instead ([`SearchParams::lipschitz_constant`]).
//! - **Lemma 1**: the maximum m̃ over the grid is within `√d·K·Δ/2` of the true maximum m
//!   ([`lemma1_bound`]). **Theorem 3**: a plan of n skills whose θs are so chosen is within
//!   `n·√d·K·Δ/2` of the skill-optimal plan ([`theorem3_bound`]); inverted, `Δ = 2ε/(n√d·K)`
//!   meets a target error ε ([`delta_for_error`]).
//!
//! [`theta_grid_search`] puts these together: it samples any [`ThetaObjective`] — an
//! [`Intersection`] or a plain closure `Fn(&[f64]) -> f64` — on the grid over a θ range in parallel (rayon), seeded per
//! grid point with [`pamdp_core::rng::task_seed`] so that the result is the same for a seed
//! whatever the thread count, and returns a [`SearchResult`] with the curve, the best θ, m̃,
//! K̂ and the bound. With [`SearchParams::pilot_samples`] it samples in two stages and spends the
//! full Monte-Carlo budget only where the maximum may lie.
//!
//! A plan hands the robot a θ *range* rather than a point (the paper's plans draw θ uniformly
//! from ranges such as `UnlockCabinet(66–72)`). [`SearchResult::ranges`] gives the maximal ranges
//! whose Inter stays within a tolerance of m̃; the paper's own route, a gradient-boosted
//! classifier of θ → "the next skill can run" (§IV-B: xgboost, 100 trees, α = 1), is
//! [`BoostedClassifier`], whose predicted probability is thresholded into ranges. Every range is
//! a [`ScoredRange`] carrying its probability for the operator built from it.
//!
//! The bounds hold for the true curve at the grid points. Monte Carlo adds a statistical error
//! (the standard errors), and an estimated K only sees what the grid sees: a feature narrower
//! than Δ can hide between grid points (the worst case of Lemma 1's proof does exactly that).
//!
//! # Example
//!
//! A skill moves a block by θ from a start position s ~ Uniform(−0.2, 0.2); the next skill can
//! run when the block is near 0.5 (a logistic precondition). Inter is largest at θ = 0.5.
//!
//! ```
//! use intersect::{theta_grid_search, Intersection, SearchParams};
//! use ndarray::ArrayView1;
//! use pamdp_core::stages::{ImageModel, PreconditionModel, StateDistribution};
//! use pamdp_core::{State, ThetaRange};
//! use rand::{Rng, RngExt};
//!
//! struct Push; // s′ = s + θ
//! impl ImageModel for Push {
//!     fn theta_dim(&self) -> usize { 1 }
//!     fn sample_next(&self, s: &[f64], theta: &[f64], _: &mut dyn Rng) -> State {
//!         vec![s[0] + theta[0]]
//!     }
//! }
//!
//! struct Start; // Z = Uniform(−0.2, 0.2)
//! impl StateDistribution for Start {
//!     fn sample(&self, rng: &mut dyn Rng) -> State { vec![rng.random_range(-0.2..0.2)] }
//! }
//!
//! #[derive(Debug)]
//! struct NearHalf; // Pre(o_j, s) = σ(10·(0.2 − |s − 0.5|))
//! impl PreconditionModel for NearHalf {
//!     fn variables(&self) -> &[usize] { &[0] }
//!     fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
//!         1.0 / (1.0 + (-10.0 * (0.2 - (s[0] - 0.5).abs())).exp())
//!     }
//! }
//!
//! # fn main() -> intersect::Result<()> {
//! let inter = Intersection::new(&Push, &NearHalf, &Start);
//! let range = ThetaRange::interval(0.0, 1.0)?;
//! let params = SearchParams {
//!     delta: 0.02,
//!     samples: 2000,
//!     common_random_numbers: true,
//!     ..SearchParams::default()
//! };
//! let found = theta_grid_search(&inter, &range, &params)?;
//!
//! assert!((found.best_theta[0] - 0.5).abs() <= 0.04);
//! assert_eq!(found.curve.len(), 50);
//! let k = found.lipschitz.as_ref().map(|l| l.k).unwrap_or_default();
//! // Inter rises from ≈ 0.05 to ≈ 0.6 over about 0.3 of θ: K is of order 2–4.
//! assert!(k > 1.0 && k < 6.0, "K̂ = {k}");
//! // Lemma 1 with K̂: |m̃ − m| ≤ √1·K̂·Δ/2.
//! assert_eq!(found.bound, Some(k * 0.02 / 2.0));
//! // The Δ that bounds a 3-skill plan's error by 0.01 with this K:
//! let delta = intersect::delta_for_error(0.01, 3, 1, k)?;
//! assert!((delta - 2.0 * 0.01 / (3.0 * k)).abs() < 1e-15);
//! # Ok(()) }
//! ```
//!
//! # Modules
//!
//! - [`estimate`]: [`Estimate`], the [`ThetaObjective`] trait, [`Intersection`].
//! - [`curve`]: [`SampledCurve`], a curve on a grid with standard errors.
//! - [`cuts`]: the intersection on a skill's own data: [`PairCut`]s where Inter(o_i, θ, o_j)
//!   changes ([`cuts::pair_cuts`], [`cuts::pair_boxes`]) and where a rare outcome is likely
//!   ([`cuts::outcome_cuts`], [`cuts::outcome_boxes`]), with their [`CutParams`]; all of one
//!   partition's cuts ([`cuts::partition_cuts`]) and those of every partition of a model's
//!   skills ([`cuts::all_cuts`]).
//! - [`search`]: [`theta_grid_search`] and [`SearchResult`].
//! - [`lipschitz`]: [`estimate_lipschitz`] and [`LipschitzEstimate`].
//! - [`bounds`]: Lemma 1, Theorem 3 and their inverse.
//! - [`ranges`]: [`tolerance_ranges`], [`ranges_above`] and [`ScoredRange`].
//! - [`region`]: [`KernelInter`], Inter over a d-dimensional Θ from a skill's own tries
//!   (a θ-conditional kernel image), and [`high_box`], the box around Definition 4's argmax
//!   where it is high, on Lemma 1's grid for a target ε.
//! - [`situations`]: Inter(o_i, θ, o_j, Z) per situation Z from a skill's own tries that
//!   reach a target or not ([`situations::Tries`]), and each situation's θ box around
//!   Definition 4's argmax, found on half the tries and judged by the other half
//!   ([`situations::situation_boxes`], [`situations::Reached`]).
//! - [`boosted`]: [`BoostedClassifier`] and [`boosted_ranges`], the paper's gradient-boosted
//!   θ probability clustering.
//! - [`params`]: [`SearchParams`] and [`BoostParams`], each with `check()`.
#![deny(missing_docs)]

pub mod boosted;
pub mod bounds;
pub mod curve;
pub mod cuts;
pub mod error;
pub mod estimate;
pub mod lipschitz;
pub mod params;
pub mod partition_search;
pub mod ranges;
pub mod region;
pub mod search;
pub mod situations;

pub use boosted::{BoostedClassifier, boosted_ranges};
pub use bounds::{covering_radius, delta_for_error, lemma1_bound, theorem3_bound};
pub use curve::SampledCurve;
pub use cuts::{CutParams, CutSearch, Cuts, Initiation, PairCut};
pub use error::{Error, Result};
pub use estimate::{Estimate, Intersection, ThetaObjective};
pub use lipschitz::{LipschitzEstimate, estimate_lipschitz};
pub use params::{BoostParams, SearchParams};
pub use partition_search::{BoostedThetaSearch, MAX_GRID_POINTS};
pub use ranges::{ScoredRange, ranges_above, tolerance_ranges};
pub use region::{HighBox, KernelInter, Lemma1Grid, RegionParams, high_box, lemma1_grid};
pub use search::{SearchResult, theta_grid_search};
