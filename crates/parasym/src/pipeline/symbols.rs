//! Symbols from grounding sets: each partition outcome's next states on a factor, and the start
//! states on a factor, are candidate distributional symbols (§II-B); sets that a two-sample test
//! cannot tell apart become one symbol (§IV-A2: "If they are not [significantly different],
//! their grounding sets are merged into a single symbol").

use ndarray::{Array2, ArrayView2, Axis};
use serde::{Deserialize, Serialize};

use crate::pipeline::Error;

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

/// Samples of the variables of one factor, from one source.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundingSet {
    /// The factor's index.
    pub factor: usize,
    /// One row per sample, one column per variable of the factor.
    pub samples: Array2<f64>,
    /// Where the samples came from.
    pub source: Source,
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

/// Decides which grounding sets over one factor describe the same distribution.
pub trait SymbolMerger: Send + Sync {
    /// Groups `sets` (all over the same variables); each group becomes one symbol. Every index
    /// appears in exactly one group.
    ///
    /// # Errors
    /// Implementation-specific.
    fn groups(&self, sets: &[ArrayView2<'_, f64>]) -> Result<Vec<Vec<usize>>, Error>;
}

/// Builds the symbols: per factor, in factor order, merge that factor's sets and make one symbol
/// per group, groups ordered by their first set. Returns the symbols and, for each input set, the
/// symbol it went into.
///
/// # Errors
/// The merger's errors; [`Error::Model`] if it loses or repeats a set.
pub fn build_symbols(
    sets: &[GroundingSet],
    n_factors: usize,
    merger: &dyn SymbolMerger,
) -> Result<(Vec<SymbolGrounding>, Vec<usize>), Error> {
    let mut symbols = Vec::new();
    let mut of_set = vec![usize::MAX; sets.len()];
    for f in 0..n_factors {
        let members: Vec<usize> = (0..sets.len()).filter(|&i| sets[i].factor == f).collect();
        if members.is_empty() {
            continue;
        }
        let views: Vec<ArrayView2<'_, f64>> =
            members.iter().map(|&i| sets[i].samples.view()).collect();
        let mut groups = merger.groups(&views)?;
        for g in &mut groups {
            g.sort_unstable();
        }
        groups.sort();
        let mut seen = vec![false; members.len()];
        for g in groups {
            let mut parts = Vec::new();
            let mut sources = Vec::new();
            for &j in &g {
                if j >= members.len() || std::mem::replace(&mut seen[j], true) {
                    return Err(Error::Model(format!(
                        "the symbol merger returned set {j} twice or out of range"
                    )));
                }
                of_set[members[j]] = symbols.len();
                parts.push(sets[members[j]].samples.view());
                sources.push(sets[members[j]].source);
            }
            let samples =
                ndarray::concatenate(Axis(0), &parts).map_err(|e| Error::Model(e.to_string()))?;
            symbols.push(SymbolGrounding {
                factor: f,
                samples,
                sources,
            });
        }
        if seen.iter().any(|s| !s) {
            return Err(Error::Model(
                "the symbol merger left a grounding set out".into(),
            ));
        }
    }
    Ok((symbols, of_set))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// Merges sets whose means lie within 0.5 of each other's (transitively, in order).
    struct ByMean;
    impl SymbolMerger for ByMean {
        fn groups(&self, sets: &[ArrayView2<'_, f64>]) -> Result<Vec<Vec<usize>>, Error> {
            let means: Vec<f64> = sets.iter().map(|s| s.mean().unwrap_or(0.0)).collect();
            let mut groups: Vec<Vec<usize>> = Vec::new();
            for (i, m) in means.iter().enumerate() {
                match groups.iter_mut().find(|g| (means[g[0]] - m).abs() < 0.5) {
                    Some(g) => g.push(i),
                    None => groups.push(vec![i]),
                }
            }
            Ok(groups)
        }
    }

    fn set(factor: usize, value: f64, rows: usize, source: Source) -> GroundingSet {
        GroundingSet {
            factor,
            samples: Array2::from_elem((rows, 1), value),
            source,
        }
    }

    #[test]
    fn alike_sets_of_one_factor_merge_and_factors_stay_apart() {
        let e = |p| Source::Effect {
            partition: p,
            outcome: 0,
        };
        let sets = vec![
            set(0, 1.0, 3, Source::Start),
            set(1, 1.0, 2, Source::Start),
            set(0, 1.2, 4, e(0)),
            set(0, 5.0, 2, e(1)),
        ];
        let (symbols, of_set) = build_symbols(&sets, 2, &ByMean).unwrap();
        assert_eq!(symbols.len(), 3);
        assert_eq!(of_set, vec![0, 2, 0, 1]);
        assert_eq!(symbols[0].samples.nrows(), 7);
        assert_eq!(symbols[0].sources, vec![Source::Start, e(0)]);
        assert_eq!(symbols[2].factor, 1);
    }

    struct Lossy;
    impl SymbolMerger for Lossy {
        fn groups(&self, _: &[ArrayView2<'_, f64>]) -> Result<Vec<Vec<usize>>, Error> {
            Ok(vec![vec![0]])
        }
    }

    #[test]
    fn a_merger_that_loses_a_set_is_an_error() {
        let sets = vec![set(0, 1.0, 3, Source::Start), set(0, 2.0, 3, Source::Start)];
        assert!(matches!(
            build_symbols(&sets, 1, &Lossy),
            Err(Error::Model(_))
        ));
    }
}
