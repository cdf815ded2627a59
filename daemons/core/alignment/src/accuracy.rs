//! Expected accuracy of a stationary (quay) alignment — the limits the tests hold
//! the filter to.
//!
//! Steady state of the φ-angle error equations (docs/error-model.md E1, E5; ENU,
//! errors computed − true, `φ̇ = −w_ie×φ − ε_n`, `δv̇ = f_n×φ + ∇_n` with
//! `f_n = [0, 0, g]`) when zero velocity holds `δv̇ = 0` and the level loop holds
//! `φ̇_E = φ̇_N = 0` (Britting, "Inertial Navigation Systems Analysis", §10.2;
//! Titterton & Weston §10.2.1, eq. 10.9–10.11, in this project's signs):
//!
//! ```text
//! δv̇_E = 0  ⇒  φ_N = ∇_E / g
//! δv̇_N = 0  ⇒  φ_E = −∇_N / g
//! φ̇_E  = 0  ⇒  φ_U = −ε_E / (Ω cosφ) + tanφ · φ_N
//! ```
//!
//! ε_n = C_b^n ε_b, ∇_n = C_b^n ∇_b: the gyro drift and accelerometer bias left
//! uncompensated. With random sensor errors of 1σ `σ_ε`, `σ_∇` (per IMU axis) the
//! same relations give the σ limits, and the white noise adds the time-dependent
//! term of [`noise_heading_sigma`].

use nalgebra::{Matrix3, Vector3};
use shared_types::earth::{self, OMEGA_E};

/// Attitude error `φ = [φ_E, φ_N, φ_U]` \[rad\] left by a stationary alignment with the
/// residual gyro drift `eps_b` \[rad/s\] and accelerometer bias `bias_b` \[m/s²\] (IMU
/// axes) at the attitude `c_b_n` and latitude `lat` (module docs).
#[must_use]
pub fn steady_state_error(
    c_b_n: &Matrix3<f64>,
    eps_b: &Vector3<f64>,
    bias_b: &Vector3<f64>,
    lat: f64,
    h: f64,
) -> Vector3<f64> {
    let g = earth::gravity(lat, h);
    let eps_n = c_b_n * eps_b;
    let bias_n = c_b_n * bias_b;
    let phi_n = bias_n.x / g;
    let phi_e = -bias_n.y / g;
    let phi_u = -eps_n.x / (OMEGA_E * lat.cos()) + lat.tan() * phi_n;
    Vector3::new(phi_e, phi_n, phi_u)
}

/// 1σ of [`steady_state_error`] for independent per-axis 1σ `sigma_eps_b` \[rad/s\]
/// and `sigma_bias_b` \[m/s²\]: `[σ_E, σ_N, σ_U]` \[rad\] (the U term combines the east
/// drift and the east bias, uncorrelated).
#[must_use]
pub fn steady_state_sigma(
    c_b_n: &Matrix3<f64>,
    sigma_eps_b: &Vector3<f64>,
    sigma_bias_b: &Vector3<f64>,
    lat: f64,
    h: f64,
) -> Vector3<f64> {
    let g = earth::gravity(lat, h);
    // σ of the n-axis components: row i of C times the per-axis σ (independent axes).
    let row_sigma = |s: &Vector3<f64>, i: usize| c_b_n.row(i).transpose().component_mul(s).norm();
    let s_eps_e = row_sigma(sigma_eps_b, 0);
    let s_bias_e = row_sigma(sigma_bias_b, 0);
    let s_bias_n = row_sigma(sigma_bias_b, 1);
    let s_u = ((s_eps_e / (OMEGA_E * lat.cos())).powi(2) + (lat.tan() * s_bias_e / g).powi(2)).sqrt();
    Vector3::new(s_bias_n / g, s_bias_e / g, s_u)
}

/// Heading 1σ \[rad\] from the white sensor noise alone after `t_s` seconds of
/// gyrocompassing: the east-axis rate `ε_E + Ω cosφ φ_U` is the slope of the tilt
/// φ_E. The gyro's angle random walk (root PSD `gyro_rpsd` \[rad/√s\]) makes the tilt a
/// random walk, whose drift rate is known to `N_g/√T`; the accelerometer's white
/// noise (root PSD `accel_rpsd` \[m/s²·√s\]) observes the tilt with white noise
/// `N_a/g`, whose slope over T (unknown intercept) is known to `√12 N_a/(g T^{3/2})`
/// (least-squares slope of a line in white noise). Divided by Ω cosφ.
#[must_use]
pub fn noise_heading_sigma(gyro_rpsd: f64, accel_rpsd: f64, lat: f64, h: f64, t_s: f64) -> f64 {
    let g = earth::gravity(lat, h);
    let var_rate = gyro_rpsd * gyro_rpsd / t_s + 12.0 * (accel_rpsd / g).powi(2) / t_s.powi(3);
    var_rate.sqrt() / (OMEGA_E * lat.cos())
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared_types::units::DEG_PER_HOUR;

    #[test]
    fn east_drift_of_0p01_dph_at_60n_gives_the_textbook_heading_error() {
        // Expected: ε/(Ω cosφ) = 0.01/(15.041 · 0.5) rad = 1.33e-3 rad (0.076°).
        let lat = 60f64.to_radians();
        let phi = steady_state_error(
            &Matrix3::identity(),
            &Vector3::new(0.01 * DEG_PER_HOUR, 0.0, 0.0),
            &Vector3::zeros(),
            lat,
            0.0,
        );
        let expected = -0.01 / (15.041_067 * 0.5);
        assert!((phi.z - expected).abs() < 1e-5 * expected.abs(), "{} vs {expected}", phi.z);
        assert_eq!((phi.x, phi.y), (0.0, 0.0));
    }
}
