//! Linearized SINS error model (φ-angle form, ENU, errors computed − true) and its
//! discretization. Derivation and the sign of every coupling: docs/error-model.md;
//! equation numbers (E1…E9) below refer to that document.

use crate::config::{GaussMarkov, ProcessNoise};
use crate::exact_product::{mul_top_rows_t, rhs_sparse, top_rows_mul};
use crate::nav::NavSnapshot;
use crate::state::{ATT, AugMatrix, BIAS, DRIFT, N, POS, SPLITS, StateMatrix, VEL};
use nalgebra::{Matrix3, SMatrix, Vector3};
use shared_types::conventions::skew;
use shared_types::earth::{self, A, E2, F as FLATTENING, GAMMA_E, M, OMEGA_E, SOMIGLIANA_K};

/// Partial derivatives of normal gravity γ(φ, h) (earth.rs, TR8350.2 eq. 4-1/4-3):
/// `(∂γ/∂φ [m/s²/rad], ∂γ/∂h [1/s²])`.
#[must_use]
pub fn gravity_partials(lat: f64, h: f64) -> (f64, f64) {
    let u = lat.sin().powi(2);
    let w2 = 1.0 - E2 * u;
    let g0 = GAMMA_E * (1.0 + SOMIGLIANA_K * u) / w2.sqrt();
    let dg0_du =
        GAMMA_E * (SOMIGLIANA_K / w2.sqrt() + (1.0 + SOMIGLIANA_K * u) * 0.5 * E2 / (w2 * w2.sqrt()));
    let height_factor =
        1.0 - 2.0 / A * (1.0 + FLATTENING + M - 2.0 * FLATTENING * u) * h + 3.0 / (A * A) * h * h;
    let dg_du = dg0_du * height_factor + g0 * 4.0 * FLATTENING * h / A;
    let dg_dlat = dg_du * (2.0 * lat).sin();
    let dg_dh = g0 * (-2.0 / A * (1.0 + FLATTENING + M - 2.0 * FLATTENING * u) + 6.0 * h / (A * A));
    (dg_dlat, dg_dh)
}

/// Derivatives of the radii of curvature with respect to latitude,
/// `(dR_M/dφ, dR_N/dφ)` \[m/rad\]: from `R_N = a/W`, `R_M = a(1−e²)/W³`,
/// `W² = 1 − e² sin²φ`.
#[must_use]
pub fn radii_lat_derivatives(lat: f64) -> (f64, f64) {
    let r = earth::radii(lat);
    let (s, c) = lat.sin_cos();
    let w2 = 1.0 - E2 * s * s;
    (3.0 * r.meridian * E2 * s * c / w2, r.prime_vertical * E2 * s * c / w2)
}

/// The continuous-time system matrix F (ẋ = F x + G w) at the computed state `nav`,
/// filled block by block (docs/error-model.md eq. E1–E9).
#[must_use]
#[allow(non_snake_case)]
pub fn system_matrix(nav: &NavSnapshot) -> StateMatrix {
    let lat = nav.lat;
    let (s, c) = lat.sin_cos();
    let t = s / c;
    let r = earth::radii(lat);
    let rm = r.meridian + nav.h;
    let rn = r.prime_vertical + nav.h;
    let (drm, drn) = radii_lat_derivatives(lat);
    let (ve, vn, vu) = (nav.v_n.x, nav.v_n.y, nav.v_n.z);

    let w_ie_n = earth::earth_rate_n(lat);
    let w_en_n = earth::transport_rate_n(lat, nav.h, &nav.v_n);
    let w_in_n = w_ie_n + w_en_n;

    // ∂ω_en/∂δv (E3): δω_en = [−δv_N/rm, δv_E/rn, δv_E tanφ/rn] + position terms.
    let dwen_dv = Matrix3::new(0.0, -1.0 / rm, 0.0, 1.0 / rn, 0.0, 0.0, t / rn, 0.0, 0.0);
    // ∂ω_ie/∂δr (E2): δω_ie = [0, −Ω sinφ, Ω cosφ] δφ, δφ = δr_N/rm.
    let dwie_dr = Matrix3::new(0.0, 0.0, 0.0, 0.0, -OMEGA_E * s / rm, 0.0, 0.0, OMEGA_E * c / rm, 0.0);
    // ∂ω_en/∂δr (E3), columns δr_E (none), δr_N (= rm δφ), δr_U (= δh).
    let dwen_dr = Matrix3::new(
        0.0,
        vn * drm / (rm * rm * rm),
        vn / (rm * rm),
        0.0,
        -ve * drn / (rn * rn * rm),
        -ve / (rn * rn),
        0.0,
        ve / (c * c * rn * rm) - ve * t * drn / (rn * rn * rm),
        -ve * t / (rn * rn),
    );
    // ∂g/∂δr (E6): g_n = [0, 0, −γ(φ, h)].
    let (dg_dlat, dg_dh) = gravity_partials(lat, nav.h);
    let dg_dr = Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -dg_dlat / rm, -dg_dh);

    let mut f = StateMatrix::zeros();
    // Attitude (E1): φ̇ = −ω_in×φ + δω_in − C_b^n δω_ib.
    f.fixed_view_mut::<3, 3>(ATT.idx, ATT.idx).copy_from(&(-skew(&w_in_n)));
    f.fixed_view_mut::<3, 3>(ATT.idx, VEL.idx).copy_from(&dwen_dv);
    f.fixed_view_mut::<3, 3>(ATT.idx, POS.idx).copy_from(&(dwie_dr + dwen_dr));
    f.fixed_view_mut::<3, 3>(ATT.idx, DRIFT.idx).copy_from(&(-nav.c_b_n));
    // Velocity (E5): δv̇ = f_n×φ + C δf − (2ω_ie+ω_en)×δv + v×(2δω_ie+δω_en) + δg.
    f.fixed_view_mut::<3, 3>(VEL.idx, ATT.idx).copy_from(&skew(&nav.f_n));
    let sv = skew(&nav.v_n);
    f.fixed_view_mut::<3, 3>(VEL.idx, VEL.idx).copy_from(&(-skew(&(2.0 * w_ie_n + w_en_n)) + sv * dwen_dv));
    f.fixed_view_mut::<3, 3>(VEL.idx, POS.idx).copy_from(&(sv * (2.0 * dwie_dr + dwen_dr) + dg_dr));
    f.fixed_view_mut::<3, 3>(VEL.idx, BIAS.idx).copy_from(&nav.c_b_n);
    // Position in local metres (E8, E9).
    f.fixed_view_mut::<3, 3>(POS.idx, VEL.idx).copy_from(&Matrix3::identity());
    let dr_dr = Matrix3::new(
        drn * vn / (rm * rn) + vu / rn - t * vn / rm,
        ve * t / rm - ve * drn / (rn * rm),
        -ve / rn,
        0.0,
        vu / rm,
        -vn / rm,
        0.0,
        0.0,
        0.0,
    );
    f.fixed_view_mut::<3, 3>(POS.idx, POS.idx).copy_from(&dr_dr);
    // Drift, bias, current (their constant parts in the augmented layout): no
    // deterministic dynamics; the Gauss–Markov parts: `augmented_system_matrix`.
    f
}

/// The Gauss–Markov process of each entry of [`SPLITS`] (drift, bias, current).
#[must_use]
pub fn split_processes(q: &ProcessNoise) -> [GaussMarkov; 3] {
    [q.gyro_drift, q.accel_bias, q.current]
}

/// The augmented system matrix (docs/error-model.md §5): the 17-state F of
/// [`system_matrix`] on 0..17 (where DRIFT, BIAS, CUR are the constant parts, with
/// no dynamics of their own), each Gauss–Markov part entering the navigation
/// errors through the same column as its group's constant part (only the sum
/// drives E1/E5), and `−1/τ` on its diagonal (0 in the random-walk limit).
#[must_use]
pub fn augmented_system_matrix(nav: &NavSnapshot, q: &ProcessNoise) -> AugMatrix {
    let f = system_matrix(nav);
    let mut fa = AugMatrix::zeros();
    fa.fixed_view_mut::<N, N>(0, 0).copy_from(&f);
    for ((base, gm), proc) in SPLITS.into_iter().zip(split_processes(q)) {
        for k in 0..base.dof {
            fa.fixed_view_mut::<N, 1>(0, gm.at(k)).copy_from(&f.column(base.at(k)));
            fa[(gm.at(k), gm.at(k))] = proc.rate();
        }
    }
    fa
}

/// Continuous process-noise covariance `G Q_w Gᵀ` (per unit time) of the augmented
/// state: sensor white noise mapped to n axes by `C_b^n` (attitude: −C, velocity:
/// +C, E1/E5), the driving-noise PSD q of each Gauss–Markov part on its diagonal;
/// the constant parts have none.
#[must_use]
pub fn continuous_noise(nav: &NavSnapshot, q: &ProcessNoise) -> AugMatrix {
    let c = &nav.c_b_n;
    let mut qc = AugMatrix::zeros();
    qc.fixed_view_mut::<3, 3>(ATT.idx, ATT.idx)
        .copy_from(&(c * Matrix3::from_diagonal(&q.gyro_arw_psd) * c.transpose()));
    qc.fixed_view_mut::<3, 3>(VEL.idx, VEL.idx)
        .copy_from(&(c * Matrix3::from_diagonal(&q.accel_vrw_psd) * c.transpose()));
    for ((_, gm), proc) in SPLITS.into_iter().zip(split_processes(q)) {
        for k in 0..gm.dof {
            qc[(gm.at(k), gm.at(k))] = proc.psd;
        }
    }
    qc
}

/// Discrete transition and noise for one step `dt` (docs/error-model.md §8):
/// `Φ = I + FΔt + ½(FΔt)²` and the trapezoid (second-order Van Loan)
/// `Q = ½(Φ Q_c Φᵀ + Q_c) Δt`.
#[must_use]
#[allow(non_snake_case)]
pub fn discretize<const D: usize>(
    F: &SMatrix<f64, D, D>,
    Qc: &SMatrix<f64, D, D>,
    dt: f64,
) -> (SMatrix<f64, D, D>, SMatrix<f64, D, D>) {
    // The products skip their zero factors with the dense products' bits
    // (exact_product.rs): F, Q_c and Φ are block-sparse.
    let fdt = F * dt;
    // F's rows below the navigation errors are diagonal (constants and
    // first-order Gauss–Markov parts), and so are Φ's.
    let phi = SMatrix::<f64, D, D>::identity() + fdt + top_rows_mul::<{ POS.end() }, D>(&(0.5 * fdt), &fdt);
    let q = 0.5 * (mul_top_rows_t::<{ POS.end() }, D>(&rhs_sparse(&phi, Qc), &phi) + Qc) * dt;
    (phi, q)
}

/// The augmented Φ and Q_d for one step (docs/error-model.md §5, §8): the series of
/// [`discretize`] for every coupling, with the diagonal of each Gauss–Markov part
/// replaced by its exact values `e^{−Δt/τ}` and `(qτ/2)(1 − e^{−2Δt/τ})`
/// ([`GaussMarkov::transition`], [`GaussMarkov::discrete_variance`]; they agree
/// with the series to O((Δt/τ)³)).
#[must_use]
pub fn discretize_augmented(nav: &NavSnapshot, q: &ProcessNoise, dt: f64) -> (AugMatrix, AugMatrix) {
    let f = augmented_system_matrix(nav, q);
    let qc = continuous_noise(nav, q);
    let (mut phi, mut qd) = discretize(&f, &qc, dt);
    for ((_, gm), proc) in SPLITS.into_iter().zip(split_processes(q)) {
        for k in 0..gm.dof {
            let i = gm.at(k);
            phi[(i, i)] = proc.transition(dt);
            qd[(i, i)] = proc.discrete_variance(dt);
        }
    }
    (phi, qd)
}

/// Rate of the navigation frame, `ω_in^n = ω_ie^n + ω_en^n` \[rad/s\] (used by callers
/// that want the Schuler/Earth-rate terms without the whole F).
#[must_use]
pub fn nav_frame_rate(nav: &NavSnapshot) -> Vector3<f64> {
    earth::earth_rate_n(nav.lat) + earth::transport_rate_n(nav.lat, nav.h, &nav.v_n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_partials_match_central_differences_of_earth_gravity() {
        // Expected: central differences of earth::gravity (the model F linearizes).
        for &(lat, h) in &[(0.0, 0.0), (0.5, 100.0), (1.05, -20.0), (-0.9, 3000.0)] {
            let (dl, dh) = gravity_partials(lat, h);
            let e = 1e-5;
            let fl = (earth::gravity(lat + e, h) - earth::gravity(lat - e, h)) / (2.0 * e);
            let fh = (earth::gravity(lat, h + 1.0) - earth::gravity(lat, h - 1.0)) / 2.0;
            assert!((dl - fl).abs() < 1e-8, "∂γ/∂φ {dl} vs {fl}");
            assert!((dh - fh).abs() < 1e-11, "∂γ/∂h {dh} vs {fh}");
        }
    }

    #[test]
    fn radii_derivatives_match_central_differences() {
        for &lat in &[0.0, 0.4, 1.0, -1.2] {
            let (dm, dn) = radii_lat_derivatives(lat);
            let e = 1e-6;
            let (rp, rm) = (earth::radii(lat + e), earth::radii(lat - e));
            assert!((dm - (rp.meridian - rm.meridian) / (2.0 * e)).abs() < 1e-3);
            assert!((dn - (rp.prime_vertical - rm.prime_vertical) / (2.0 * e)).abs() < 1e-3);
        }
    }

    #[test]
    fn discretization_of_a_scalar_matches_exp_to_second_order() {
        // Φ = 1 + aΔt + (aΔt)²/2: error vs e^{aΔt} is (aΔt)³/6.
        let mut f = StateMatrix::zeros();
        f[(0, 0)] = -1e-3;
        let (phi, _) = discretize(&f, &StateMatrix::zeros(), 1.0);
        assert!((phi[(0, 0)] - (-1e-3f64).exp()).abs() < 2e-10);
    }
}
