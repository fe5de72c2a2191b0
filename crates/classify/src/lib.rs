//! Precondition models for parasym: the conditional symbols of Ames, Thackston & Konidaris
//! (IROS 2018, §II-B), Pre(o, s) = P(s ∈ I_o), as probabilistic classifiers.
//!
//! # Example
//!
//! An RBF SVM with Platt probabilities on points inside and outside the unit circle:
//!
//! ```
//! use classify::{ProbabilisticSvm, SvmParams};
//! use ndarray::Array2;
//!
//! // A 20 × 20 grid over [−1.5, 1.5]².
//! let x = Array2::from_shape_fn((400, 2), |(i, j)| {
//!     let k = if j == 0 { i % 20 } else { i / 20 };
//!     -1.5 + 3.0 * k as f64 / 19.0
//! });
//! let y: Vec<bool> = x.outer_iter().map(|r| r[0] * r[0] + r[1] * r[1] < 1.0).collect();
//! let model = ProbabilisticSvm::fit(x.view(), &y, &SvmParams::default(), 5, 7)?;
//! let p = model.predict_proba(ndarray::array![[0.0, 0.0], [1.4, 1.4]].view())?;
//! assert!(p[0] > 0.5 && p[1] < 0.5);
//! # Ok::<(), classify::ClassifyError>(())
//! ```
#![deny(missing_docs)]

pub mod anova;
pub mod error;
pub mod folds;
pub mod grid;
pub mod learner;
pub mod logistic;
pub mod platt;
pub mod prob;
pub mod scale;
pub mod stability;
pub mod svm;
pub mod wrapper;

mod cv;
mod data;
mod kernel;
mod smo;

pub use anova::{anova_top_k, f_classif};
pub use error::{ClassifyError, Result};
pub use folds::stratified_folds;
pub use grid::{GridParams, GridPoint, GridSearch, Scoring, grid_search};
pub use kernel::rbf;
pub use learner::{Params, PreconditionClassifier, Selection, SvmPreconditionLearner};
pub use logistic::L1Logistic;
pub use platt::Sigmoid;
pub use prob::ProbabilisticSvm;
pub use scale::Scaler;
pub use stability::{Stability, StabilityParams, stability_selection};
pub use svm::{ClassWeight, Svm, SvmParams};
pub use wrapper::{WrapperParams, wrapper_selection};
