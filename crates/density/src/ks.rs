//! The two-sample Kolmogorov–Smirnov test, as scipy's `ks_2samp` (two-sided).
//!
//! statrs 0.19 has `ks_twosample`, but it does not give scipy's numbers: its asymptotic
//! p-value is Kolmogorov's limiting series at √(mn/(m+n))·D, where scipy evaluates the exact
//! finite-n distribution `kstwo.sf(D, round(mn/(m+n)))`, and its exact method counts lattice
//! paths in unnormalized floating point and refuses m·n > 10,000, where scipy is exact up to
//! 10,000 values per sample. So this module has its own:
//!
//! - the statistic D = sup |F₁ − F₂| from counts of each sample at or below every data value
//!   (ties handled as scipy does);
//! - **exact**: P(D ≥ d) over the C(m+n, n) equally likely interleavings. For m = n, the
//!   alternating reflection sum in Horner form; otherwise one minus the probability that a
//!   random lattice path stays strictly inside the band |x/m − y/n| < d, by the recurrence
//!   P(x, y) = x/(x+y)·P(x−1, y) + y/(x+y)·P(x, y−1), which keeps every entry a probability (no
//!   overflow, no size limit but time, O(m·n));
//! - **asymptotic**: the two-sided one-sample Kolmogorov distribution at n = round(mn/(m+n)),
//!   computed as Simard & L'Ecuyer (2011) recommend and scipy does: Ruben–Gambino closed forms at
//!   the ends, the Durbin matrix (Marsaglia–Tsang–Wang) for small n·x², the Pelz–Good expansion
//!   for large n, and 2 × the exact one-sided Smirnov tail (Birnbaum–Tingey sum, in logs) for the
//!   upper tail. Where scipy uses Pomeranz's recursion (n ≤ 140, 0.754693 < n·x² ≤ 4) we use the
//!   Durbin matrix, which is also exact.

use serde::{Deserialize, Serialize};

use crate::{DensityError, Result};

/// How a KS p-value is computed (scipy's `method`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum KsMethod {
    /// Exact when both samples have at most 10,000 values, else asymptotic (scipy's `auto`).
    Auto,
    /// The exact null distribution (scipy's `exact`; falls back to asymptotic when
    /// lcm(m, n) does not fit in 31 bits, as scipy does).
    Exact,
    /// The asymptotic distribution (scipy's `asymp`).
    Asymptotic,
}

/// The result of [`ks_2samp`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KsResult {
    /// D = sup_x |F₁(x) − F₂(x)| (for the exact method, rounded to a multiple of 1/lcm(m, n) as
    /// scipy does).
    pub statistic: f64,
    /// P(D ≥ statistic) under the hypothesis that both samples come from one distribution.
    pub pvalue: f64,
    /// The method actually used ([`KsMethod::Exact`] or [`KsMethod::Asymptotic`]).
    pub method: KsMethod,
}

/// Two-sided two-sample Kolmogorov–Smirnov test; equals scipy's
/// `ks_2samp(a, b, method=...)`.
///
/// # Errors
/// An empty sample ([`DensityError::Empty`]) or a NaN ([`DensityError::NonFinite`], row = index,
/// column 0 for `a` and 1 for `b`). Infinite values are allowed.
///
/// ```
/// use density::{ks_2samp, KsMethod};
/// // scipy.stats.ks_2samp([1, 2, 3, 4], [3, 4, 5, 6, 7]) → D = 0.6, p = 0.2857142857142857
/// let r = ks_2samp(&[1.0, 2.0, 3.0, 4.0], &[3.0, 4.0, 5.0, 6.0, 7.0], KsMethod::Auto)?;
/// assert!((r.statistic - 0.6).abs() < 1e-15);
/// assert!((r.pvalue - 2.0 / 7.0).abs() < 1e-12);
/// # Ok::<(), density::DensityError>(())
/// ```
pub fn ks_2samp(a: &[f64], b: &[f64], method: KsMethod) -> Result<KsResult> {
    let a = sorted_sample(a, "first KS sample", 0)?;
    let b = sorted_sample(b, "second KS sample", 1)?;
    let d = statistic(&a, &b);
    let (n1, n2) = (a.len(), b.len());
    let mut use_exact = match method {
        KsMethod::Auto => n1.max(n2) <= 10_000,
        KsMethod::Exact => true,
        KsMethod::Asymptotic => false,
    };
    let g = gcd(n1, n2);
    let (n1g, n2g) = (n1 / g, n2 / g);
    if use_exact && n1g as f64 >= i32::MAX as f64 / n2g as f64 {
        use_exact = false;
    }
    if use_exact {
        let lcm = (n1g * n2) as f64;
        let h = (d * lcm).round_ties_even();
        let d_lattice = h / lcm;
        let p = if h == 0.0 {
            1.0
        } else if n1 == n2 {
            prob_outside_square(n1, h as usize)
        } else {
            1.0 - prob_inside_band(n1, n2, g, h as usize)
        };
        if (0.0..=1.0).contains(&p) {
            return Ok(KsResult {
                statistic: d_lattice,
                pvalue: p,
                method: KsMethod::Exact,
            });
        }
    }
    let (m, n) = (n1.max(n2) as f64, n1.min(n2) as f64);
    let en = (m * n / (m + n)).round_ties_even().max(1.0);
    Ok(KsResult {
        statistic: d,
        pvalue: kolmogorov_sf(en as usize, d).clamp(0.0, 1.0),
        method: KsMethod::Asymptotic,
    })
}

fn sorted_sample(x: &[f64], what: &str, column: usize) -> Result<Vec<f64>> {
    if x.is_empty() {
        return Err(DensityError::Empty {
            what: what.to_string(),
        });
    }
    if let Some(row) = x.iter().position(|v| v.is_nan()) {
        return Err(DensityError::NonFinite {
            what: what.to_string(),
            row,
            column,
            value: f64::NAN,
        });
    }
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    Ok(v)
}

/// sup |F₁ − F₂| over the pooled values, with F counted at-or-below (searchsorted right).
fn statistic(a: &[f64], b: &[f64]) -> f64 {
    let (n1, n2) = (a.len() as f64, b.len() as f64);
    let (mut max, mut min) = (f64::NEG_INFINITY, f64::INFINITY);
    for &v in a.iter().chain(b) {
        let c1 = a.partition_point(|x| *x <= v) as f64 / n1;
        let c2 = b.partition_point(|x| *x <= v) as f64 / n2;
        let diff = c1 - c2;
        max = max.max(diff);
        min = min.min(diff);
    }
    let min_s = (-min).clamp(0.0, 1.0);
    if min_s > max { min_s } else { max }
}

fn gcd(mut a: usize, mut b: usize) -> usize {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// P(D_{n,n} ≥ h/n) = 2 Σ_k (−1)^{k−1} C(2n, n−kh)/C(2n, n), in nested (Horner) form so that no
/// subtraction of large terms happens.
fn prob_outside_square(n: usize, h: usize) -> f64 {
    let mut p = 0.0;
    for k in (0..=n / h).rev() {
        let mut a = 1.0;
        for j in 0..h {
            a = (n as f64 - (k * h + j) as f64) * a / (n as f64 + (k * h + j) as f64 + 1.0);
        }
        p = a * (1.0 - p);
    }
    2.0 * p
}

/// The probability that a uniformly random monotone lattice path from (0, 0) to (m, n) keeps
/// |x·n/g − y·m/g| < h at every point (so D < h/lcm).
fn prob_inside_band(m: usize, n: usize, g: usize, h: usize) -> f64 {
    let (m, n) = if m < n { (n, m) } else { (m, n) };
    let (mg, ng, h) = ((m / g) as i64, (n / g) as i64, h as i64);
    // y may be in (x·ng − h)/mg < y < (x·ng + h)/mg.
    let band = |x: i64| {
        let lo = (x * ng - h).div_euclid(mg) + 1;
        let hi = (x * ng + h - 1).div_euclid(mg);
        (lo.max(0) as usize, (hi.min(n as i64)).max(-1))
    };
    let mut p = vec![0.0f64; n + 1];
    let (_, hi0) = band(0);
    for v in p.iter_mut().take((hi0 + 1) as usize) {
        *v = 1.0;
    }
    let mut prev_lo = 0usize;
    for x in 1..=m {
        let (lo, hi) = band(x as i64);
        if hi < lo as i64 {
            return 0.0;
        }
        for v in &mut p[prev_lo..lo.min(n + 1)] {
            *v = 0.0;
        }
        let xf = x as f64;
        for y in lo..=hi as usize {
            let left = p[y];
            let below = if y > 0 { p[y - 1] } else { 0.0 };
            let yf = y as f64;
            p[y] = (xf * left + yf * below) / (xf + yf);
        }
        prev_lo = lo;
    }
    p[n]
}

/// P(D_n ≥ x) for the two-sided one-sample statistic with n values (scipy's `kstwo.sf`).
pub(crate) fn kolmogorov_sf(n: usize, x: f64) -> f64 {
    let nf = n as f64;
    if x >= 1.0 {
        return 0.0;
    }
    if x <= 0.0 {
        return 1.0;
    }
    let t = nf * x;
    if t <= 1.0 {
        // Ruben–Gambino: P(D_n ≤ x) = n!/nⁿ (2t − 1)ⁿ for 1/2n ≤ x ≤ 1/n.
        if t <= 0.5 {
            return 1.0;
        }
        let cdf = if n <= 140 {
            (1..=n)
                .map(|i| i as f64 / nf * (2.0 * t - 1.0))
                .product::<f64>()
        } else {
            (log_factorial_over_power(nf) + nf * (2.0 * t - 1.0).ln()).exp()
        };
        return (1.0 - cdf).clamp(0.0, 1.0);
    }
    if t >= nf - 1.0 {
        return (2.0 * (1.0 - x).powf(nf)).clamp(0.0, 1.0);
    }
    if x >= 0.5 {
        return (2.0 * smirnov_sf(n, x)).clamp(0.0, 1.0);
    }
    let nx2 = t * x;
    if n <= 140 {
        if nx2 <= 4.0 {
            return (1.0 - durbin_cdf(n, x)).clamp(0.0, 1.0);
        }
        return (2.0 * smirnov_sf(n, x)).clamp(0.0, 1.0);
    }
    if nx2 >= 370.0 {
        return 0.0;
    }
    if nx2 >= 2.2 {
        return (2.0 * smirnov_sf(n, x)).clamp(0.0, 1.0);
    }
    let cdf = if n <= 100_000 && nf * x.powf(1.5) <= 1.4 {
        durbin_cdf(n, x)
    } else {
        pelz_good_cdf(nf, x)
    };
    (1.0 - cdf).clamp(0.0, 1.0)
}

/// log(n!/nⁿ) by Stirling's series.
fn log_factorial_over_power(n: f64) -> f64 {
    const C: [f64; 8] = [
        -2.955_065_359_477_124e-2,
        6.410_256_410_256_41e-3,
        -1.917_526_917_526_917_5e-3,
        8.417_508_417_508_417e-4,
        -5.952_380_952_380_952e-4,
        7.936_507_936_507_937e-4,
        -2.777_777_777_777_778e-3,
        8.333_333_333_333_333e-2,
    ];
    let rn = 1.0 / n;
    let poly = C.iter().fold(0.0, |acc, c| acc * (rn / n) + c);
    n.ln() / 2.0 - n + crate::kernel::LN_2PI / 2.0 + rn * poly
}

/// The one-sided Smirnov tail P(D⁺_n ≥ x), exactly, by the Birnbaum–Tingey sum
/// x Σ_{j ≤ n(1−x)} C(n, j) (1 − x − j/n)^{n−j} (x + j/n)^{j−1}, term by term in logs.
fn smirnov_sf(n: usize, x: f64) -> f64 {
    let nf = n as f64;
    let jmax = (nf * (1.0 - x)).floor() as usize;
    let mut log_c = 0.0; // log C(n, j)
    let mut terms = Vec::with_capacity(jmax + 1);
    for j in 0..=jmax.min(n) {
        if j > 0 {
            log_c += ((n - j + 1) as f64).ln() - (j as f64).ln();
        }
        let jf = j as f64;
        let a = 1.0 - x - jf / nf;
        let b = x + jf / nf;
        if n > j && a <= 0.0 {
            continue; // (1 − x − j/n)^{n−j} = 0 at the last j when n(1 − x) is an integer
        }
        let la = if n == j { 0.0 } else { (nf - jf) * a.ln() };
        terms.push(log_c + la + (jf - 1.0) * b.ln());
    }
    x * crate::kernel::log_sum_exp(&terms).exp()
}

/// P(D_n ≤ d) by Durbin's matrix method as Marsaglia, Tsang & Wang (2003) give it: the
/// (k, k) entry of Hⁿ times n!/nⁿ, with scaling to keep the powers in range.
fn durbin_cdf(n: usize, d: f64) -> f64 {
    let nf = n as f64;
    let nd = nf * d;
    if nd <= 0.5 {
        return 0.0;
    }
    let k = nd.ceil() as usize;
    let h = k as f64 - nd;
    let m = 2 * k - 1;
    let mut w = vec![0.0; m];
    let mut v: Vec<f64> = (1..=m).map(|i| 1.0 - h.powi(i as i32)).collect();
    let mut fac = 1.0;
    for j in 1..=m {
        w[j - 1] = fac;
        fac /= j as f64;
        v[j - 1] *= fac;
    }
    let tt = (2.0 * h - 1.0).max(0.0).powi(m as i32) - 2.0 * h.powi(m as i32);
    v[m - 1] = (1.0 + tt) * fac;
    let mut hm = vec![0.0; m * m];
    for i in 1..m {
        for r in (i - 1)..m {
            hm[r * m + i] = w[r - (i - 1)];
        }
    }
    for r in 0..m {
        hm[r * m] = v[r];
    }
    for c in 0..m {
        hm[(m - 1) * m + c] = v[m - 1 - c];
    }
    const E: i32 = 128;
    let ep = 2f64.powi(E);
    let mut pw = identity(m);
    let (mut expnt, mut h_expnt) = (0i64, 0i64);
    let mut nn = n;
    while nn > 0 {
        if nn % 2 == 1 {
            pw = matmul(&pw, &hm, m);
            expnt += h_expnt;
        }
        hm = matmul(&hm, &hm, m);
        h_expnt *= 2;
        if hm[(k - 1) * m + (k - 1)].abs() > ep {
            hm.iter_mut().for_each(|x| *x /= ep);
            h_expnt += E as i64;
        }
        nn /= 2;
    }
    let mut p = pw[(k - 1) * m + (k - 1)];
    for i in 1..=n {
        p = i as f64 * p / nf;
        if p.abs() < 1.0 / ep {
            p *= ep;
            expnt -= E as i64;
        }
    }
    if expnt != 0 {
        p *= 2f64.powf(expnt as f64);
    }
    p.clamp(0.0, 1.0)
}

fn identity(m: usize) -> Vec<f64> {
    let mut a = vec![0.0; m * m];
    (0..m).for_each(|i| a[i * m + i] = 1.0);
    a
}

fn matmul(a: &[f64], b: &[f64], m: usize) -> Vec<f64> {
    let mut c = vec![0.0; m * m];
    for i in 0..m {
        for l in 0..m {
            let x = a[i * m + l];
            if x == 0.0 {
                continue;
            }
            for j in 0..m {
                c[i * m + j] += x * b[l * m + j];
            }
        }
    }
    c
}

/// The Pelz–Good (1976) expansion of P(D_n ≤ x) in powers of 1/√n, via Jacobi theta forms
/// suited to small z = x√n.
fn pelz_good_cdf(n: f64, x: f64) -> f64 {
    use std::f64::consts::PI;
    let sqrt2pi = (2.0 * PI).sqrt();
    let (pi2, pi4, pi6) = (PI * PI, PI.powi(4), PI.powi(6));
    let z = n.sqrt() * x;
    let (z2, z3, z4, z6) = (z * z, z.powi(3), z.powi(4), z.powi(6));
    let qlog = -pi2 / 8.0 / z2;
    if qlog < -708.0 {
        return 0.0;
    }
    let q = qlog.exp();
    let k1a = -z2;
    let k1b = pi2 / 4.0;
    let k2a = 6.0 * z6 + 2.0 * z4;
    let k2b = (2.0 * z4 - 5.0 * z2) * pi2 / 4.0;
    let k2c = pi4 * (1.0 - 2.0 * z2) / 16.0;
    let k3d = pi6 * (5.0 - 30.0 * z2) / 64.0;
    let k3c = pi4 * (-60.0 * z2 + 212.0 * z4) / 16.0;
    let k3b = pi2 * (135.0 * z4 - 96.0 * z6) / 4.0;
    let k3a = -30.0 * z6 - 90.0 * z.powi(8);
    let mut kk = [0.0f64; 4];
    let maxk = (16.0 * z / PI).ceil() as i64;
    for k in (1..=maxk).rev() {
        let mf = (2 * k - 1) as f64;
        let (m2, m4, m6) = (mf * mf, mf.powi(4), mf.powi(6));
        let qp = q.powf(8.0 * k as f64);
        let coeffs = [
            1.0,
            k1a + k1b * m2,
            k2a + k2b * m2 + k2c * m4,
            k3a + k3b * m2 + k3c * m4 + k3d * m6,
        ];
        for (v, c) in kk.iter_mut().zip(coeffs) {
            *v = *v * qp + c;
        }
    }
    let div = [z, 6.0 * z4, 72.0 * z.powi(7), 6480.0 * z.powi(10)];
    for (v, dv) in kk.iter_mut().zip(div) {
        *v = *v * q * sqrt2pi / dv;
    }
    let q2 = (-pi2 / 2.0 / z2).exp();
    let sqrt3z = 3f64.sqrt() * z;
    let (mut k2extra, mut k3extra) = (0.0, 0.0);
    for k in (1..=maxk).rev() {
        let kf = k as f64;
        let qp = q2.powf(kf * kf);
        k2extra += kf * kf * qp;
        let kpi = PI * kf;
        k3extra += (sqrt3z + kpi) * (sqrt3z - kpi) * kf * kf * qp;
    }
    kk[2] += k2extra * pi2 * sqrt2pi / (-36.0 * z3);
    kk[3] += k3extra * pi2 * sqrt2pi / (216.0 * z6);
    kk.iter()
        .enumerate()
        .map(|(i, v)| v / n.powf(i as f64 / 2.0))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_band_probability_matches_a_hand_count() {
        // m = 2, n = 1: paths (x,y): xxy, xyx, yxx. D for each: 1, 1/2, 1 → P(D ≥ 1) = 2/3.
        // lcm = 2, h = 2 ⇒ inside = paths with D < 1 = 1/3.
        assert!((prob_inside_band(2, 1, 1, 2) - 1.0 / 3.0).abs() < 1e-15);
        // m = n = 2: P(D ≥ 1) = 2/C(4,2) = 1/3.
        assert!((prob_outside_square(2, 2) - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn durbin_and_smirnov_agree_where_both_apply() {
        // For x ≥ 0.5 the two-sided tail is exactly twice the one-sided one.
        let (n, x) = (20, 0.55);
        let (a, b) = (1.0 - durbin_cdf(n, x), 2.0 * smirnov_sf(n, x));
        assert!((a - b).abs() < 1e-12, "{a} {b}");
    }
}

#[cfg(test)]
mod kstwo_tests {
    #![allow(clippy::unwrap_used)]

    #[test]
    fn kolmogorov_sf_equals_scipy_kstwo_sf_on_every_branch() {
        let f: serde_json::Value =
            serde_json::from_str(include_str!("../../../fixtures/density/ks.json")).unwrap();
        let mut bad = Vec::new();
        for e in f["kstwo"].as_array().unwrap() {
            let n = e["n"].as_u64().unwrap() as usize;
            let x = e["x"].as_f64().unwrap();
            let want = e["sf"].as_f64().unwrap();
            let got = super::kolmogorov_sf(n, x);
            if (got - want).abs() > 1e-6 * want.abs().max(1e-6) {
                bad.push(format!("n={n} x={x}: {got} vs {want}"));
            }
        }
        assert!(bad.is_empty(), "{}", bad.join("\n"));
    }
}
