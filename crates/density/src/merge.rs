//! Symbol merging by two-sample KS tests (paper §IV-A2): "Each effect distribution is checked
//! against the other effect distributions using a 2-sample Kolmogorov–Smirnov test to ensure
//! that the distributions are significantly different. If they are not, their grounding sets are
//! merged into a single symbol."

use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use crate::{DensityError, KsResult, MergeParams, Result, ks_2samp};

/// The per-dimension comparison of two sample sets over the same variables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// One KS test per variable (column).
    pub tests: Vec<KsResult>,
    /// The Bonferroni threshold α / d each p-value is compared with.
    pub threshold: f64,
    /// True when no variable differs significantly: p ≥ α / d, or D ≤
    /// [`MergeParams::min_statistic`], for every one.
    pub same: bool,
}

/// Compares two sample sets (rows = samples, same columns) variable by variable with the KS
/// test, Bonferroni-corrected over the d variables, on the samples as given (not on draws from
/// a fitted density, so the test has the power of the real sample counts).
///
/// # Errors
/// Bad `params`; different column counts ([`DensityError::DimensionMismatch`]); an empty set;
/// a NaN.
pub fn compare(
    a: ArrayView2<'_, f64>,
    b: ArrayView2<'_, f64>,
    params: &MergeParams,
) -> Result<Comparison> {
    params.check()?;
    if a.ncols() != b.ncols() {
        return Err(DensityError::DimensionMismatch {
            what: "columns of the second sample set".into(),
            expected: a.ncols(),
            got: b.ncols(),
        });
    }
    if a.ncols() == 0 {
        return Err(DensityError::Empty {
            what: "sample set columns".into(),
        });
    }
    let threshold = params.alpha / a.ncols() as f64;
    let tests = a
        .columns()
        .into_iter()
        .zip(b.columns())
        .map(|(x, y)| ks_2samp(&x.to_vec(), &y.to_vec(), params.method))
        .collect::<Result<Vec<_>>>()?;
    let same = tests
        .iter()
        .all(|t| t.pvalue >= threshold || t.statistic <= params.min_statistic);
    Ok(Comparison {
        tests,
        threshold,
        same,
    })
}

/// Groups sample sets over the same variables into symbols: two sets are joined when
/// [`compare`] finds them the same, and groups are the connected components of that relation
/// (so "the same as" is closed transitively, as merging grounding sets one pair at a time
/// would). Each group lists set indices ascending; groups are ordered by their smallest index.
/// The result depends only on the sets, not on the order pairs are examined, and permuting the
/// input permutes the indices of the output.
///
/// ```
/// use density::{merge_groups, MergeParams};
/// use ndarray::Array2;
///
/// let at = |c: f64| Array2::from_shape_fn((60, 1), |(i, _)| c + (i as f64 * 0.618).fract());
/// let sets = [at(0.0), at(5.0), at(0.01)];
/// let views: Vec<_> = sets.iter().map(|s| s.view()).collect();
/// // Sets 0 and 2 are one symbol, set 1 another.
/// assert_eq!(merge_groups(&views, &MergeParams::default())?, vec![vec![0, 2], vec![1]]);
/// # Ok::<(), density::DensityError>(())
/// ```
///
/// # Errors
/// As [`compare`], for the first bad pair; sets are checked before any test runs.
pub fn merge_groups(sets: &[ArrayView2<'_, f64>], params: &MergeParams) -> Result<Vec<Vec<usize>>> {
    params.check()?;
    for (i, s) in sets.iter().enumerate() {
        if s.nrows() == 0 || s.ncols() == 0 {
            return Err(DensityError::Empty {
                what: format!("sample set {i}"),
            });
        }
        if s.ncols() != sets[0].ncols() {
            return Err(DensityError::DimensionMismatch {
                what: format!("columns of sample set {i}"),
                expected: sets[0].ncols(),
                got: s.ncols(),
            });
        }
    }
    let _span = tracing::debug_span!("merge_groups", sets = sets.len()).entered();
    let mut parent: Vec<usize> = (0..sets.len()).collect();
    for i in 0..sets.len() {
        for j in (i + 1)..sets.len() {
            if find(&mut parent, i) != find(&mut parent, j)
                && compare(sets[i], sets[j], params)?.same
            {
                let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                parent[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut slot = vec![usize::MAX; sets.len()];
    for i in 0..sets.len() {
        let r = find(&mut parent, i);
        if slot[r] == usize::MAX {
            slot[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[slot[r]].push(i);
    }
    Ok(groups)
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// The symbol merger of the paper: two-sample Kolmogorov–Smirnov tests per dimension,
/// Bonferroni-corrected ([`compare`]), the [`pamdp_core::SymbolMerger`] of the pipeline, grouped by complete linkage.
#[derive(Clone, Debug, Default)]
pub struct KsMerger {
    /// The test's settings.
    pub params: MergeParams,
}

impl pamdp_core::SymbolMerger for KsMerger {
    /// Complete linkage: each set, in order, joins the first group with every member of which
    /// the KS tests find no significant difference, else starts a group. Unlike connected
    /// components, A ~ B and B ~ C do not put A with C when A and C differ.
    fn groups(&self, sets: &[ArrayView2<'_, f64>]) -> pamdp_core::Result<Vec<Vec<usize>>> {
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for (i, set) in sets.iter().enumerate() {
            let mut home = None;
            for (g, members) in groups.iter().enumerate() {
                let mut all = true;
                for &j in members {
                    let c = compare(*set, sets[j], &self.params)
                        .map_err(|e| pamdp_core::Error::failed("effects", "symbol merging", e))?;
                    if !c.same {
                        all = false;
                        break;
                    }
                }
                if all {
                    home = Some(g);
                    break;
                }
            }
            match home {
                Some(g) => groups[g].push(i),
                None => groups.push(vec![i]),
            }
        }
        Ok(groups)
    }
}
