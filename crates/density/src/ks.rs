//! Two-sample Kolmogorov–Smirnov test.

use serde::{Deserialize, Serialize};

/// How a KS p-value is computed (scipy's `method`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum KsMethod {
    /// Exact when both samples have at most 10,000 values, else asymptotic.
    Auto,
    /// The exact null distribution.
    Exact,
    /// The asymptotic distribution.
    Asymptotic,
}
