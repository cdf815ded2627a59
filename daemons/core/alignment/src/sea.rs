//! Alignment at sea with GNSS, from any initial heading: the inertial-frame coarse
//! alignment on a moving base (velocity-aided), then the fine alignment with GNSS
//! velocity and position in the 17-state filter.
//!
//! # Coarse: velocity-aided inertial frame
//!
//! The navigation equation `v̇ = f_n − (2 w_ie + w_en)×v + g` multiplied by
//! `C_n^n0` (with `Ċ_n^n0 = C_n^n0 [w_in ×]`, `w_in = w_ie + w_en`) gives
//! `d(C_n^n0 v)/dt = C_n^n0 (f_n − w_ie×v + g)`, hence
//!
//! ```text
//! V_n0(t) = ∫ C_n^n0 f_n dτ = C_n^n0(t) v(t) − v(0) + ∫ C_n^n0 (w_ie×v − g) dτ
//! ```
//!
//! (Silson, IEEE TIM 60(6) 2011; Wu & Pan, "Velocity/position integration formula
//! part I", IEEE TAES 49(2) 2013, eq. 10–13 in the velocity form). The right-hand
//! side needs only the GNSS velocity and position; the left is matched, as at the
//! quay, by `V_b0 = ∫ C_b^b0 f_b dτ` from the IMU ([`crate::InertialFrameCoarse`]).
//! No initial heading enters: the result is the same whether the heading given in
//! `nav.toml` is 6° or 180° off. The ship's own velocity changes (yaw sway, turns)
//! add direction information to the Earth rate's.
//!
//! The integral is evaluated at the GNSS epochs (trapezoid over 1 s: the integrand
//! changes by `w_ie×Δv`, < 1e-4 m/s² per second of sway), `C_n^n0` by the rotation
//! vector of `w_in` at the mid-interval fix.

use crate::body_integral::BodyIntegral;
use crate::error::AlignError;
use crate::fine::{FineAlignment, Fix, QuayConfig};
use crate::inertial::solve_pairs;
use crate::status::{AlignPhase, AlignStatus};
use integrator::ImuIncrement;
use integrator::rotation::quat_from_rotation_vector;
use nalgebra::{Matrix3, Vector3};
use shared_types::earth;

/// The velocity-aided inertial-frame coarse alignment.
#[derive(Debug, Clone)]
pub struct MovingBaseCoarse {
    body: BodyIntegral,
    t0: f64,
    v0: Option<Vector3<f64>>,
    last: Option<(f64, Fix)>,
    c_n_n0: Matrix3<f64>,
    integral: Vector3<f64>,
    integrand_last: Vector3<f64>,
    pairs: Vec<(f64, Vector3<f64>, Vector3<f64>)>,
    /// `C_b^b0` at the last fix (the result refers to that time).
    q_at_fix: nalgebra::UnitQuaternion<f64>,
}

impl MovingBaseCoarse {
    /// Start at `t0`. The alignment starts at the first GNSS fix (increments
    /// before it are dropped).
    #[must_use]
    pub fn new(t0: f64) -> Self {
        Self {
            body: BodyIntegral::new(t0),
            t0,
            v0: None,
            last: None,
            c_n_n0: Matrix3::identity(),
            integral: Vector3::zeros(),
            integrand_last: Vector3::zeros(),
            pairs: Vec::new(),
            q_at_fix: nalgebra::UnitQuaternion::identity(),
        }
    }

    fn integrand(fix: &Fix) -> Vector3<f64> {
        earth::earth_rate_n(fix.lat).cross(&fix.v_n) - earth::gravity_n(fix.lat, fix.h)
    }

    /// Add one IMU increment.
    pub fn push(&mut self, imu: &ImuIncrement) -> Result<(), AlignError> {
        self.body.push(imu).map(|_| ())
    }

    /// A GNSS fix valid at the time of the last increment (or at `t0` first).
    ///
    /// A NaN vertical velocity (not given: NMEA has none) is taken as 0. The
    /// vertical of `V_n0` is dominated by the gravity integral (g·t ≈ 3000 m/s
    /// after 300 s), against which a ship's heave velocity (±0.4 m/s for 0.5 m
    /// at 8 s) is a 1e-4 error, and it averages out over the fit.
    pub fn gnss(&mut self, fix: &Fix) -> Result<(), AlignError> {
        let t = self.body.t;
        if !(fix.lat.is_finite()
            && fix.lon.is_finite()
            && fix.h.is_finite()
            && fix.v_n.x.is_finite()
            && fix.v_n.y.is_finite()
            && !fix.v_n.z.is_infinite())
        {
            return Err(AlignError::NonFinite { field: "GNSS fix", t });
        }
        let mut fix = *fix;
        if fix.v_n.z.is_nan() {
            fix.v_n.z = 0.0;
        }
        let fix = &fix;
        let Some((t_prev, prev)) = self.last else {
            // The frames b0, n0 are fixed at the first fix: increments before it are
            // dropped (V_b0 and V_n0 must start at the same instant, or one second of
            // a 6° roll puts ~1 m/s of horizontal velocity into V_b0 alone).
            self.body = BodyIntegral::new(t);
            self.t0 = t;
            self.v0 = Some(fix.v_n);
            self.integrand_last = Self::integrand(fix);
            self.last = Some((t, *fix));
            return Ok(());
        };
        let dt = t - t_prev;
        if dt <= 0.0 {
            return Ok(());
        }
        // C_n^n0 over the interval: rotation by w_in at the mid-interval state.
        let mid = Fix {
            lat: 0.5 * (prev.lat + fix.lat),
            lon: fix.lon,
            h: 0.5 * (prev.h + fix.h),
            v_n: 0.5 * (prev.v_n + fix.v_n),
        };
        let w_in = earth::earth_rate_n(mid.lat) + earth::transport_rate_n(mid.lat, mid.h, &mid.v_n);
        let c_new = self.c_n_n0 * quat_from_rotation_vector(&(w_in * dt)).to_rotation_matrix().into_inner();
        let g_new = Self::integrand(fix);
        self.integral += 0.5 * dt * (self.c_n_n0 * self.integrand_last + c_new * g_new);
        self.c_n_n0 = c_new;
        self.integrand_last = g_new;
        let v0 = self.v0.unwrap_or_default();
        let v_n0 = self.c_n_n0 * fix.v_n - v0 + self.integral;
        self.pairs.push((t, self.body.v_b0, v_n0));
        self.q_at_fix = self.body.q_b_b0;
        self.last = Some((t, *fix));
        Ok(())
    }

    /// Seconds between the first and the last fix.
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.last.map_or(0.0, |(t, _)| t - self.t0)
    }

    /// `(t, C_b^n, fix)` at the last fix.
    pub fn result(&self, min_duration_s: f64) -> Result<(f64, Matrix3<f64>, Fix), AlignError> {
        let have = self.duration();
        let Some((t, fix)) = self.last else {
            return Err(AlignError::NotEnoughData {
                what: "moving-base coarse alignment",
                have,
                need: min_duration_s,
            });
        };
        if have < min_duration_s || self.pairs.len() < 2 {
            return Err(AlignError::NotEnoughData {
                what: "moving-base coarse alignment",
                have,
                need: min_duration_s,
            });
        }
        let c_b0_n0 = solve_pairs(&self.pairs)?;
        Ok((t, self.c_n_n0.transpose() * c_b0_n0 * self.q_at_fix.to_rotation_matrix().into_inner(), fix))
    }
}

#[derive(Debug, Clone)]
enum Stage {
    Coarse(MovingBaseCoarse),
    Fine(Box<FineAlignment>),
}

/// Alignment at sea: coarse (velocity-aided inertial frame) for
/// `config.coarse_duration_s`, then fine with GNSS. In the config, `lat`, `lon`, `h`
/// are only the vertical-channel reference height `h` (0 at sea);
/// `zero_velocity_sigma_mps` and `position_sigma_m` are the GNSS receiver's σ.
#[derive(Debug, Clone)]
pub struct SeaAlignment {
    config: QuayConfig,
    stage: Stage,
}

impl SeaAlignment {
    /// Start at `t0`; feed the first GNSS fix (at `t0`) before the first increment.
    #[must_use]
    pub fn new(config: QuayConfig, t0: f64) -> Self {
        Self { config, stage: Stage::Coarse(MovingBaseCoarse::new(t0)) }
    }

    /// Add one IMU increment.
    pub fn push(&mut self, imu: &ImuIncrement) -> Result<(), AlignError> {
        match &mut self.stage {
            Stage::Coarse(c) => c.push(imu),
            Stage::Fine(f) => f.push_imu_only(imu),
        }
    }

    /// A GNSS fix at the time of the last increment: a coarse step, the switch to
    /// fine, or a filter epoch. Returns the status.
    pub fn gnss(&mut self, fix: &Fix) -> Result<AlignStatus, AlignError> {
        match &mut self.stage {
            Stage::Coarse(c) => {
                c.gnss(fix)?;
                if c.duration() + 1e-9 >= self.config.coarse_duration_s {
                    let (t, c_b_n, at) = c.result(self.config.coarse_duration_s)?;
                    let fine = FineAlignment::new_at(self.config, t, &c_b_n, &at)?;
                    let st = fine.status();
                    self.stage = Stage::Fine(Box::new(fine));
                    return Ok(st);
                }
                Ok(AlignStatus {
                    phase: AlignPhase::Coarse,
                    t: fix_time(c),
                    sigma_heading: f64::INFINITY,
                    sigma_level: [f64::INFINITY; 2],
                })
            }
            Stage::Fine(f) => f.gnss(fix),
        }
    }

    /// The fine alignment, once started.
    #[must_use]
    pub fn fine(&self) -> Option<&FineAlignment> {
        match &self.stage {
            Stage::Fine(f) => Some(f),
            Stage::Coarse(_) => None,
        }
    }
}

fn fix_time(c: &MovingBaseCoarse) -> f64 {
    c.t0 + c.duration()
}
