//! The strapdown integrator: one [`Integrator::step`] per IMU increment.

use crate::config::{DEFAULT_MAX_DT_S, IntegratorConfig, VerticalChannel};
use crate::coning::MultiSample;
use crate::earth_terms::EarthTerms;
use crate::error::StepError;
use crate::rotation::quat_from_rotation_vector;
use crate::types::{ImuIncrement, NavCorrection, NavSolution};
use crate::vertical::VerticalLoop;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use shared_types::conventions::{Attitude, ship_rate_relative_to_nav, wrap_pi, wrap_two_pi};
use shared_types::earth;
use std::cell::OnceCell;

/// Previous samples used by the coning/sculling compensation (module
/// [`crate::coning`]): the current increment plus two previous ones, residual
/// coning drift ∝ Ω⁷h⁶ (≈ −β²(Ωh)⁷/(280 h)).
pub const CONING_PREVIOUS_SAMPLES: usize = 2;

/// Strapdown integrator (Savage, "Strapdown Analytics", ch. 7).
#[derive(Debug, Clone)]
pub struct Integrator {
    config: IntegratorConfig,
    sol: NavSolution,
    max_dt: f64,
    multi: MultiSample,
    vertical: VerticalLoop,
    gyro_drift_b: Vector3<f64>,
    accel_bias_b: Vector3<f64>,
    /// Mean dv_n/dt of the last step: extrapolates the velocity to mid-interval.
    accel_n_last: Vector3<f64>,
    /// Meridian radius of the last step (only to extrapolate the latitude).
    r_meridian_last: f64,
    /// Compensated mean rates of the last step (zero before the first step).
    w_ib_b: Vector3<f64>,
    f_b: Vector3<f64>,
    f_n: Vector3<f64>,
    /// What the outputs derive from the attitude (`C_b^n`, `C_o^n`, the Euler
    /// angles), computed once per state on first use: a navigator asks for
    /// `C_b^n` up to four times and for the attitude twice per sample. Emptied
    /// at every change of `sol.q_b_n`. (A `OnceCell`, read by reference: a
    /// `Cell<Option<_>>` copied the 176 bytes at every use.)
    derived: OnceCell<Derived>,
}

/// Attitude-derived quantities of one state (see [`Integrator::derived`]).
/// The heading is not among them: the heading rate of every sample needs the
/// pitch and roll only, the heading is computed when asked for
/// ([`Integrator::ship_attitude`], at the output rate).
#[derive(Debug, Clone, Copy)]
struct Derived {
    c_b_n: Matrix3<f64>,
    c_o_n: Matrix3<f64>,
    pitch: f64,
    roll: f64,
}

impl Integrator {
    /// An integrator starting from `initial`.
    #[must_use]
    pub fn new(config: IntegratorConfig, initial: NavSolution) -> Self {
        Self {
            config,
            sol: initial,
            max_dt: DEFAULT_MAX_DT_S,
            multi: MultiSample::new(CONING_PREVIOUS_SAMPLES),
            vertical: VerticalLoop::new(config.vertical),
            gyro_drift_b: Vector3::zeros(),
            accel_bias_b: Vector3::zeros(),
            accel_n_last: Vector3::zeros(),
            r_meridian_last: earth::radii(initial.lat).meridian,
            w_ib_b: Vector3::zeros(),
            f_b: Vector3::zeros(),
            f_n: Vector3::zeros(),
            derived: OnceCell::new(),
        }
    }

    /// `C_b^n`, `C_o^n`, the ship's pitch and roll of the current state, computed
    /// at most once per state: the same operations as before the cache (so the
    /// same bits), only not repeated.
    fn derived(&self) -> &Derived {
        self.derived.get_or_init(|| {
            let c_b_n = self.sol.q_b_n.to_rotation_matrix().into_inner();
            let c_o_n = self.config.mounting.c_o_n(&c_b_n);
            let (pitch, roll) = pitch_roll(&c_o_n);
            Derived { c_b_n, c_o_n, pitch, roll }
        })
    }

    /// An integrator starting from the ship's attitude: `C_b^n = C_o^n C_b^o`
    /// through the configured mounting.
    #[must_use]
    pub fn from_ship_attitude(
        config: IntegratorConfig,
        t: f64,
        lat: f64,
        lon: f64,
        h: f64,
        v_n: Vector3<f64>,
        attitude: &Attitude,
    ) -> Self {
        let c_b_n = config.mounting.c_b_n(&attitude.c_o_n());
        let q_b_n = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(c_b_n));
        Self::new(config, NavSolution { t, lat, lon, h, v_n, q_b_n })
    }

    /// Largest accepted interval \[s\] (default [`DEFAULT_MAX_DT_S`]).
    pub fn set_max_dt(&mut self, max_dt: f64) {
        self.max_dt = max_dt;
    }

    /// Largest accepted interval \[s\].
    #[must_use]
    pub fn max_dt(&self) -> f64 {
        self.max_dt
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &IntegratorConfig {
        &self.config
    }

    /// Integrate one IMU increment over `(solution().t, imu.t]`.
    ///
    /// Errors (the state is then unchanged): non-finite input, `dt ≤ 0`,
    /// `dt > max_dt`.
    pub fn step(&mut self, imu: &ImuIncrement) -> Result<(), StepError> {
        let t = imu.t;
        if !t.is_finite() {
            return Err(StepError::NonFinite { field: "t", t });
        }
        if !imu.dtheta_b.iter().all(|x| x.is_finite()) {
            return Err(StepError::NonFinite { field: "dtheta_b", t });
        }
        if !imu.dv_b.iter().all(|x| x.is_finite()) {
            return Err(StepError::NonFinite { field: "dv_b", t });
        }
        let dt = t - self.sol.t;
        if dt <= 0.0 {
            return Err(StepError::TimeNotIncreasing { t, t_prev: self.sol.t });
        }
        if dt > self.max_dt {
            return Err(StepError::DtTooLarge { t, dt, max_dt: self.max_dt });
        }
        // Nothing below can fail: the state is mutated from here on.

        // Sensor compensation (set_sensor_compensation).
        let dtheta = imu.dtheta_b - self.gyro_drift_b * dt;
        let dv = imu.dv_b - self.accel_bias_b * dt;

        // Body rotation vector and velocity increment in b(k−1) (coning.rs).
        let (phi_b, dv_sf_b) = self.multi.update(&dtheta, &dv, dt);

        // Mid-interval state, extrapolated from the last step's mean acceleration
        // (Savage §7.2.2.1: the navigation-frame terms are evaluated at t − h/2 by
        // extrapolation so that the update stays second order without iteration).
        let s = self.sol;
        let half = 0.5 * dt;
        let v_mid = s.v_n + self.accel_n_last * half;
        let h_mid = s.h + v_mid.z * half;
        let lat_mid = s.lat + v_mid.y * half / (self.r_meridian_last + s.h);
        // One sin_cos for every Earth term (earth_terms.rs: bit for bit the
        // shared_types::earth functions, which each took the sine again).
        let e = EarthTerms::at(lat_mid, h_mid, &v_mid);
        let (w_ie, w_en) = (e.w_ie_n, e.w_en_n);
        let w_in = w_ie + w_en;
        let zeta = w_in * dt;

        // Velocity (Savage eq. 7.2.2.2-22): Δv_sf^n = (I − ½[ζ×]) C_b^n(k−1) Δv_sf^b.
        let dv_b_n = s.q_b_n * dv_sf_b;
        let dv_sf_n = dv_b_n - 0.5 * zeta.cross(&dv_b_n);
        let g_n = Vector3::new(0.0, 0.0, -e.gravity(h_mid));
        let coriolis = (2.0 * w_ie + w_en).cross(&v_mid);
        let mut dv_n = dv_sf_n + (g_n - coriolis) * dt;

        // Vertical channel (config.rs, VerticalDamping).
        let r_m = e.meridian + h_mid;
        let r_n = e.prime_vertical + h_mid;
        let vc = if self.vertical.damping.is_some() {
            let omega_s2 = -g_n.z / (r_m * r_n).sqrt();
            self.vertical.correction(s.h, dt, omega_s2)
        } else {
            Default::default()
        };
        dv_n.z += vc.dv_u;
        let v_new = s.v_n + dv_n;

        // Position: trapezoidal velocity, radii at mid-interval (Savage §7.3).
        let v_avg = 0.5 * (s.v_n + v_new);
        let lat_new = s.lat + v_avg.y * dt / r_m;
        let mut lon_new = s.lon + v_avg.x * dt / (r_n * e.cos_lat);
        if lon_new.abs() > std::f64::consts::PI {
            lon_new = wrap_pi(lon_new);
        }
        let h_new = s.h + v_avg.z * dt + vc.dh;

        // Attitude (Savage eq. 7.1-1): q_b_n(k) = q(−ζ) ⊗ q_b_n(k−1) ⊗ q(φ_b):
        // the body quaternion turns b(k) into b(k−1), the navigation one n(k−1) into n(k).
        let q = quat_from_rotation_vector(&(-zeta)) * s.q_b_n * quat_from_rotation_vector(&phi_b);
        let q_b_n = UnitQuaternion::new_normalize(q.into_inner());

        self.sol = NavSolution { t, lat: lat_new, lon: lon_new, h: h_new, v_n: v_new, q_b_n };
        self.vertical.accel_error = vc.accel_error;
        self.accel_n_last = dv_n / dt;
        self.r_meridian_last = e.meridian;
        self.derived = OnceCell::new();
        self.w_ib_b = dtheta / dt;
        self.f_b = dv / dt;
        self.f_n = dv_sf_n / dt;
        Ok(())
    }

    /// The current navigation solution.
    #[must_use]
    pub fn solution(&self) -> &NavSolution {
        &self.sol
    }

    /// `C_b^n`, IMU to navigation axes.
    #[must_use]
    pub fn c_b_n(&self) -> Matrix3<f64> {
        self.derived().c_b_n
    }

    /// Ship heading, pitch and roll: `C_o^n = C_b^n (C_b^o)ᵀ`.
    #[must_use]
    pub fn ship_attitude(&self) -> Attitude {
        let d = self.derived();
        Attitude { heading: heading(&d.c_o_n), pitch: d.pitch, roll: d.roll }
    }

    /// Mean compensated gyro rate over the last step, IMU axes \[rad/s\] (zero before
    /// the first step).
    #[must_use]
    pub fn w_ib_b(&self) -> Vector3<f64> {
        self.w_ib_b
    }

    /// Mean compensated specific force over the last step, IMU axes \[m/s²\] (zero
    /// before the first step).
    #[must_use]
    pub fn f_b(&self) -> Vector3<f64> {
        self.f_b
    }

    /// Mean specific force over the last step in navigation axes \[m/s²\]: the
    /// rotation- and sculling-compensated increment `Δv_sf^n / dt`, i.e.
    /// `C_b^n f_b` averaged over the step (zero before the first step).
    #[must_use]
    pub fn f_n(&self) -> Vector3<f64> {
        self.f_n
    }

    /// Rate of the navigation frame `w_in_n = w_ie_n + w_en_n` at the current state \[rad/s\].
    #[must_use]
    pub fn w_in_n(&self) -> Vector3<f64> {
        let s = &self.sol;
        EarthTerms::at(s.lat, s.h, &s.v_n).w_in_n()
    }

    /// Ship's `[K̇, ψ̇, θ̇]` \[rad/s\] from the last step's gyro rate (method.md eq. 1,
    /// via `conventions::ship_rate_relative_to_nav` and `Attitude::euler_rates`).
    #[must_use]
    pub fn euler_rates(&self) -> [f64; 3] {
        let c_b_o = &self.config.mounting.c_b_o;
        let d = self.derived();
        let w_no_o = ship_rate_relative_to_nav(&self.w_ib_b, c_b_o, &d.c_o_n, &self.w_in_n());
        self.ship_attitude().euler_rates(&w_no_o)
    }

    /// `euler_rates()[0]`, the heading rate K̇ \[rad/s\] (method.md eq. 1), bit for
    /// bit, without the heading, the pitch and roll rates: the one rate every
    /// sample needs (the turn detector's input).
    #[must_use]
    pub fn heading_rate(&self) -> f64 {
        let c_b_o = &self.config.mounting.c_b_o;
        let d = self.derived();
        let w_no_o = ship_rate_relative_to_nav(&self.w_ib_b, c_b_o, &d.c_o_n, &self.w_in_n());
        // The K̇ of `Attitude::euler_rates`, operation for operation.
        let (st, ct) = d.roll.sin_cos();
        let (_, cp) = d.pitch.sin_cos();
        (w_no_o.x * st - w_no_o.z * ct) / cp
    }

    /// Full-state feedback: remove the estimated error (computed − true):
    /// `C_b^n ← R(φ) C_b^n` (exact rotation by the rotation vector φ, ≈ (I + [φ×]) C_b^n),
    /// `v ← v − δv`, `lat ← lat − δlat`, `lon ← lon − δlon`, `h ← h − δh`.
    /// The coning history and the extrapolation rates are kept: they are increments
    /// and rates, which the correction does not change.
    pub fn apply_correction(&mut self, c: &NavCorrection) {
        let s = &mut self.sol;
        s.q_b_n = UnitQuaternion::new_normalize((quat_from_rotation_vector(&c.phi_n) * s.q_b_n).into_inner());
        s.v_n -= c.dv_n;
        s.lat -= c.d_lat;
        s.lon = wrap_pi(s.lon - c.d_lon);
        s.h -= c.d_h;
        self.derived = OnceCell::new();
    }

    /// Gyro drift \[rad/s\] and accelerometer bias \[m/s²\], IMU axes, subtracted from
    /// every later increment (`dθ −= drift·dt`, `dv −= bias·dt`).
    pub fn set_sensor_compensation(&mut self, gyro_drift_b: Vector3<f64>, accel_bias_b: Vector3<f64>) {
        self.gyro_drift_b = gyro_drift_b;
        self.accel_bias_b = accel_bias_b;
    }

    /// The current `(gyro_drift_b, accel_bias_b)` compensation.
    #[must_use]
    pub fn sensor_compensation(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.gyro_drift_b, self.accel_bias_b)
    }

    /// Height reference of the damped vertical channel \[m\]; `None` withdraws it
    /// (the loop holds its acceleration-error estimate and stops correcting). No
    /// effect with [`VerticalChannel::Free`].
    pub fn set_height_reference(&mut self, h_ref: Option<f64>) {
        if let Some(d) = self.vertical.damping.as_mut() {
            match h_ref {
                Some(h) if h.is_finite() => {
                    d.h_ref = h;
                    self.vertical.reference_valid = true;
                    if let VerticalChannel::Damped(c) = &mut self.config.vertical {
                        c.h_ref = h;
                    }
                }
                _ => self.vertical.reference_valid = false,
            }
        }
    }

    /// The vertical loop's estimate of the vertical acceleration error δa \[m/s²\]
    /// (zero with a free channel).
    #[must_use]
    pub fn vertical_accel_error(&self) -> f64 {
        self.vertical.accel_error
    }

    /// Previous samples the coning/sculling compensation would use for a next step
    /// of interval `dt` (0 after a start or an irregular
    /// interval, up to [`CONING_PREVIOUS_SAMPLES`]).
    #[must_use]
    pub fn coning_samples(&self, dt: f64) -> usize {
        self.multi.usable(dt)
    }
}

/// Pitch and roll of `C_o^n`: those of `Attitude::from_c_o_n`, operation for
/// operation (test `heading_pitch_roll_are_those_of_the_attitude`).
fn pitch_roll(c: &Matrix3<f64>) -> (f64, f64) {
    (c[(2, 1)].clamp(-1.0, 1.0).asin(), (-c[(2, 0)]).atan2(c[(2, 2)]))
}

/// Heading of `C_o^n`, as `Attitude::from_c_o_n`.
fn heading(c: &Matrix3<f64>) -> f64 {
    wrap_two_pi(c[(0, 1)].atan2(c[(1, 1)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_pitch_roll_are_those_of_the_attitude() {
        // Expected: shared_types' Attitude::from_c_o_n, bit for bit, over a grid
        // of attitudes including the wrap of the heading and the pitch limits.
        for k in 0..73 {
            for p in -9..=9 {
                for r in -12..=12 {
                    let a = Attitude::from_degrees(
                        f64::from(k) * 5.0 - 0.3,
                        f64::from(p) * 9.99,
                        f64::from(r) * 14.9,
                    );
                    let c = a.c_o_n();
                    let want = Attitude::from_c_o_n(&c);
                    let (pitch, roll) = pitch_roll(&c);
                    assert_eq!(heading(&c).to_bits(), want.heading.to_bits());
                    assert_eq!(pitch.to_bits(), want.pitch.to_bits());
                    assert_eq!(roll.to_bits(), want.roll.to_bits());
                }
            }
        }
    }
}
