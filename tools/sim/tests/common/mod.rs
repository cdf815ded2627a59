//! Shared helpers of the integration tests.
#![allow(dead_code)]

use nalgebra::{Matrix3, Vector3};
use recording::NavRow;
use shared_types::conventions::{Attitude, rot_z};
use shared_types::earth;
use shared_types::units::DEG;
use sim::{Harmonic, Heave, Scenario};

/// The paper's motion with ideal sensors, no current, noise-free GNSS (always on) and a
/// noise-free two-component log.
pub fn ideal(duration_s: f64) -> Scenario {
    let mut s = Scenario { duration_s, ..Scenario::default() };
    s.imu.ideal = true;
    s.current.sigma_mps = 0.0;
    s.gnss.available_until_s = None;
    s.gnss.sigma_pos_m = 0.0;
    s.gnss.sigma_h_m = 0.0;
    s.gnss.sigma_vel_mps = 0.0;
    s.log.sigma_mps = 0.0;
    s.log.two_component = true;
    s
}

/// No oscillation at all.
pub fn calm(s: &mut Scenario) {
    s.motion.yaw = Harmonic { amplitude_deg: 0.0, period_s: 1.0, phase_deg: 0.0 };
    s.motion.pitch = s.motion.yaw;
    s.motion.roll = s.motion.yaw;
    s.motion.heave = Heave { amplitude_m: 0.0, period_s: 1.0, phase_deg: 0.0 };
}

/// `C_n^e` of the ENU frame at (lat, lon): columns east, north, up in ECEF.
pub fn c_n_e(lat: f64, lon: f64) -> Matrix3<f64> {
    let (sp, cp) = lat.sin_cos();
    let (sl, cl) = lon.sin_cos();
    Matrix3::new(-sl, -sp * cl, cp * cl, cl, -sp * sl, cp * sl, 0.0, cp, sp)
}

/// `C_o^n` of a truth row.
pub fn c_o_n(r: &NavRow) -> Matrix3<f64> {
    Attitude::from_degrees(r.heading_deg, r.pitch_deg, r.roll_deg).c_o_n()
}

/// True `C_b^i` at elapsed time `t` from a truth row: `C_e^i(t) C_n^e C_o^n C_b^o`,
/// with the inertial frame coinciding with ECEF at t = 0.
pub fn c_b_i(r: &NavRow, t: f64, c_b_o: &Matrix3<f64>) -> Matrix3<f64> {
    rot_z(earth::OMEGA_E * t) * c_n_e(r.lat_deg * DEG, r.lon_deg * DEG) * c_o_n(r) * c_b_o
}

/// Rotation angle of `a^T b` [rad] (robust for small angles).
pub fn angle_between(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    let d = a.transpose() * b;
    let v = Vector3::new(d[(2, 1)] - d[(1, 2)], d[(0, 2)] - d[(2, 0)], d[(1, 0)] - d[(0, 1)]) / 2.0;
    v.norm().asin()
}

/// Rotation matrix of the rotation vector `phi` (Rodrigues).
pub fn rotation(phi: &Vector3<f64>) -> Matrix3<f64> {
    let a = phi.norm();
    if a < 1e-300 {
        return Matrix3::identity();
    }
    let k = shared_types::conventions::skew(&(phi / a));
    Matrix3::identity() + k * a.sin() + k * k * (1.0 - a.cos())
}
