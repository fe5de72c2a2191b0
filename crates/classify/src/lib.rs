//! Precondition models for parasym: the conditional symbols of Ames, Thackston & Konidaris
//! (IROS 2018, §II-B), Pre(o, s) = P(s ∈ I_o) — the probability that skill o can run from state
//! s — as probabilistic classifiers, one per partition.
//!
//! The paper fits RBF-kernel SVMs with Platt probabilities (LIBSVM, its reference \[5\]) chosen by
//! grid search, after feature selection by randomised logistic regression (catapult, §IV-A2) or
//! the ANOVA F-test (coffee, §IV-B). No Rust crate offered that (smartcore's SVC has no
//! probabilities and cannot be reloaded), so this crate owns the whole chain:
//!
//! - [`Svm`]: C-SVC with the RBF kernel, trained by SMO with the second-order working-set
//!   selection of Fan, Chen & Lin (2005), shrinking and an LRU kernel cache, as LIBSVM;
//!   per-class weights of C ([`ClassWeight`], class-balanced by default). Decision values
//!   agree with LIBSVM's (scikit-learn 1.9.1) to 1e-3 with the same support vectors
//!   (`tests/reference.rs`).
//! - [`Sigmoid`]: Platt's P(y = 1 | f) = 1/(1 + exp(A f + B)) by the Newton method with
//!   backtracking of Lin, Lin & Weng (2007) — LIBSVM's `sigmoid_train`, equal to 1e-9.
//! - [`ProbabilisticSvm`]: an SVM plus a sigmoid fitted on cross-validated decision values.
//! - [`svm_grid_search`]: (C, γ) by stratified k-fold CV ([`stratified_folds`]), in parallel with
//!   rayon, seeded, independent of the thread count; one kernel matrix per γ is shared by every
//!   C and fold, its rows computed when first read.
//! - [`Scaler`]: standardisation fitted on the training data and stored in the model.
//! - Feature selection: [`stability_selection`] with randomised L1 logistic regression
//!   ([`L1Logistic`], proximal Newton with coordinate descent; the paper's 500 resamples and
//!   55 % threshold), [`f_classif`] / [`anova_top_k`] (the ANOVA F-test), and the JAIR authors'
//!   drop-one/add-one [`wrapper_selection`].
//! - [`SvmPreconditionLearner`] implements pamdp-core's
//!   [`PreconditionLearner`](pamdp_core::PreconditionLearner) and returns a
//!   [`PreconditionClassifier`], a serde model whose `variables()` are the selected state
//!   variables and which reloads to bit-identical predictions.
//! - [`fit_partition`] ([`partition_fit`]): a partition's precondition from its skill's data,
//!   with any `PreconditionLearner`: positives, negatives drawn by group ([`fair_shares`]), and
//!   the check that the model accepts little but the partition's own start states, with refits
//!   (hard negatives, or the variable that tells them apart kept) until it does.
//!
//! Fallbacks, each documented where it happens and tested: a partition with one class only
//! (it ran from every state seen) or a single sample of a class gives a constant model with
//! Laplace's (N₊ + 1)/(N + 2); too few samples for the folds lowers the folds; a constant
//! feature is standardised to 0 and gets F = 0; stability selection that keeps nothing (no
//! variable carries a linear signal, e.g. a disc-shaped precondition) keeps every variable and
//! leaves the choice to the SVM. The raw APIs return typed errors ([`ClassifyError`]).
//!
//! Batch prediction evaluates kernels directly (one exp per support vector and point, rows in
//! parallel); faer is not used: with the few selected state variables of these problems half of
//! the kernel cost is the exponential, which a matrix product cannot remove, and the direct
//! evaluation is already faster than LIBSVM's in the benchmark (`benches/svm.rs`;
//! docs/classify.md). A faer variant was not benchmarked.
//!
//! # Example
//!
//! A precondition learned from states where a skill ran (x₀ > 0 and x₁ > −0.5) and where it did
//! not, through pamdp-core's trait:
//!
//! ```
//! use classify::{SvmLearnerParams, Selection, SvmPreconditionLearner};
//! use ndarray::Array2;
//! use pamdp_core::{PreconditionLearner, PreconditionModel};
//!
//! // A 20 × 20 grid over [−1.5, 1.5]² and a third variable that carries no signal.
//! let x = Array2::from_shape_fn((400, 3), |(i, j)| match j {
//!     0 => -1.5 + 3.0 * (i % 20) as f64 / 19.0,
//!     1 => -1.5 + 3.0 * (i / 20) as f64 / 19.0,
//!     _ => ((i * 7919) % 13) as f64,
//! });
//! let inside = |r: ndarray::ArrayView1<'_, f64>| r[0] > 0.0 && r[1] > -0.5;
//! let pos: Vec<usize> = (0..400).filter(|&i| inside(x.row(i))).collect();
//! let neg: Vec<usize> = (0..400).filter(|&i| !inside(x.row(i))).collect();
//! let (pos, neg) = (x.select(ndarray::Axis(0), &pos), x.select(ndarray::Axis(0), &neg));
//!
//! let learner = SvmPreconditionLearner::new(SvmLearnerParams::fast())?;
//! let pre = learner.learn(pos.view(), neg.view(), 7)?;
//! assert_eq!(pre.variables(), &[0, 1]); // the noise variable is not selected
//! assert!(pre.probability(ndarray::array![1.0, 0.5, 5.0].view()) > 0.9);
//! assert!(pre.probability(ndarray::array![-1.0, 0.5, 5.0].view()) < 0.1);
//! assert!(pre.probability(ndarray::array![1.0, -1.2, 5.0].view()) < 0.1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod anova;
pub mod error;
pub mod folds;
pub mod grid;
pub mod learner;
pub mod logistic;
pub mod partition_fit;
pub mod platt;
pub mod prob;
pub mod scale;
pub mod stability;
pub mod svm;
pub mod wrapper;

mod cv;
mod data;
mod kernel;
mod predict;
mod smo;

pub use anova::{anova_top_k, f_classif};
pub use error::{ClassifyError, Result};
pub use folds::stratified_folds;
pub use grid::{GridParams, GridPoint, GridSearch, Scoring, svm_grid_search};
pub use kernel::rbf;
pub use learner::{PreconditionClassifier, Selection, SvmLearnerParams, SvmPreconditionLearner};
pub use logistic::L1Logistic;
pub use partition_fit::{fair_shares, fit_partition};
pub use platt::Sigmoid;
pub use prob::ProbabilisticSvm;
pub use scale::Scaler;
pub use stability::{Stability, StabilityParams, stability_selected, stability_selection};
pub use svm::{ClassWeight, Svm, SvmParams};
pub use wrapper::{WrapperParams, wrapper_selection};
