//! The groundings of distributional symbols (§II-B, §IV-A2), as the stages that build symbols
//! and those that read them share them: the factors a symbol is defined over, and the samples
//! grounding it with where they came from. The `density` crate builds them (its `factors` and
//! `symbols` modules, which re-export these types); operator building
//! ([`crate::OperatorBuilder`]) reads them.

use ndarray::{Array2, Axis};
use serde::{Deserialize, Serialize};

/// A factor: state variables (indices, ascending) that exactly the same outcomes change
/// (Konidaris, Kaelbling & Lozano-Pérez 2018, §4.2). A symbol is defined over one factor, so an
/// effect that changes several independent factors is described by one symbol per factor.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Factor {
    /// The state variables of the factor.
    pub variables: Vec<usize>,
}

/// Where a grounding set came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Source {
    /// The start states of episodes.
    Start,
    /// The next states of one outcome of one partition.
    Effect {
        /// The partition's index in the learner's list.
        partition: usize,
        /// The outcome's index within the partition.
        outcome: usize,
    },
}

/// A learned distributional symbol: a factor and the samples grounding it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SymbolGrounding {
    /// The factor the symbol is defined over.
    pub factor: usize,
    /// The grounding samples (the union of the merged sets), one row per sample.
    pub samples: Array2<f64>,
    /// The sets merged into it.
    pub sources: Vec<Source>,
}

impl SymbolGrounding {
    /// The grounding with at most `max` of its samples (every k-th row, in order): reading a
    /// state's symbol from it is as good for the sets a DBSCAN scale separates, and costs
    /// `max` rows however many samples the data gave.
    pub fn thinned(&self, max: usize) -> SymbolGrounding {
        let n = self.samples.nrows();
        if n <= max {
            return self.clone();
        }
        let rows: Vec<usize> = (0..max).map(|k| k * n / max).collect();
        SymbolGrounding {
            factor: self.factor,
            samples: self.samples.select(Axis(0), &rows),
            sources: self.sources.clone(),
        }
    }
}
