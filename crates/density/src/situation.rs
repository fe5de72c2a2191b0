//! One symbol per situation: the symbol merger that groups grounding sets whose distributions
//! coincide at the clustering resolution ([`SituationMerger`]), the default of `parasym`'s
//! pipeline; the paper's KS test is [`crate::KsMerger`].

use std::sync::Arc;

use pamdp_core::{Clusterer, SymbolMerger};

use crate::error::{DensityError, Result};
use crate::wasserstein::SortedColumns;

/// One situation, one symbol: grounding sets whose distributions coincide at the clustering
/// resolution are one symbol, whatever the sample size.
///
/// Two sets are the same situation when, on every variable of their factor, the first
/// Wasserstein distance between their samples ([`crate::wasserstein_1d`], the area between
/// the two empirical distribution functions, in the variable's units) is at most half the
/// resolution ε — the DBSCAN radius the partitions were clustered with, the scale below which
/// the user said states do not differ. A pixel of jitter between two sets of a wall lying in
/// one place is a pixel, at 100 samples or 100,000; two places one ε apart stay two symbols.
/// Sets are grouped by complete linkage, in order: each joins the first group every member of
/// which it matches, so A ~ B and B ~ C do not put A with C when A and C differ. Then two
/// groups whose pooled samples match (the same test on the pooled samples) are joined, the
/// earlier taking the later, until no two match: complete linkage alone can leave one
/// situation as two groups of nearly one distribution, which no state can be read as apart.
///
/// Why not the paper's test alone (§IV-A2, [`crate::KsMerger`]): a two-sample Kolmogorov–Smirnov
/// test asks whether two samples come from *exactly* the same distribution, and its power grows
/// with the sample size. On thousands of nearly deterministic samples it finds a difference of
/// a pixel or two significant: the catapult at 10,000 shots gave 52 symbols (the paper: 16),
/// at 100,000 shots 290, one physical situation (a wall lying at one place) split into several
/// symbols that no operator links, so the model grows with the data instead of with the world.
/// The JAIR authors' code merges by overlap (means within 0.1 and ranges overlapping in every
/// dimension, on normalized states); this rule is the same idea with a distance that is
/// defined for any pair of distributions and tied to the user's own clustering scale.
///
/// With [`SituationMerger::chained`], sets are also one situation when a dense chain of samples
/// joins them: all sets of the factor are pooled and clustered by the [`Clusterer`] given (in
/// `parasym`, DBSCAN at radius ε/2 with the clustering's `min_samples`), and sets most of whose
/// samples fall in one cluster are one symbol. A wall knocked down lands where θ sent it, and the landing places of neighbouring θ
/// ranges form one continuous strip; each range's set alone is narrow and lies more than ε/2
/// from the next range's, so without the chain the strip becomes one symbol per θ range, and
/// more data (more, narrower ranges) gives more symbols. The chain needs density at half the
/// clustering scale, so two places one ε apart, with nothing between them, stay two symbols.
#[derive(Clone, Debug)]
pub struct SituationMerger {
    /// The resolution ε, in the state variables' units (the partitions' DBSCAN radius).
    resolution: f64,
    /// The clustering of the pooled samples whose clusters join sets; `None` joins sets by
    /// their distance alone.
    chain: Option<Arc<dyn Clusterer>>,
}

impl SituationMerger {
    /// The merger at resolution ε.
    ///
    /// # Errors
    /// [`DensityError::InvalidParameter`] unless ε is finite and positive.
    pub fn new(resolution: f64) -> Result<Self> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(DensityError::invalid(
                "symbol resolution",
                resolution,
                "must be finite and positive",
            ));
        }
        Ok(Self {
            resolution,
            chain: None,
        })
    }

    /// The merger at resolution ε that also joins sets a dense chain of samples connects: the
    /// clusters `chain` finds in the pooled samples of a factor (DBSCAN at radius ε/2 with the
    /// partitions' `min_samples` is the chain `parasym` uses).
    ///
    /// # Errors
    /// [`DensityError::InvalidParameter`] unless ε is finite and positive.
    pub fn chained(resolution: f64, chain: impl Clusterer + 'static) -> Result<Self> {
        Ok(Self {
            chain: Some(Arc::new(chain)),
            ..Self::new(resolution)?
        })
    }

    /// The resolution ε.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The clustering that joins chained sets, when there is one.
    pub fn chain(&self) -> Option<&dyn Clusterer> {
        self.chain.as_deref()
    }

    /// For each set, the cluster of the pooled DBSCAN at radius ε/2 that holds more than half
    /// of its samples, if any (all `None` without chaining).
    fn homes(
        &self,
        sets: &[ndarray::ArrayView2<'_, f64>],
    ) -> pamdp_core::Result<Vec<Option<usize>>> {
        let Some(chain) = &self.chain else {
            return Ok(vec![None; sets.len()]);
        };
        let rows: usize = sets.iter().map(|s| s.nrows()).sum();
        let cols = sets.first().map_or(0, |s| s.ncols());
        if rows == 0 || cols == 0 || sets.len() < 2 {
            return Ok(vec![None; sets.len()]);
        }
        let mut pool = ndarray::Array2::zeros((rows, cols));
        let mut at = 0;
        for s in sets {
            pool.slice_mut(ndarray::s![at..at + s.nrows(), ..])
                .assign(s);
            at += s.nrows();
        }
        let labels = chain.clusters(pool.view())?;
        let mut at = 0;
        Ok(sets
            .iter()
            .map(|s| {
                let mine = &labels[at..at + s.nrows()];
                at += s.nrows();
                let mut counts: std::collections::BTreeMap<usize, usize> = Default::default();
                for l in mine.iter().flatten() {
                    *counts.entry(*l).or_default() += 1;
                }
                counts
                    .into_iter()
                    .find(|&(_, c)| 2 * c > s.nrows())
                    .map(|(l, _)| l)
            })
            .collect())
    }

    /// Whether two sets are one situation: every column's W₁ at most ε/2.
    fn same(&self, a: &SortedColumns, b: &SortedColumns) -> bool {
        (0..a.ncols()).all(|c| a.distance(b, c).is_some_and(|d| d <= self.resolution / 2.0))
    }
}

impl SymbolMerger for SituationMerger {
    fn groups(&self, sets: &[ndarray::ArrayView2<'_, f64>]) -> pamdp_core::Result<Vec<Vec<usize>>> {
        let sorted = sets
            .iter()
            .map(|s| SortedColumns::new(*s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| pamdp_core::Error::failed("effects", "symbol merging", e))?;
        let homes = self.homes(sets)?;
        let mut groups: Vec<Vec<usize>> = Vec::new();
        // The group each pooled cluster's sets went into.
        let mut group_of: std::collections::BTreeMap<usize, usize> = Default::default();
        for (i, set) in sorted.iter().enumerate() {
            let chained = homes[i].and_then(|c| group_of.get(&c).copied());
            let g = match chained.or_else(|| {
                groups
                    .iter()
                    .position(|g| g.iter().all(|&j| self.same(set, &sorted[j])))
            }) {
                Some(g) => {
                    groups[g].push(i);
                    g
                }
                None => {
                    groups.push(vec![i]);
                    groups.len() - 1
                }
            };
            if let Some(c) = homes[i] {
                group_of.entry(c).or_insert(g);
            }
        }
        self.join_pooled(sets, groups)
    }
}

impl SituationMerger {
    /// The second pass of [`SituationMerger::groups`]: two groups whose pooled samples are one
    /// situation (every column's W₁ at most ε/2, as for two sets) become one, the earlier
    /// taking the later, until no two are.
    ///
    /// Complete linkage keeps a set out of a group when one member is more than ε/2 from it,
    /// so one situation can end as two groups with nearly the same distribution: on the
    /// 10⁶-shot catapult (seed 7) a wall lying flat gave `wall3.y ≈ 0.100 ± 0.006` from 90,039
    /// samples and `0.100 ± 0.000` from 25,904; this pass joins wall 3's three such pairs
    /// (27 symbols → 24). A state read by its nearest grounding sample cannot tell such a pair
    /// apart. Groups one ε apart stay two (their pooled W₁ is about ε).
    fn join_pooled(
        &self,
        sets: &[ndarray::ArrayView2<'_, f64>],
        mut groups: Vec<Vec<usize>>,
    ) -> pamdp_core::Result<Vec<Vec<usize>>> {
        let pool = |g: &[usize]| -> pamdp_core::Result<SortedColumns> {
            let views: Vec<_> = g.iter().map(|&i| sets[i]).collect();
            let rows = ndarray::concatenate(ndarray::Axis(0), &views)
                .map_err(|e| pamdp_core::Error::failed("effects", "symbol merging", e))?;
            SortedColumns::new(rows.view())
                .map_err(|e| pamdp_core::Error::failed("effects", "symbol merging", e))
        };
        let mut pooled = groups
            .iter()
            .map(|g| pool(g))
            .collect::<pamdp_core::Result<Vec<_>>>()?;
        loop {
            let n = groups.len();
            let pair = (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                .find(|&(i, j)| self.same(&pooled[i], &pooled[j]));
            let Some((i, j)) = pair else {
                return Ok(groups);
            };
            let later = groups.remove(j);
            pooled.remove(j);
            groups[i].extend(later);
            groups[i].sort_unstable();
            pooled[i] = pool(&groups[i])?;
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use ndarray::{Array2, ArrayView2};

    /// Every row in one cluster.
    #[derive(Debug)]
    struct OneCluster;
    impl Clusterer for OneCluster {
        fn clusters(&self, rows: ArrayView2<'_, f64>) -> pamdp_core::Result<Vec<Option<usize>>> {
            Ok(vec![Some(0); rows.nrows()])
        }
    }

    fn at(x: f64, n: usize) -> Array2<f64> {
        Array2::from_shape_fn((n, 1), |(i, _)| x + 0.001 * i as f64)
    }

    #[test]
    fn sets_within_half_the_resolution_are_one_symbol_and_a_chain_joins_the_rest() {
        let sets = [at(0.0, 20), at(0.1, 20), at(2.0, 20)];
        let views: Vec<ArrayView2<'_, f64>> = sets.iter().map(|s| s.view()).collect();
        let plain = SituationMerger::new(0.32).unwrap();
        // W₁ of the first two is 0.1 ≤ 0.16; the third lies 2 away.
        assert_eq!(plain.groups(&views).unwrap(), vec![vec![0, 1], vec![2]]);
        // A chain that holds every sample joins all three.
        let chained = SituationMerger::chained(0.32, OneCluster).unwrap();
        assert_eq!(chained.groups(&views).unwrap(), vec![vec![0, 1, 2]]);
        assert!(chained.chain().is_some() && plain.chain().is_none());
        assert_eq!(plain.resolution(), 0.32);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                SituationMerger::new(bad),
                Err(DensityError::InvalidParameter { .. })
            ));
        }
    }
}
