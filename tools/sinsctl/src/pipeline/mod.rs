//! The in-process navigator: the integrator at the IMU rate, the turn detector on
//! its heading rate, and — when GNSS or log data are present — the schedule and
//! the 17-state filter at the measurement epochs, with full-state feedback.
//!
//! The same [`Navigator`] is what the daemons run behind iceoryx2 (one call per
//! received message), so batch replay and the live system compute the same
//! numbers in the same order.
//!
//! Order of work at an IMU sample at time t:
//! 1. integrate the increment (integrator),
//! 2. accumulate the interval means for the filter ([`interval_means`]),
//! 3. feed the heading rate to the turn detector (method.md eq. 1, 2),
//! 4. for every measurement with time ≤ t: one filter epoch — predict to t, ask
//!    the schedule for the mode and the mask, apply the updates of that mode,
//!    feed the whole estimate back to the integrator (method.md "Kalman filter").

pub mod interval_means;
pub mod memory_sink;
pub mod output_clock;

pub use memory_sink::MemorySink;

use estimator::measurement::MeasurementKind;
use estimator::nav::NavSnapshot;
use estimator::state::{ATT, BIAS, CUR, DRIFT, POS};
use estimator::{EstimationMask, Estimator, Measurement, UpdateOutcome};
use integrator::{ImuIncrement, Integrator, IntegratorConfig, NavCorrection, StepError, VerticalChannel};
use nalgebra::Vector3;
use recording::{GnssRow, ImuRow, LogRow, NavRow};
use shared_types::units::{DEG, DEG_PER_HOUR};
use supervisor::{Mode as PlanMode, Plan, Schedule, ScheduleEvent, TurnDetector, TurnEvent};

use crate::config::{OneComponentLog, RunConfig, VerticalMode};
use interval_means::IntervalMeans;

/// The navigation mode written in `nav.csv` column `mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NavMode {
    /// No reference at all: free inertial (vertical damped to the height reference).
    FreeInertial = 0,
    /// GNSS used (observation mode).
    Observation = 1,
    /// Log used (autonomous mode).
    Autonomous = 2,
}

/// One row of `nav.csv`: the ten contract columns plus status.
#[derive(Debug, Clone, Copy)]
pub struct NavOutput {
    /// The contract columns.
    pub row: NavRow,
    /// Current mode.
    pub mode: NavMode,
    /// Turn flag of the detector.
    pub turn: bool,
    /// Smoothed heading rate [deg/s].
    pub smoothed_heading_rate_dps: f64,
    /// 1σ of the heading error [deg] (NaN in a free-inertial run).
    pub heading_sigma_deg: f64,
    /// 1σ of the level errors, RMS of east and north tilt [deg] (NaN free inertial).
    pub level_sigma_deg: f64,
    /// 1σ horizontal position, DRMS [m] (NaN free inertial).
    pub position_sigma_m: f64,
    /// Heading, pitch and roll rates of the ship over the last IMU step
    /// [deg/s] (conventions.rs `Attitude::euler_rates`, eq. 1 for the heading).
    pub rates_dps: [f64; 3],
}

/// Extra `nav.csv` column names after the ten contract columns, in order.
pub const NAV_EXTRA_COLUMNS: [&str; 9] = [
    "mode",
    "turn",
    "smoothed_heading_rate_dps",
    "heading_sigma_deg",
    "level_sigma_deg",
    "position_sigma_m",
    "heading_rate_dps",
    "pitch_rate_dps",
    "roll_rate_dps",
];

impl NavOutput {
    /// The extra columns as numbers, in [`NAV_EXTRA_COLUMNS`] order.
    #[must_use]
    pub fn extras(&self) -> [f64; 9] {
        [
            f64::from(self.mode as u8),
            f64::from(u8::from(self.turn)),
            self.smoothed_heading_rate_dps,
            self.heading_sigma_deg,
            self.level_sigma_deg,
            self.position_sigma_m,
            self.rates_dps[0],
            self.rates_dps[1],
            self.rates_dps[2],
        ]
    }
}

/// One row of `estimates.csv` (file units: deg/h, m/s², m/s), estimates then 1σ.
#[derive(Debug, Clone, Copy)]
pub struct EstimatesOutput {
    /// Time [s].
    pub t_s: f64,
    /// The 8 estimates: gyro drift x,y,z [deg/h], accel bias x,y,z [m/s²], current E,N [m/s].
    pub values: [f64; 8],
    /// Their 1σ, same units.
    pub sigmas: [f64; 8],
}

/// Something that happened, for `events.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time [s].
    pub t_s: f64,
    /// Short machine-readable kind (`turn_start`, `mode_changed`, `gate_rejected`, ...).
    pub kind: &'static str,
    /// Human-readable detail (no commas).
    pub detail: String,
}

/// Where the navigator's outputs go.
pub trait NavSink {
    /// A decimated navigation row.
    fn nav(&mut self, out: &NavOutput) -> anyhow::Result<()>;
    /// A decimated estimates row.
    fn estimates(&mut self, out: &EstimatesOutput) -> anyhow::Result<()>;
    /// An event.
    fn event(&mut self, ev: &Event) -> anyhow::Result<()>;
}

/// Errors that stop a run.
#[derive(Debug, thiserror::Error)]
pub enum NavError {
    /// A configuration value the libraries rejected.
    #[error("configuration: {0}")]
    Config(String),
    /// The integrator refused an IMU sample.
    #[error("IMU sample at t = {t_s} s: {source}")]
    Imu {
        /// Time of the sample.
        t_s: f64,
        /// Why.
        source: StepError,
    },
    /// A sink failed to write.
    #[error("writing output: {0:#}")]
    Output(anyhow::Error),
    /// A measurement handed over before the navigation reached its time.
    #[error("{what} at t = {t_s} s is later than the navigation time {nav_t_s} s (handed over too early)")]
    Early {
        /// Which stream.
        what: &'static str,
        /// Its time.
        t_s: f64,
        /// The navigator's time.
        nav_t_s: f64,
    },
}

/// The filter side of the navigator: absent in a free-inertial run.
#[derive(Debug)]
struct FilterChain {
    estimator: Estimator,
    schedule: Schedule,
    plan: Option<Plan>,
    last_epoch_t: f64,
    last_gnss_t: Option<f64>,
    turn_events: Vec<TurnEvent>,
}

/// Sum of the normalized innovations squared (NIS, with the prior covariance) of
/// one measurement kind, accepted and rejected updates alike, for consistency
/// checks: over many updates `sum / count` should be close to `dof`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NisSum {
    /// Σ NIS.
    pub sum: f64,
    /// Number of updates.
    pub count: u64,
    /// Degrees of freedom of one update.
    pub dof: usize,
}

impl NisSum {
    /// Mean NIS, NaN without updates.
    #[must_use]
    pub fn mean(&self) -> f64 {
        if self.count == 0 { f64::NAN } else { self.sum / self.count as f64 }
    }
}

/// Index of a measurement kind in [`RunCounters::nis`].
#[must_use]
pub fn kind_index(k: MeasurementKind) -> usize {
    match k {
        MeasurementKind::GnssPosition => 0,
        MeasurementKind::GnssVelocity => 1,
        MeasurementKind::LogOneComponent => 2,
        MeasurementKind::LogTwoComponent => 3,
        MeasurementKind::Height => 4,
    }
}

/// Counters a run reports at its end.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunCounters {
    /// NIS sums per measurement kind, indexed by [`kind_index`]
    /// (GNSS position, GNSS velocity, log one-component, log two-component, height).
    pub nis: [NisSum; 5],
    /// IMU samples integrated.
    pub imu_samples: u64,
    /// GNSS fixes received.
    pub gnss_fixes: u64,
    /// Log samples received.
    pub log_samples: u64,
    /// Filter epochs (predict + updates + feedback).
    pub filter_epochs: u64,
    /// Measurements rejected by the χ² gate.
    pub gate_rejections: u64,
    /// Turns detected.
    pub turns: u64,
}

/// The in-process navigator.
#[derive(Debug)]
pub struct Navigator {
    cfg: RunConfig,
    integrator: Option<Integrator>,
    detector: TurnDetector,
    /// A fast smoothing of the heading rate for the log's sideslip: the turn flag
    /// rises ~35 s into a 1°/s turn (five 15 s lags), but the ship slips sideways
    /// from the start; de-weighting the log on this faster signal keeps the first
    /// half minute of a turn from being fed to (or gated out of) the filter.
    sideslip_rate: supervisor::LagCascade,
    filter: Option<FilterChain>,
    means: IntervalMeans,
    nav_clock: output_clock::OutputClock,
    est_clock: output_clock::OutputClock,
    counters: RunCounters,
    have_gnss: bool,
    have_log: bool,
    last_t: Option<f64>,
}

impl Navigator {
    /// A navigator for a recording that has (or lacks) GNSS and log data. Without
    /// either — or with `[filter] enabled = false` — the run is free inertial.
    pub fn new(cfg: RunConfig, have_gnss: bool, have_log: bool) -> Result<Self, NavError> {
        let detector = TurnDetector::new(cfg.maneuver).map_err(|e| NavError::Config(e.to_string()))?;
        let filter = if cfg.filter.enabled && (have_gnss || have_log) {
            let est_cfg = cfg.estimator_config().map_err(|e| NavError::Config(format!("[estimator] {e}")))?;
            Some(FilterChain {
                estimator: Estimator::new(est_cfg)
                    .map_err(|e| NavError::Config(format!("[estimator] {e}")))?,
                schedule: Schedule::new(cfg.schedule, cfg.estimation)
                    .map_err(|e| NavError::Config(e.to_string()))?,
                plan: None,
                last_epoch_t: f64::NAN,
                last_gnss_t: None,
                turn_events: Vec::new(),
            })
        } else {
            None
        };
        let sideslip_rate = supervisor::LagCascade::new(2, cfg.filter.sideslip_lag_time_constant_s);
        Ok(Self {
            sideslip_rate,
            nav_clock: output_clock::OutputClock::new(cfg.output.nav_rate_hz, 0.0),
            est_clock: output_clock::OutputClock::new(cfg.output.estimates_rate_hz, 0.0),
            cfg,
            integrator: None,
            detector,
            filter,
            means: IntervalMeans::default(),
            counters: RunCounters::default(),
            have_gnss,
            have_log,
            last_t: None,
        })
    }

    /// Counters so far.
    #[must_use]
    pub fn counters(&self) -> RunCounters {
        self.counters
    }

    /// The integrator, once the first IMU row has been seen.
    #[must_use]
    pub fn integrator(&self) -> Option<&Integrator> {
        self.integrator.as_ref()
    }

    /// Time of the last IMU sample.
    #[must_use]
    pub fn time(&self) -> Option<f64> {
        self.last_t
    }

    fn integrator_config(&self) -> IntegratorConfig {
        // With the filter running, the height measurement (eq. 4) bounds the vertical
        // channel and the filter's error model is that of the free channel; the
        // damping loop is for free-inertial runs only.
        let vertical = if self.filter.is_some() || self.cfg.vertical.mode == VerticalMode::Free {
            VerticalChannel::Free
        } else {
            VerticalChannel::Damped(integrator::VerticalDamping {
                h_ref: self.cfg.vertical.h_ref_m,
                time_constant_s: self.cfg.vertical.time_constant_s,
            })
        };
        IntegratorConfig { mounting: self.cfg.imu.mounting(), vertical }
    }

    /// Process one IMU row (the first one only sets the start state and time).
    pub fn on_imu(&mut self, row: &ImuRow, sink: &mut impl NavSink) -> Result<(), NavError> {
        let Some(integ) = self.integrator.as_mut() else {
            return self.start(row, sink);
        };
        let imu = ImuIncrement {
            t: row.t_s,
            dtheta_b: Vector3::from(row.dtheta_rad),
            dv_b: Vector3::from(row.dv_mps),
        };
        let t_prev = integ.solution().t;
        integ.step(&imu).map_err(|source| NavError::Imu { t_s: row.t_s, source })?;
        let dt = row.t_s - t_prev;
        self.counters.imu_samples += 1;
        self.last_t = Some(row.t_s);
        if self.filter.is_some() {
            self.means.add(dt, &integ.c_b_n(), &integ.f_n(), &integ.w_ib_b());
        }
        let k_dot = integ.euler_rates()[0];
        if self.filter.is_some() {
            self.sideslip_rate.update(row.t_s, k_dot);
        }
        match self.detector.update(row.t_s, k_dot) {
            Ok(Some(ev)) => {
                self.note_turn(&ev, sink)?;
                if let Some(f) = self.filter.as_mut() {
                    f.turn_events.push(ev);
                }
            }
            Ok(None) => {}
            Err(e) => return Err(NavError::Config(format!("turn detector: {e}"))),
        }
        // Keep the covariance propagating through gaps in the measurements. The
        // margin of half a step keeps this from firing at a sample where a
        // measurement on the regular grid is about to be handed over (1 Hz
        // measurements with the default 1 s interval): that epoch predicts anyway.
        if let Some(f) = self.filter.as_ref()
            && row.t_s - f.last_epoch_t > self.cfg.filter.max_predict_interval_s + 0.5 * dt
        {
            self.epoch(row.t_s, None, None, sink)?;
        }
        self.emit(row.t_s, sink)
    }

    fn start(&mut self, row: &ImuRow, sink: &mut impl NavSink) -> Result<(), NavError> {
        let i = self.cfg.initial;
        let mut integ = Integrator::from_ship_attitude(
            self.integrator_config(),
            row.t_s,
            i.lat_deg * DEG,
            i.lon_deg * DEG,
            i.h_m,
            Vector3::new(i.ve_mps, i.vn_mps, i.vu_mps),
            &i.attitude(),
        );
        if let Some(max_dt) = self.cfg.imu.max_dt_s {
            integ.set_max_dt(max_dt);
        }
        self.integrator = Some(integ);
        self.last_t = Some(row.t_s);
        self.nav_clock = output_clock::OutputClock::new(self.cfg.output.nav_rate_hz, row.t_s);
        self.est_clock = output_clock::OutputClock::new(self.cfg.output.estimates_rate_hz, row.t_s);
        if let Some(f) = self.filter.as_mut() {
            f.last_epoch_t = row.t_s;
        }
        sink.event(&Event {
            t_s: row.t_s,
            kind: "start",
            detail: format!(
                "{} gnss={} log={}",
                if self.filter.is_some() { "filter" } else { "free-inertial" },
                self.have_gnss,
                self.have_log
            ),
        })
        .map_err(NavError::Output)?;
        self.emit(row.t_s, sink)
    }

    /// The measurements due at the current IMU sample — at most one GNSS fix and
    /// one log sample, both with times at or before the navigation time (the
    /// first IMU sample at or after their time) — in ONE filter epoch: one
    /// predict, the updates of the current mode, one feedback.
    pub fn on_measurements(
        &mut self,
        gnss: Option<&GnssRow>,
        log: Option<&LogRow>,
        sink: &mut impl NavSink,
    ) -> Result<(), NavError> {
        if let Some(g) = gnss {
            self.counters.gnss_fixes += 1;
            self.check_late("gnss.csv row", g.t_s)?;
            if let Some(f) = self.filter.as_mut() {
                f.last_gnss_t = Some(g.t_s);
            }
        }
        if let Some(l) = log {
            self.counters.log_samples += 1;
            self.check_late("log.csv row", l.t_s)?;
        }
        let Some(t) = self.last_t.or(gnss.map(|g| g.t_s)).or(log.map(|l| l.t_s)) else { return Ok(()) };
        self.epoch(t, gnss, log, sink)
    }

    /// A GNSS fix alone ([`Navigator::on_measurements`]).
    pub fn on_gnss(&mut self, fix: &GnssRow, sink: &mut impl NavSink) -> Result<(), NavError> {
        self.on_measurements(Some(fix), None, sink)
    }

    /// A log sample alone ([`Navigator::on_measurements`]).
    pub fn on_log(&mut self, log: &LogRow, sink: &mut impl NavSink) -> Result<(), NavError> {
        self.on_measurements(None, Some(log), sink)
    }

    fn check_late(&self, what: &'static str, t_s: f64) -> Result<(), NavError> {
        // A measurement is used at the first IMU sample at or after its time, so it
        // must not be later than the navigation time (it would be used early).
        match self.last_t {
            Some(nav_t) if t_s > nav_t + 1e-9 => Err(NavError::Early { what, t_s, nav_t_s: nav_t }),
            _ => Ok(()),
        }
    }

    fn snapshot(integ: &Integrator, means: &mut IntervalMeans) -> NavSnapshot {
        let s = integ.solution();
        let m = means.take(&integ.c_b_n(), &integ.f_n());
        NavSnapshot {
            t: s.t,
            lat: s.lat,
            lon: s.lon,
            h: s.h,
            v_n: s.v_n,
            c_b_n: m.c_b_n,
            f_n: m.f_n,
            w_ib_b: if m.duration > 0.0 { m.w_ib_b } else { integ.w_ib_b() },
        }
    }

    /// One filter epoch at time `t`.
    fn epoch(
        &mut self,
        t: f64,
        gnss: Option<&GnssRow>,
        log: Option<&LogRow>,
        sink: &mut impl NavSink,
    ) -> Result<(), NavError> {
        let (Some(integ), Some(f)) = (self.integrator.as_mut(), self.filter.as_mut()) else {
            return Ok(());
        };
        let fcfg = self.cfg.filter;
        let dt = t - f.last_epoch_t;
        // The error model (F, Q) takes the interval means of C_b^n and f_n; the
        // measurement models refer to the attitude at t (a 1 s mean lags the
        // heading by K̇/2: 0.09 m/s of transverse log speed in a 1°/s turn).
        let mean_snap = Self::snapshot(integ, &mut self.means);
        let snap = NavSnapshot { c_b_n: integ.c_b_n(), f_n: integ.f_n(), ..mean_snap };
        if dt > 0.0 {
            if let Err(e) = f.estimator.predict(dt, &mean_snap) {
                sink.event(&Event { t_s: t, kind: "filter_error", detail: e.to_string() })
                    .map_err(NavError::Output)?;
            }
            f.last_epoch_t = t;
        }
        self.counters.filter_epochs += 1;
        let gnss_available = self.have_gnss && f.last_gnss_t.is_some_and(|tg| t - tg <= fcfg.gnss_timeout_s);
        let plan = f
            .schedule
            .update(t, gnss_available, &f.turn_events)
            .map_err(|e| NavError::Config(format!("schedule: {e}")))?;
        f.turn_events.clear();
        f.plan = Some(plan);
        for ev in f.schedule.drain_events() {
            let (kind, detail) = describe_schedule_event(&ev);
            sink.event(&Event { t_s: t, kind, detail }).map_err(NavError::Output)?;
        }
        let mask = EstimationMask {
            gyro_drift: plan.mask.gyro_drift,
            accel_bias: plan.mask.accel_bias,
            current: plan.mask.current,
        };
        let h_ref = self.cfg.vertical.h_ref_m;
        let turning = self.detector.is_turning()
            || self.sideslip_rate.output().abs() > fcfg.sideslip_rate_threshold_dps.to_radians();
        let log_meas = log.map(|l| log_measurement(l, &fcfg, turning));
        let mut measurements: [Option<(Measurement, f64)>; 4] = [None, None, None, None];
        match plan.mode {
            PlanMode::Observation => {
                if let Some(g) = gnss {
                    // A fix older than the nav time by up to one IMU interval: move it
                    // forward along its own velocity (at 10 m/s, 10 ms is 0.1 m).
                    let lag = t - g.t_s;
                    let (mn, me) = estimator::nav::metres_per_radian(snap.lat, snap.h);
                    let v = Vector3::from(g.v_enu_mps);
                    measurements[0] = Some((
                        Measurement::GnssPosition {
                            lat: g.lat_deg * DEG + v.y * lag / mn,
                            lon: g.lon_deg * DEG + v.x * lag / me,
                            h: g.h_m + v.z * lag,
                            sigma_m: g.sigma_pos_m,
                        },
                        1.0,
                    ));
                    measurements[1] =
                        Some((Measurement::GnssVelocity { v_n: v, sigma_mps: g.sigma_vel_mps }, 1.0));
                }
                // GNSS minus log is the current: learning it now hands the autonomous
                // phase a known current instead of its prior σ.
                if fcfg.log_in_observation {
                    measurements[2] = log_meas;
                }
            }
            PlanMode::Autonomous => {
                measurements[2] = log_meas;
                measurements[3] = Some((Measurement::Height { h_ref }, 1.0));
            }
        }
        if gnss.is_none() && log.is_none() {
            // A periodic epoch in a gap: keep the vertical channel referenced.
            measurements[3] = Some((Measurement::Height { h_ref }, 1.0));
        }
        for (m, scale) in measurements.iter().flatten() {
            let outcome = f.estimator.update_scaled(m, &snap, &mask, *scale);
            if let UpdateOutcome::Accepted { nis, .. } | UpdateOutcome::Rejected { nis, .. } = outcome {
                let n = &mut self.counters.nis[kind_index(m.kind())];
                n.sum += nis;
                n.count += 1;
                n.dof = measurement_dof(m.kind());
            }
            match outcome {
                UpdateOutcome::Accepted { .. } => {}
                UpdateOutcome::Rejected { nis, threshold } => {
                    self.counters.gate_rejections += 1;
                    sink.event(&Event {
                        t_s: t,
                        kind: "gate_rejected",
                        detail: format!("{} nis={nis:.1} threshold={threshold:.1}", kind_name(m.kind())),
                    })
                    .map_err(NavError::Output)?;
                }
                UpdateOutcome::Skipped(r) => {
                    sink.event(&Event {
                        t_s: t,
                        kind: "measurement_skipped",
                        detail: format!("{} {r:?}", kind_name(m.kind())),
                    })
                    .map_err(NavError::Output)?;
                }
                UpdateOutcome::Failed(e) => {
                    sink.event(&Event { t_s: t, kind: "filter_error", detail: e.to_string() })
                        .map_err(NavError::Output)?;
                }
            }
        }
        // Full-state feedback (method.md): the integrator takes the navigation
        // errors and the sensor errors; the filter's estimate restarts from zero.
        let c = f.estimator.take_correction();
        integ.apply_correction(&NavCorrection {
            phi_n: c.phi_n,
            dv_n: c.dv_n,
            d_lat: c.d_lat,
            d_lon: c.d_lon,
            d_h: c.d_h,
        });
        let (drift, bias) = integ.sensor_compensation();
        integ.set_sensor_compensation(drift + c.gyro_drift_b, bias + c.accel_bias_b);
        Ok(())
    }

    fn note_turn(&mut self, ev: &TurnEvent, sink: &mut impl NavSink) -> Result<(), NavError> {
        let e = match *ev {
            TurnEvent::Started { detected_s, start_estimate_s, direction, .. } => {
                self.counters.turns += 1;
                Event {
                    t_s: detected_s,
                    kind: "turn_start",
                    detail: format!("{direction:?} estimated_start_s={start_estimate_s:.2}"),
                }
            }
            TurnEvent::Ended { detected_s, end_estimate_s, peak_smoothed_rate, .. } => Event {
                t_s: detected_s,
                kind: "turn_end",
                detail: format!(
                    "estimated_end_s={end_estimate_s:.2} peak_smoothed_rate_dps={:.3}",
                    peak_smoothed_rate.to_degrees()
                ),
            },
        };
        sink.event(&e).map_err(NavError::Output)
    }

    fn emit(&mut self, t: f64, sink: &mut impl NavSink) -> Result<(), NavError> {
        let Some(integ) = self.integrator.as_ref() else { return Ok(()) };
        if self.nav_clock.due(t) {
            let s = integ.solution();
            let a = integ.ship_attitude().to_degrees();
            let (mode, hs, ls, ps) = match self.filter.as_ref() {
                None => (NavMode::FreeInertial, f64::NAN, f64::NAN, f64::NAN),
                Some(f) => {
                    let sg = f.estimator.sigma();
                    let mode = match f.plan.map(|p| p.mode) {
                        Some(PlanMode::Observation) => NavMode::Observation,
                        Some(PlanMode::Autonomous) => NavMode::Autonomous,
                        None if self.have_gnss => NavMode::Observation,
                        None => NavMode::Autonomous,
                    };
                    let level = ((sg[ATT.at(0)].powi(2) + sg[ATT.at(1)].powi(2)) / 2.0).sqrt();
                    let pos = (sg[POS.at(0)].powi(2) + sg[POS.at(1)].powi(2)).sqrt();
                    (mode, sg[ATT.at(2)].to_degrees(), level.to_degrees(), pos)
                }
            };
            let out = NavOutput {
                row: NavRow {
                    t_s: t,
                    lat_deg: s.lat.to_degrees(),
                    lon_deg: s.lon.to_degrees(),
                    h_m: s.h,
                    v_enu_mps: [s.v_n.x, s.v_n.y, s.v_n.z],
                    heading_deg: a[0],
                    pitch_deg: a[1],
                    roll_deg: a[2],
                },
                mode,
                turn: self.detector.is_turning(),
                smoothed_heading_rate_dps: self.detector.smoothed_rate().to_degrees(),
                heading_sigma_deg: hs,
                level_sigma_deg: ls,
                position_sigma_m: ps,
                rates_dps: integ.euler_rates().map(f64::to_degrees),
            };
            sink.nav(&out).map_err(NavError::Output)?;
        }
        if let Some(f) = self.filter.as_ref()
            && self.est_clock.due(t)
        {
            let x = f.estimator.state();
            let sg = f.estimator.sigma();
            let (drift, bias) = integ.sensor_compensation();
            let mut values = [0.0; 8];
            let mut sigmas = [0.0; 8];
            for i in 0..3 {
                values[i] = (drift[i] + x[DRIFT.at(i)]) / DEG_PER_HOUR;
                sigmas[i] = sg[DRIFT.at(i)] / DEG_PER_HOUR;
                values[3 + i] = bias[i] + x[BIAS.at(i)];
                sigmas[3 + i] = sg[BIAS.at(i)];
            }
            for i in 0..2 {
                values[6 + i] = x[CUR.at(i)];
                sigmas[6 + i] = sg[CUR.at(i)];
            }
            sink.estimates(&EstimatesOutput { t_s: t, values, sigmas }).map_err(NavError::Output)?;
        }
        Ok(())
    }

    /// The current filter plan (mode and mask), if the filter runs.
    #[must_use]
    pub fn plan(&self) -> Option<Plan> {
        self.filter.as_ref().and_then(|f| f.plan)
    }

    /// The estimator, if the filter runs.
    #[must_use]
    pub fn estimator(&self) -> Option<&Estimator> {
        self.filter.as_ref().map(|f| &f.estimator)
    }
}

fn measurement_dof(k: MeasurementKind) -> usize {
    match k {
        MeasurementKind::GnssPosition | MeasurementKind::GnssVelocity => 3,
        MeasurementKind::LogTwoComponent => 2,
        MeasurementKind::LogOneComponent | MeasurementKind::Height => 1,
    }
}

/// The log measurement of one sample and its R scale (docs/decisions.md,
/// "One-component log").
fn log_measurement(l: &LogRow, fcfg: &crate::config::FilterConfig, turning: bool) -> (Measurement, f64) {
    match (l.v_trans_mps, fcfg.one_component_log) {
        (Some(v_trans), _) if fcfg.use_log_transverse => {
            (Measurement::LogTwoComponent { v_long: l.v_long_mps, v_trans }, 1.0)
        }
        // The bow component of the water velocity is what the log measures,
        // whatever the drift angle: exact through a turn, no de-weighting.
        (_, OneComponentLog::LongitudinalOnly) => {
            (Measurement::LogOneComponent { v_long: l.v_long_mps }, 1.0)
        }
        // method.md eq. 3: the water velocity taken along the heading, i.e. a zero
        // transverse speed through the water is part of the measurement. The
        // sideslip of a turn (up to 6°) makes that wrong, so the update is
        // de-weighted while turning.
        (_, OneComponentLog::ZeroTransverse) => (
            Measurement::LogTwoComponent { v_long: l.v_long_mps, v_trans: 0.0 },
            if turning { fcfg.log_turn_noise_scale } else { 1.0 },
        ),
    }
}

/// Name of a measurement kind in events and reports.
#[must_use]
pub fn kind_name(k: MeasurementKind) -> &'static str {
    match k {
        MeasurementKind::GnssPosition => "gnss_position",
        MeasurementKind::GnssVelocity => "gnss_velocity",
        MeasurementKind::LogOneComponent => "log_one_component",
        MeasurementKind::LogTwoComponent => "log_two_component",
        MeasurementKind::Height => "height",
    }
}

fn describe_schedule_event(ev: &ScheduleEvent) -> (&'static str, String) {
    match *ev {
        ScheduleEvent::Started { mode, mask, .. } => {
            ("schedule_start", format!("mode={mode:?} mask={mask:?}"))
        }
        ScheduleEvent::ModeChanged { from, to, reason, .. } => {
            ("mode_changed", format!("{from:?} -> {to:?} reason={reason:?}"))
        }
        ScheduleEvent::WindowOpened { turn_start, .. } => {
            ("window_opened", format!("turn_start_s={turn_start:.2}"))
        }
        ScheduleEvent::WindowExtended { turn_start, .. } => {
            ("window_extended", format!("turn_start_s={turn_start:.2}"))
        }
        ScheduleEvent::WindowEndSet { turn_end, window_end, .. } => {
            ("window_end_set", format!("turn_end_s={turn_end:.2} window_end_s={window_end:.2}"))
        }
        ScheduleEvent::WindowClosed { .. } => ("window_closed", String::new()),
        ScheduleEvent::Frozen { .. } => ("frozen", "drift and bias estimates frozen".into()),
        ScheduleEvent::Unfrozen { .. } => ("unfrozen", "drift and bias estimation on".into()),
    }
}
