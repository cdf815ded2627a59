//! The integrator node: strapdown integration at the IMU rate, the pairing of
//! measurements with IMU samples, the filter-epoch requests and the feedback.
//!
//! Order of work at an IMU sample at time t (the same in `sinsctl run` and in
//! `sinsd-integrator`):
//! 1. [`IntegratorNode::on_imu`]: integrate the increment, accumulate the interval
//!    means of the error model's couplings ([`crate::interval_means`]), return the
//!    [`NavState`] at t (before any correction at t);
//! 2. [`IntegratorNode::next_epoch`], until `None`: the next [`FilterEpoch`] due at
//!    t — the GNSS fix and/or log sample whose time is at or before t (one of each
//!    per epoch), else a gap epoch when no measurement came for
//!    `[filter] max_predict_interval_s`;
//! 3. [`IntegratorNode::apply`] of each epoch's [`Correction`] (full-state feedback,
//!    method.md "Kalman filter"), before the next sample.

use std::collections::VecDeque;

use integrator::{ImuIncrement, Integrator, IntegratorConfig, NavCorrection, StepError, VerticalChannel};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use shared_types::messages::{
    AidingMode, Correction, FilterEpoch, GnssFix, Header, ImuSample, LogSpeed, NavMode, NavState,
};
use shared_types::units::{DEG, seconds_to_ns};

use crate::config::{RunConfig, VerticalMode};
use crate::convert::time_s;
use crate::interval_means::IntervalMeans;

/// Measurements older than the first IMU sample (unusable) and out of order.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PairingCounters {
    /// Measurements with a time before the first IMU sample (skipped).
    pub before_start: u64,
    /// Measurements older than the previous one of the same stream (skipped).
    pub out_of_order: u64,
    /// Epochs requested.
    pub epochs: u64,
}

/// The 1σ and aiding mode the integrator publishes with its state.
#[derive(Debug, Clone, Copy)]
struct Status {
    sigma_heading: f64,
    sigma_level_n: [f64; 2],
    sigma_pos_n: [f64; 3],
    aiding: AidingMode,
}

/// The integrator node.
#[derive(Debug)]
pub struct IntegratorNode {
    integ_cfg: IntegratorConfig,
    cfg: RunConfig,
    filter_on: bool,
    integ: Option<Integrator>,
    means: IntervalMeans,
    t_start: f64,
    last_epoch_t: f64,
    last_dt: f64,
    gnss: VecDeque<GnssFix>,
    log: VecDeque<LogSpeed>,
    last_gnss_ns: Option<i64>,
    last_log_ns: Option<i64>,
    nav_sequence: u64,
    epoch_sequence: u64,
    status: Status,
    counters: PairingCounters,
    /// A persisted state to resume from at the next IMU sample.
    resume: Option<crate::persist::IntegratorState>,
    /// The solution was resumed after a restart and has not been checked since:
    /// published with the validity bits cleared and mode `Aligning`.
    resumed: bool,
    /// Corrections received (applied or refused), for [`FilterEpoch::corrections_applied`].
    corrections: u64,
}

/// A measurement is used at the first IMU sample at or after its time; 1 ns of
/// tolerance covers nothing but representation (times are integer ns).
fn due(t_meas: f64, t_nav: f64) -> bool {
    t_meas <= t_nav + 1e-9
}

impl IntegratorNode {
    /// A node for `cfg`. `filter_on`: the estimator runs (a recording with GNSS or
    /// log and `[filter] enabled`); then the vertical channel is free (the height
    /// measurement bounds it, method.md eq. 4) and epochs are requested.
    /// `initial_sigma`: the filter's initial 1σ (heading, level E/N, position
    /// E/N/U) published until the first correction arrives.
    #[must_use]
    pub fn new(cfg: &RunConfig, filter_on: bool, have_gnss: bool, initial_sigma: Option<[f64; 6]>) -> Self {
        let vertical = if filter_on || cfg.vertical.mode == VerticalMode::Free {
            VerticalChannel::Free
        } else {
            VerticalChannel::Damped(integrator::VerticalDamping {
                h_ref: cfg.vertical.h_ref_m,
                time_constant_s: cfg.vertical.time_constant_s,
            })
        };
        let s = initial_sigma.unwrap_or([f64::NAN; 6]);
        let aiding = match (filter_on, have_gnss) {
            (false, _) => AidingMode::None,
            (true, true) => AidingMode::Observation,
            (true, false) => AidingMode::Autonomous,
        };
        Self {
            integ_cfg: IntegratorConfig { mounting: cfg.imu.mounting(), vertical },
            cfg: cfg.clone(),
            filter_on,
            integ: None,
            means: IntervalMeans::default(),
            t_start: f64::NAN,
            last_epoch_t: f64::NAN,
            last_dt: 0.0,
            gnss: VecDeque::new(),
            log: VecDeque::new(),
            last_gnss_ns: None,
            last_log_ns: None,
            nav_sequence: 0,
            epoch_sequence: 0,
            status: Status {
                sigma_heading: s[0],
                sigma_level_n: [s[1], s[2]],
                sigma_pos_n: [s[3], s[4], s[5]],
                aiding,
            },
            counters: PairingCounters::default(),
            resume: None,
            resumed: false,
            corrections: 0,
        }
    }

    /// Resume from `state` at the next IMU sample (a restarted daemon). The ship
    /// moved while the daemon was down (at 10 m/s, 10 m per second; rolling 6°
    /// with a 6 s period, the level is off by up to the whole amplitude), so the
    /// resumed solution is published with its validity bits cleared and mode
    /// `Aligning` until it is re-aligned (issue 6): a consumer sees the flag, never
    /// a stale attitude presented as valid.
    pub fn resume_from(&mut self, state: crate::persist::IntegratorState) {
        self.resume = Some(state);
    }

    /// The state to persist (`None` before the first sample).
    #[must_use]
    pub fn save(&self) -> Option<crate::persist::IntegratorState> {
        let integ = self.integ.as_ref()?;
        let s = integ.solution();
        let (drift, bias) = integ.sensor_compensation();
        let q = s.q_b_n;
        Some(crate::persist::IntegratorState {
            t_s: s.t,
            lat: s.lat,
            lon: s.lon,
            h: s.h,
            v_n: s.v_n.into(),
            q_b_n: [q.w, q.i, q.j, q.k],
            gyro_drift_b: drift.into(),
            accel_bias_b: bias.into(),
            sigma: [
                self.status.sigma_heading,
                self.status.sigma_level_n[0],
                self.status.sigma_level_n[1],
                self.status.sigma_pos_n[0],
                self.status.sigma_pos_n[1],
                self.status.sigma_pos_n[2],
            ],
        })
    }

    /// The integrator, once the first IMU sample has been seen.
    #[must_use]
    pub fn integrator(&self) -> Option<&Integrator> {
        self.integ.as_ref()
    }

    /// Pairing counters so far.
    #[must_use]
    pub fn counters(&self) -> PairingCounters {
        self.counters
    }

    /// Queue a GNSS fix until the IMU sample at or after its time. A fix older
    /// than the previous one is skipped and counted (`false`).
    pub fn push_gnss(&mut self, fix: GnssFix) -> bool {
        let t = fix.header.sensor_time_ns;
        if self.last_gnss_ns.is_some_and(|p| t < p) {
            self.counters.out_of_order += 1;
            return false;
        }
        self.last_gnss_ns = Some(t);
        self.gnss.push_back(fix);
        true
    }

    /// Queue a log sample (as [`IntegratorNode::push_gnss`]).
    pub fn push_log(&mut self, log: LogSpeed) -> bool {
        let t = log.header.sensor_time_ns;
        if self.last_log_ns.is_some_and(|p| t < p) {
            self.counters.out_of_order += 1;
            return false;
        }
        self.last_log_ns = Some(t);
        self.log.push_back(log);
        true
    }

    /// Time of the last IMU sample.
    #[must_use]
    pub fn time(&self) -> Option<f64> {
        self.integ.as_ref().map(|i| i.solution().t)
    }

    /// Integrate one IMU sample (the first one sets the start state and time) and
    /// return the navigation state at its time.
    pub fn on_imu(&mut self, s: &ImuSample) -> Result<NavState, StepError> {
        let t = time_s(&s.header);
        match self.integ.as_mut() {
            None => self.start(t),
            Some(integ) => {
                let imu = ImuIncrement {
                    t,
                    dtheta_b: Vector3::from(s.delta_angle_b),
                    dv_b: Vector3::from(s.delta_velocity_b),
                };
                let t_prev = integ.solution().t;
                integ.step(&imu)?;
                let dt = t - t_prev;
                self.last_dt = dt;
                if self.filter_on {
                    self.means.add(dt, &integ.c_b_n(), &integ.f_n(), &integ.w_ib_b());
                }
            }
        }
        Ok(self.nav_state())
    }

    fn start(&mut self, t: f64) {
        if let Some(r) = self.resume.take() {
            let [w, x, y, z] = r.q_b_n;
            let sol = integrator::NavSolution {
                t,
                lat: r.lat,
                lon: r.lon,
                h: r.h,
                v_n: Vector3::from(r.v_n),
                q_b_n: UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z)),
            };
            let mut integ = Integrator::new(self.integ_cfg, sol);
            integ.set_sensor_compensation(Vector3::from(r.gyro_drift_b), Vector3::from(r.accel_bias_b));
            if let Some(max_dt) = self.cfg.imu.max_dt_s {
                integ.set_max_dt(max_dt);
            }
            self.status.sigma_heading = r.sigma[0];
            self.status.sigma_level_n = [r.sigma[1], r.sigma[2]];
            self.status.sigma_pos_n = [r.sigma[3], r.sigma[4], r.sigma[5]];
            self.integ = Some(integ);
            self.t_start = t;
            self.last_epoch_t = t;
            self.resumed = true;
            return;
        }
        let i = self.cfg.initial;
        let mut integ = Integrator::from_ship_attitude(
            self.integ_cfg,
            t,
            i.lat_deg * DEG,
            i.lon_deg * DEG,
            i.h_m,
            Vector3::new(i.ve_mps, i.vn_mps, i.vu_mps),
            &i.attitude(),
        );
        if let Some(max_dt) = self.cfg.imu.max_dt_s {
            integ.set_max_dt(max_dt);
        }
        self.integ = Some(integ);
        self.t_start = t;
        self.last_epoch_t = t;
    }

    fn nav_state(&mut self) -> NavState {
        let Some(integ) = self.integ.as_ref() else { return NavState::default() };
        let s = integ.solution();
        let a = integ.ship_attitude();
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(integ.c_b_n()));
        let mut n = NavState {
            header: Header {
                sensor_time_ns: seconds_to_ns(s.t),
                sequence: self.nav_sequence,
                flags: NavState::ATTITUDE_VALID
                    | NavState::HEADING_VALID
                    | NavState::VELOCITY_VALID
                    | NavState::POSITION_VALID,
                ..Header::default()
            },
            lat: s.lat,
            lon: s.lon,
            h: s.h,
            v_n: [s.v_n.x, s.v_n.y, s.v_n.z],
            heading: a.heading,
            pitch: a.pitch,
            roll: a.roll,
            w_ib_b: integ.w_ib_b().into(),
            f_b: integ.f_b().into(),
            attitude_rates: integ.euler_rates(),
            sigma_heading: self.status.sigma_heading,
            sigma_level_n: self.status.sigma_level_n,
            sigma_pos_n: self.status.sigma_pos_n,
            ..NavState::default()
        };
        n.set_attitude_b_n(&q);
        n.set_mode(NavMode::Navigating);
        if self.resumed {
            n.header.flags = 0;
            n.set_mode(NavMode::Aligning);
        }
        n.set_aiding(self.status.aiding);
        self.nav_sequence += 1;
        n
    }

    /// The next filter epoch due at the current sample, if any (call until `None`).
    pub fn next_epoch(&mut self) -> Option<FilterEpoch> {
        if !self.filter_on {
            return None;
        }
        let t = self.integ.as_ref()?.solution().t;
        let gnss = Self::pop_due(&mut self.gnss, t, self.t_start, &mut self.counters);
        let log = Self::pop_due(&mut self.log, t, self.t_start, &mut self.counters);
        // Keep the covariance propagating through gaps in the measurements. The
        // margin of half a step keeps this from firing at a sample where a
        // measurement on the regular grid is about to be handed over (1 Hz
        // measurements with the default 1 s interval): that epoch predicts anyway.
        let gap = t - self.last_epoch_t > self.cfg.filter.max_predict_interval_s + 0.5 * self.last_dt;
        if gnss.is_none() && log.is_none() && !gap {
            return None;
        }
        Some(self.epoch(t, gnss, log))
    }

    fn pop_due<M: Copy + HasHeader>(
        queue: &mut VecDeque<M>,
        t: f64,
        t_start: f64,
        counters: &mut PairingCounters,
    ) -> Option<M> {
        while let Some(m) = queue.front().copied() {
            let tm = time_s(m.header());
            if !due(tm, t) {
                return None;
            }
            queue.pop_front();
            // Measurements older than the first IMU sample cannot be used.
            if tm < t_start - 1e-9 {
                counters.before_start += 1;
                continue;
            }
            return Some(m);
        }
        None
    }

    /// Whether a measurement is waiting for a later IMU sample.
    #[must_use]
    pub fn pending(&self) -> (usize, usize) {
        (self.gnss.len(), self.log.len())
    }

    fn epoch(&mut self, t: f64, gnss: Option<GnssFix>, log: Option<LogSpeed>) -> FilterEpoch {
        let Some(integ) = self.integ.as_ref() else { return FilterEpoch::default() };
        let s = integ.solution();
        let m = self.means.take(&integ.c_b_n(), &integ.f_n());
        let (drift, bias) = integ.sensor_compensation();
        let mut e = FilterEpoch {
            header: Header {
                sensor_time_ns: seconds_to_ns(t),
                sequence: self.epoch_sequence,
                ..Header::default()
            },
            nav_sequence: self.nav_sequence.wrapping_sub(1),
            corrections_applied: self.corrections,
            t_s: t,
            dt_s: t - self.last_epoch_t,
            lat: s.lat,
            lon: s.lon,
            h: s.h,
            v_n: s.v_n.into(),
            c_b_n_mean: row_major(&m.c_b_n),
            f_n_mean: m.f_n.into(),
            w_ib_b_mean: if m.duration > 0.0 { m.w_ib_b.into() } else { integ.w_ib_b().into() },
            c_b_n: row_major(&integ.c_b_n()),
            f_n: integ.f_n().into(),
            gyro_drift_b: drift.into(),
            accel_bias_b: bias.into(),
            ..FilterEpoch::default()
        };
        if let Some(g) = gnss {
            e.gnss = g;
            e.header.set(FilterEpoch::HAS_GNSS, true);
        }
        if let Some(l) = log {
            e.log = l;
            e.header.set(FilterEpoch::HAS_LOG, true);
        }
        self.last_epoch_t = t;
        self.epoch_sequence += 1;
        self.counters.epochs += 1;
        e
    }

    /// Apply an epoch's correction: remove the navigation errors, replace the
    /// sensor compensation by the totals, take over the 1σ and the aiding mode.
    /// A correction with a non-finite field is refused whole (`false`).
    pub fn apply(&mut self, c: &Correction) -> bool {
        let Some(integ) = self.integ.as_mut() else { return false };
        self.corrections += 1;
        if !c.is_finite() {
            return false;
        }
        integ.apply_correction(&NavCorrection {
            phi_n: Vector3::from(c.phi_n),
            dv_n: Vector3::from(c.dv_n),
            d_lat: c.d_lat,
            d_lon: c.d_lon,
            d_h: c.d_h,
        });
        integ.set_sensor_compensation(Vector3::from(c.gyro_drift_b), Vector3::from(c.accel_bias_b));
        self.status = Status {
            sigma_heading: c.sigma_heading,
            sigma_level_n: c.sigma_level_n,
            sigma_pos_n: c.sigma_pos_n,
            aiding: c.aiding().unwrap_or(AidingMode::None),
        };
        true
    }
}

/// A matrix as 9 numbers, row by row.
#[must_use]
pub fn row_major(m: &Matrix3<f64>) -> [f64; 9] {
    [m[(0, 0)], m[(0, 1)], m[(0, 2)], m[(1, 0)], m[(1, 1)], m[(1, 2)], m[(2, 0)], m[(2, 1)], m[(2, 2)]]
}

/// 9 numbers, row by row, as a matrix.
#[must_use]
pub fn from_row_major(a: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::from_row_slice(a)
}

trait HasHeader {
    fn header(&self) -> &Header;
}
impl HasHeader for GnssFix {
    fn header(&self) -> &Header {
        &self.header
    }
}
impl HasHeader for LogSpeed {
    fn header(&self) -> &Header {
        &self.header
    }
}
