//! Two-sample statistics for comparing versions: pure functions on slices,
//! no I/O. Each test is the one `scipy.stats` computes under its defaults,
//! so that a user can check a figure in a notebook (and
//! `tests/it/stats_scipy.rs` checks every one against scipy on the same
//! numbers):
//!
//! | here | scipy |
//! |---|---|
//! | [`wilcoxon`] | `wilcoxon(d)`: zeros dropped; for `n ≤ 50` exact without ties or zeros, and for `n ≤ 13` with them the exact distribution over the sign flips; else normal with the tie correction |
//! | [`mann_whitney`] | `mannwhitneyu(x, y)`: exact without ties unless both `n > 8`, else normal with continuity and tie corrections |
//! | [`binomial_test`] | `binomtest(k, n, 0.5)`, two-sided; McNemar's exact test is it on the discordant pairs |
//! | [`fisher_exact`] | `fisher_exact`, two-sided |
//! | [`wilson`] | `binomtest(k, n).proportion_ci(method="wilson")` |
//!
//! The intervals of the location estimates are those of the tests, by
//! inversion: [`paired_shift`] is the Hodges–Lehmann estimate (the median
//! of the Walsh averages) with the set of shifts `θ` that [`wilcoxon`] does
//! not reject on `d − θ`; [`unpaired_shift`] the same for [`mann_whitney`]
//! on the pairwise differences. Exact intervals are distribution-free, which
//! a bootstrap of 50 seeds is not.

use statrs::distribution::{ContinuousCDF, Normal};
use statrs::function::beta::inv_beta_reg;

/// A test's significance: its statistic and two-sided p-value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Significance {
    /// The statistic, as scipy reports it (see each test).
    pub statistic: f64,
    /// Two-sided p-value, in `[0, 1]`.
    pub p: f64,
    /// Whether the p-value is exact (else the normal approximation).
    pub exact: bool,
}

/// A location estimate with its confidence interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shift {
    /// The Hodges–Lehmann estimate.
    pub estimate: f64,
    /// Lower end of the interval.
    pub lo: f64,
    /// Upper end of the interval.
    pub hi: f64,
}

fn standard_normal() -> Normal {
    Normal::standard()
}

/// `z` with `P(Z > z) = q` for a standard normal `Z`.
pub(crate) fn normal_quantile_upper(q: f64) -> f64 {
    standard_normal().inverse_cdf(1.0 - q)
}

/// Ranks of `values` from 1, ties given their mean rank, and the tie
/// groups' sizes.
fn ranks(values: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; values.len()];
    let mut ties = Vec::new();
    let mut i = 0;
    while i < order.len() {
        let mut j = i + 1;
        while j < order.len() && values[order[j]] == values[order[i]] {
            j += 1;
        }
        let mean = (i + j + 1) as f64 / 2.0;
        for &k in &order[i..j] {
            ranks[k] = mean;
        }
        if j - i > 1 {
            ties.push(j - i);
        }
        i = j;
    }
    (ranks, ties)
}

/// Counts of each value `0 ..= n(n+1)/2` of the signed-rank sum `W+` over
/// the `2^n` sign patterns (`n ≤ 62`).
fn signed_rank_counts(n: usize) -> Vec<u64> {
    let m = n * (n + 1) / 2;
    let mut counts = vec![0u64; m + 1];
    counts[0] = 1;
    for k in 1..=n {
        for s in (k..=m).rev() {
            counts[s] += counts[s - k];
        }
    }
    counts
}

/// Largest sample size with an exact signed-rank distribution (scipy's).
const WILCOXON_EXACT_MAX: usize = 50;

/// The Wilcoxon signed-rank test of the differences `d` against a zero
/// median, as `scipy.stats.wilcoxon(d)`: zeros dropped; the statistic is
/// `min(W+, W−)`. `None` for fewer than one non-zero difference.
pub fn wilcoxon(d: &[f64]) -> Option<Significance> {
    let nonzero: Vec<f64> = d.iter().copied().filter(|x| *x != 0.0).collect();
    let n = nonzero.len();
    if n == 0 {
        return None;
    }
    let abs: Vec<f64> = nonzero.iter().map(|x| x.abs()).collect();
    let (r, ties) = ranks(&abs);
    let r_plus: f64 = r
        .iter()
        .zip(&nonzero)
        .filter(|(_, x)| **x > 0.0)
        .map(|(r, _)| r)
        .sum();
    let m = (n * (n + 1)) as f64 / 2.0;
    let t = r_plus.min(m - r_plus);
    let clean = ties.is_empty() && n == d.len();
    let exact = d.len() <= WILCOXON_EXACT_MAX && (clean || d.len() <= WILCOXON_FLIPS_MAX);
    let p = if exact && clean {
        let counts = signed_rank_counts(n);
        let total = 2f64.powi(n as i32);
        let below: u64 = counts[..=t as usize].iter().sum();
        (2.0 * below as f64 / total).min(1.0)
    } else if exact {
        sign_flip_p(&r, &nonzero, r_plus)
    } else {
        let se = signed_rank_variance(n, &ties).sqrt();
        let z = (t - m / 2.0) / se;
        (2.0 * standard_normal().cdf(z)).min(1.0)
    };
    Some(Significance {
        statistic: t,
        p,
        exact,
    })
}

/// Largest sample with ties or zeros whose p-value comes from every sign
/// flip (scipy's deterministic permutation test: `2^13` flips).
const WILCOXON_FLIPS_MAX: usize = 13;

/// The two-sided p-value of `W+ = r_plus` over every flip of the signs of
/// the non-zero differences of ranks `r`.
fn sign_flip_p(r: &[f64], nonzero: &[f64], r_plus: f64) -> f64 {
    debug_assert_eq!(r.len(), nonzero.len());
    let n = r.len();
    let (mut below, mut above) = (0u64, 0u64);
    for pattern in 0u64..(1 << n) {
        let w: f64 = (0..n)
            .filter(|&i| pattern >> i & 1 == 1)
            .map(|i| r[i])
            .sum();
        below += u64::from(w <= r_plus);
        above += u64::from(w >= r_plus);
    }
    let total = (1u64 << n) as f64;
    (2.0 * below.min(above) as f64 / total).min(1.0)
}

/// The variance of `W+` under the null, with scipy's tie correction.
fn signed_rank_variance(n: usize, ties: &[usize]) -> f64 {
    let n = n as f64;
    let correction: f64 = ties.iter().map(|&t| (t * t * t - t) as f64).sum::<f64>() / 48.0;
    n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - correction
}

/// The median of sorted `v`.
fn median_sorted(v: &[f64]) -> f64 {
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The median of `v` (`NaN` for none).
pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    median_sorted(&s)
}

/// The largest `c` such that a two-sided test rejects at `alpha` when its
/// rank statistic is `≤ c`: the exact signed-rank distribution for
/// `n ≤ 50`, else the normal one. `None` when no value is rejected.
fn signed_rank_critical(n: usize, alpha: f64) -> Option<usize> {
    if n <= WILCOXON_EXACT_MAX {
        let counts = signed_rank_counts(n);
        let total = 2f64.powi(n as i32);
        let mut below = 0u64;
        let mut c = None;
        for (t, &k) in counts.iter().enumerate() {
            below += k;
            if 2.0 * below as f64 / total < alpha {
                c = Some(t);
            } else {
                break;
            }
        }
        return c;
    }
    let m = (n * (n + 1)) as f64 / 4.0;
    let bound = m - normal_quantile_upper(alpha / 2.0) * signed_rank_variance(n, &[]).sqrt();
    let c = bound.ceil() - 1.0;
    (c >= 0.0).then_some(c as usize)
}

/// The Hodges–Lehmann estimate of the paired differences `d` (new − base)
/// and its `1 − alpha` interval from the signed-rank test: the median of
/// the Walsh averages `(d_i + d_j)/2, i ≤ j`, and their order statistics
/// `c + 1` and `M − c`. `None` for an empty `d`; the interval is the whole
/// line when `d` is too short for any test to reject.
pub fn paired_shift(d: &[f64], alpha: f64) -> Option<Shift> {
    let n = d.len();
    if n == 0 {
        return None;
    }
    let mut walsh = Vec::with_capacity(n * (n + 1) / 2);
    for i in 0..n {
        for j in i..n {
            walsh.push(0.5 * (d[i] + d[j]));
        }
    }
    walsh.sort_by(f64::total_cmp);
    let estimate = median_sorted(&walsh);
    let (lo, hi) = match signed_rank_critical(n, alpha) {
        Some(c) => (walsh[c], walsh[walsh.len() - 1 - c]),
        None => (f64::NEG_INFINITY, f64::INFINITY),
    };
    Some(Shift { estimate, lo, hi })
}

/// Counts of each value `0 ..= n1 n2` of the Mann–Whitney `U` over the
/// `C(n1 + n2, n1)` arrangements: the coefficients of the Gaussian
/// binomial `∏ (1 − q^(N+i)) / (1 − q^i), i = 1 ..= m` (`m` the smaller
/// size, `N` the larger), in integers so that no tail cancels.
fn mann_whitney_counts(n1: usize, n2: usize) -> Vec<f64> {
    let (m, big) = (n1.min(n2), n1.max(n2));
    let degree = m * big;
    let mut poly = vec![0i128; degree + 1];
    poly[0] = 1;
    for i in 1..=m {
        let up = big + i;
        for u in (up..=degree).rev() {
            poly[u] -= poly[u - up];
        }
        for u in i..=degree {
            poly[u] += poly[u - i];
        }
    }
    poly.into_iter().map(|c| c as f64).collect()
}

/// Above this size for both samples, the normal approximation (scipy's
/// `method="auto"`); below, without ties, the exact distribution.
const MANN_WHITNEY_EXACT_MAX: usize = 8;

/// Whether samples of these sizes take the exact distribution.
fn mann_whitney_exact(n1: usize, n2: usize) -> bool {
    n1 <= MANN_WHITNEY_EXACT_MAX || n2 <= MANN_WHITNEY_EXACT_MAX
}

/// The Mann–Whitney U test of `x` against `y`, as
/// `scipy.stats.mannwhitneyu(x, y)`: the statistic is `U` of `x`. `None`
/// when either sample is empty.
pub fn mann_whitney(x: &[f64], y: &[f64]) -> Option<Significance> {
    let (n1, n2) = (x.len(), y.len());
    if n1 == 0 || n2 == 0 {
        return None;
    }
    let all: Vec<f64> = x.iter().chain(y).copied().collect();
    let (r, ties) = ranks(&all);
    let r1: f64 = r[..n1].iter().sum();
    let u1 = r1 - (n1 * (n1 + 1)) as f64 / 2.0;
    let u2 = (n1 * n2) as f64 - u1;
    let u = u1.max(u2);
    let exact = mann_whitney_exact(n1, n2) && ties.is_empty();
    let p = if exact {
        let counts = mann_whitney_counts(n1, n2);
        let total: f64 = counts.iter().sum();
        let at_or_above: f64 = counts[u as usize..].iter().sum();
        (2.0 * at_or_above / total).min(1.0)
    } else {
        let mu = (n1 * n2) as f64 / 2.0;
        let s = mann_whitney_variance(n1, n2, &ties).sqrt();
        if s > 0.0 {
            (2.0 * standard_normal().sf((u - mu - 0.5) / s)).clamp(0.0, 1.0)
        } else {
            // Every value tied: nothing tells the samples apart.
            1.0
        }
    };
    Some(Significance {
        statistic: u1,
        p,
        exact,
    })
}

/// The variance of `U` under the null, with the tie correction.
fn mann_whitney_variance(n1: usize, n2: usize, ties: &[usize]) -> f64 {
    let n = (n1 + n2) as f64;
    let tie: f64 = ties.iter().map(|&t| (t * t * t - t) as f64).sum();
    (n1 * n2) as f64 / 12.0 * ((n + 1.0) - tie / (n * (n - 1.0)))
}

/// The Hodges–Lehmann shift of `y` against `x` (the median of every
/// `y_j − x_i`) and its `1 − alpha` interval from the Mann–Whitney test:
/// the differences' order statistics `c + 1` and `N − c`, `c` the largest
/// `U` the test rejects below (exact for a sample of at most 8, else
/// normal with its continuity correction). `None` when either is empty.
pub fn unpaired_shift(x: &[f64], y: &[f64], alpha: f64) -> Option<Shift> {
    let (n1, n2) = (x.len(), y.len());
    if n1 == 0 || n2 == 0 {
        return None;
    }
    let mut diffs: Vec<f64> = Vec::with_capacity(n1 * n2);
    for &b in x {
        for &a in y {
            diffs.push(a - b);
        }
    }
    diffs.sort_by(f64::total_cmp);
    let estimate = median_sorted(&diffs);
    let c = if mann_whitney_exact(n1, n2) {
        let counts = mann_whitney_counts(n1, n2);
        let total: f64 = counts.iter().sum();
        let mut below = 0.0;
        let mut c = None;
        for (u, &k) in counts.iter().enumerate() {
            below += k;
            if 2.0 * below / total < alpha {
                c = Some(u);
            } else {
                break;
            }
        }
        c
    } else {
        let mu = (n1 * n2) as f64 / 2.0;
        let s = mann_whitney_variance(n1, n2, &[]).sqrt();
        // Rejected when mu − u − 0.5 > z s, by symmetry of the upper tail.
        let bound = mu - 0.5 - normal_quantile_upper(alpha / 2.0) * s;
        let c = bound.ceil() - 1.0;
        (c >= 0.0).then_some(c as usize)
    };
    let (lo, hi) = match c {
        Some(c) => (diffs[c], diffs[diffs.len() - 1 - c]),
        None => (f64::NEG_INFINITY, f64::INFINITY),
    };
    Some(Shift { estimate, lo, hi })
}

/// `ln C(n, k)`.
fn ln_choose(n: u64, k: u64) -> f64 {
    ln_factorial(n) - ln_factorial(k) - ln_factorial(n - k)
}

fn ln_factorial(n: u64) -> f64 {
    statrs::function::factorial::ln_factorial(n)
}

/// scipy's relative tolerance for "as or less likely than observed".
const AS_LIKELY: f64 = 1.0 + 1e-7;

/// The exact two-sided binomial test of `k` successes in `n` trials
/// against `p = 1/2`, as `scipy.stats.binomtest(k, n)`: the probability of
/// every outcome no more likely than `k`. McNemar's exact test is this on
/// the discordant pairs. 1 for `n = 0`.
pub fn binomial_test(k: u64, n: u64) -> f64 {
    if n == 0 {
        return 1.0;
    }
    let pmf = |i: u64| (ln_choose(n, i) - n as f64 * std::f64::consts::LN_2).exp();
    let observed = pmf(k);
    let p: f64 = (0..=n)
        .map(pmf)
        .filter(|&q| q <= observed * AS_LIKELY)
        .sum();
    p.min(1.0)
}

/// The two-sided exact test of a 2×2 table `[[a, b], [c, d]]`, as
/// `scipy.stats.fisher_exact`: the hypergeometric probability of every
/// table with its margins no more likely than the observed one.
pub fn fisher_exact(table: [[u64; 2]; 2]) -> f64 {
    let [[a, b], [c, d]] = table;
    let (row1, col1, n) = (a + b, a + c, a + b + c + d);
    if n == 0 {
        return 1.0;
    }
    let lo = col1.saturating_sub(n - row1);
    let hi = row1.min(col1);
    let pmf =
        |x: u64| (ln_choose(row1, x) + ln_choose(n - row1, col1 - x) - ln_choose(n, col1)).exp();
    let observed = pmf(a);
    let p: f64 = (lo..=hi)
        .map(pmf)
        .filter(|&q| q <= observed * AS_LIKELY)
        .sum();
    p.min(1.0)
}

/// The Wilson score interval of `k` successes in `n` trials at
/// `1 − alpha`; `(0, 1)` for `n = 0`.
pub fn wilson(k: u64, n: u64, alpha: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = normal_quantile_upper(alpha / 2.0);
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The Clopper–Pearson ("exact") interval of `k` successes in `n` trials
/// at `1 − alpha`: the proportions at which seeing `k` or fewer, and `k`
/// or more, each has probability `alpha / 2`, from the beta quantiles;
/// `(0, 1)` for `n = 0`. Its coverage is at least `1 − alpha` for every
/// proportion (Wilson's is so only on average), which a failure
/// probability stated as a bound needs. `k` above `n` counts as `n`.
pub fn clopper_pearson(k: u64, n: u64, alpha: f64) -> (f64, f64) {
    clopper_pearson_effective(k.min(n) as f64, n as f64, alpha)
}

/// [`clopper_pearson`] of real counts: `k` failures in `n` trials where
/// both are effective counts, as for an importance-sampling estimate (the
/// Monte Carlo sample with its mean and variance, see
/// [`crate::scenario::risk`]). For whole counts it is the exact interval;
/// `(0, 1)` for `n ≤ 0`; `k` is clamped to `[0, n]`.
pub fn clopper_pearson_effective(k: f64, n: f64, alpha: f64) -> (f64, f64) {
    if n <= 0.0 || n.is_nan() {
        return (0.0, 1.0);
    }
    let k = k.clamp(0.0, n);
    let lo = match k {
        0.0 => 0.0,
        _ => inv_beta_reg(k, n - k + 1.0, alpha / 2.0),
    };
    let hi = match k == n {
        true => 1.0,
        false => inv_beta_reg(k + 1.0, n - k, 1.0 - alpha / 2.0),
    };
    (lo, hi)
}

/// Holm's step-down adjustment of `p`, in the input's order: the family's
/// error rate is held at the level the adjusted values are compared with.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut adjusted = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

/// The paired seeds a two-sided signed-rank test at `alpha` needs to find
/// a shift of `effect` with `power`, when the differences spread with
/// standard deviation `sd`: the normal sample size over the test's
/// asymptotic relative efficiency `3/π` (Noether). `None` for a zero effect
/// or spread.
pub fn paired_seeds_needed(effect: f64, sd: f64, alpha: f64, power: f64) -> Option<u64> {
    if effect == 0.0 || sd.is_nan() || sd <= 0.0 || !effect.is_finite() {
        return None;
    }
    let z = normal_quantile_upper(alpha / 2.0) + normal_quantile_upper(1.0 - power);
    let normal = (z * sd / effect).powi(2);
    Some((normal * std::f64::consts::PI / 3.0).ceil() as u64)
}

/// The sample standard deviation of `v` (`n − 1`); 0 for fewer than two.
pub fn std_dev(v: &[f64]) -> f64 {
    let n = v.len();
    if n < 2 {
        return 0.0;
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signed_rank_counts_sum_to_two_to_the_n() {
        for n in [1, 5, 20, 50] {
            let c = signed_rank_counts(n);
            assert_eq!(c.iter().sum::<u64>(), 1u64 << n);
            // Symmetric about n(n+1)/4.
            assert!(c.iter().zip(c.iter().rev()).all(|(a, b)| a == b));
        }
    }

    #[test]
    fn mann_whitney_counts_sum_to_the_arrangements() {
        let c = mann_whitney_counts(4, 6);
        assert_eq!(c.iter().sum::<f64>(), 210.0);
        assert!(c.iter().zip(c.iter().rev()).all(|(a, b)| a == b));
    }

    #[test]
    fn holm_is_monotone_and_capped() {
        let adjusted = holm(&[0.01, 0.04, 0.03, 0.5, 0.4]);
        let expected = [0.05, 0.12, 0.12, 0.8, 0.8];
        for (a, e) in adjusted.iter().zip(expected) {
            assert!((a - e).abs() < 1e-12, "{adjusted:?}");
        }
    }
}
