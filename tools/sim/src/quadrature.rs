//! Gauss–Legendre quadrature (Abramowitz & Stegun, Table 25.4).
//!
//! Four nodes integrate polynomials up to degree 7 exactly; on one IMU period of a
//! motion with frequencies ≲ 1 rad/s the remainder `(b−a)^9 (4!)^4 f⁽⁸⁾ / (9 (8!)^3)`
//! is below 1e-18 even at 20 Hz, far under the 1e-9 target.

/// Nodes on [−1, 1].
const X: [f64; 4] =
    [-0.861_136_311_594_052_6, -0.339_981_043_584_856_3, 0.339_981_043_584_856_3, 0.861_136_311_594_052_6];
/// Weights on [−1, 1] (sum 2).
const W: [f64; 4] =
    [0.347_854_845_137_453_9, 0.652_145_154_862_546_1, 0.652_145_154_862_546_1, 0.347_854_845_137_453_9];

/// The nodes and weights mapped to [a, b]: `∫_a^b f ≈ Σ w_i f(t_i)`.
#[must_use]
pub fn gauss_legendre_4(a: f64, b: f64) -> [(f64, f64); 4] {
    let (c, h) = ((a + b) / 2.0, (b - a) / 2.0);
    [0, 1, 2, 3].map(|i| (c + h * X[i], h * W[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_degree_7_exactly_and_sine_accurately() {
        // ∫_0^2 t^7 dt = 2^8/8 = 32.
        let s: f64 = gauss_legendre_4(0.0, 2.0).iter().map(|(t, w)| w * t.powi(7)).sum();
        assert!((s - 32.0).abs() < 1e-12);
        // ∫_0^0.05 sin(t) dt = 1 − cos(0.05) = 2 sin²(0.025) (written without cancellation).
        let s: f64 = gauss_legendre_4(0.0, 0.05).iter().map(|(t, w)| w * t.sin()).sum();
        assert!((s - 2.0 * 0.025f64.sin().powi(2)).abs() < 1e-18);
    }
}
