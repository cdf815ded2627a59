//! Multi-sample coning and sculling compensation using previous samples.
//!
//! With one IMU sample per attitude update, the body rotation vector over the
//! interval and the velocity increment in the start-of-interval body frame are
//! (Savage, "Strapdown Analytics", §7.1.1.1 and §7.2.2.2; Ignagni, "Efficient class
//! of optimized coning compensation algorithms", J. Guidance 19(2), 1996):
//!
//! ```text
//! φ_k  = Δθ_k + Σ_j k_j Δθ_{k−j} × Δθ_k
//! Δv'_k = Δv_k + ½ Δθ_k × Δv_k + Σ_j k_j (Δθ_{k−j} × Δv_k + Δv_{k−j} × Δθ_k)
//! ```
//!
//! The sculling sum uses the coning coefficients (Ignagni, "Duality of optimal
//! strapdown sculling and coning compensation algorithms", Navigation 45(2), 1998).
//!
//! # Coefficients (derived here)
//!
//! For classical coning (half-angle β, frequency Ω, x = Ωh) the increments satisfy
//! `(Δθ_{k−j} × Δθ_k)·axis = 4 sin²β sin²(x/2) sin(jx)`, while the exact
//! non-commutativity term per step is `(1 − cos β)(x − sin x)` (to leading order
//! in β). Matching the Taylor series of `4 sin²(x/2) Σ k_j sin(jx)` to
//! `(x − sin x)/2` term by term gives the moment conditions
//!
//! ```text
//! Σ k_j j = 1/12,   Σ k_j j³ = −1/60,   Σ k_j j⁵ = 1/84,  …
//! ```
//!
//! whose solutions with 1, 2, 3 previous samples are
//! `[1/12]`, `[7/60, −1/60]`, `[113/840, −13/420, 1/280]`. The residual coning drift
//! per step is then `≈ −β² x⁵/60`, `−β² x⁷/280` and `O(β² x⁹)` respectively
//! (drift rate = residual / h), versus `−β² x³/12` with no compensation
//! (the full expression, with the β⁴ terms of the exact rotation vector, is in
//! `tests/all/coning.rs`).
//!
//! Previous samples are used only when their interval equals the current one
//! (relative difference ≤ [`SAME_DT_TOLERANCE`]): the coefficients assume uniform
//! sampling. After a start or an irregular interval the algorithm falls back to
//! fewer previous samples (lower order) and climbs back as uniform samples arrive.

use nalgebra::Vector3;

/// Most previous samples any algorithm here uses.
pub const MAX_PREVIOUS: usize = 3;

/// Relative tolerance for two intervals to count as equal (clock jitter of a
/// well-behaved IMU is far below this; larger steps break the uniform-sampling
/// assumption of the coefficients).
pub const SAME_DT_TOLERANCE: f64 = 1e-6;

/// `COEFFICIENTS[n]` are `k_1..k_n` for `n` previous samples (module docs).
pub const COEFFICIENTS: [[f64; MAX_PREVIOUS]; MAX_PREVIOUS + 1] = [
    [0.0, 0.0, 0.0],
    [1.0 / 12.0, 0.0, 0.0],
    [7.0 / 60.0, -1.0 / 60.0, 0.0],
    [113.0 / 840.0, -13.0 / 420.0, 1.0 / 280.0],
];

/// History of previous increments and the compensation itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultiSample {
    /// Previous samples to use at most (0..=3).
    max_previous: usize,
    /// `dtheta[0]` is the most recent previous increment.
    dtheta: [Vector3<f64>; MAX_PREVIOUS],
    dv: [Vector3<f64>; MAX_PREVIOUS],
    /// Number of valid previous samples, all with interval `dt`.
    count: usize,
    dt: f64,
}

impl MultiSample {
    /// Compensation with at most `max_previous` previous samples (clamped to 0..=3).
    #[must_use]
    pub fn new(max_previous: usize) -> Self {
        Self {
            max_previous: max_previous.min(MAX_PREVIOUS),
            dtheta: [Vector3::zeros(); MAX_PREVIOUS],
            dv: [Vector3::zeros(); MAX_PREVIOUS],
            count: 0,
            dt: 0.0,
        }
    }

    /// Number of previous samples the next step of interval `dt` would use.
    #[must_use]
    pub fn usable(&self, dt: f64) -> usize {
        if (dt - self.dt).abs() <= SAME_DT_TOLERANCE * dt { self.count.min(self.max_previous) } else { 0 }
    }

    /// Forget the history (e.g. after a data gap).
    pub fn reset(&mut self) {
        self.count = 0;
    }

    /// Rotation vector `φ_k` (body frame at the end relative to the start of the
    /// interval) and the velocity increment in the start-of-interval body frame
    /// (rotation + sculling compensated) for the increments `dtheta`, `dv` over `dt`.
    /// Pushes them into the history.
    pub fn update(
        &mut self,
        dtheta: &Vector3<f64>,
        dv: &Vector3<f64>,
        dt: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let n = self.usable(dt);
        let k = &COEFFICIENTS[n];
        let mut cone = Vector3::zeros();
        let mut scul = Vector3::zeros();
        for ((kj, th), v) in k.iter().zip(&self.dtheta).zip(&self.dv).take(n) {
            cone += *kj * th.cross(dtheta);
            scul += *kj * (th.cross(dv) + v.cross(dtheta));
        }
        let phi = dtheta + cone;
        let dv_sf = dv + 0.5 * dtheta.cross(dv) + scul;
        if n == 0 {
            self.count = 0;
        }
        if self.max_previous > 0 {
            for j in (1..self.max_previous).rev() {
                self.dtheta[j] = self.dtheta[j - 1];
                self.dv[j] = self.dv[j - 1];
            }
            self.dtheta[0] = *dtheta;
            self.dv[0] = *dv;
            self.count = (self.count + 1).min(self.max_previous);
        }
        self.dt = dt;
        (phi, dv_sf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_satisfy_the_moment_conditions() {
        // Moment conditions from the module docs (Taylor matching), checked with
        // exact rationals written independently of the table.
        let moments = [1.0 / 12.0, -1.0 / 60.0, 1.0 / 84.0];
        for (n, k) in COEFFICIENTS.iter().enumerate().skip(1) {
            for (m, target) in moments.iter().enumerate().take(n) {
                let p = (2 * m + 1) as i32;
                let s: f64 = k.iter().enumerate().map(|(j, kj)| kj * ((j + 1) as f64).powi(p)).sum();
                assert!((s - target).abs() < 1e-15, "n = {n}, moment j^{p}: {s}");
            }
        }
    }

    #[test]
    fn falls_back_on_irregular_interval() {
        let mut m = MultiSample::new(2);
        let a = Vector3::new(1e-3, 2e-3, 0.0);
        assert_eq!(m.usable(0.01), 0);
        m.update(&a, &a, 0.01);
        assert_eq!(m.usable(0.01), 1);
        m.update(&a, &a, 0.01);
        m.update(&a, &a, 0.01);
        assert_eq!(m.usable(0.01), 2);
        assert_eq!(m.usable(0.0101), 0);
        m.update(&a, &a, 0.0101);
        assert_eq!(m.usable(0.0101), 1);
    }
}
