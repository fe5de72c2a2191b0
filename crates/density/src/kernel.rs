//! The Gaussian kernel sum at the heart of every density here, in log space.
//!
//! For points x_1..x_n (already standardized), a query x and bandwidth h,
//!
//! ```text
//! log Σ_i exp(−½‖x − x_i‖² / h²)  =  −½ d²_min / h²  +  log Σ_i exp(−½ (d²_i − d²_min) / h²)
//! ```
//!
//! (the log-sum-exp trick with the nearest point as the shift, so nothing underflows however far
//! the query is). A point is skipped when its term is below exp(−c²/2) times the largest one;
//! with n points the skipped mass is at most n·exp(−c²/2) of the sum, so the log changes by at
//! most n·exp(−c²/2). The cut-off is c² = 2 ln(n / tol) to keep that below `tol`
//! (c ≈ 8.6 bandwidths for n = 10⁴, tol = 10⁻¹²): the cut-off changes results by less than the
//! tolerance, never by more, and a query far from all points still gets its exact value.

/// ln(2π).
pub(crate) const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// c² such that skipping terms below exp(−c²/2)·max changes the log-sum by at most `tol`.
pub(crate) fn cutoff_sq(n: usize, tol: f64) -> f64 {
    if tol <= 0.0 {
        return f64::INFINITY;
    }
    (2.0 * ((n.max(1) as f64) / tol).ln()).max(0.0)
}

/// ‖a − b‖².
#[inline]
pub(crate) fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Squared distances from `x` to every row of `points` (row-major, width `x.len()`) into
/// `buf`; returns the smallest.
pub(crate) fn sq_dists_into(points: &[f64], x: &[f64], buf: &mut Vec<f64>) -> f64 {
    buf.clear();
    let mut min = f64::INFINITY;
    for row in points.chunks_exact(x.len().max(1)) {
        let d2 = sq_dist(row, x);
        min = min.min(d2);
        buf.push(d2);
    }
    min
}

/// log Σ_i exp(−½ d²_i / h²) from the squared distances `d2` (smallest `min`), skipping terms
/// below exp(−c²/2)·max where `cut2` = c². −∞ when `d2` is empty.
pub(crate) fn log_sum_from_sq(d2: &[f64], min: f64, inv_h2: f64, cut2: f64) -> f64 {
    if d2.is_empty() {
        return f64::NEG_INFINITY;
    }
    let mut s = 0.0;
    for &d in d2 {
        let t = (d - min) * inv_h2;
        if t <= cut2 {
            s += (-0.5 * t).exp();
        }
    }
    -0.5 * min * inv_h2 + s.ln()
}

/// e^u for u in [−708, 0], to within about one ulp (the tests bound it by 4·10⁻¹⁶ relative).
///
/// Written without branches or table look-ups, so a loop of them vectorizes: u = k·ln 2 + r with
/// k = round(u / ln 2) (by the 1.5·2⁵² shift), |r| ≤ ln 2 / 2, e^r by its Taylor polynomial of
/// degree 13 (remainder below 10⁻¹⁷), and 2^k put straight into the exponent bits.
#[inline(always)]
pub(crate) fn exp_nonpos(u: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    const C: [f64; 14] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5_040.0,
        1.0 / 40_320.0,
        1.0 / 362_880.0,
        1.0 / 3_628_800.0,
        1.0 / 39_916_800.0,
        1.0 / 479_001_600.0,
        1.0 / 6_227_020_800.0,
    ];
    let kf = u * std::f64::consts::LOG2_E + SHIFT;
    let k = kf - SHIFT;
    let r = (u - k * LN2_HI) - k * LN2_LO;
    let mut p = C[13];
    for c in C[..13].iter().rev() {
        p = p * r + c;
    }
    p * f64::from_bits(kf.to_bits().wrapping_add(1023) << 52)
}

/// Σ_i exp(−t_i · a) for t_i·a ≥ 0, in a fixed order (four interleaved partial sums, then the
/// tail), so the result depends only on the input. Terms below e^−708 count as e^−708: the
/// callers shift so the largest term is 1, where that changes the sum by under 10⁻³⁰⁰ per term.
pub(crate) fn sum_exp_neg(t: &[f64], a: f64) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut chunks = t.chunks_exact(4);
    for c in &mut chunks {
        for (s, v) in acc.iter_mut().zip(c) {
            *s += exp_nonpos((-v * a).max(-708.0));
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for v in chunks.remainder() {
        s += exp_nonpos((-v * a).max(-708.0));
    }
    s
}

/// out_i = exp(−t_i · a) for t_i·a ≥ 0 (terms below e^−708 as e^−708).
pub(crate) fn exp_neg_into(t: &[f64], a: f64, out: &mut [f64]) {
    for (o, v) in out.iter_mut().zip(t) {
        *o = exp_nonpos((-v * a).max(-708.0));
    }
}

/// Σ_i v_i in a fixed order (four interleaved partial sums, then the tail).
pub(crate) fn sum_fixed(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut chunks = v.chunks_exact(4);
    for c in &mut chunks {
        for (s, x) in acc.iter_mut().zip(c) {
            *s += x;
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for x in chunks.remainder() {
        s += x;
    }
    s
}

/// log of the normalizing constant of a d-dimensional Gaussian kernel with bandwidth h:
/// log((2π)^{d/2} h^d).
pub(crate) fn log_norm(dim: usize, h: f64) -> f64 {
    dim as f64 * (0.5 * LN_2PI + h.ln())
}

/// log Σ_i exp(a_i), exactly, −∞ for no terms.
pub(crate) fn log_sum_exp(a: &[f64]) -> f64 {
    let max = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        return max;
    }
    max + a.iter().map(|v| (v - max).exp()).sum::<f64>().ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_sum_matches_direct_sum_for_moderate_distances() {
        let d2 = [0.5, 1.0, 2.0, 4.0];
        let h: f64 = 0.7;
        let direct: f64 = d2
            .iter()
            .map(|d| (-0.5 * d / (h * h)).exp())
            .sum::<f64>()
            .ln();
        let got = log_sum_from_sq(&d2, 0.5, 1.0 / (h * h), f64::INFINITY);
        assert!((got - direct).abs() < 1e-14);
    }

    #[test]
    fn far_query_keeps_its_exact_value() {
        // exp(−½·10⁶) underflows, the log-sum-exp does not.
        let d2 = [1e6, 1e6 + 2.0];
        let got = log_sum_from_sq(&d2, 1e6, 1.0, cutoff_sq(2, 1e-12));
        let want = -0.5e6 + (1.0 + (-1.0f64).exp()).ln();
        assert!((got - want).abs() < 1e-9);
    }

    #[test]
    fn cutoff_bounds_the_error() {
        let c2 = cutoff_sq(1000, 1e-12);
        // The largest term skipped is below exp(−c²/2) ≤ tol / n.
        assert!((-0.5 * c2).exp() * 1000.0 <= 1e-12 * (1.0 + 1e-9));
        assert_eq!(cutoff_sq(10, 0.0), f64::INFINITY);
    }

    #[test]
    fn fast_exp_is_within_an_ulp_or_two() {
        let mut worst = 0.0f64;
        for i in 0..200_000 {
            let u = -(i as f64) * 3.54e-3; // down to −708
            let (got, want) = (exp_nonpos(u), u.exp());
            worst = worst.max(((got - want) / want).abs());
        }
        assert!(worst < 4e-16, "{worst:e}");
        assert_eq!(exp_nonpos(0.0), 1.0);
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.5];
        let direct: f64 = t.iter().map(|v: &f64| (-v * 0.3).exp()).sum();
        assert!((sum_exp_neg(&t, 0.3) - direct).abs() < 1e-15 * direct);
    }

    #[test]
    fn log_sum_exp_of_nothing_is_minus_infinity() {
        assert_eq!(log_sum_exp(&[]), f64::NEG_INFINITY);
        assert!((log_sum_exp(&[0.0, 0.0]) - 2f64.ln()).abs() < 1e-15);
    }
}
