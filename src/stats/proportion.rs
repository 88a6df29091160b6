//! Statistics of success proportions: the Wilson score interval for one rate, and two tests for
//! the difference between two rates (pooled two-proportion z-test, Fisher's exact test), all in
//! plain Rust with no numerical dependency.
//!
//! Conventions: a proportion is `successes` out of `trials`; every p-value is two-sided.

/// The standard normal quantile for a two-sided 95 % interval, Φ⁻¹(0.975).
pub const Z_95: f64 = 1.959_963_984_540_054;

/// The significance level of every "significant" statement.
pub const ALPHA: f64 = 0.05;

/// Fisher's test replaces the z-test when any expected cell count of the 2 × 2 table is below
/// this (the usual rule of thumb for the normal approximation, Cochran 1954).
pub const MIN_EXPECTED_CELL: f64 = 5.0;

/// A two-sided interval `[low, high]` for a proportion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub low: f64,
    pub high: f64,
}

/// The Wilson score interval for `successes / trials` at normal quantile `z` (use [`Z_95`]),
/// or `None` without trials (or more successes than trials).
///
/// With p̂ = k/n: centre (p̂ + z²/2n) / (1 + z²/n), half-width
/// z / (1 + z²/n) · √(p̂(1 − p̂)/n + z²/4n²). Unlike the Wald interval it stays inside [0, 1]
/// and is usable for small n and for p̂ = 0 or 1.
pub fn wilson(successes: u64, trials: u64, z: f64) -> Option<Interval> {
    if trials == 0 || successes > trials {
        return None;
    }
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let denominator = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denominator;
    let half = z / denominator * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // At p̂ = 0 (1) the lower (upper) bound is exactly 0 (1); rounding would miss it.
    Some(Interval {
        low: if successes == 0 {
            0.0
        } else {
            (centre - half).max(0.0)
        },
        high: if successes == trials {
            1.0
        } else {
            (centre + half).min(1.0)
        },
    })
}

/// Which test produced a p-value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Test {
    /// Pooled two-proportion z-test (normal approximation).
    TwoProportionZ,
    /// Fisher's exact test on the 2 × 2 table (two-sided, by summing the probabilities of all
    /// tables no more likely than the observed one).
    FisherExact,
}

impl Test {
    /// A short name for tables.
    pub fn name(self) -> &'static str {
        match self {
            Test::TwoProportionZ => "z-test",
            Test::FisherExact => "Fisher exact",
        }
    }
}

/// The outcome of comparing two proportions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Comparison {
    pub test: Test,
    pub p_value: f64,
}

/// Compares `k1 / n1` with `k2 / n2`: Fisher's exact test when any expected cell is below
/// [`MIN_EXPECTED_CELL`], the two-proportion z-test otherwise. `None` when either side has no
/// trials (or more successes than trials).
pub fn compare(k1: u64, n1: u64, k2: u64, n2: u64) -> Option<Comparison> {
    if n1 == 0 || n2 == 0 || k1 > n1 || k2 > n2 {
        return None;
    }
    let total = (n1 + n2) as f64;
    let successes = (k1 + k2) as f64;
    let failures = total - successes;
    let min_expected = [n1 as f64, n2 as f64]
        .into_iter()
        .flat_map(|n| [n * successes / total, n * failures / total])
        .fold(f64::INFINITY, f64::min);
    if min_expected < MIN_EXPECTED_CELL {
        fisher_exact(k1, n1, k2, n2).map(|p_value| Comparison {
            test: Test::FisherExact,
            p_value,
        })
    } else {
        two_proportion_z(k1, n1, k2, n2).map(|(_, p_value)| Comparison {
            test: Test::TwoProportionZ,
            p_value,
        })
    }
}

/// The pooled two-proportion z-test: returns (z, two-sided p).
///
/// z = (p̂₁ − p̂₂) / √(p̂(1 − p̂)(1/n₁ + 1/n₂)) with the pooled p̂ = (k₁ + k₂)/(n₁ + n₂);
/// p = erfc(|z|/√2). When both samples are all successes or all failures the difference is
/// 0 and p = 1.
pub fn two_proportion_z(k1: u64, n1: u64, k2: u64, n2: u64) -> Option<(f64, f64)> {
    if n1 == 0 || n2 == 0 || k1 > n1 || k2 > n2 {
        return None;
    }
    let (n1f, n2f) = (n1 as f64, n2 as f64);
    let pooled = (k1 + k2) as f64 / (n1f + n2f);
    let se = (pooled * (1.0 - pooled) * (1.0 / n1f + 1.0 / n2f)).sqrt();
    if se == 0.0 {
        return Some((0.0, 1.0));
    }
    let z = (k1 as f64 / n1f - k2 as f64 / n2f) / se;
    Some((z, erfc(z.abs() / std::f64::consts::SQRT_2).min(1.0)))
}

/// Fisher's exact test, two-sided, for the table [[k1, n1 − k1], [k2, n2 − k2]].
///
/// With the margins fixed, the count `a` in the top-left cell is hypergeometric:
/// P(a) = C(n1, a) C(n2, s − a) / C(n1 + n2, s), s = k1 + k2. The p-value sums P over all `a`
/// with P(a) ≤ P(k1) (within a relative 10⁻⁷, so that ties are not lost to rounding), as R's
/// `fisher.test` does.
pub fn fisher_exact(k1: u64, n1: u64, k2: u64, n2: u64) -> Option<f64> {
    if n1 == 0 || n2 == 0 || k1 > n1 || k2 > n2 {
        return None;
    }
    let total = n1 + n2;
    let s = k1 + k2;
    let ln_fact = ln_factorials(total);
    let ln_choose =
        |n: u64, k: u64| ln_fact[n as usize] - ln_fact[k as usize] - ln_fact[(n - k) as usize];
    let ln_denominator = ln_choose(total, s);
    let ln_p = |a: u64| ln_choose(n1, a) + ln_choose(n2, s - a) - ln_denominator;
    let observed = ln_p(k1);
    let low = s.saturating_sub(n2);
    let high = s.min(n1);
    let threshold = observed + 1e-7_f64.ln_1p();
    let p: f64 = (low..=high)
        .map(ln_p)
        .filter(|&lp| lp <= threshold)
        .map(f64::exp)
        .sum();
    Some(p.min(1.0))
}

/// ln(i!) for i in 0..=n.
fn ln_factorials(n: u64) -> Vec<f64> {
    let mut out = Vec::with_capacity(n as usize + 1);
    let mut acc = 0.0;
    out.push(acc);
    for i in 1..=n {
        acc += (i as f64).ln();
        out.push(acc);
    }
    out
}

/// The complementary error function, erfc(x) = 1 − erf(x).
///
/// Chebyshev fit of Numerical Recipes (2nd ed., §6.2, `erfcc`): fractional error below
/// 1.2 × 10⁻⁷ everywhere, ample for p-values.
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tolerance: f64) -> bool {
        (a - b).abs() <= tolerance
    }

    #[test]
    fn wilson_seven_of_ten() {
        // By hand: p = 0.7, z² = 3.8415; denominator 1.38415; centre (0.7 + 0.19207) / 1.38415
        // = 0.64450; half = 1.95996 / 1.38415 · √(0.021 + 0.0096037) = 0.24771.
        let ci = wilson(7, 10, Z_95).unwrap();
        assert!(close(ci.low, 0.3968, 5e-5), "{ci:?}");
        assert!(close(ci.high, 0.8922, 5e-5), "{ci:?}");
    }

    #[test]
    fn wilson_extremes_stay_in_the_unit_interval() {
        let none = wilson(0, 10, Z_95).unwrap();
        assert_eq!(none.low, 0.0);
        // z² / (n + z²) = 3.8415 / 13.8415.
        assert!(close(none.high, 0.27753, 5e-5), "{none:?}");
        let all = wilson(10, 10, Z_95).unwrap();
        assert!(close(all.low, 1.0 - 0.27753, 5e-5), "{all:?}");
        assert_eq!(all.high, 1.0);
        assert_eq!(wilson(0, 0, Z_95), None);
        assert_eq!(wilson(3, 2, Z_95), None);
    }

    #[test]
    fn fisher_small_table_by_hand() {
        // [[3, 1], [1, 3]]: margins 4/4, s = 4; P(a) = C(4,a) C(4,4−a) / C(8,4) = 1, 16, 36,
        // 16, 1 over 70. Observed a = 3 (16/70); tables at most as likely: a = 0, 1, 3, 4 →
        // 34/70.
        let p = fisher_exact(3, 4, 1, 4).unwrap();
        assert!(close(p, 34.0 / 70.0, 1e-12), "{p}");
        // [[4, 0], [0, 4]] → (1 + 1) / 70.
        let p = fisher_exact(4, 4, 0, 4).unwrap();
        assert!(close(p, 2.0 / 70.0, 1e-12), "{p}");
        // Equal rates → 1.
        assert!(close(fisher_exact(2, 4, 2, 4).unwrap(), 1.0, 1e-12));
    }

    #[test]
    fn fisher_asymmetric_margins() {
        // [[1, 9], [11, 3]] (R: fisher.test gives p = 0.002759): n1 = 10, n2 = 14, s = 12.
        let p = fisher_exact(1, 10, 11, 14).unwrap();
        assert!(close(p, 0.002_759, 2e-6), "{p}");
    }

    #[test]
    fn z_test_by_hand() {
        // 30/50 vs 20/50: pooled 0.5, se = √(0.25 · 0.04) = 0.1, z = 2.0, p = 0.0455003.
        let (z, p) = two_proportion_z(30, 50, 20, 50).unwrap();
        assert!(close(z, 2.0, 1e-12), "{z}");
        assert!(close(p, 0.045_500_26, 1e-6), "{p}");
        assert_eq!(two_proportion_z(5, 5, 7, 7), Some((0.0, 1.0)));
        assert_eq!(two_proportion_z(1, 0, 1, 2), None);
    }

    #[test]
    fn compare_chooses_the_test_by_expected_cells() {
        let big = compare(30, 50, 20, 50).unwrap();
        assert_eq!(big.test, Test::TwoProportionZ);
        let small = compare(3, 4, 1, 4).unwrap();
        assert_eq!(small.test, Test::FisherExact);
        assert!(close(small.p_value, 34.0 / 70.0, 1e-12));
        assert_eq!(compare(0, 0, 1, 2), None);
    }

    #[test]
    fn erfc_values() {
        assert!(close(erfc(0.0), 1.0, 1e-7));
        assert!(close(erfc(1.0), 0.157_299_207, 1e-7));
        assert!(close(erfc(-1.0), 1.842_700_793, 1e-7));
        assert!(close(erfc(3.0), 2.209_049_7e-5, 1e-10));
    }
}
