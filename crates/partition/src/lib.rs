//! Subgoal partitions of parameterized skills: DBSCAN, option partitioning and regression
//! clustering over θ.
//!
//! The symbols of Ames, Thackston & Konidaris (IROS 2018) come from partitions of each skill
//! within which the subgoal property holds (§II-B): the effect does not depend on the start
//! state. For a parameterized skill the property is asked of θ ranges: the strong
//! parameterized subgoal property (Definition 5, Image(Z, o, θ) = Effect_{θl,θu}(o)) and the
//! weak one (Definition 6, equal intersection with every next skill's initiation set). This
//! crate finds those partitions from execution data:
//!
//! - [`Dbscan`] — DBSCAN on a static kd-tree ([`kd_tree`]) whose labels equal scikit-learn's exactly (tested against
//!   scikit-learn 1.9.1 fixtures), with core flags and the cluster count.
//! - [`OptionPartitioner`] — the JAIR option partitioning (Konidaris, Kaelbling &
//!   Lozano-Pérez 2018): group by effect mask, cluster effects, split clusters whose start
//!   states overlap in part, merge those whose start states are one cluster.
//! - [`RegressionClustering`] — cut Θ into ranges of piecewise-linear effect by exact
//!   BIC-penalized segmentation, and test each range's start-state dependence with a partial
//!   F-test ([`subgoal_test`]).
//! - [`ThetaPartitioner`] — pamdp-core's [`Partitioner`](pamdp_core::Partitioner): θ ranges ×
//!   effect clusters, each [`Partition`](pamdp_core::Partition) with its θ range, sample
//!   indices and outcome probabilities. One θ is cut into intervals; θ of two or more
//!   dimensions into axis-aligned boxes ([`boxes`]: the leaves of a classification tree of the
//!   effect labels on θ).
//! - [`cut_pieces`] — partition surgery: a partition cut at θ ranges or boxes found elsewhere
//!   (the intersection's cuts), each piece with its outcomes restricted to its samples
//!   ([`pieces`]).
//!
//! - [`Cells`] — where each skill's initiation set ends on each variable, from the states
//!   where it ran and failed ([`initiation_thresholds`]), and [`refine_outcomes`], which splits
//!   an outcome whose next states straddle such a bound ([`cells`]).
//! - [`scale`] — the clustering scale chosen from a [`Dataset`](pamdp_core::Dataset): each
//!   variable's resolution ([`resolution()`] over its values, [`scale::resolutions`]), the data
//!   in those units, and the partitioner and start-state DBSCAN at ε = 1, with a smaller
//!   minimum for a rarely run skill ([`scale::Scale`]).
//!
//! Every algorithm takes a `Params` struct with the paper's defaults, validated by `check()`.
//!
//! # Example
//!
//! DBSCAN on two groups of points and a stray one:
//!
//! ```
//! use ndarray::array;
//! use partition::DbscanParams;
//!
//! # fn main() -> partition::Result<()> {
//! let points = array![[0.0, 0.0], [0.1, 0.0], [0.0, 0.1], [3.0, 3.0], [3.1, 3.0], [3.0, 3.1], [9.0, 0.0]];
//! let dbscan = DbscanParams { eps: 0.2, min_samples: 3 }.check()?;
//! let clustering = dbscan.fit(points.view())?;
//! assert_eq!(clustering.n_clusters(), 2);
//! assert_eq!(clustering.sklearn_labels(), vec![0, 0, 0, 1, 1, 1, -1]);
//! assert!(DbscanParams { eps: -1.0, min_samples: 3 }.check().is_err());
//! # Ok(()) }
//! ```
//!
//! A skill `slide(θ)` that lands at x′ = 1 for θ < 0.5 and at x′ = 2 above, cut into two θ
//! ranges by the [`ThetaPartitioner`]:
//!
//! ```
//! use ndarray::{Array1, Array2};
//! use pamdp_core::{Partitioner, SkillData, SkillId};
//! use partition::{DbscanParams, OptionParams, PartitionParams};
//!
//! # fn main() -> pamdp_core::Result<()> {
//! let n = 200;
//! let theta = Array2::from_shape_fn((n, 1), |(i, _)| i as f64 / n as f64);
//! let after = Array2::from_shape_fn((n, 1), |(i, _)| if theta[[i, 0]] < 0.5 { 1.0 } else { 2.0 });
//! let data = SkillData {
//!     skill: SkillId(0),
//!     rows: (0..n).collect(),
//!     episode: vec![0; n],
//!     theta,
//!     before: Array2::zeros((n, 1)),
//!     after,
//!     reward: Array1::zeros(n),
//!     executed: vec![true; n],
//!     noise: Vec::new(),
//! };
//! let dbscan = DbscanParams { eps: 0.1, min_samples: 5 };
//! let params = PartitionParams::with_option(OptionParams { effect: dbscan, start: dbscan, mask_tolerance: 1e-6, noise_sigmas: 6.0 });
//! let partitions = params.check()?.partition(&data)?;
//! assert_eq!(partitions.len(), 2);
//! assert_eq!(partitions[0].theta_range.upper(), &[0.4975]); // midway between θ = 0.495 and 0.5
//! assert_eq!(partitions[0].samples, (0..100).collect::<Vec<_>>());
//! assert_eq!(partitions[1].outcomes[0].probability.get(), 1.0);
//! # Ok(()) }
//! ```
#![deny(missing_docs)]

pub mod boxes;
pub mod cells;
pub mod data;
pub mod dbscan;
pub mod error;
pub mod kd_tree;
pub mod option;
pub mod params;
pub mod partitioner;
pub mod pieces;
pub mod regression;
pub mod resolution;
pub mod scale;

pub use cells::{
    CellParams, CellRule, Cells, RunRegion, initiation_thresholds, refine_outcomes, spread,
    value_range,
};
pub use data::check_skill_data;
pub use dbscan::{Clustering, Dbscan};
pub use error::{CoreError, PartitionError, Result};
pub use option::{EffectCluster, OptionPartitioner, SubgoalPartition};
pub use params::{CutMethod, DbscanParams, OptionParams, PartitionParams, RegressionParams};
pub use partitioner::{ThetaPartition, ThetaPartitioner, join_small_ranges};
pub use pieces::{PieceCut, box_piece, cut_pieces};
pub use regression::{RegressionClustering, SubgoalTest, ThetaSegment, subgoal_test};
pub use resolution::{ResolutionParams, resolution};
