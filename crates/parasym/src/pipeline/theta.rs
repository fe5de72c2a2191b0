//! The θ search stage: the trait and the range it returns live in `pamdp-core`
//! ([`ThetaSearch`], [`ThetaChoice`]), the paper's search in `intersect`
//! ([`BoostedThetaSearch`]: gradient-boosted θ probability clustering, §IV-B2). They are
//! re-exported here, where the pipeline uses them.

pub use intersect::{BoostedThetaSearch, MAX_GRID_POINTS};
pub use pamdp_core::{ThetaChoice, ThetaSearch};
