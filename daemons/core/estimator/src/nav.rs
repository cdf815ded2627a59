//! The plain data exchanged with the integrator: its state at a filter step
//! ([`NavSnapshot`]) and the feedback ([`Correction`]); and the one place where an
//! error-state estimate is applied to a navigation state ([`corrected`]).

use crate::state::{ATT, POS, StateVector, VEL};
use nalgebra::{Matrix3, Vector3};
use shared_types::conventions::skew;
use shared_types::earth;

/// The integrator's (computed) state at the time of a predict or update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavSnapshot {
    /// Time \[s\].
    pub t: f64,
    /// Geodetic latitude \[rad\].
    pub lat: f64,
    /// Longitude \[rad\].
    pub lon: f64,
    /// Ellipsoidal height \[m\].
    pub h: f64,
    /// Velocity over ground, ENU \[m/s\].
    pub v_n: Vector3<f64>,
    /// Body-to-nav matrix `C_b^n`, the MEAN over the last propagation interval
    /// (an end-point matrix is wrong for the drift coupling during a 6°/6 s roll).
    pub c_b_n: Matrix3<f64>,
    /// Specific force in n axes, mean over the last interval \[m/s²\].
    pub f_n: Vector3<f64>,
    /// Compensated gyro rate in IMU axes \[rad/s\].
    pub w_ib_b: Vector3<f64>,
}

impl NavSnapshot {
    /// Whether every number is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        [self.t, self.lat, self.lon, self.h].iter().all(|x| x.is_finite())
            && self.v_n.iter().all(|x| x.is_finite())
            && self.c_b_n.iter().all(|x| x.is_finite())
            && self.f_n.iter().all(|x| x.is_finite())
            && self.w_ib_b.iter().all(|x| x.is_finite())
    }
}

/// Full-state feedback, "computed minus true" errors. The integrator applies it as
/// `C_b^n ← (I + [φ×]) C_b^n`, `v ← v − δv`, `lat ← lat − d_lat`, `lon ← lon − d_lon`,
/// `h ← h − d_h`, gyro compensation `+= gyro_drift_b`, accel compensation
/// `+= accel_bias_b`. The current is not fed back (it stays a filter state).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Correction {
    /// Attitude error φ = \[φ_E, φ_N, φ_U\] \[rad\].
    pub phi_n: Vector3<f64>,
    /// Velocity error, ENU \[m/s\].
    pub dv_n: Vector3<f64>,
    /// Latitude error \[rad\].
    pub d_lat: f64,
    /// Longitude error \[rad\].
    pub d_lon: f64,
    /// Height error \[m\].
    pub d_h: f64,
    /// Gyro drift, IMU axes \[rad/s\].
    pub gyro_drift_b: Vector3<f64>,
    /// Accelerometer bias, IMU axes \[m/s²\].
    pub accel_bias_b: Vector3<f64>,
}

/// Metres per radian of latitude and of longitude, `(R_M + h, (R_N + h) cosφ)`, at
/// the computed position: the metric of the position-error block (state.rs).
#[must_use]
pub fn metres_per_radian(lat: f64, h: f64) -> (f64, f64) {
    let r = earth::radii(lat);
    (r.meridian + h, (r.prime_vertical + h) * lat.cos())
}

/// A navigation state with an error estimate removed: the filter's estimate of
/// the true state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectedNav {
    /// `C_b^n` \[-\] (`(I + [φ×]) C'`, first order, not re-orthonormalised).
    pub c_b_n: Matrix3<f64>,
    /// Velocity ENU \[m/s\].
    pub v_n: Vector3<f64>,
    /// Latitude \[rad\].
    pub lat: f64,
    /// Longitude \[rad\].
    pub lon: f64,
    /// Height \[m\].
    pub h: f64,
}

/// Apply the error estimate `x` to the computed state `nav` with exactly the
/// correction convention of [`Correction`] (the measurement predictions h(x̂) use
/// this, so each H is the exact derivative of its prediction).
#[must_use]
pub fn corrected(nav: &NavSnapshot, x: &StateVector) -> CorrectedNav {
    let phi = x.fixed_rows::<3>(ATT.idx).into_owned();
    let dv = x.fixed_rows::<3>(VEL.idx).into_owned();
    let dr = x.fixed_rows::<3>(POS.idx).into_owned();
    let (m_lat, m_lon) = metres_per_radian(nav.lat, nav.h);
    CorrectedNav {
        c_b_n: (Matrix3::identity() + skew(&phi)) * nav.c_b_n,
        v_n: nav.v_n - dv,
        lat: nav.lat - dr.y / m_lat,
        lon: nav.lon - dr.x / m_lon,
        h: nav.h - dr.z,
    }
}
