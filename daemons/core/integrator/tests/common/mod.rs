//! Test helpers: exact IMU increments for a stationary IMU and for rotations about
//! a fixed body axis, attitude-error extraction, Schuler frequency.
#![allow(dead_code)]

use integrator::{ImuIncrement, Integrator, NavSolution};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use shared_types::earth;

/// Test latitude, 59.9° N (the paper's sea trials area).
pub fn lat() -> f64 {
    59.9_f64.to_radians()
}

/// Truth for a stationary IMU with attitude `c_b_n`.
pub fn stationary_truth(c_b_n: &Matrix3<f64>, lat: f64, lon: f64, h: f64) -> NavSolution {
    NavSolution {
        t: 0.0,
        lat,
        lon,
        h,
        v_n: Vector3::zeros(),
        q_b_n: UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*c_b_n)),
    }
}

/// Exact increments of a stationary IMU over `dt` (the body rotates with the Earth
/// at the constant rate `C_n^b w_ie_n`, and feels the constant specific force
/// `C_n^b [0, 0, γ(φ, h)]`), plus constant sensor errors `drift_b`, `bias_b`.
pub fn stationary_increment(
    c_b_n: &Matrix3<f64>,
    lat: f64,
    h: f64,
    t: f64,
    dt: f64,
    drift_b: &Vector3<f64>,
    bias_b: &Vector3<f64>,
) -> ImuIncrement {
    let c_n_b = c_b_n.transpose();
    ImuIncrement {
        t,
        dtheta_b: (c_n_b * earth::earth_rate_n(lat) + drift_b) * dt,
        dv_b: (c_n_b * Vector3::new(0.0, 0.0, earth::gravity(lat, h)) + bias_b) * dt,
    }
}

/// Small-angle attitude error φ of `c_computed` against `c_true` with the project
/// convention `C' = (I − [φ×]) C`: `E = C' Cᵀ ≈ I − [φ×]`.
pub fn attitude_error(c_computed: &Matrix3<f64>, c_true: &Matrix3<f64>) -> Vector3<f64> {
    let e = c_computed * c_true.transpose();
    Vector3::new(0.5 * (e[(1, 2)] - e[(2, 1)]), 0.5 * (e[(2, 0)] - e[(0, 2)]), 0.5 * (e[(0, 1)] - e[(1, 0)]))
}

/// Position error of a solution against a stationary truth, ENU metres.
pub fn position_error_enu(s: &NavSolution, truth: &NavSolution) -> Vector3<f64> {
    earth::delta_geodetic_to_enu(truth.lat, truth.h, s.lat - truth.lat, s.lon - truth.lon, s.h - truth.h)
}

/// Schuler frequency √(g/R), R = √(R_M R_N) (Titterton & Weston §3.5 / §12.3),
/// computed here from the WGS-84 radii and normal gravity.
pub fn schuler_frequency(lat: f64) -> f64 {
    let r = earth::radii(lat);
    (earth::gravity(lat, 0.0) / (r.meridian * r.prime_vertical).sqrt()).sqrt()
}

/// Run a stationary IMU with sensor errors for `t_end` at interval `dt`, calling
/// `observe(t, φ, δv, δpos_enu)` after every step.
pub fn run_stationary(
    nav: &mut Integrator,
    truth: &NavSolution,
    dt: f64,
    t_end: f64,
    drift_b: &Vector3<f64>,
    bias_b: &Vector3<f64>,
    mut observe: impl FnMut(f64, &Vector3<f64>, &Vector3<f64>, &Vector3<f64>),
) {
    let c_true = truth.q_b_n.to_rotation_matrix().into_inner();
    let n = (t_end / dt).round() as usize;
    for k in 1..=n {
        let t = k as f64 * dt;
        let imu = stationary_increment(&c_true, truth.lat, truth.h, t, dt, drift_b, bias_b);
        assert!(nav.step(&imu).is_ok(), "step {k} failed");
        let s = nav.solution();
        let phi = attitude_error(&nav.c_b_n(), &c_true);
        observe(t, &phi, &(s.v_n - truth.v_n), &position_error_enu(s, truth));
    }
}

/// Moving average of `x` (uniform samples) over a window of `w` samples centred
/// at index `i`.
pub fn centred_mean(x: &[f64], i: usize, w: usize) -> f64 {
    let a = i - w / 2;
    x[a..a + w].iter().sum::<f64>() / w as f64
}
