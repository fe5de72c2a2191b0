//! Factors: groups of state variables that the same partitions change (Konidaris, Kaelbling &
//! Lozano-Pérez 2018, §4.2). A symbol is defined over one factor, so an effect that changes
//! several independent factors is described by one symbol per factor — the paper's Figure 2
//! shows this: wall 1's x is one symbol, its (y, φ) another.
//!
//! The [`Factor`] type lives in `pamdp-core` (`pamdp_core::grounding`), where operator building
//! reads it through the [`pamdp_core::OperatorBuilder`] stage; finding factors from the
//! partitions' effect masks is this crate's ([`factors`]), as are the symbols built on them
//! ([`crate::symbols`]) and the images read through those symbols ([`crate::images`]). No other
//! concept crate groups variables.

pub use pamdp_core::grounding::Factor;

/// Groups variables by the set of outcome masks that contain them. Variables no mask contains
/// form no factor: nothing changes them, so no symbol needs to speak of them.
///
/// `masks[k]` is the list of variables outcome `k` changes. Factors come out ordered by their
/// first variable, so the result does not depend on the order of the masks' entries.
pub fn factors(n_vars: usize, masks: &[Vec<usize>]) -> Vec<Factor> {
    let mut modified_by: Vec<Vec<usize>> = vec![Vec::new(); n_vars];
    for (k, mask) in masks.iter().enumerate() {
        for &v in mask {
            if v < n_vars && modified_by[v].last() != Some(&k) {
                modified_by[v].push(k);
            }
        }
    }
    let mut out: Vec<(Vec<usize>, Factor)> = Vec::new();
    for (v, by) in modified_by.into_iter().enumerate() {
        if by.is_empty() {
            continue;
        }
        match out.iter_mut().find(|(key, _)| *key == by) {
            Some((_, f)) => f.variables.push(v),
            None => out.push((by, Factor { variables: vec![v] })),
        }
    }
    out.into_iter().map(|(_, f)| f).collect()
}

/// The index of the factor holding variable `v`, if any.
pub fn factor_of(factors: &[Factor], v: usize) -> Option<usize> {
    factors.iter().position(|f| f.variables.contains(&v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variables_changed_together_share_a_factor() {
        // Outcome 0 slides wall 1 (x only); outcome 1 topples it (x, y, φ); outcome 2 topples
        // wall 2 (vars 3, 4, 5). Var 6 never changes.
        let masks = vec![vec![0], vec![0, 1, 2], vec![3, 4, 5]];
        let f = factors(7, &masks);
        let vars: Vec<Vec<usize>> = f.iter().map(|f| f.variables.clone()).collect();
        assert_eq!(vars, vec![vec![0], vec![1, 2], vec![3, 4, 5]]);
        assert_eq!(factor_of(&f, 2), Some(1));
        assert_eq!(factor_of(&f, 6), None);
    }

    #[test]
    fn mask_order_does_not_matter() {
        let a = factors(4, &[vec![2, 0], vec![1]]);
        let b = factors(4, &[vec![0, 2], vec![1]]);
        assert_eq!(a, b);
        assert_eq!(a[0].variables, vec![0, 2]);
    }
}
