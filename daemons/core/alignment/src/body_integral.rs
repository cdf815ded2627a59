//! The body-frame half of the inertial-frame alignment: `C_b^b0(t)` from the gyros
//! and `V_b0(t) = ∫ C_b^b0 f_b dτ` from the accelerometers, coning/sculling
//! compensated as in the strapdown integrator.

use crate::error::AlignError;
use integrator::ImuIncrement;
use integrator::coning::MultiSample;
use integrator::rotation::quat_from_rotation_vector;
use nalgebra::{UnitQuaternion, Vector3};

/// `C_b^b0` and `V_b0` since `t0`.
#[derive(Debug, Clone)]
pub struct BodyIntegral {
    /// Time of the last increment \[s\].
    pub t: f64,
    /// `C_b^b0` as a quaternion.
    pub q_b_b0: UnitQuaternion<f64>,
    /// `∫ C_b^b0 f_b dτ` \[m/s\].
    pub v_b0: Vector3<f64>,
    multi: MultiSample,
}

impl BodyIntegral {
    /// Start at `t0`.
    #[must_use]
    pub fn new(t0: f64) -> Self {
        Self {
            t: t0,
            q_b_b0: UnitQuaternion::identity(),
            v_b0: Vector3::zeros(),
            multi: MultiSample::new(integrator::CONING_PREVIOUS_SAMPLES),
        }
    }

    /// Add one increment over `(t, imu.t]`; returns its interval.
    pub fn push(&mut self, imu: &ImuIncrement) -> Result<f64, AlignError> {
        if !(imu.t.is_finite() && imu.dtheta_b.iter().chain(imu.dv_b.iter()).all(|x| x.is_finite())) {
            return Err(AlignError::NonFinite { field: "IMU increment", t: imu.t });
        }
        let dt = imu.t - self.t;
        if dt.is_nan() || dt <= 0.0 {
            return Err(AlignError::Step(integrator::StepError::TimeNotIncreasing {
                t: imu.t,
                t_prev: self.t,
            }));
        }
        // Body rotation vector and velocity increment in b(k−1) (integrator::coning).
        let (phi_b, dv_b) = self.multi.update(&imu.dtheta_b, &imu.dv_b, dt);
        self.v_b0 += self.q_b_b0 * dv_b;
        self.q_b_b0 =
            UnitQuaternion::new_normalize((self.q_b_b0 * quat_from_rotation_vector(&phi_b)).into_inner());
        self.t = imu.t;
        Ok(dt)
    }
}
