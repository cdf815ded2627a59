//! What an ideal IMU measures along the analytic motion, and the position ODE.
//!
//! * Angular rate relative to inertial space, IMU axes (Titterton & Weston 2nd ed.
//!   §3.5, eq. 3.31 rearranged; Groves 2nd ed. eq. 5.41):
//!   `ω_ib^b = C_o^b (ω_no^o + C_n^o (ω_ie^n + ω_en^n))`.
//! * Specific force, from the navigation equation in the local-level frame
//!   `v̇_n = C_b^n f_b − (2ω_ie^n + ω_en^n) × v_n + g_n` (Titterton & Weston eq. 3.70;
//!   Groves eq. 5.54): `f_b = C_n^b (v̇_n + (2ω_ie^n + ω_en^n) × v_n − g_n)`,
//!   with g_n the WGS-84 normal gravity (it includes the centrifugal term).
//! * Position: `φ̇ = v_N/(R_M + h)`, `λ̇ = v_E/((R_N + h) cos φ)` (Groves eq. 2.111).

use nalgebra::{Matrix3, Vector2, Vector3};
use shared_types::earth;

use crate::motion::{AttitudeState, VelocityState};

/// Ideal IMU outputs at an instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuTruth {
    /// `ω_ib^b` [rad/s].
    pub w_ib_b: Vector3<f64>,
    /// `f^b` [m/s²].
    pub f_b: Vector3<f64>,
}

/// Ideal gyro and accelerometer outputs for attitude `att`, velocity `vel`, at
/// latitude `lat` [rad], with the mounting `c_b_o`.
#[must_use]
pub fn imu_truth(att: &AttitudeState, vel: &VelocityState, lat: f64, c_b_o: &Matrix3<f64>) -> ImuTruth {
    let w_ie_n = earth::earth_rate_n(lat);
    let w_en_n = earth::transport_rate_n(lat, vel.h, &vel.v_n);
    let c_n_o = att.c_o_n.transpose();
    let c_o_b = c_b_o.transpose();
    let w_ib_b = c_o_b * (att.w_no_o + c_n_o * (w_ie_n + w_en_n));
    let f_n = vel.a_n + (2.0 * w_ie_n + w_en_n).cross(&vel.v_n) - earth::gravity_n(lat, vel.h);
    ImuTruth { w_ib_b, f_b: c_o_b * (c_n_o * f_n) }
}

/// Rates of latitude and longitude [rad/s] at latitude `lat`, height `h`, ground velocity `v_n`.
#[must_use]
pub fn position_rate(lat: f64, h: f64, v_n: &Vector3<f64>) -> Vector2<f64> {
    let r = earth::radii(lat);
    Vector2::new(v_n.y / (r.meridian + h), v_n.x / ((r.prime_vertical + h) * lat.cos()))
}
