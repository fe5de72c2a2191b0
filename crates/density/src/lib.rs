//! Effect distributions for parasym: the distributional symbols of Ames, Thackston & Konidaris
//! (IROS 2018, §II-B and §IV-A2).
//!
//! A skill's effect is a distribution over the state variables it changes. For an ordinary
//! skill (or a partition obeying the subgoal property) it is Eff(o), fitted here by a Gaussian
//! kernel density estimate, [`Kde`]. For a parameterized skill the image of Definition 2,
//! Image(Z, o, θ) = P(s′ | o, θ), depends on θ, and [`ConditionalKde`] fits it with a product
//! kernel over θ and s′. Both standardize every variable, pick their bandwidths by k-fold
//! held-out log-likelihood, evaluate log-densities with an exact log-sum-exp, and sample.
//!
//! Symbols are merged as in §IV-A2: two effect distributions over the same variables are one
//! symbol when a two-sample Kolmogorov–Smirnov test ([`ks_2samp`]) finds no dimension
//! significantly different (Bonferroni-corrected); [`merge_groups`] returns the groups, and
//! [`KsMerger`] is that rule as pamdp-core's [`SymbolMerger`](pamdp_core::SymbolMerger). The KS
//! test's power grows with the sample size, so on thousands of nearly deterministic samples it
//! splits one situation into many; [`SituationMerger`], `parasym`'s default, groups sets whose
//! first Wasserstein distance ([`wasserstein_1d`]) on every variable is at most half the
//! clustering resolution, and joins sets a dense chain of samples connects (a
//! [`Clusterer`](pamdp_core::Clusterer), such as `partition::Dbscan`).
//!
//! A distributional symbol is over one factor, a group of state variables that exactly the
//! same outcomes change ([`factors`]). The symbols themselves come from grounding sets
//! ([`symbols`]): each partition outcome's next states on a factor, and the episodes' start
//! states on a factor, are candidates, and [`symbols::build_symbols`] makes one
//! [`symbols::SymbolGrounding`] of each group a merger returns (its errors are
//! [`SymbolError`]). [`symbols::SymbolIndex`] reads a state's symbols: on each factor, the one
//! with a grounding sample nearest the state, found with `partition`'s kd-tree.
//!
//! The probabilistic operators of §IV-A3 are built over those symbols ([`operators`]):
//! [`operators::build_operators`] estimates each partition's precondition classifier, any
//! [`PreconditionModel`](pamdp_core::PreconditionModel), on every combination of the symbols of
//! the factors it reads, keeps the combinations likely enough, and gives each an operator whose
//! outcomes add their symbols and delete the other symbols of the factors they change (its
//! errors are [`OperatorError`]). Each operator's θ range is its partition's, narrowed where
//! the data's tries in its symbols did something else significantly more often at an edge
//! ([`narrow`]).
//!
//! The learner predicts from the data's own tries rather than from a kernel density ([`images`]):
//! [`images::Images`] keeps each skill's tries, and a state and θ give the next state of one of
//! the k tries that started nearest — a k-nearest-neighbour estimate of P(s′ | s, θ) whose draws
//! are states the world was seen in. [`images::Images::open_loop`] carries particles through a
//! plan with it (the paper's Equation 2 over the images of Definition 2), and
//! [`images::SkillImage`] and [`images::StartStates`] are the same tries as pamdp-core's
//! [`ImageModel`](pamdp_core::ImageModel) and [`StateDistribution`](pamdp_core::StateDistribution),
//! so that `intersect` can estimate Inter on the data.
//!
//! The grounding sets themselves are gathered from the partitions and the data by [`sets`]
//! (start situations by a [`StartClusterer`](pamdp_core::StartClusterer), effect sets per
//! outcome and factor, and each set's side of the intersection cuts), and [`tries`] reads the
//! data's kept tries in symbols (their situations and the outcomes they left), for the operators
//! estimated from tries rather than from partitions.
//!
//! # Example
//!
//! ```
//! use density::{Kde, KdeParams};
//! use ndarray::Array2;
//!
//! # fn main() -> Result<(), density::DensityError> {
//! // A wall's resting x (metres) and angle (radians) after a shot: two clumps.
//! let data = Array2::from_shape_fn((200, 2), |(i, j)| {
//!     let clump = if i % 2 == 0 { 0.0 } else { 1.0 };
//!     let jitter = ((i * 7919 % 101) as f64 / 101.0 - 0.5) * 0.1;
//!     if j == 0 { 5.0 + 2.0 * clump + jitter } else { 1.57 * clump + jitter }
//! });
//! let kde = Kde::fit(data.view(), &KdeParams::default(), 7)?;
//!
//! // Far more density on a clump than between the clumps.
//! assert!(kde.log_density(&[5.0, 0.0])? > kde.log_density(&[6.0, 0.8])? + 5.0);
//!
//! // Seeded sampling: the same seed gives the same draws.
//! let draws = kde.sample_n(100, 1);
//! assert_eq!(draws, kde.sample_n(100, 1));
//! # Ok(()) }
//! ```
#![deny(missing_docs)]

mod conditional;
mod cv;
mod data;
mod error;
pub mod factors;
pub mod goal;
pub mod images;
mod kde;
pub mod kernel;
mod ks;
mod merge;
pub mod narrow;
pub mod operators;
mod params;
pub mod sets;
mod situation;
pub mod symbols;
pub mod tries;
mod wasserstein;

pub use conditional::{ConditionalKde, ConditionalSelection};
pub use cv::kfold;
pub use data::Standardizer;
pub use error::{DensityError, OperatorError, Result, SymbolError};
pub use kde::{BandwidthSelection, Kde};
pub use ks::{KsMethod, KsResult, ks_2samp};
pub use merge::{Comparison, KsMerger, compare, merge_groups};
pub use params::{ConditionalKdeParams, KdeParams, MergeParams, logspace, root_two_grid};
pub use situation::SituationMerger;
pub use wasserstein::{SortedColumns, wasserstein_1d};
