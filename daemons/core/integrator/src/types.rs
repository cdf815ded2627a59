//! Plain data exchanged with the integrator: IMU increments, the navigation
//! solution and the Kalman filter's full-state correction.

use crate::rotation::{quat_from_rotation_vector, rotation_vector_from_quat};
use nalgebra::{UnitQuaternion, Vector3};

/// One IMU sample: the integrals over `(t_prev, t]` of the gyro rate `w_ib_b` and of
/// the specific force `f_b`, in IMU axes b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuIncrement {
    /// End of the integration interval \[s\].
    pub t: f64,
    /// Angle increment `∫ w_ib_b dt` \[rad\].
    pub dtheta_b: Vector3<f64>,
    /// Velocity increment `∫ f_b dt` \[m/s\].
    pub dv_b: Vector3<f64>,
}

/// The navigation solution at time `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavSolution {
    /// Time \[s\].
    pub t: f64,
    /// Geodetic latitude \[rad\].
    pub lat: f64,
    /// Longitude \[rad\], in `(−π, π]`.
    pub lon: f64,
    /// Ellipsoidal height \[m\].
    pub h: f64,
    /// Velocity over the ground, ENU \[m/s\].
    pub v_n: Vector3<f64>,
    /// Attitude: rotates IMU axes b to navigation axes n (`v_n = q_b_n * v_b`).
    pub q_b_n: UnitQuaternion<f64>,
}

/// Full-state correction from the Kalman filter. Every field is an error
/// "computed minus true", so applying it subtracts it (see
/// [`crate::Integrator::apply_correction`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NavCorrection {
    /// Attitude error `φ = [φ_E, φ_N, φ_U]` \[rad\] with `C_b^{n'} = (I − [φ×]) C_b^n`
    /// (exactly: `C_b^{n'} = R(−φ) C_b^n`, R the rotation by the rotation vector).
    pub phi_n: Vector3<f64>,
    /// Velocity error `v_computed − v_true`, ENU \[m/s\].
    pub dv_n: Vector3<f64>,
    /// Latitude error \[rad\].
    pub d_lat: f64,
    /// Longitude error \[rad\].
    pub d_lon: f64,
    /// Height error \[m\].
    pub d_h: f64,
}

impl NavCorrection {
    /// The exact error of `computed` with respect to `truth` (computed − true), such
    /// that applying it to `computed` gives `truth`. Useful to score a solution
    /// against a simulation. The longitude difference is wrapped to `(−π, π]`.
    #[must_use]
    pub fn between(computed: &NavSolution, truth: &NavSolution) -> Self {
        // C_true = R(φ) C_computed  ⇒  R(φ) = C_true C_computedᵀ.
        let q = truth.q_b_n * computed.q_b_n.inverse();
        Self {
            phi_n: rotation_vector_from_quat(&q),
            dv_n: computed.v_n - truth.v_n,
            d_lat: computed.lat - truth.lat,
            d_lon: shared_types::conventions::wrap_pi(computed.lon - truth.lon),
            d_h: computed.h - truth.h,
        }
    }

    /// `truth` corrupted by this error: the solution whose [`NavCorrection::between`]
    /// the truth is `self` (inverse of applying the correction).
    #[must_use]
    pub fn corrupt(&self, truth: &NavSolution) -> NavSolution {
        NavSolution {
            t: truth.t,
            lat: truth.lat + self.d_lat,
            lon: shared_types::conventions::wrap_pi(truth.lon + self.d_lon),
            h: truth.h + self.d_h,
            v_n: truth.v_n + self.dv_n,
            q_b_n: quat_from_rotation_vector(&(-self.phi_n)) * truth.q_b_n,
        }
    }
}
