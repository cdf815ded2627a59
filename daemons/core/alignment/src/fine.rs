//! Fine alignment at the quay (gyrocompassing) with the project's 17-state filter.
//!
//! The strapdown integrator (daemons/core/integrator) propagates the attitude from the
//! coarse result; the filter (daemons/core/estimator, error model docs/error-model.md)
//! is updated every `update_interval_s` with two measurements that a moored ship
//! has without any sensor but the IMU:
//!
//! * **zero velocity**: the ground velocity of a moored ship is zero up to the sway
//!   and heave — the filter's GNSS-velocity measurement with `v = 0` and the sway
//!   as its noise;
//! * **known position**: the quay's surveyed position — the GNSS-position
//!   measurement with the survey's σ.
//!
//! Full-state feedback after every update, as in navigation: the attitude and
//! velocity errors are removed from the integrator and the drift/bias estimates
//! added to its sensor compensation. The heading becomes observable through the
//! `Ω cosφ φ_U` coupling into the east tilt rate (method.md "Key error equations";
//! the limit is in [`crate::accuracy`]).

use crate::error::AlignError;
use crate::status::{AlignCriteria, AlignPhase, AlignStatus};
use estimator::state::{ATT, StateMatrix};
use estimator::{EstimationMask, Estimator, EstimatorConfig, Measurement, NavSnapshot, UpdateOutcome};
use integrator::{
    ImuIncrement, Integrator, IntegratorConfig, NavCorrection, NavSolution, VerticalChannel, VerticalDamping,
};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use shared_types::conventions::{Attitude, Mounting};
use shared_types::units::DEG;

/// Configuration of the quay alignment (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuayConfig {
    /// Quay latitude \[rad\].
    pub lat: f64,
    /// Quay longitude \[rad\].
    pub lon: f64,
    /// Quay (IMU) ellipsoidal height \[m\].
    pub h: f64,
    /// IMU mounting `C_b^o`.
    pub mounting: Mounting,
    /// Priors and process noise of the filter. Its initial attitude σ is the
    /// accuracy assumed for the coarse result; its GNSS measurement noise is
    /// replaced by the two σ below.
    pub filter: EstimatorConfig,
    /// Filter update interval \[s\].
    pub update_interval_s: f64,
    /// 1σ of the zero-velocity measurement `[horizontal, vertical]` \[m/s\]: the sway
    /// and heave velocity of the moored ship.
    pub zero_velocity_sigma_mps: [f64; 2],
    /// 1σ of the known position `[horizontal, vertical]` \[m\].
    pub position_sigma_m: [f64; 2],
    /// When the alignment is done.
    pub criteria: AlignCriteria,
    /// Length of the coarse (inertial-frame) phase before the filter starts \[s\].
    pub coarse_duration_s: f64,
}

impl QuayConfig {
    /// The paper's IMU class (method.md "Sensors") through the estimator's own
    /// defaults (drift σ 0.02°/h, bias σ 0.01 m/s², noise 0.02°/h/√Hz and
    /// 3e-4 m/s²/√Hz); coarse result assumed good to 0.1° level and 1° heading;
    /// moored sway 0.02 m/s horizontal, heave 0.1 m/s; position surveyed to 1 m
    /// (0.5 m vertical, heave); 1 s updates; 120 s coarse phase.
    #[must_use]
    pub fn paper_imu(lat: f64, lon: f64, h: f64) -> Self {
        let mut filter = EstimatorConfig::default();
        filter.initial_sigma.attitude_rad = Vector3::new(0.1 * DEG, 0.1 * DEG, 1.0 * DEG);
        filter.initial_sigma.velocity_mps = Vector3::repeat(0.1);
        filter.initial_sigma.position_m = Vector3::repeat(1.0);
        Self {
            lat,
            lon,
            h,
            mounting: Mounting::default(),
            filter,
            update_interval_s: 1.0,
            zero_velocity_sigma_mps: [0.02, 0.1],
            position_sigma_m: [1.0, 0.5],
            criteria: AlignCriteria::default(),
            coarse_duration_s: 120.0,
        }
    }

    /// At sea with GNSS (the sim's receiver: 2 m / 3 m position, 0.05 m/s velocity
    /// noise; heave 0.5 m): the paper's IMU priors, a 300 s velocity-aided coarse
    /// phase (its heading is GNSS-velocity-noise limited: ≈8° after 120 s, ≈1.3°
    /// after 300 s, measured — docs/alignment.md) assumed good to 3°; `h` is the
    /// vertical-channel reference (0 at sea); `lat`, `lon` are unused (the fixes
    /// carry the position).
    #[must_use]
    pub fn sea_gnss(lat: f64, lon: f64) -> Self {
        let mut c = Self::paper_imu(lat, lon, 0.0);
        c.filter.initial_sigma.attitude_rad.z = 3.0 * DEG;
        c.zero_velocity_sigma_mps = [0.05, 0.05];
        c.position_sigma_m = [2.0, 3.0];
        c.coarse_duration_s = 300.0;
        c
    }

    fn validate(&self) -> Result<(), AlignError> {
        let bad = |key: &'static str, v: f64| AlignError::BadConfig {
            key,
            detail: format!("must be a finite number > 0, got {v}"),
        };
        for (key, v) in [
            ("update_interval_s", self.update_interval_s),
            ("zero_velocity_sigma_mps[0]", self.zero_velocity_sigma_mps[0]),
            ("zero_velocity_sigma_mps[1]", self.zero_velocity_sigma_mps[1]),
            ("position_sigma_m[0]", self.position_sigma_m[0]),
            ("position_sigma_m[1]", self.position_sigma_m[1]),
            ("coarse_duration_s", self.coarse_duration_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(key, v));
            }
        }
        if !(self.lat.is_finite()
            && self.lat.abs() < 85.0 * DEG
            && self.lon.is_finite()
            && self.h.is_finite())
        {
            return Err(AlignError::BadConfig {
                key: "position",
                detail: format!(
                    "lat {} rad (|lat| < 85°), lon {}, h {} must be finite",
                    self.lat, self.lon, self.h
                ),
            });
        }
        Ok(())
    }
}

/// Time-weighted means of `C_b^n`, `f_n`, `w_ib_b` between filter epochs (the
/// error model needs interval means on a swaying base: docs/error-model.md, and
/// daemons/core/pipeline/src/interval_means.rs for the same reason in navigation).
#[derive(Debug, Clone, Copy, Default)]
struct Means {
    c_b_n: Matrix3<f64>,
    f_n: Vector3<f64>,
    w_ib_b: Vector3<f64>,
    duration: f64,
}

/// A position/velocity reference at one epoch: the quay's survey and zero velocity,
/// or a GNSS fix at sea.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fix {
    /// Latitude \[rad\].
    pub lat: f64,
    /// Longitude \[rad\].
    pub lon: f64,
    /// Ellipsoidal height \[m\].
    pub h: f64,
    /// Velocity over ground, ENU \[m/s\].
    pub v_n: Vector3<f64>,
}

/// What the navigation takes over when the alignment is done.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Handover {
    /// The aligned navigation solution.
    pub solution: NavSolution,
    /// Total gyro-drift compensation, IMU axes \[rad/s\].
    pub gyro_drift_b: Vector3<f64>,
    /// Total accelerometer-bias compensation, IMU axes \[m/s²\].
    pub accel_bias_b: Vector3<f64>,
    /// The filter's covariance (17 states, estimator::state order).
    pub covariance: StateMatrix,
}

/// The fine alignment, fed one IMU increment at a time after the coarse attitude.
#[derive(Debug, Clone)]
pub struct FineAlignment {
    config: QuayConfig,
    integ: Integrator,
    est: Estimator,
    means: Means,
    t_start: f64,
    next_update: f64,
    drift_b: Vector3<f64>,
    bias_b: Vector3<f64>,
    status: AlignStatus,
    rejected: u64,
}

impl FineAlignment {
    /// Start at time `t0` from the coarse attitude `c_b_n` (IMU to ENU), at rest at the
    /// configured position.
    pub fn new(config: QuayConfig, t0: f64, c_b_n: &Matrix3<f64>) -> Result<Self, AlignError> {
        let fix = Fix { lat: config.lat, lon: config.lon, h: config.h, v_n: Vector3::zeros() };
        Self::new_at(config, t0, c_b_n, &fix)
    }

    /// Start at time `t0` from the attitude `c_b_n` at the position and velocity of
    /// `start` (at sea: the GNSS fix at t0).
    pub fn new_at(
        config: QuayConfig,
        t0: f64,
        c_b_n: &Matrix3<f64>,
        start: &Fix,
    ) -> Result<Self, AlignError> {
        config.validate()?;
        let mut filter = config.filter;
        let [vh, vv] = config.zero_velocity_sigma_mps;
        let [ph, pv] = config.position_sigma_m;
        let r = &mut filter.measurement_noise;
        r.gnss_velocity_horizontal_mps = vh;
        r.gnss_velocity_vertical_mps = vv;
        r.gnss_position_horizontal_m = ph;
        r.gnss_position_vertical_m = pv;
        filter.c_b_o = config.mounting.c_b_o;
        let est = Estimator::new(filter)?;
        let icfg = IntegratorConfig {
            mounting: config.mounting,
            vertical: VerticalChannel::Damped(VerticalDamping {
                h_ref: config.h,
                ..VerticalDamping::default()
            }),
        };
        let q_b_n = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(c_b_n));
        let sol = NavSolution { t: t0, lat: start.lat, lon: start.lon, h: start.h, v_n: start.v_n, q_b_n };
        let s = est.sigma();
        Ok(Self {
            config,
            integ: Integrator::new(icfg, sol),
            est,
            means: Means::default(),
            t_start: t0,
            next_update: t0 + config.update_interval_s,
            drift_b: Vector3::zeros(),
            bias_b: Vector3::zeros(),
            status: AlignStatus {
                phase: AlignPhase::Aligning,
                t: t0,
                sigma_heading: s[ATT.at(2)],
                sigma_level: [s[ATT.at(0)], s[ATT.at(1)]],
            },
            rejected: 0,
        })
    }

    /// Add one increment; returns the new status at each filter epoch.
    pub fn push(&mut self, imu: &ImuIncrement) -> Result<Option<AlignStatus>, AlignError> {
        self.push_imu_only(imu)?;
        if imu.t + 1e-9 < self.next_update {
            return Ok(None);
        }
        self.next_update += self.config.update_interval_s;
        let c = &self.config;
        let fix = Fix { lat: c.lat, lon: c.lon, h: c.h, v_n: Vector3::zeros() };
        self.epoch(imu.t, &fix)?;
        Ok(Some(self.status))
    }

    /// Add one increment without running a filter epoch (the epochs come from
    /// [`FineAlignment::gnss`]: alignment at sea).
    pub fn push_imu_only(&mut self, imu: &ImuIncrement) -> Result<(), AlignError> {
        let t_prev = self.integ.solution().t;
        self.integ.step(imu)?;
        let dt = imu.t - t_prev;
        self.means.c_b_n += self.integ.c_b_n() * dt;
        self.means.f_n += self.integ.f_n() * dt;
        self.means.w_ib_b += self.integ.w_ib_b() * dt;
        self.means.duration += dt;
        Ok(())
    }

    /// A filter epoch with a GNSS fix valid at the time of the last increment (its
    /// σ are the configured `zero_velocity_sigma_mps` / `position_sigma_m`, which at
    /// sea are the receiver's). Error if the fix is not at that time.
    pub fn gnss(&mut self, fix: &Fix) -> Result<AlignStatus, AlignError> {
        let t = self.integ.solution().t;
        if !(fix.lat.is_finite()
            && fix.lon.is_finite()
            && fix.h.is_finite()
            && fix.v_n.x.is_finite()
            && fix.v_n.y.is_finite()
            && !fix.v_n.z.is_infinite())
        {
            // A NaN v_U is "not given" (NMEA): the velocity update is then horizontal.
            return Err(AlignError::NonFinite { field: "GNSS fix", t });
        }
        self.epoch(t, fix)?;
        Ok(self.status)
    }

    fn epoch(&mut self, t: f64, fix: &Fix) -> Result<(), AlignError> {
        let m = std::mem::take(&mut self.means);
        let s = *self.integ.solution();
        let d = m.duration;
        let mean_snap = NavSnapshot {
            t,
            lat: s.lat,
            lon: s.lon,
            h: s.h,
            v_n: s.v_n,
            c_b_n: m.c_b_n / d,
            f_n: m.f_n / d,
            w_ib_b: m.w_ib_b / d,
        };
        self.est.predict(d, &mean_snap).map_err(|e| AlignError::Filter { t, detail: e.to_string() })?;
        // Measurements refer to the state at t (estimator_node.rs does the same).
        let snap = NavSnapshot { c_b_n: self.integ.c_b_n(), f_n: self.integ.f_n(), ..mean_snap };
        let c = &self.config;
        for meas in [
            Measurement::GnssVelocity { v_n: fix.v_n, sigma_mps: None },
            Measurement::GnssPosition { lat: fix.lat, lon: fix.lon, h: fix.h, sigma_m: None },
        ] {
            match self.est.update(&meas, &snap, &EstimationMask::ALL) {
                UpdateOutcome::Accepted { .. } | UpdateOutcome::Skipped(_) => {}
                UpdateOutcome::Rejected { .. } => self.rejected += 1,
                UpdateOutcome::Failed(e) => return Err(AlignError::Filter { t, detail: e.to_string() }),
            }
        }
        let k = self.est.take_correction();
        self.integ.apply_correction(&NavCorrection {
            phi_n: k.phi_n,
            dv_n: k.dv_n,
            d_lat: k.d_lat,
            d_lon: k.d_lon,
            d_h: k.d_h,
        });
        self.drift_b += k.gyro_drift_b;
        self.bias_b += k.accel_bias_b;
        self.integ.set_sensor_compensation(self.drift_b, self.bias_b);
        let sig = self.est.sigma();
        let sigma_heading = sig[ATT.at(2)];
        let sigma_level = [sig[ATT.at(0)], sig[ATT.at(1)]];
        let phase = if self.status.phase == AlignPhase::Aligned
            || c.criteria.met(sigma_heading, sigma_level, t - self.t_start)
        {
            AlignPhase::Aligned
        } else {
            AlignPhase::Aligning
        };
        self.status = AlignStatus { phase, t, sigma_heading, sigma_level };
        Ok(())
    }

    /// The latest status.
    #[must_use]
    pub fn status(&self) -> AlignStatus {
        self.status
    }

    /// The current navigation solution (attitude `q_b_n`).
    #[must_use]
    pub fn solution(&self) -> &NavSolution {
        self.integ.solution()
    }

    /// The ship's heading, pitch and roll through the mounting.
    #[must_use]
    pub fn ship_attitude(&self) -> Attitude {
        self.integ.ship_attitude()
    }

    /// The estimated gyro drift and accelerometer bias (IMU axes, SI).
    #[must_use]
    pub fn sensor_errors(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.drift_b, self.bias_b)
    }

    /// The filter (σ of every state, counters).
    #[must_use]
    pub fn filter(&self) -> &Estimator {
        &self.est
    }

    /// Measurements the χ² gate refused so far.
    #[must_use]
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// What the navigation takes over.
    #[must_use]
    pub fn handover(&self) -> Handover {
        Handover {
            solution: *self.integ.solution(),
            gyro_drift_b: self.drift_b,
            accel_bias_b: self.bias_b,
            covariance: *self.est.covariance(),
        }
    }
}
