//! χ² quantiles for the consistency bounds, by the Wilson–Hilferty cube-root
//! normal approximation (Wilson & Hilferty 1931; Abramowitz & Stegun 26.4.17):
//! `χ²_p(k) ≈ k (1 − 2/(9k) + z_p √(2/(9k)))³`, z_p the standard normal quantile.
//! At the 2.5 % and 97.5 % points its relative error is below 1 % from k = 10 on
//! and below 0.1 % from k = 50 on (it is poor in the lower tail for k < 10: 16 %
//! at k = 3); the Monte Carlo bounds here have k = N·d ≥ 40 (tests below).

/// Standard normal 97.5 % point (two-sided 95 %).
pub const Z_975: f64 = 1.959_963_984_540_054;

/// The p-quantile of χ²(k) for p = 2.5 % (`upper = false`) or 97.5 % (`upper = true`).
#[must_use]
pub fn chi2_quantile_95(k: f64, upper: bool) -> f64 {
    let z = if upper { Z_975 } else { -Z_975 };
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// The two-sided 95 % bounds of the average of `n` independent χ²(`dof`) values:
/// `[χ²_{0.025}(n·dof)/n, χ²_{0.975}(n·dof)/n]` (Bar-Shalom, Li & Kirubarajan,
/// "Estimation with Applications to Tracking and Navigation", §5.4.2).
#[must_use]
pub fn mean_bounds_95(n: f64, dof: f64) -> (f64, f64) {
    let k = n * dof;
    (chi2_quantile_95(k, false) / n, chi2_quantile_95(k, true) / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table values of χ² quantiles (Abramowitz & Stegun table 26.8).
    const TABLE: [(f64, f64, f64); 3] =
        [(10.0, 3.247, 20.483), (50.0, 32.357, 71.420), (100.0, 74.222, 129.561)];

    #[test]
    fn wilson_hilferty_matches_the_table() {
        for (k, lo, hi) in TABLE {
            let (a, b) = (chi2_quantile_95(k, false), chi2_quantile_95(k, true));
            // 1 % at k = 10, 0.1 % from k = 50 on (the approximation's known accuracy).
            let tol = if k < 20.0 { 0.01 } else { 0.001 };
            assert!((a / lo - 1.0).abs() < tol, "k={k}: lower {a} vs {lo}");
            assert!((b / hi - 1.0).abs() < tol, "k={k}: upper {b} vs {hi}");
        }
    }

    #[test]
    fn mean_bounds_bracket_the_dof_and_narrow_with_n() {
        // 25 runs of 3 dof: k = 75; the mean of χ²(3) is 3, the bounds shrink as 1/√n.
        let (lo, hi) = mean_bounds_95(25.0, 3.0);
        assert!(lo < 3.0 && hi > 3.0);
        let (lo2, hi2) = mean_bounds_95(100.0, 3.0);
        assert!(lo2 > lo && hi2 < hi);
        // Normal limit: half-width ≈ 1.96 √(2·3/n) = 0.96 for n = 25 (within 10 %).
        assert!(((hi - lo) / 2.0 / 0.960 - 1.0).abs() < 0.1, "{lo} {hi}");
    }
}
