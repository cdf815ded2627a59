//! χ² quantiles, the one implementation of the tree: the thresholds of the windowed
//! integrity tests (this crate) and the NEES/NIS consistency bounds of the paper
//! study (`mean_bounds_95`).
//!
//! `χ²_k(p) ≈ k (1 − 2/(9k) + z_p √(2/(9k)))³` (Wilson & Hilferty 1931; Abramowitz
//! & Stegun 26.4.17), z_p the standard normal p-quantile: for a tail probability α by
//! Acklam's rational approximation (relative error < 1.2e-9), at the 2.5 % and
//! 97.5 % points the exact [`Z_975`]. The cube-root approximation is within 1 % of
//! the table for k ≥ 30 down to α = 1e-8 (checked below against the exact quantiles
//! of even k), and at the 2.5 % and 97.5 % points within 1 % from k = 10 on and
//! 0.1 % from k = 50 on (it is poor in the lower tail for k < 10: 16 % at k = 3).
//! The integrity windows have k ≥ 30, the Monte Carlo bounds k = N·d ≥ 40.

/// Standard normal 97.5 % point (two-sided 95 %).
pub const Z_975: f64 = 1.959_963_984_540_054;

/// Upper (1 − alpha) quantile of the standard normal distribution, 0 < alpha < 1.
#[must_use]
pub fn normal_upper_quantile(alpha: f64) -> f64 {
    // Acklam's coefficients for the lower quantile Φ⁻¹(p), p = alpha here; the
    // upper quantile is −Φ⁻¹(alpha).
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] =
        [7.784_695_709_041_462e-3, 3.224_671_290_700_398e-1, 2.445_134_137_142_996, 3.754_408_661_907_416];
    let p = alpha.clamp(1e-300, 1.0 - 1e-16);
    let lower = if p < 0.024_25 {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - 0.024_25 {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    -lower
}

/// The quantile of χ²(k) at the standard normal quantile `z` (Wilson–Hilferty):
/// z = Φ⁻¹(p) gives the p-quantile.
#[must_use]
pub fn chi2_quantile_at_z(k: f64, z: f64) -> f64 {
    let c = 2.0 / (9.0 * k);
    k * (1.0 - c + z * c.sqrt()).powi(3)
}

/// Upper (1 − alpha) quantile of χ²(k) (Wilson–Hilferty).
#[must_use]
pub fn chi2_upper_quantile(k: f64, alpha: f64) -> f64 {
    chi2_quantile_at_z(k, normal_upper_quantile(alpha))
}

/// The p-quantile of χ²(k) for p = 2.5 % (`upper = false`) or 97.5 % (`upper = true`).
#[must_use]
pub fn chi2_quantile_95(k: f64, upper: bool) -> f64 {
    chi2_quantile_at_z(k, if upper { Z_975 } else { -Z_975 })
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

    #[test]
    fn normal_quantiles_match_the_table() {
        // Python's statistics.NormalDist().inv_cdf(1 − alpha) (Wichura's AS241,
        // an independent algorithm).
        for (alpha, z) in [(0.025, 1.959_963_985), (1e-3, 3.090_232_306), (1e-8, 5.612_001_244)] {
            let got = normal_upper_quantile(alpha);
            assert!((got - z).abs() < 1e-7, "alpha {alpha}: {got} vs {z}");
        }
    }

    #[test]
    fn chi2_quantiles_within_one_percent_for_the_window_sizes() {
        // Exact: for even k the survival function is e^{−x/2} Σ_{i<k/2} (x/2)^i / i!
        // (Abramowitz & Stegun 26.4.21), solved for x by bisection (in Python).
        for (k, alpha, q) in [(30.0, 1e-3, 59.703), (60.0, 1e-8, 142.968), (180.0, 1e-8, 307.533)] {
            let got = chi2_upper_quantile(k, alpha);
            assert!((got / q - 1.0).abs() < 0.01, "k {k} alpha {alpha}: {got} vs {q}");
        }
    }

    /// Table values of χ² quantiles at 2.5 % and 97.5 % (Abramowitz & Stegun table 26.8).
    const TABLE_95: [(f64, f64, f64); 3] =
        [(10.0, 3.247, 20.483), (50.0, 32.357, 71.420), (100.0, 74.222, 129.561)];

    #[test]
    fn wilson_hilferty_95_matches_the_table() {
        for (k, lo, hi) in TABLE_95 {
            let (a, b) = (chi2_quantile_95(k, false), chi2_quantile_95(k, true));
            // 1 % at k = 10, 0.1 % from k = 50 on (the approximation's known accuracy).
            let tol = if k < 20.0 { 0.01 } else { 0.001 };
            assert!((a / lo - 1.0).abs() < tol, "k={k}: lower {a} vs {lo}");
            assert!((b / hi - 1.0).abs() < tol, "k={k}: upper {b} vs {hi}");
        }
    }

    #[test]
    fn z_975_is_the_normal_quantile() {
        // Acklam's approximation at alpha = 2.5 % agrees with the constant to its
        // stated relative error (1.2e-9).
        assert!((normal_upper_quantile(0.025) / Z_975 - 1.0).abs() < 1.2e-9);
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
