//! Analytic coarse alignment on a fixed base (Titterton & Weston, "Strapdown Inertial
//! Navigation Technology", 2nd ed., §10.2.1; Britting, "Inertial Navigation Systems
//! Analysis", §10): the mean specific force is the reference "up" (`f = −g`) and the mean
//! gyro rate the Earth rate `w_ie_n = [0, Ω cosφ, Ω sinφ]`, matched by TRIAD.
//!
//! On a swaying base the mean gyro rate is dominated by the sway (1° of yaw sway at
//! 40 s is 0.16°/s, 40 times Ω): use [`crate::InertialFrameCoarse`] there.

use crate::attitude_fit::triad;
use crate::error::AlignError;
use integrator::ImuIncrement;
use nalgebra::{Matrix3, Vector3};
use shared_types::earth;

/// Mean rates over a block of increments: `(w_ib_b, f_b, duration)`.
pub fn mean_rates(
    samples: &[ImuIncrement],
    t_start: f64,
) -> Result<(Vector3<f64>, Vector3<f64>, f64), AlignError> {
    let mut dth = Vector3::zeros();
    let mut dv = Vector3::zeros();
    let mut t_prev = t_start;
    for s in samples {
        if !(s.dtheta_b.iter().chain(s.dv_b.iter()).all(|x| x.is_finite()) && s.t.is_finite()) {
            return Err(AlignError::NonFinite { field: "IMU increment", t: s.t });
        }
        dth += s.dtheta_b;
        dv += s.dv_b;
        t_prev = s.t;
    }
    let dur = t_prev - t_start;
    if !(dur > 0.0) {
        return Err(AlignError::NotEnoughData {
            what: "analytic coarse alignment",
            have: dur.max(0.0),
            need: 1.0,
        });
    }
    Ok((dth / dur, dv / dur, dur))
}

/// `C_b^n` from the mean gyro rate `w_ib_b` and mean specific force `f_b` at latitude
/// `lat`: TRIAD with "up" (`f_n = [0, 0, γ]`) as the exact first vector and the Earth
/// rate as the second. Error near the poles (Earth rate parallel to up).
pub fn analytic_static(
    w_ib_b: &Vector3<f64>,
    f_b: &Vector3<f64>,
    lat: f64,
) -> Result<Matrix3<f64>, AlignError> {
    let up_n = Vector3::new(0.0, 0.0, 1.0);
    triad(f_b, w_ib_b, &up_n, &earth::earth_rate_n(lat))
}
