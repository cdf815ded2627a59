//! The estimator node: at each [`FilterEpoch`], the schedule's mode and mask
//! (method.md "Estimation schedule"), one predict, the updates of the mode, and
//! the whole estimate fed back as a [`Correction`] (method.md "Kalman filter").

use estimator::nav::NavSnapshot;
use estimator::state::{ATT, BIAS, CUR, DRIFT, POS, VEL};
use estimator::{EstimationMask, Estimator, Measurement, UpdateOutcome};
use nalgebra::Vector3;
use shared_types::messages::{
    AidingMode, Correction, Estimates, FilterEpoch, GnssFix, Header, LogSpeed, ManeuverState,
};
use supervisor::{GnssStatus, Mode as PlanMode, Plan, Schedule, ScheduleEvent, TurnEvent};

use crate::config::{FilterConfig, OneComponentLog, RunConfig};
use crate::convert::time_s;
use crate::gnss_integrity::{
    GnssIntegrity, GnssRejection, GnssTrustChange, GnssVerdict, UntrustReason, gnss_measurements,
};
use crate::integrator_node::from_row_major;
use crate::log_integrity::{LogChange, LogIntegrity};
use crate::mode_manager::{Aiding, ModeManager};
use crate::outputs::{Event, NavError, NisSum, kind_index, kind_name};
use crate::supervisor_node::turn_event;

/// What one epoch produced.
#[derive(Debug, Clone)]
pub struct EpochResult {
    /// The feedback for the integrator.
    pub correction: Correction,
    /// The estimates after the epoch (sensor errors as totals).
    pub estimates: Estimates,
    /// Events of the epoch (gate rejections, schedule changes, filter errors).
    pub events: Vec<Event>,
}

/// Counters of the estimator node.
#[derive(Debug, Clone, Copy, Default)]
pub struct EstimatorCounters {
    /// NIS sums per measurement kind ([`kind_index`]).
    pub nis: [NisSum; 5],
    /// Epochs processed.
    pub epochs: u64,
    /// Updates rejected by the χ² gate.
    pub gate_rejections: u64,
    /// GNSS fixes and log samples the epochs carried.
    pub gnss_fixes: u64,
    /// Log samples the epochs carried.
    pub log_samples: u64,
    /// Turn events lost (a maneuver state skipped: `turns_detected` jumped).
    pub turn_events_lost: u64,
    /// GNSS fixes the integrity monitor kept from the filter (stale, jump, untrusted).
    pub gnss_integrity_rejections: u64,
    /// Times GNSS was declared untrusted.
    pub gnss_untrusted: u64,
    /// Times the log was isolated.
    pub log_isolations: u64,
}

/// The estimator node.
#[derive(Debug)]
pub struct EstimatorNode {
    fcfg: FilterConfig,
    icfg: crate::config::IntegrityConfig,
    gnss_integrity: GnssIntegrity,
    log_integrity: LogIntegrity,
    modes: ModeManager,
    last_log_t: Option<f64>,
    log_present: bool,
    log_was_lost: bool,
    h_ref: f64,
    have_gnss: bool,
    estimator: Estimator,
    schedule: Schedule,
    plan: Option<Plan>,
    last_gnss_t: Option<f64>,
    turn_events: Vec<TurnEvent>,
    maneuver: Option<ManeuverState>,
    counters: EstimatorCounters,
    sequence: u64,
    /// Corrections sent that the integrator had not applied at the last snapshot
    /// (real time only; lockstep waits for each, so this stays empty).
    outstanding: std::collections::VecDeque<Correction>,
    /// Restored from a state file (the schedule's origin stays at t = 0).
    restored: bool,
    /// The moored mode after a quay alignment (`crate::moored`), once started.
    moored: Option<crate::moored::MooredHold>,
    /// Covariance resets after IMU gaps (`Header::reset_counter` of the
    /// corrections and estimates).
    resets: u32,
}

impl EstimatorNode {
    /// A node for `cfg`; `have_gnss`: the system has a GNSS receiver (observation
    /// mode is possible while its fixes keep coming).
    pub fn new(cfg: &RunConfig, have_gnss: bool) -> Result<Self, NavError> {
        let est_cfg = cfg.estimator_config().map_err(|e| NavError::Config(format!("[estimator] {e}")))?;
        Ok(Self {
            fcfg: cfg.filter,
            icfg: cfg.integrity,
            gnss_integrity: GnssIntegrity::new(&cfg.integrity),
            log_integrity: LogIntegrity::new(&cfg.integrity),
            modes: ModeManager::default(),
            last_log_t: None,
            log_present: false,
            log_was_lost: false,
            h_ref: cfg.vertical.h_ref_m,
            have_gnss,
            estimator: Estimator::new(est_cfg).map_err(|e| NavError::Config(format!("[estimator] {e}")))?,
            schedule: Schedule::new(cfg.schedule.supervisor(), cfg.estimation)
                .map_err(|e| NavError::Config(e.to_string()))?,
            plan: None,
            last_gnss_t: None,
            turn_events: Vec::new(),
            maneuver: None,
            counters: EstimatorCounters::default(),
            sequence: 0,
            outstanding: std::collections::VecDeque::new(),
            restored: false,
            moored: None,
            resets: 0,
        })
    }

    /// The filter.
    #[must_use]
    pub fn estimator(&self) -> &Estimator {
        &self.estimator
    }

    /// The current plan (mode and mask), after the first epoch.
    #[must_use]
    pub fn plan(&self) -> Option<Plan> {
        self.plan
    }

    /// Counters so far.
    #[must_use]
    pub fn counters(&self) -> EstimatorCounters {
        self.counters
    }

    /// The aiding in force (GNSS, log, free inertial), after the first epoch.
    #[must_use]
    pub fn aiding(&self) -> Option<Aiding> {
        self.modes.current()
    }

    /// The GNSS integrity monitor.
    #[must_use]
    pub fn gnss_integrity(&self) -> &GnssIntegrity {
        &self.gnss_integrity
    }

    /// The log integrity monitor.
    #[must_use]
    pub fn log_integrity(&self) -> &LogIntegrity {
        &self.log_integrity
    }

    /// `nav_sequence` of the last maneuver state seen.
    #[must_use]
    pub fn maneuver_sequence(&self) -> Option<u64> {
        self.maneuver.map(|m| m.nav_sequence)
    }

    /// The state to persist.
    #[must_use]
    pub fn save(&self, t_s: f64) -> crate::persist::EstimatorState {
        crate::persist::EstimatorState {
            t_s,
            x: self.estimator.augmented_state().iter().copied().collect(),
            p: self.estimator.augmented_covariance().iter().copied().collect(),
            markov_feedback: self.estimator.markov_feedback().iter().copied().collect(),
            last_gnss_t_s: self.last_gnss_t,
        }
    }

    /// Resume from a persisted state (a restarted daemon): the estimate and its
    /// covariance come back; the schedule starts afresh (its mode follows GNSS at
    /// the next epoch; an estimation window that was open stays closed until the
    /// next turn).
    pub fn restore(&mut self, s: &crate::persist::EstimatorState) -> Result<(), NavError> {
        let n = estimator::state::N_AUG;
        if s.x.len() != n || s.p.len() != n * n || s.markov_feedback.len() != n {
            return Err(NavError::Config(format!(
                "state file holds {} states, {} covariance entries and {} fed-back Markov parts, not {n}, {} and {n}",
                s.x.len(),
                s.p.len(),
                s.markov_feedback.len(),
                n * n
            )));
        }
        let x = estimator::state::AugVector::from_column_slice(&s.x);
        let p = estimator::state::AugMatrix::from_column_slice(&s.p);
        let k = estimator::state::AugVector::from_column_slice(&s.markov_feedback);
        self.estimator
            .set_augmented_state(x, p, k)
            .map_err(|e| NavError::Config(format!("state file covariance: {e}")))?;
        self.last_gnss_t = s.last_gnss_t_s;
        // The schedule starts afresh with its origin at t = 0: a restarted filter
        // does not re-enter a trial's observation period.
        self.restored = true;
        Ok(())
    }

    /// Start from an alignment's filter (docs/alignment.md, hand-over): its total
    /// gyro drift and accelerometer bias (IMU axes, rad/s and m/s²) and its
    /// covariance (17×17, `estimator::state` order, column-major). The navigation
    /// errors are zero: the navigation starts from the aligned solution, which has
    /// the alignment's feedback applied. The integrator takes the compensation from
    /// the first correction (totals), one epoch later.
    pub fn take_over(&mut self, drift_b: [f64; 3], bias_b: [f64; 3], p: &[f64]) -> Result<(), NavError> {
        let n = estimator::state::N;
        if p.len() != n * n {
            return Err(NavError::Config(format!(
                "hand-over covariance has {} entries, not {}",
                p.len(),
                n * n
            )));
        }
        let mut x = estimator::state::StateVector::zeros();
        for i in 0..3 {
            x[DRIFT.at(i)] = drift_b[i];
            x[BIAS.at(i)] = bias_b[i];
        }
        let p = estimator::state::StateMatrix::from_column_slice(p);
        self.estimator.set_state(x, p).map_err(|e| NavError::Config(format!("hand-over covariance: {e}")))
    }

    /// Start moored at the berth `(lat, lon [rad], h [m])`: the aligned position
    /// (`crate::moored`; after [`EstimatorNode::take_over`]).
    pub fn start_moored(&mut self, cfg: crate::config::MooredConfig, berth: (f64, f64, f64)) {
        self.moored = Some(crate::moored::MooredHold::new(cfg, berth));
    }

    /// The moored mode's state, if the navigation started moored.
    #[must_use]
    pub fn moored(&self) -> Option<&crate::moored::MooredHold> {
        self.moored.as_ref()
    }

    /// The filter's initial 1σ as the integrator publishes it (heading, level E/N,
    /// position E/N/U), from the same configuration.
    pub fn initial_sigma(cfg: &RunConfig) -> Result<[f64; 6], NavError> {
        let est_cfg = cfg.estimator_config().map_err(|e| NavError::Config(format!("[estimator] {e}")))?;
        let e = Estimator::new(est_cfg).map_err(|e| NavError::Config(format!("[estimator] {e}")))?;
        let sg = e.sigma();
        Ok([sg[ATT.at(2)], sg[ATT.at(0)], sg[ATT.at(1)], sg[POS.at(0)], sg[POS.at(1)], sg[POS.at(2)]])
    }

    /// The estimates before the first epoch (zero sensor errors, initial 1σ).
    #[must_use]
    pub fn estimates_now(
        &self,
        t_ns: i64,
        drift_b: [f64; 3],
        bias_b: [f64; 3],
        aiding: AidingMode,
    ) -> Estimates {
        let x = self.estimator.state();
        let sg = self.estimator.sigma();
        let mut e = Estimates {
            header: Header {
                sensor_time_ns: t_ns,
                sequence: self.sequence,
                reset_counter: self.resets,
                ..Header::default()
            },
            ..Estimates::default()
        };
        let att = [(Estimates::ATT_U, 2), (Estimates::ATT_E, 0), (Estimates::ATT_N, 1)];
        for (to, from) in att {
            e.x[to] = x[ATT.at(from)];
            e.sigma[to] = sg[ATT.at(from)];
        }
        for i in 0..3 {
            e.x[Estimates::VEL + i] = x[VEL.at(i)];
            e.sigma[Estimates::VEL + i] = sg[VEL.at(i)];
            // The estimate is the integrator's compensation plus the filter's
            // residual (zero right after the feedback).
            e.x[Estimates::GYRO + i] = drift_b[i] + x[DRIFT.at(i)];
            e.sigma[Estimates::GYRO + i] = sg[DRIFT.at(i)];
            e.x[Estimates::ACCEL + i] = bias_b[i] + x[BIAS.at(i)];
            e.sigma[Estimates::ACCEL + i] = sg[BIAS.at(i)];
        }
        // Position errors stay in metres E, N, U here (the filter's own units).
        for i in 0..3 {
            e.x[Estimates::POS + i] = x[POS.at(i)];
            e.sigma[Estimates::POS + i] = sg[POS.at(i)];
        }
        for i in 0..2 {
            e.x[Estimates::CURRENT + i] = x[CUR.at(i)];
            e.sigma[Estimates::CURRENT + i] = sg[CUR.at(i)];
        }
        let g = self.estimator.gate_counters();
        use estimator::measurement::MeasurementKind as K;
        e.gate_rejected_gnss_pos = g.of(K::GnssPosition).rejected as u32;
        e.gate_rejected_gnss_vel = g.of(K::GnssVelocity).rejected as u32;
        e.gate_rejected_log = (g.of(K::LogOneComponent).rejected + g.of(K::LogTwoComponent).rejected) as u32;
        e.gate_rejected_height = g.of(K::Height).rejected as u32;
        e.set_mode(aiding);
        if self.plan.is_some_and(|p| frozen(&p.mask.gyro_drift, &p.mask.accel_bias)) {
            e.header.set(Estimates::SENSOR_ERRORS_FROZEN, true);
        }
        e
    }

    /// Take the maneuver state of a navigation sample: its turn event is queued for
    /// the schedule's next epoch, its flags are the ones used at an epoch of the
    /// same sample.
    pub fn on_maneuver(&mut self, m: &ManeuverState) {
        if let Some(prev) = self.maneuver {
            let started_between = m.turns_detected.saturating_sub(prev.turns_detected);
            let seen = u32::from(m.event == shared_types::messages::TurnEventKind::Started.as_raw());
            self.counters.turn_events_lost += u64::from(started_between.saturating_sub(seen));
        }
        if let Some(ev) = turn_event(m) {
            self.turn_events.push(ev);
        }
        self.maneuver = Some(*m);
    }

    /// The request as if the integrator had already applied the corrections it had
    /// not yet received when it took the snapshot (real time: "a correction is
    /// applied when it arrives, referred to the epoch it was computed for"). Without
    /// this, an epoch requested before the previous correction arrived would see
    /// the error that correction removes and remove it a second time.
    fn with_outstanding(&mut self, req: &FilterEpoch) -> FilterEpoch {
        // Corrections the integrator had received, and any older than 10 s (a
        // restarted integrator counts from zero again), are settled.
        while let Some(c) = self.outstanding.front() {
            let settled = c.header.sequence < req.corrections_applied
                || shared_types::units::ns_to_seconds(req.header.sensor_time_ns - c.header.sensor_time_ns)
                    > 10.0;
            if !settled {
                break;
            }
            self.outstanding.pop_front();
        }
        let mut r = *req;
        for c in &self.outstanding {
            r.lat -= c.d_lat;
            r.lon -= c.d_lon;
            r.h -= c.d_h;
            for i in 0..3 {
                r.v_n[i] -= c.dv_n[i];
            }
            // C_b^n = (I + [φ×]) C_b^n' (the integrator's attitude correction, to first order).
            let phi = nalgebra::Vector3::from(c.phi_n);
            let fix = nalgebra::Matrix3::identity() + phi.cross_matrix();
            r.c_b_n = crate::integrator_node::row_major(&(fix * from_row_major(&r.c_b_n)));
            r.c_b_n_mean = crate::integrator_node::row_major(&(fix * from_row_major(&r.c_b_n_mean)));
            r.gyro_drift_b = c.gyro_drift_b;
            r.accel_bias_b = c.accel_bias_b;
        }
        r
    }

    /// One filter epoch: prediction over the interval, the monitors and the
    /// schedule's plan, the measurement updates the plan allows, full-state
    /// feedback.
    pub fn on_epoch(&mut self, req: &FilterEpoch) -> Result<EpochResult, NavError> {
        let req = &self.with_outstanding(req);
        let t = req.t_s;
        let mut events = Vec::new();
        let mean_snap = NavSnapshot {
            t,
            lat: req.lat,
            lon: req.lon,
            h: req.h,
            v_n: Vector3::from(req.v_n),
            c_b_n: from_row_major(&req.c_b_n_mean),
            f_n: Vector3::from(req.f_n_mean),
            w_ib_b: Vector3::from(req.w_ib_b_mean),
        };
        // The error model (F, Q) takes the interval means of C_b^n and f_n; the
        // measurement models refer to the attitude at t (a 1 s mean lags the
        // heading by K̇/2: 0.09 m/s of transverse log speed in a 1°/s turn).
        let snap =
            NavSnapshot { c_b_n: from_row_major(&req.c_b_n), f_n: Vector3::from(req.f_n), ..mean_snap };
        self.predict(req, &mean_snap, &mut events);
        if let Some(sigma) = req.gap_reset() {
            self.gap_reset(t, sigma, &snap, &mut events);
        }
        let gnss = req.gnss();
        let gnss_ok = match gnss {
            Some(g) if self.icfg.enabled => self.check_gnss(t, g, &snap, &mut events),
            _ => true,
        };
        let (plan, gnss_status) = self.plan_epoch(t, &mut events)?;
        let mask = EstimationMask {
            gyro_drift: plan.mask.gyro_drift,
            accel_bias: plan.mask.accel_bias,
            current: plan.mask.current,
        };
        let (log_meas, log_present) = self.log_measurement_checked(req, &snap, &mut events);
        let mut measurements = self.measurements(req, plan.mode, gnss.filter(|_| gnss_ok), log_meas, &snap);
        let moored = self.moored_epoch(req, &mut events);
        if moored {
            // The position hold holds the height (the height reference is the sea
            // surface's, not the quay's).
            measurements[3] = None;
        }
        for (m, scale) in measurements.iter().flatten() {
            self.update(t, m, *scale, &snap, &mask, &mut events);
        }
        if moored {
            // The position hold at every epoch, GNSS or not: without it the white
            // noise of the fixes reaches the level through the velocity (measured
            // on the PSINS file with 1.5 m fixes: pitch and roll 0.04° off instead
            // of 0.02°, docs/alignment.md "Moored").
            self.moored_updates(t, &snap, &mask, &mut events);
        }
        let (correction, estimates) = self.feedback(req, &plan, &mask, gnss_status, log_present, &mut events);
        Ok(EpochResult { correction, estimates, events })
    }

    /// Count the epoch's measurements and predict the covariance over its interval.
    fn predict(&mut self, req: &FilterEpoch, mean_snap: &NavSnapshot, events: &mut Vec<Event>) {
        let t = req.t_s;
        if let Some(g) = req.gnss() {
            self.counters.gnss_fixes += 1;
            self.last_gnss_t = Some(time_s(&g.header));
        }
        if req.log().is_some() {
            self.counters.log_samples += 1;
            self.last_log_t = Some(t);
        }
        if req.dt_s > 0.0
            && let Err(e) = self.estimator.predict(req.dt_s, mean_snap)
        {
            events.push(Event { t_s: t, kind: "filter_error", detail: e.to_string() });
        }
        if self.counters.epochs == 0 && !self.restored {
            // The navigation start: the first epoch's interval begins at the first
            // IMU sample (FilterEpoch::dt_s).
            self.schedule.set_origin(req.t_s - req.dt_s);
        }
        self.counters.epochs += 1;
    }

    /// The covariance reset of an IMU gap the integrator recovered
    /// (`estimator::covariance_reset`): the level replaced by the re-level's σ
    /// plus the tilt of the residual accelerometer bias (the re-level took the
    /// compensated specific force: δf_N/g tilts φ_E, δf_E/g tilts φ_N, with the
    /// bias covariance carried to ENU by C_b^n), heading, velocity and position
    /// inflated. An event either way; a refused reset leaves P as it was.
    fn gap_reset(&mut self, t: f64, sigma: &[f64; 9], snap: &NavSnapshot, events: &mut Vec<Event>) {
        let p_bias = self.estimator.covariance().fixed_view::<3, 3>(BIAS.idx, BIAS.idx).into_owned();
        let p_f = snap.c_b_n * p_bias * snap.c_b_n.transpose();
        let g = shared_types::earth::gravity(snap.lat, snap.h);
        let mut s = *sigma;
        s[0] = s[0].hypot(p_f[(1, 1)].max(0.0).sqrt() / g);
        s[1] = s[1].hypot(p_f[(0, 0)].max(0.0).sqrt() / g);
        let reset = estimator::covariance_reset::GapReset::from_sigma(&s);
        let applied = reset.map(|r| {
            // On the augmented covariance, so that the split of drift, bias and
            // current into constant and Gauss–Markov parts the filter has learnt
            // is kept (set_state would re-split the totals by the prior).
            let mut p = *self.estimator.augmented_covariance();
            r.apply(&mut p);
            let (x, fed_back) = (*self.estimator.augmented_state(), *self.estimator.markov_feedback());
            self.estimator.set_augmented_state(x, p, fed_back).map_err(|e| e.to_string())
        });
        match applied {
            Ok(Ok(())) => {
                self.resets = self.resets.wrapping_add(1);
                let sg = self.estimator.sigma();
                events.push(Event {
                    t_s: t,
                    kind: "filter_gap_reset",
                    detail: format!(
                        "IMU gap: level 1-sigma {:.4}/{:.4} deg, heading {:.3} deg, position {:.1}/{:.1} m",
                        sg[ATT.at(0)].to_degrees(),
                        sg[ATT.at(1)].to_degrees(),
                        sg[ATT.at(2)].to_degrees(),
                        sg[POS.at(0)],
                        sg[POS.at(1)]
                    ),
                });
            }
            Ok(Err(e)) => {
                events.push(Event { t_s: t, kind: "filter_error", detail: format!("gap reset: {e}") })
            }
            Err(e) => events.push(Event { t_s: t, kind: "filter_error", detail: e.to_string() }),
        }
    }

    /// The moored mode's departure tests at this epoch; whether it is still moored.
    fn moored_epoch(&mut self, req: &FilterEpoch, events: &mut Vec<Event>) -> bool {
        let Some(m) = self.moored.as_mut() else { return false };
        events.extend(m.check(req, req.gnss(), req.log()));
        m.active()
    }

    /// The zero-velocity and position-hold updates of a moored epoch.
    fn moored_updates(&mut self, t: f64, snap: &NavSnapshot, mask: &EstimationMask, events: &mut Vec<Event>) {
        let Some(m) = self.moored.as_mut() else { return };
        for (k, meas) in m.measurements().iter().enumerate() {
            let outcome = self.estimator.update_moored(meas, snap, mask, m.noise());
            m.note(k, &outcome, meas.dof());
            let name = crate::moored::moored_kind_name(k);
            report_outcome(t, name, &outcome, &mut self.counters.gate_rejections, events);
        }
    }

    /// The schedule's plan at `t` (method.md "Estimation schedule") from the GNSS
    /// status and the turn events since the last epoch.
    fn plan_epoch(&mut self, t: f64, events: &mut Vec<Event>) -> Result<(Plan, GnssStatus), NavError> {
        let gnss_available =
            self.have_gnss && self.last_gnss_t.is_some_and(|tg| t - tg <= self.fcfg.gnss_timeout_s);
        let gnss_status = match (gnss_available, self.gnss_integrity.trusted()) {
            (false, _) => GnssStatus::Lost,
            (true, false) => GnssStatus::Untrusted,
            (true, true) => GnssStatus::Usable,
        };
        let plan = self
            .schedule
            .update_with(t, gnss_status, &self.turn_events)
            .map_err(|e| NavError::Config(format!("schedule: {e}")))?;
        self.turn_events.clear();
        self.plan = Some(plan);
        for ev in self.schedule.drain_events() {
            let (kind, detail) = describe_schedule_event(&ev);
            events.push(Event { t_s: t, kind, detail });
        }
        Ok((plan, gnss_status))
    }

    /// The log measurement of the epoch if the log monitor lets it through, and
    /// whether the log is present (a loss and its end are events; the first
    /// sample is not a regained log).
    fn log_measurement_checked(
        &mut self,
        req: &FilterEpoch,
        snap: &NavSnapshot,
        events: &mut Vec<Event>,
    ) -> (Option<(Measurement, f64)>, bool) {
        let t = req.t_s;
        let fcfg = self.fcfg;
        let log = req.log();
        let turning = self.maneuver.is_some_and(|m| {
            m.in_turn() || m.sideslip_rate.abs() > fcfg.sideslip_rate_threshold_dps.to_radians()
        });
        let log_meas = log.map(|l| log_measurement(l, &fcfg, turning));
        let log_ok = match (log, log_meas) {
            (Some(l), Some((m, scale))) if self.icfg.enabled => self.check_log(t, l, &m, scale, snap, events),
            _ => true,
        };
        let log_present = self.last_log_t.is_some_and(|tl| t - tl <= self.icfg.log_timeout_s);
        if log_present != self.log_present && (!log_present || self.log_was_lost) {
            self.log_was_lost = !log_present;
            events.push(Event {
                t_s: t,
                kind: if log_present { "log_regained" } else { "log_lost" },
                detail: format!("last sample at {:.2} s", self.last_log_t.unwrap_or(f64::NAN)),
            });
        }
        self.log_present = log_present;
        (log_meas.filter(|_| log_ok), log_present)
    }

    /// The updates the plan allows at this epoch, in order: GNSS position, GNSS
    /// velocity, log, height (method.md eq. 3, 4).
    fn measurements(
        &self,
        req: &FilterEpoch,
        mode: PlanMode,
        gnss: Option<&GnssFix>,
        log_meas: Option<(Measurement, f64)>,
        snap: &NavSnapshot,
    ) -> [Option<(Measurement, f64)>; 4] {
        let t = req.t_s;
        let h_ref = self.h_ref;
        let mut measurements: [Option<(Measurement, f64)>; 4] = [None, None, None, None];
        match mode {
            PlanMode::Observation => {
                if let Some(g) = gnss {
                    // A fix older than the nav time by up to one IMU interval: moved
                    // forward along its own velocity (gnss_measurements).
                    let (pos, vel) = gnss_measurements(g, time_s(&g.header), t, snap);
                    measurements[0] = Some((pos, 1.0));
                    // Position-only fix (no speed and course): no velocity update.
                    measurements[1] = vel.map(|v| (v, 1.0));
                    if !g.has_height() {
                        // No GNSS height: the vertical stays on the height reference
                        // (method.md eq. 4), the position update is horizontal.
                        measurements[3] = Some((Measurement::Height { h_ref }, 1.0));
                    }
                }
                // GNSS minus log is the current: learning it now hands the autonomous
                // phase a known current instead of its prior σ.
                if self.fcfg.log_in_observation {
                    measurements[2] = log_meas;
                }
            }
            PlanMode::Autonomous => {
                measurements[2] = log_meas;
                measurements[3] = Some((Measurement::Height { h_ref }, 1.0));
            }
        }
        if req.gnss().is_none() && req.log().is_none() {
            // A periodic epoch in a gap: keep the vertical channel referenced.
            measurements[3] = Some((Measurement::Height { h_ref }, 1.0));
        }
        measurements
    }

    /// One measurement update through its χ² gate; NIS counted, rejections events.
    fn update(
        &mut self,
        t: f64,
        m: &Measurement,
        scale: f64,
        snap: &NavSnapshot,
        mask: &EstimationMask,
        events: &mut Vec<Event>,
    ) {
        let outcome = self.estimator.update_scaled(m, snap, mask, scale);
        if let UpdateOutcome::Accepted { nis, .. } | UpdateOutcome::Rejected { nis, .. } = outcome {
            let n = &mut self.counters.nis[kind_index(m.kind())];
            n.sum += nis;
            n.count += 1;
            n.dof_sum += m.dof() as u64;
        }
        report_outcome(t, kind_name(m.kind()), &outcome, &mut self.counters.gate_rejections, events);
    }

    /// Full-state feedback (method.md): the integrator takes the navigation
    /// errors and the sensor errors; the filter's estimate restarts from zero.
    /// The aiding mode of the correction follows the plan and the log's state.
    fn feedback(
        &mut self,
        req: &FilterEpoch,
        plan: &Plan,
        mask: &EstimationMask,
        gnss_status: GnssStatus,
        log_present: bool,
        events: &mut Vec<Event>,
    ) -> (Correction, Estimates) {
        let t = req.t_s;
        let c = self.estimator.take_correction();
        let drift: [f64; 3] = (Vector3::from(req.gyro_drift_b) + c.gyro_drift_b).into();
        let bias: [f64; 3] = (Vector3::from(req.accel_bias_b) + c.accel_bias_b).into();
        let log_usable = log_present && self.log_integrity.trusted();
        let why = format!(
            "gnss={gnss_status:?} log={}",
            match (log_present, self.log_integrity.trusted()) {
                (false, _) => "lost",
                (true, false) => "isolated",
                (true, true) => "ok",
            }
        );
        let moored = self.moored.as_ref().is_some_and(crate::moored::MooredHold::active);
        let (aiding, mode_event) =
            self.modes.update_moored(t, moored, plan.mode == PlanMode::Observation, log_usable, &why);
        events.extend(mode_event);
        // With integrity off no monitor can declare the log unusable, so
        // autonomous mode is log mode (docs/nav-toml.md, `[integrity] enabled`).
        let aiding = if self.icfg.enabled || aiding != Aiding::FreeInertial {
            aiding.aiding_mode()
        } else {
            AidingMode::Autonomous
        };
        let sg = self.estimator.sigma();
        let mut correction = Correction {
            phi_n: c.phi_n.into(),
            dv_n: c.dv_n.into(),
            d_lat: c.d_lat,
            d_lon: c.d_lon,
            d_h: c.d_h,
            gyro_drift_b: drift,
            accel_bias_b: bias,
            sigma_heading: sg[ATT.at(2)],
            sigma_level_n: [sg[ATT.at(0)], sg[ATT.at(1)]],
            sigma_pos_n: [sg[POS.at(0)], sg[POS.at(1)], sg[POS.at(2)]],
            ..Correction::zero(
                Header {
                    sensor_time_ns: req.header.sensor_time_ns,
                    sequence: self.sequence,
                    reset_counter: self.resets,
                    ..Header::default()
                },
                req.nav_sequence,
            )
        };
        correction.set_aiding(aiding);
        if frozen(&mask.gyro_drift, &mask.accel_bias) {
            correction.header.set(Correction::SENSOR_ERRORS_FROZEN, true);
        }
        let estimates = self.estimates_now(req.header.sensor_time_ns, drift, bias, aiding);
        self.outstanding.push_back(correction);
        self.sequence += 1;
        (correction, estimates)
    }
}

impl EstimatorNode {
    /// Run the GNSS monitor on a fix; events for rejections and trust changes.
    /// Returns whether the fix may reach the filter.
    fn check_gnss(
        &mut self,
        t: f64,
        g: &shared_types::messages::GnssFix,
        snap: &NavSnapshot,
        events: &mut Vec<Event>,
    ) -> bool {
        let fix_t = time_s(&g.header);
        let (pos, vel) = gnss_measurements(g, fix_t, t, snap);
        let c = self.gnss_integrity.check(t, fix_t, &pos, vel.as_ref(), &self.estimator, snap);
        if let GnssVerdict::Reject(r) = c.verdict {
            self.counters.gnss_integrity_rejections += 1;
            // While GNSS is untrusted every fix is rejected: the untrusted event said
            // so once (counted, not logged per fix).
            let report = self.gnss_integrity.trusted() || c.change.is_some();
            match r {
                _ if !report => {}
                GnssRejection::Stale { since_previous_s, age_s } => events.push(Event {
                    t_s: t,
                    kind: "gnss_stale",
                    detail: format!(
                        "fix_t_s={fix_t:.3} since_previous_s={since_previous_s:.3} age_s={age_s:.3}"
                    ),
                }),
                GnssRejection::Jump { nis_pos, nis_vel } => events.push(Event {
                    t_s: t,
                    kind: "gnss_jump",
                    detail: format!(
                        "nis_pos={nis_pos:.1} nis_vel={nis_vel:.1} threshold={:.1}",
                        self.icfg.gnss_jump_nis
                    ),
                }),
                GnssRejection::Untrusted => {}
            }
        }
        match c.change {
            Some(GnssTrustChange::Untrusted(reason)) => {
                self.counters.gnss_untrusted += 1;
                let detail = match reason {
                    UntrustReason::Window { nis_sum, threshold, fixes } => {
                        format!("window nis_sum={nis_sum:.1} threshold={threshold:.1} fixes={fixes}")
                    }
                    UntrustReason::Jumps { count } => format!("jumps count={count}"),
                    UntrustReason::Stale { count } => format!("stale count={count}"),
                };
                events.push(Event { t_s: t, kind: "gnss_untrusted", detail });
            }
            Some(GnssTrustChange::Trusted { consistent_s }) => events.push(Event {
                t_s: t,
                kind: "gnss_trusted",
                detail: format!("consistent_s={consistent_s:.1}"),
            }),
            None => {}
        }
        c.verdict == GnssVerdict::Accept
    }

    /// Run the log monitor on a sample; events for isolation and restoration.
    fn check_log(
        &mut self,
        t: f64,
        l: &LogSpeed,
        m: &Measurement,
        scale: f64,
        snap: &NavSnapshot,
        events: &mut Vec<Event>,
    ) -> bool {
        let v_trans = l.v_trans.is_finite().then_some(l.v_trans);
        let c = self.log_integrity.check(t, l.v_long, v_trans, m, scale, &self.estimator, snap);
        match c.change {
            Some(LogChange::Isolated(f)) => {
                self.counters.log_isolations += 1;
                events.push(Event {
                    t_s: t,
                    kind: "log_isolated",
                    detail: format!("{f:?}").replace(',', ";"),
                });
            }
            Some(LogChange::Restored { consistent_s }) => events.push(Event {
                t_s: t,
                kind: "log_restored",
                detail: format!("consistent_s={consistent_s:.1}"),
            }),
            None => {}
        }
        c.accept
    }
}

/// No drift and no bias component may be corrected (method.md: frozen between windows).
fn frozen(drift: &[bool; 3], bias: &[bool; 3]) -> bool {
    !drift.iter().chain(bias).any(|&b| b)
}

/// The log measurement of one sample and its R scale (docs/decisions.md,
/// "One-component log").
fn log_measurement(l: &LogSpeed, fcfg: &FilterConfig, turning: bool) -> (Measurement, f64) {
    let v_trans = l.v_trans.is_finite().then_some(l.v_trans);
    match (v_trans, fcfg.one_component_log) {
        (Some(v_trans), _) if fcfg.use_log_transverse => {
            (Measurement::LogTwoComponent { v_long: l.v_long, v_trans }, 1.0)
        }
        // The bow component of the water velocity is what the log measures,
        // whatever the drift angle: exact through a turn, no de-weighting.
        (_, OneComponentLog::LongitudinalOnly) => (Measurement::LogOneComponent { v_long: l.v_long }, 1.0),
        // method.md eq. 3: the water velocity taken along the heading, i.e. a zero
        // transverse speed through the water is part of the measurement. The
        // sideslip of a turn (up to 6°) makes that wrong, so the update is
        // de-weighted while turning.
        (_, OneComponentLog::ZeroTransverse) => (
            Measurement::LogTwoComponent { v_long: l.v_long, v_trans: 0.0 },
            if turning { fcfg.log_turn_noise_scale } else { 1.0 },
        ),
    }
}

pub fn describe_schedule_event(ev: &ScheduleEvent) -> (&'static str, String) {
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

/// The event of an update that was not accepted (`gate_rejected`, counted;
/// `measurement_skipped`; `filter_error`), named `name`: one rule for the
/// GNSS/log/height updates and the moored ones.
fn report_outcome(
    t: f64,
    name: &str,
    outcome: &UpdateOutcome,
    gate_rejections: &mut u64,
    events: &mut Vec<Event>,
) {
    match outcome {
        UpdateOutcome::Accepted { .. } => {}
        UpdateOutcome::Rejected { nis, threshold } => {
            *gate_rejections += 1;
            events.push(Event {
                t_s: t,
                kind: "gate_rejected",
                detail: format!("{name} nis={nis:.1} threshold={threshold:.1}"),
            });
        }
        UpdateOutcome::Skipped(r) => {
            events.push(Event { t_s: t, kind: "measurement_skipped", detail: format!("{name} {r:?}") });
        }
        UpdateOutcome::Failed(e) => {
            events.push(Event { t_s: t, kind: "filter_error", detail: e.to_string() });
        }
    }
}
