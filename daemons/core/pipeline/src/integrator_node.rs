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
//!
//! A sample that is not the next regular one (a gap, NaN, saturation, time going
//! backwards, a restarted stream) is classified by [`crate::imu_faults`] and handled
//! here without stopping the run (docs/faults-imu.md): short gaps are bridged by
//! integrating the mean of the rates on both sides, unusable samples hold the state
//! and publish it invalid (mode `Fault`), longer interruptions clear the validity
//! bits for the rest of the run (mode `Aligning`, as a resumed solution).

use std::collections::VecDeque;

use integrator::{ImuIncrement, Integrator, IntegratorConfig, NavCorrection, StepError, VerticalChannel};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use shared_types::messages::{
    AidingMode, Correction, FilterEpoch, GnssFix, Header, ImuSample, LogSpeed, NavMode, NavState,
};
use shared_types::units::{DEG, seconds_to_ns};

use crate::config::{RunConfig, VerticalMode};
use crate::convert::time_s;
use crate::gap_recovery::{self, MotionHistory};
use crate::imu_faults::{ImuFaultConfig, ImuFaultCounters, ImuFaultKind, ImuMonitor, Verdict};
use crate::interval_means::IntervalMeans;
use crate::outputs::Event;

/// Longest measurement queue [messages]: a GNSS or log stream on another time
/// base than the IMU (after an IMU restart) would otherwise grow it without bound;
/// the oldest are dropped and counted. 1 Hz for over an hour.
pub const MAX_QUEUED_MEASUREMENTS: usize = 4096;

/// Most sub-steps that bridge one gap (a gap of hours is dead-reckoned instead).
const MAX_BRIDGE_STEPS: u64 = 10_000;

/// Measurements older than the first IMU sample (unusable) and out of order.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PairingCounters {
    /// Measurements with a time before the first IMU sample (skipped).
    pub before_start: u64,
    /// Measurements older than the previous one of the same stream (skipped).
    pub out_of_order: u64,
    /// Epochs requested.
    pub epochs: u64,
    /// Measurements discarded: queued when the IMU stream restarted, or the oldest
    /// of a queue over [`MAX_QUEUED_MEASUREMENTS`].
    pub discarded: u64,
}

/// The navigation state of the sample just processed, not yet assembled: what
/// every sample's consumer needs (the supervisor: time, sequence, heading rate),
/// and what [`IntegratorNode::nav_state_of`] builds the full [`NavState`] from
/// (the one [`IntegratorNode::on_imu`] returns) for the samples that are
/// published or written. Building it only then saves the quaternion, the Euler
/// angles' heading, the pitch and roll rates and a 400-byte message per sample
/// (docs/benchmarks.md, issue 22); the numbers are the same.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleState {
    /// `header.sensor_time_ns` of the state.
    pub sensor_time_ns: i64,
    /// `header.sequence` of the state.
    pub sequence: u64,
    /// `attitude_rates[0]`: the heading rate K̇ \[rad/s\].
    pub heading_rate: f64,
    /// An unusable sample: the held state, flags 0, mode `Fault`.
    fault: bool,
    /// There is a state (false only for an unusable first sample).
    has_state: bool,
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
    /// Corrections received (applied or refused), for [`FilterEpoch::corrections_applied`].
    corrections: u64,
    /// Epoch time [ns] and `nav_sequence` of the last correction applied.
    last_correction: Option<(i64, u64)>,
    /// IMU fault classification, events and counters.
    monitor: ImuMonitor,
    /// Raw (uncompensated) mean rates `[w_ib_b, f_b]` of the last sample
    /// integrated: one side of the mean that bridges a gap.
    last_raw_rates: Option<(Vector3<f64>, Vector3<f64>)>,
    /// An interruption the solution cannot be trusted across (gap too long,
    /// restart): published with the validity bits cleared and mode `Aligning`
    /// from then on, as a resumed solution (docs/faults-imu.md).
    interrupted: bool,
    /// `Header::reset_counter` of the published states: +1 at each jump of the
    /// state or of its time base (restart, dead-reckoned gap).
    reset_counter: u32,
    /// The last seconds of the solution, for carrying it across a gap
    /// (`crate::gap_recovery`).
    history: MotionHistory,
    /// Carried across a gap: published degraded until the filter's σ is back
    /// under the valid thresholds.
    recovering: Option<Recovery>,
    /// The estimator's reset for the next epoch (`FilterEpoch::gap_sigma`).
    pending_reset: Option<[f64; 9]>,
    /// Gap recovery events, drained with the IMU fault events.
    recovery_events: Vec<Event>,
}

/// A solution carried across an IMU gap (`crate::gap_recovery`).
#[derive(Debug, Clone, Copy)]
struct Recovery {
    /// Time of the first sample after the gap [s].
    since_t: f64,
    /// Time of the epoch that carried the reset [ns], once sent.
    reset_epoch_ns: Option<i64>,
    /// A correction computed after the reset has been applied: the published σ
    /// is the reset filter's.
    filter_sigma: bool,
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
        // A navigation aligned at the quay starts moored (`crate::moored`; its
        // configuration says how it was aligned, `NavigationStart::cfg`).
        let moored = cfg.initial.align == crate::config::AlignMode::Quay && cfg.moored.enabled;
        let aiding = match (filter_on, have_gnss) {
            (false, _) => AidingMode::None,
            (true, _) if moored => AidingMode::Moored,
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
            corrections: 0,
            last_correction: None,
            monitor: ImuMonitor::new(ImuFaultConfig::from(&cfg.imu)),
            last_raw_rates: None,
            interrupted: false,
            reset_counter: 0,
            history: MotionHistory::default(),
            recovering: None,
            pending_reset: None,
            recovery_events: Vec::new(),
        }
    }

    /// Resume from `state`, a restarted daemon's saved solution at `state.t_s`:
    /// the next IMU sample continues it from that time, as if the daemon had not
    /// stopped. The samples after `t_s` come from the IMU publisher's history
    /// (runtime `IMU_HISTORY`); if some are missing (the IMU daemon was down too),
    /// the gap is classified as any other (`crate::imu_faults`): bridged when
    /// short, else the solution is published not valid (mode `Aligning`) until
    /// re-aligned (docs/daemons.md, "Restart"). Feed it no sample or measurement at
    /// or before `t_s`: they are in the saved state already.
    pub fn resume_from(&mut self, state: crate::persist::IntegratorState) {
        let r = state;
        let [w, x, y, z] = r.q_b_n;
        let sol = integrator::NavSolution {
            t: r.t_s,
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
        self.t_start = r.t_s;
        self.last_epoch_t = r.last_epoch_t_s.min(r.t_s);
        if r.nominal_dt_s > 0.0 && r.nominal_dt_s.is_finite() {
            self.monitor.note_interval(r.nominal_dt_s);
        }
        self.nav_sequence = r.nav_sequence;
        self.epoch_sequence = r.epoch_sequence;
        self.corrections = r.corrections;
        self.reset_counter = r.reset_counter;
        self.last_correction = r.last_correction;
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
            last_epoch_t_s: self.last_epoch_t,
            nominal_dt_s: self.monitor.nominal_dt().unwrap_or(0.0),
            nav_sequence: self.nav_sequence,
            epoch_sequence: self.epoch_sequence,
            corrections: self.corrections,
            reset_counter: self.reset_counter,
            last_correction: self.last_correction,
        })
    }

    /// Epoch time [ns] and `nav_sequence` of the last correction applied.
    #[must_use]
    pub fn last_correction(&self) -> Option<(i64, u64)> {
        self.last_correction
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
        if self.gnss.len() >= MAX_QUEUED_MEASUREMENTS {
            self.gnss.pop_front();
            self.counters.discarded += 1;
        }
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
        if self.log.len() >= MAX_QUEUED_MEASUREMENTS {
            self.log.pop_front();
            self.counters.discarded += 1;
        }
        self.log.push_back(log);
        true
    }

    /// Time of the last IMU sample.
    #[must_use]
    pub fn time(&self) -> Option<f64> {
        self.integ.as_ref().map(|i| i.solution().t)
    }

    /// IMU fault counters so far.
    #[must_use]
    pub fn imu_faults(&self) -> ImuFaultCounters {
        self.monitor.counters()
    }

    /// The IMU fault events since the last call (every fault is one; a run of
    /// unusable samples is one at its start and one at its end). Undrained, the
    /// oldest beyond [`crate::imu_faults::MAX_QUEUED_EVENTS`] are dropped (the
    /// faults are logged, rate-limited, either way).
    pub fn take_events(&mut self) -> Vec<Event> {
        let mut events = self.monitor.take_events();
        events.append(&mut self.recovery_events);
        events
    }

    /// Whether the solution is carried across an IMU gap and not yet back under
    /// the valid thresholds (published with `NavState::DEGRADED`).
    #[must_use]
    pub fn degraded(&self) -> bool {
        self.recovering.is_some()
    }

    /// Whether an interruption has invalidated the solution for the rest of the run.
    #[must_use]
    pub fn interrupted(&self) -> bool {
        self.interrupted
    }

    /// Integrate one IMU sample (the first one sets the start state and time) and
    /// return the navigation state at its time.
    ///
    /// Faults do not stop the run (module docs). `Err` only for a sample dropped
    /// because its time is at or before the last one's: it has no state to give,
    /// and the node's state is unchanged.
    pub fn on_imu(&mut self, s: &ImuSample) -> Result<NavState, StepError> {
        let p = self.step_imu(s)?;
        Ok(self.nav_state_of(&p))
    }

    /// [`IntegratorNode::on_imu`] without assembling the [`NavState`]: the
    /// [`SampleState`] it is built from, by [`IntegratorNode::nav_state_of`]
    /// before the node changes again (the next sample, an epoch's correction).
    ///
    /// # Errors
    /// As [`IntegratorNode::on_imu`].
    pub fn step_imu(&mut self, s: &ImuSample) -> Result<SampleState, StepError> {
        let t = time_s(&s.header);
        let t_last = self.integ.as_ref().map(|i| i.solution().t);
        let verdict = self.monitor.classify(s, t, t_last);
        if !matches!(verdict, Verdict::Unusable(_) | Verdict::Behind) {
            // Ends a run of unusable samples (its event before this sample's own).
            self.monitor.usable_sample(t);
        }
        match verdict {
            Verdict::First => self.start(t),
            Verdict::Regular => {
                let dt = t - t_last.unwrap_or(t);
                self.step_raw(t, Vector3::from(s.delta_angle_b), Vector3::from(s.delta_velocity_b))?;
                self.monitor.note_interval(dt);
            }
            Verdict::Bridge { missing, covers_gap, nominal_dt } => {
                let gap = t - t_last.unwrap_or(t);
                self.bridge(s, t, covers_gap, nominal_dt)?;
                self.monitor.add_bridged_samples(missing);
                self.monitor.report(
                    ImuFaultKind::GapBridged,
                    t,
                    format!(
                        "{missing} samples missing over {gap:.4} s bridged by the {}; outputs valid",
                        if covers_gap {
                            "increment spanning the gap"
                        } else {
                            "mean of the rates either side"
                        }
                    ),
                );
            }
            Verdict::TooLong { covers_gap, nominal_dt } => {
                let gap = t - t_last.unwrap_or(t);
                let limit = self.monitor.config().max_bridged_gap_s;
                if let Some(how) = self.recover_gap(s, t, covers_gap, nominal_dt)? {
                    self.monitor.report(
                        ImuFaultKind::GapTooLong,
                        t,
                        format!("{gap:.3} s without IMU data (limit {limit:.3} s) {how}"),
                    );
                    self.update_recovery();
                    return Ok(self.published());
                }
                let how = self.long_gap(s, t, covers_gap, nominal_dt)?;
                self.interrupted = true;
                self.monitor.report(
                    ImuFaultKind::GapTooLong,
                    t,
                    format!(
                        "{gap:.3} s without IMU data (limit {:.3} s) {how}; outputs invalid until re-aligned",
                        self.monitor.config().max_bridged_gap_s
                    ),
                );
            }
            Verdict::Unusable(why) => {
                self.monitor.unusable_sample(t, why);
                return Ok(self.fault_state(t));
            }
            Verdict::Behind => {
                let t_prev = t_last.unwrap_or(t);
                self.monitor.report(
                    ImuFaultKind::TimeBackwards,
                    t,
                    format!("sample at {t:.6} s not after the last one at {t_prev:.6} s dropped"),
                );
                return Err(StepError::TimeNotIncreasing { t, t_prev });
            }
            Verdict::Restart { first_t } => {
                let t_prev = t_last.unwrap_or(first_t);
                self.restart(first_t);
                self.step_raw(t, Vector3::from(s.delta_angle_b), Vector3::from(s.delta_velocity_b))?;
                self.monitor.report(
                    ImuFaultKind::StreamRestart,
                    t,
                    format!(
                        "time base restarted at {first_t:.6} s (last {t_prev:.6} s): state held; \
                         queued measurements discarded; outputs invalid until re-aligned"
                    ),
                );
            }
        }
        self.update_recovery();
        Ok(self.published())
    }

    /// One integrator step with raw increments over `(solution().t, t]`.
    fn step_raw(&mut self, t: f64, dtheta_b: Vector3<f64>, dv_b: Vector3<f64>) -> Result<(), StepError> {
        let Some(integ) = self.integ.as_mut() else { return Ok(()) };
        let t_prev = integ.solution().t;
        integ.step(&ImuIncrement { t, dtheta_b, dv_b })?;
        let dt = t - t_prev;
        self.last_dt = dt;
        self.last_raw_rates = Some((dtheta_b / dt, dv_b / dt));
        if self.filter_on {
            self.means.add(dt, &integ.c_b_n(), &integ.f_n(), &integ.w_ib_b());
        }
        Ok(())
    }

    /// Bridge a gap ending with sample `s` at `t`: with an increment that spans
    /// the gap, its mean rate over the gap in steps of about the nominal interval;
    /// otherwise the missing part `(t_last, t − nominal]` at the mean of the rates
    /// of the samples either side (trapezoid rule: error T³/12·|ω̈| against
    /// T²/2·|ω̇| for holding the last rate; imu_faults.rs
    /// `DEFAULT_MAX_BRIDGED_GAP_S`), then the sample over its own interval.
    fn bridge(&mut self, s: &ImuSample, t: f64, covers_gap: bool, nominal_dt: f64) -> Result<(), StepError> {
        let Some(t0) = self.time() else { return Ok(()) };
        let dtheta = Vector3::from(s.delta_angle_b);
        let dv = Vector3::from(s.delta_velocity_b);
        let max_step = self.integ.as_ref().map_or(1.0, Integrator::max_dt) * 0.5;
        let steps = |span: f64| -> u64 {
            let by_rate = (span / nominal_dt).round().max(1.0).min(MAX_BRIDGE_STEPS as f64);
            by_rate.max((span / max_step).ceil()) as u64
        };
        if covers_gap {
            let span = t - t0;
            let n = steps(span);
            for k in 1..=n {
                let tk = if k == n { t } else { t0 + span * (k as f64) / (n as f64) };
                self.step_raw(tk, dtheta / n as f64, dv / n as f64)?;
            }
            return Ok(());
        }
        let t_own = t - nominal_dt;
        let (w_now, f_now) = (dtheta / nominal_dt, dv / nominal_dt);
        let (w_before, f_before) = self.last_raw_rates.unwrap_or((w_now, f_now));
        let (w_mean, f_mean) = (0.5 * (w_before + w_now), 0.5 * (f_before + f_now));
        let span = t_own - t0;
        let n = steps(span);
        for k in 1..=n {
            let tk = if k == n { t_own } else { t0 + span * (k as f64) / (n as f64) };
            let h = tk - self.time().unwrap_or(t0);
            self.step_raw(tk, w_mean * h, f_mean * h)?;
        }
        self.step_raw(t, dtheta, dv)
    }

    /// A gap longer than the bridged limit. Up to half the integrator's `max_dt`
    /// it is bridged as a short one (the best estimate there is, and the state
    /// stays continuous); longer, the attitude and velocity are held and the
    /// position dead-reckoned with the last velocity (integrating rolling-ship
    /// rates for minutes would turn the heading by whatever the last rate was),
    /// and the time base moves to `t`. Returns how it was handled.
    fn long_gap(
        &mut self,
        s: &ImuSample,
        t: f64,
        covers_gap: bool,
        nominal_dt: f64,
    ) -> Result<&'static str, StepError> {
        let Some(integ) = self.integ.as_ref() else { return Ok("") };
        let sol = *integ.solution();
        let gap = t - sol.t;
        if gap <= 0.5 * integ.max_dt() {
            self.bridge(s, t, covers_gap, nominal_dt)?;
            return Ok("bridged by the mean rates");
        }
        let r = shared_types::earth::radii(sol.lat);
        let moved = integrator::NavSolution {
            t,
            lat: sol.lat + sol.v_n.y * gap / (r.meridian + sol.h),
            lon: shared_types::conventions::wrap_pi(
                sol.lon + sol.v_n.x * gap / ((r.prime_vertical + sol.h) * sol.lat.cos()),
            ),
            ..sol
        };
        self.rebase(moved);
        self.interrupted = true;
        Ok("dead-reckoned with the last velocity, attitude held")
    }

    /// Carry the solution across a gap ending with sample `s` at `t` in which
    /// samples were lost (`crate::gap_recovery`): heading, velocity and position
    /// extrapolated along the trend of the last seconds, the attitude re-levelled
    /// from the sample's specific force, the σ grown by the bounds of what the
    /// gap can have hidden, the estimator's reset queued for the next epoch, the
    /// outputs degraded until the filter's σ is back under the valid thresholds.
    /// `None` (handled as before: invalid until re-aligned) without the filter,
    /// with an increment spanning the gap, after an interruption, with too short
    /// a history or a gap over `gap_recovery::MAX_RECOVERED_GAP_S`.
    fn recover_gap(
        &mut self,
        s: &ImuSample,
        t: f64,
        covers_gap: bool,
        nominal_dt: f64,
    ) -> Result<Option<String>, StepError> {
        if !self.filter_on || covers_gap || self.interrupted {
            return Ok(None);
        }
        let Some(integ) = self.integ.as_ref() else { return Ok(None) };
        let sol = *integ.solution();
        // The sample's increment covers only its own interval, which starts
        // one nominal interval before it: the gap is what lies before that.
        let t_own = t - nominal_dt;
        let gap_s = t_own - sol.t;
        let Some(plan) = gap_recovery::plan(&self.history, gap_s) else { return Ok(None) };
        let (_, bias) = integ.sensor_compensation();
        let f_b = Vector3::from(s.delta_velocity_b) / nominal_dt - bias;
        let turned = gap_recovery::turn_heading(&integ.c_b_n(), plan.heading_change);
        let levelled = gap_recovery::relevel(&turned, &f_b, plan.accel);
        let q_b_n = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(levelled));
        let v1 = sol.v_n + Vector3::new(plan.dv[0], plan.dv[1], 0.0);
        let (de, dn) = ((sol.v_n.x + 0.5 * plan.dv[0]) * gap_s, (sol.v_n.y + 0.5 * plan.dv[1]) * gap_s);
        let r = shared_types::earth::radii(sol.lat);
        let carried = integrator::NavSolution {
            t: t_own,
            lat: sol.lat + dn / (r.meridian + sol.h),
            lon: shared_types::conventions::wrap_pi(
                sol.lon + de / ((r.prime_vertical + sol.h) * sol.lat.cos()),
            ),
            h: sol.h,
            v_n: v1,
            q_b_n,
        };
        // The epoch interval keeps running across the gap: the estimator
        // predicts its covariance over the whole of it.
        let last_epoch_t = self.last_epoch_t;
        self.rebase(carried);
        self.last_epoch_t = last_epoch_t;
        // Measurements timed inside the gap have no IMU state to pair with (and
        // would reach the filter seconds late, as stale fixes).
        let keep_after = t_own - crate::merge::PAIRING_TOLERANCE_S;
        for q in [&mut self.gnss as &mut dyn QueueLen, &mut self.log] {
            self.counters.discarded += q.drop_before(keep_after);
        }
        self.step_raw(t, Vector3::from(s.delta_angle_b), Vector3::from(s.delta_velocity_b))?;
        let st = &mut self.status;
        st.sigma_heading = st.sigma_heading.hypot(plan.sigma_heading);
        st.sigma_level_n = [plan.sigma_level; 2];
        st.sigma_pos_n[0] = st.sigma_pos_n[0].hypot(plan.sigma_pos[0]);
        st.sigma_pos_n[1] = st.sigma_pos_n[1].hypot(plan.sigma_pos[1]);
        self.pending_reset = Some(plan.reset_sigma());
        self.recovering = Some(Recovery { since_t: t, reset_epoch_ns: None, filter_sigma: false });
        self.history.clear();
        Ok(Some(format!(
            "recovered: heading carried {:+.3} deg along the trend of the last seconds, velocity and \
             position extrapolated, re-levelled from the specific force{}; heading 1-sigma +{:.3} deg, \
             level {:.4} deg; outputs degraded until the filter re-converges",
            plan.heading_change.to_degrees(),
            if plan.accelerating { " less the predicted acceleration (ship accelerating)" } else { "" },
            plan.sigma_heading.to_degrees(),
            plan.sigma_level.to_degrees(),
        )))
    }

    /// A recovery at the current sample: ended by a later interruption (invalid
    /// until re-aligned) or, once the filter's σ is under the thresholds, with
    /// its event; and the motion history of a solution in use. Every sample with
    /// a state passes here, built or not (the in-process chain builds only the
    /// rows it writes), so the recovery ends at the same sample in both paths.
    fn update_recovery(&mut self) {
        if self.interrupted {
            // A later interruption (another gap that cannot be carried, a
            // restart) ends the recovery: invalid until re-aligned.
            self.recovering = None;
            self.pending_reset = None;
        }
        let Some(integ) = self.integ.as_ref() else { return };
        let t = integ.solution().t;
        if let Some(r) = self.recovering
            && r.filter_sigma
            && self.recovery_sigmas_ok() == (true, true)
        {
            self.recovering = None;
            self.recovery_events.push(Event {
                t_s: t,
                kind: "imu_gap_recovered",
                detail: format!(
                    "valid again {:.1} s after the gap: heading 1-sigma {:.3} deg, level {:.4}/{:.4} deg",
                    t - r.since_t,
                    self.status.sigma_heading.to_degrees(),
                    self.status.sigma_level_n[0].to_degrees(),
                    self.status.sigma_level_n[1].to_degrees()
                ),
            });
        }
        if !self.interrupted && self.history.wants(t) {
            let v = integ.solution().v_n;
            self.history.observe(t, integ.ship_attitude().heading, v.x, v.y);
        }
    }

    /// (heading, level) σ under the thresholds of a valid output.
    fn recovery_sigmas_ok(&self) -> (bool, bool) {
        let heading_ok = self.status.sigma_heading <= gap_recovery::VALID_SIGMA_HEADING_RAD;
        let level_ok = self.status.sigma_level_n.iter().all(|s| *s <= gap_recovery::VALID_SIGMA_LEVEL_RAD);
        (heading_ok, level_ok)
    }

    /// The degraded state of a recovery in the published flags: the `DEGRADED`
    /// bit, and the attitude / heading bits cleared until the filter's σ (taken
    /// after the reset) is under the valid thresholds.
    fn degraded_flags(&self, n: &mut NavState) {
        if let Some(r) = self.recovering {
            let (heading_ok, level_ok) = self.recovery_sigmas_ok();
            n.header.flags |= NavState::DEGRADED;
            if !heading_ok || !r.filter_sigma {
                n.header.flags &= !NavState::HEADING_VALID;
            }
            if !level_ok || !r.filter_sigma {
                n.header.flags &= !NavState::ATTITUDE_VALID;
            }
        }
    }

    /// The stream restarted on a new time base at `first_t`: the state is held
    /// (how long the IMU was away is unknown), the queued measurements are
    /// discarded (they belong to the old time base) and the rate is re-learnt.
    fn restart(&mut self, first_t: f64) {
        let Some(integ) = self.integ.as_ref() else { return };
        let sol = integrator::NavSolution { t: first_t, ..*integ.solution() };
        self.rebase(sol);
        self.counters.discarded += (self.gnss.len() + self.log.len()) as u64;
        self.gnss.clear();
        self.log.clear();
        self.last_gnss_ns = None;
        self.last_log_ns = None;
        self.t_start = first_t;
        self.monitor.reset_rate();
        self.interrupted = true;
    }

    /// Continue from `sol` (its time is the new time base): a fresh integrator
    /// (coning history and vertical loop restart) with the same compensation.
    fn rebase(&mut self, sol: integrator::NavSolution) {
        let Some(old) = self.integ.as_ref() else { return };
        let (drift, bias) = old.sensor_compensation();
        let mut integ = Integrator::new(self.integ_cfg, sol);
        integ.set_sensor_compensation(drift, bias);
        integ.set_max_dt(old.max_dt());
        self.integ = Some(integ);
        self.last_epoch_t = sol.t;
        self.means = IntervalMeans::default();
        self.last_raw_rates = None;
        self.reset_counter = self.reset_counter.wrapping_add(1);
    }

    /// The held state published at an unusable sample's time `t`: validity bits
    /// cleared, mode `Fault` (NavMode: "outputs are stale"; [`Self::nav_state_of`]).
    fn fault_state(&mut self, t: f64) -> SampleState {
        SampleState { sensor_time_ns: seconds_to_ns(t), fault: true, ..self.published() }
    }

    fn start(&mut self, t: f64) {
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

    /// The state of the current solution as published: its sequence number
    /// taken (every sample with a state has one, built or not).
    fn published(&mut self) -> SampleState {
        let Some(integ) = self.integ.as_ref() else {
            let d = NavState::default();
            return SampleState {
                sensor_time_ns: d.header.sensor_time_ns,
                sequence: d.header.sequence,
                heading_rate: d.attitude_rates[0],
                fault: false,
                has_state: false,
            };
        };
        let p = SampleState {
            sensor_time_ns: seconds_to_ns(integ.solution().t),
            sequence: self.nav_sequence,
            heading_rate: integ.heading_rate(),
            fault: false,
            has_state: true,
        };
        self.nav_sequence += 1;
        p
    }

    /// The [`NavState`] of a sample from its [`SampleState`], while the node is
    /// still at that sample (before the next sample or correction).
    #[must_use]
    pub fn nav_state_of(&self, p: &SampleState) -> NavState {
        let mut n = self.assemble(p);
        if p.fault {
            n.header.sensor_time_ns = p.sensor_time_ns;
            n.header.flags = 0;
            n.set_mode(NavMode::Fault);
        } else if p.has_state {
            self.degraded_flags(&mut n);
        }
        n
    }

    fn assemble(&self, p: &SampleState) -> NavState {
        let Some(integ) = self.integ.as_ref().filter(|_| p.has_state) else { return NavState::default() };
        let s = integ.solution();
        let a = integ.ship_attitude();
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(integ.c_b_n()));
        let mut n = NavState {
            header: Header {
                sensor_time_ns: seconds_to_ns(s.t),
                sequence: p.sequence,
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
        n.header.reset_counter = self.reset_counter;
        if self.interrupted {
            n.header.flags = 0;
            n.set_mode(NavMode::Aligning);
        }
        n.set_aiding(self.status.aiding);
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
        // A recovered IMU gap: the estimator's reset at once.
        let reset = self.pending_reset.is_some();
        if gnss.is_none() && log.is_none() && !gap && !reset {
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
            if !crate::merge::due_s(tm, t) {
                return None;
            }
            queue.pop_front();
            // Measurements older than the first IMU sample cannot be used.
            if tm < t_start - crate::merge::PAIRING_TOLERANCE_S {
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
        if let Some(r) = self.pending_reset.take() {
            e.gap_sigma = r;
            e.header.set(FilterEpoch::GAP_RESET, true);
            e.header.reset_counter = self.reset_counter;
            if let Some(rec) = self.recovering.as_mut() {
                rec.reset_epoch_ns = Some(e.header.sensor_time_ns);
            }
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
        self.last_correction = Some((c.header.sensor_time_ns, c.nav_sequence));
        // After a recovered gap the σ of a correction computed before the reset
        // (in flight in real time) is the filter's before the gap: not taken.
        if let Some(rec) = self.recovering.as_mut() {
            match rec.reset_epoch_ns {
                Some(e) if c.header.sensor_time_ns >= e => rec.filter_sigma = true,
                _ => {
                    self.status.aiding = c.aiding().unwrap_or(AidingMode::None);
                    return true;
                }
            }
        }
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

/// A measurement queue whose entries before a time can be dropped.
trait QueueLen {
    /// Drop the entries timed before `t` [s]; how many.
    fn drop_before(&mut self, t: f64) -> u64;
}
impl<M: HasHeader> QueueLen for VecDeque<M> {
    fn drop_before(&mut self, t: f64) -> u64 {
        let n = self.len();
        self.retain(|m| time_s(m.header()) >= t);
        (n - self.len()) as u64
    }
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
