//! The alignment phase of a run (`[initial] align = "quay" | "sea"`,
//! docs/alignment.md): the leading IMU rows (and, at sea, the GNSS fixes) go to the
//! `alignment` crate until its σ criteria are met; the navigation then starts from
//! the aligned state at that IMU row. With `align = "given"` nothing here runs and
//! a run is unchanged.
//!
//! Hand-over: the aligned position, velocity and attitude become the `[initial]` of
//! the navigation, and the alignment filter's drift/bias estimates and its whole
//! covariance become the navigation filter's start ([`AlignedStart::handover`],
//! `EstimatorNode::take_over`): the same 17 states, so the heading–east-drift
//! correlation of gyrocompassing is kept (without it the heading wandered by
//! 0.08° after the hand-over at sea — docs/alignment.md).

use std::collections::VecDeque;

use alignment::{
    AlignError, AlignPhase, AlignStatus, Fix, Handover, QuayAlignment, QuayConfig, SeaAlignment,
};
use integrator::ImuIncrement;
use nalgebra::Vector3;
use recording::{GnssRow, ImuRow};
use shared_types::messages::{GnssFix, ImuSample, LogSpeed};
use shared_types::units::DEG;

use crate::config::{AlignMode, InitialConfig, RunConfig};
use crate::outputs::Event;

/// Why the alignment phase failed.
#[derive(Debug, thiserror::Error)]
pub enum AlignPhaseError {
    /// The alignment library refused a sample or a configuration.
    #[error("alignment at t = {t_s} s: {source}")]
    Align {
        /// Time of the IMU row.
        t_s: f64,
        /// Why.
        source: AlignError,
    },
    /// The estimator configuration of `nav.toml` is invalid.
    #[error("alignment: [estimator]: {0}")]
    Config(#[from] estimator::ConfigError),
    /// An alignment without a position in `[initial]` and without GNSS.
    #[error(
        "[initial] align = \"{0}\" without lat_deg, lon_deg, h_m needs a GNSS receiver for the \
         position (none is configured): give the position in nav.toml"
    )]
    NoPosition(&'static str),
    /// The data ended before a GNSS fix gave the position (or decided `auto`).
    #[error(
        "alignment did not start: no valid GNSS fix by t = {t_s} s to give the position \
         (or, with align = \"auto\", to tell a ship at rest from one under way)"
    )]
    NoFix {
        /// Last IMU time.
        t_s: f64,
    },
    /// The IMU rows ended before the σ criteria were met.
    #[error(
        "alignment did not finish: the IMU data ended at t = {t_s} s in phase {phase:?} \
         (heading σ {sigma_heading_deg:.3}°; criteria: docs/alignment.md)"
    )]
    NotFinished {
        /// Last IMU time.
        t_s: f64,
        /// Phase reached.
        phase: AlignPhase,
        /// Heading σ reached \[deg\].
        sigma_heading_deg: f64,
    },
}

/// The aligned start of the navigation.
#[derive(Debug, Clone, Copy)]
pub struct AlignedStart {
    /// Time of the IMU row the navigation starts at \[s\].
    pub t_s: f64,
    /// The state at that row (`align = "given"`).
    pub initial: InitialConfig,
    /// The final alignment status.
    pub status: AlignStatus,
    /// The alignment filter's sensor-error estimates and covariance.
    pub handover: Handover,
}

impl AlignedStart {
    /// 1σ of the aligned attitude `[φ_E, φ_N, φ_U]` \[deg\] (the navigation filter's
    /// initial attitude σ).
    #[must_use]
    pub fn attitude_sigma_deg(&self) -> [f64; 3] {
        let s = &self.status;
        [s.sigma_level[0] / DEG, s.sigma_level[1] / DEG, s.sigma_heading / DEG]
    }

    /// The `aligned` event for `events.csv`.
    #[must_use]
    pub fn event(&self, mode: AlignMode) -> Event {
        let i = &self.initial;
        Event {
            t_s: self.t_s,
            kind: "aligned",
            detail: format!(
                "{mode:?} heading_deg={:.4} pitch_deg={:.4} roll_deg={:.4} sigma_heading_deg={:.4} sigma_level_deg={:.4};{:.4}",
                i.heading_deg,
                i.pitch_deg,
                i.roll_deg,
                self.status.sigma_heading / DEG,
                self.status.sigma_level[0] / DEG,
                self.status.sigma_level[1] / DEG
            ),
        }
    }
}

#[derive(Debug)]
enum Engine {
    Quay(Box<QuayAlignment>),
    Sea(Box<SeaAlignment>),
}

/// Where the position of an alignment came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PositionSource {
    /// `[initial]` lat_deg, lon_deg, h_m.
    Config,
    /// The first valid GNSS fix, of time `t_s`.
    Gnss {
        /// The fix's time \[s\].
        t_s: f64,
    },
}

/// How long `align = "auto"` waits at the start for a GNSS fix to tell a ship
/// at rest from one under way before it aligns at the quay at the configured
/// position \[s\] (a receiver that is on has a fix within seconds; one that has none
/// after this long is not a reason to delay the alignment).
pub const AUTO_GNSS_WAIT_S: f64 = 30.0;

/// A fix gives the position when its σ (if it has one) is at most this \[m\]
/// (`auto` takes a fix slower than `[moored] departure_speed_mps` as at rest).
pub const MAX_POSITION_FIX_SIGMA_M: f64 = 30.0;

/// The alignment phase, fed like the navigator (GNSS rows queued, then the IMU row).
#[derive(Debug)]
pub struct AlignmentPhase {
    /// `Auto` until decided, then `Quay` or `Sea`.
    mode: AlignMode,
    config: QuayConfig,
    engine: Option<Engine>,
    pending: Vec<Fix>,
    last: Option<(f64, AlignStatus)>,
    /// Where the position came from, once known.
    position: Option<PositionSource>,
    /// The run's configuration (the engine's is made from it once the mode and
    /// the position are known).
    cfg: RunConfig,
    /// Speed over ground that counts as under way (`auto`) \[m/s\].
    underway_mps: f64,
    /// The first fix with a valid position: gives a missing position.
    first_fix: Option<(f64, Fix)>,
    /// The first fix that also has a velocity: decides `auto`.
    first_velocity_fix: Option<(f64, Fix)>,
    /// Time of the first IMU row.
    t_first: Option<f64>,
    /// Events for the run's `events.csv` (position source, auto decision).
    events: Vec<Event>,
}

impl AlignmentPhase {
    /// The phase for `cfg`, or `None` with `align = "given"`; `have_gnss`: a GNSS
    /// receiver is configured (it may give the position and decide `auto`).
    ///
    /// # Errors
    /// An invalid `[estimator]`; no position and no GNSS.
    pub fn new(cfg: &RunConfig, have_gnss: bool) -> Result<Option<Self>, AlignPhaseError> {
        let i = &cfg.initial;
        if i.align == AlignMode::Given {
            return Ok(None);
        }
        if !i.position_known() && !have_gnss {
            return Err(AlignPhaseError::NoPosition(i.align.name()));
        }
        let (lat, lon, h) =
            if i.position_known() { (i.lat_deg * DEG, i.lon_deg * DEG, i.h_m) } else { (0.0, 0.0, 0.0) };
        let config = Self::engine_config(cfg, AlignMode::Quay, lat, lon, h)?;
        // Without GNSS, `auto` can only be at rest: the quay.
        let mode = if i.align == AlignMode::Auto && !have_gnss { AlignMode::Quay } else { i.align };
        let mut events = Vec::new();
        if mode != i.align {
            events.push(Event {
                t_s: f64::NAN,
                kind: "align_mode",
                detail: "auto -> quay: no GNSS configured, the ship is taken to be at rest".into(),
            });
        }
        Ok(Some(Self {
            mode,
            config,
            engine: None,
            pending: Vec::new(),
            last: None,
            position: i.position_known().then_some(PositionSource::Config),
            cfg: cfg.clone(),
            underway_mps: cfg.moored.departure_speed_mps,
            first_fix: None,
            first_velocity_fix: None,
            t_first: None,
            events,
        }))
    }

    /// The alignment library's configuration for `mode` at `(lat, lon, h)`: the
    /// run's own filter priors and noises, the alignment's attitude, velocity and
    /// position σ (the coarse result's accuracy, at rest / the fix).
    fn engine_config(
        cfg: &RunConfig,
        mode: AlignMode,
        lat: f64,
        lon: f64,
        h: f64,
    ) -> Result<QuayConfig, AlignPhaseError> {
        let mut config = match mode {
            AlignMode::Sea => QuayConfig::sea_gnss(lat, lon),
            _ => QuayConfig::paper_imu(lat, lon, h),
        };
        let run_filter = cfg.estimator.to_config()?;
        let s0 = config.filter.initial_sigma;
        config.filter = run_filter;
        config.filter.initial_sigma.attitude_rad = s0.attitude_rad;
        config.filter.initial_sigma.velocity_mps = s0.velocity_mps;
        config.filter.initial_sigma.position_m = s0.position_m;
        config.mounting = cfg.imu.mounting();
        Ok(config)
    }

    /// Events since the last call (the position's source, `auto`'s decision);
    /// an event without a time (NaN) belongs to the first IMU row.
    pub fn take_events(&mut self) -> Vec<Event> {
        std::mem::take(&mut self.events)
    }

    /// Where the position came from, once known.
    #[must_use]
    pub fn position_source(&self) -> Option<PositionSource> {
        self.position
    }

    /// The mode.
    #[must_use]
    pub fn mode(&self) -> AlignMode {
        self.mode
    }

    /// The latest status (`None` before the second IMU sample).
    #[must_use]
    pub fn status(&self) -> Option<AlignStatus> {
        self.last.map(|(_, s)| s)
    }

    /// Queue a GNSS fix message (the daemons' input; `sinsctl run` converts its rows
    /// to messages first, `pipeline::convert`, so both paths align on the same bits).
    pub fn push_gnss_fix(&mut self, fix: &GnssFix) {
        self.push_gnss(&crate::convert::gnss_row(fix));
    }

    /// One IMU sample message: [`Self::on_imu`] on its row (times from the message's
    /// nanoseconds, as the navigation nodes read them).
    pub fn on_imu_sample(&mut self, s: &ImuSample) -> Result<Option<AlignedStart>, AlignPhaseError> {
        self.on_imu(&crate::convert::imu_row(s))
    }

    /// Queue a GNSS row (used at sea at the next IMU row; at the quay only the
    /// first valid fix, for a position `[initial]` does not give and for `auto`).
    pub fn push_gnss(&mut self, row: &GnssRow) {
        // A fix gives the position when its latitude and longitude are valid; a
        // receiver that reports no height (GLL, RMC-only, a blank GGA altitude:
        // docs/nmea.md) gives the height reference of `[vertical]`, the height the
        // filter holds a ship at anyway. Only a fix with a velocity can tell `auto`
        // whether the ship is under way, and only such a fix feeds the sea
        // alignment (its velocity is the alignment's measurement).
        let position_ok = row.lat_deg.is_finite()
            && row.lon_deg.is_finite()
            && row.lat_deg.abs() <= 89.0
            && row.sigma_pos_m.is_none_or(|s| s.is_finite() && s <= MAX_POSITION_FIX_SIGMA_M);
        if !position_ok {
            return;
        }
        let h = if row.h_m.is_finite() { row.h_m } else { self.cfg.vertical.h_ref_m };
        let fix =
            Fix { lat: row.lat_deg * DEG, lon: row.lon_deg * DEG, h, v_n: Vector3::from(row.v_enu_mps) };
        if self.first_fix.is_none() {
            self.first_fix = Some((row.t_s, fix));
        }
        let has_velocity = row.v_enu_mps[0].is_finite() && row.v_enu_mps[1].is_finite();
        if has_velocity && self.first_velocity_fix.is_none() {
            self.first_velocity_fix = Some((row.t_s, fix));
        }
        if self.mode == AlignMode::Sea && has_velocity && row.h_m.is_finite() {
            self.pending.push(fix);
        }
    }

    /// Decide what the start waits for: `auto`'s choice and a missing position
    /// from the first fix. `true` when the alignment can start at `t`.
    fn ready(&mut self, t: f64, cfg_position: (f64, f64, f64)) -> bool {
        let first = self.first_fix;
        if self.mode == AlignMode::Auto {
            let waited = self.t_first.is_some_and(|t0| t - t0 >= AUTO_GNSS_WAIT_S);
            match self.first_velocity_fix {
                Some((tf, f)) => {
                    let sog = f.v_n.x.hypot(f.v_n.y);
                    let underway = sog >= self.underway_mps;
                    self.mode = if underway { AlignMode::Sea } else { AlignMode::Quay };
                    if underway {
                        self.pending.push(f);
                    }
                    self.events.push(Event {
                        t_s: t,
                        kind: "align_mode",
                        detail: format!(
                            "auto -> {}: GNSS speed over ground {sog:.2} m/s at t_s={tf:.3} ({} {:.2} m/s)",
                            self.mode.name(),
                            if underway { "at or above" } else { "below" },
                            self.underway_mps
                        ),
                    });
                }
                None if waited && (self.position.is_some() || first.is_some()) => {
                    self.mode = AlignMode::Quay;
                    self.events.push(Event {
                        t_s: t,
                        kind: "align_mode",
                        detail: format!(
                            "auto -> quay: no GNSS fix with a velocity in the first {AUTO_GNSS_WAIT_S:.0} s, the ship is taken to be at rest"
                        ),
                    });
                }
                None => return false,
            }
        }
        if self.position.is_none() {
            let Some((tf, f)) = first else { return false };
            self.position = Some(PositionSource::Gnss { t_s: tf });
            self.config.lat = f.lat;
            self.config.lon = f.lon;
            self.config.h = f.h;
            self.events.push(Event {
                t_s: t,
                kind: "position_source",
                detail: format!(
                    "gnss fix t_s={tf:.3} lat_deg={:.7} lon_deg={:.7} h_m={:.2}",
                    f.lat / DEG,
                    f.lon / DEG,
                    f.h
                ),
            });
        } else if self.position == Some(PositionSource::Config) && self.engine.is_none() {
            let (lat, lon, h) = cfg_position;
            self.events.push(Event {
                t_s: t,
                kind: "position_source",
                detail: format!("config lat_deg={lat:.7} lon_deg={lon:.7} h_m={h:.2}"),
            });
        }
        true
    }

    /// One IMU row; `Some` when aligned at this row (the navigation starts here).
    pub fn on_imu(&mut self, row: &ImuRow) -> Result<Option<AlignedStart>, AlignPhaseError> {
        let t = row.t_s;
        let err = |source| AlignPhaseError::Align { t_s: t, source };
        self.t_first.get_or_insert(t);
        for e in &mut self.events {
            if e.t_s.is_nan() {
                e.t_s = t;
            }
        }
        if self.engine.is_none() {
            let cfg_position = (self.config.lat / DEG, self.config.lon / DEG, self.config.h);
            if !self.ready(t, cfg_position) {
                // Waiting for the first fix: the samples before it are not used.
                return Ok(None);
            }
            // The engine for the decided mode at the known position.
            let (lat, lon, h) = (self.config.lat, self.config.lon, self.config.h);
            self.config = Self::engine_config(&self.cfg, self.mode, lat, lon, h)?;
        }
        let Some(engine) = self.engine.as_mut() else {
            // The first row starts the alignment (its increments are not used, as
            // the navigator does with the first row).
            let mut e = match self.mode {
                AlignMode::Sea => Engine::Sea(Box::new(SeaAlignment::new(self.config, t))),
                _ => Engine::Quay(Box::new(QuayAlignment::new(self.config, t))),
            };
            if let Engine::Sea(s) = &mut e {
                for f in self.pending.drain(..) {
                    s.gnss(&f).map_err(err)?;
                }
            }
            self.engine = Some(e);
            return Ok(None);
        };
        let imu =
            ImuIncrement { t, dtheta_b: Vector3::from(row.dtheta_rad), dv_b: Vector3::from(row.dv_mps) };
        let status = match engine {
            Engine::Quay(q) => q.push(&imu).map_err(err)?,
            Engine::Sea(s) => {
                s.push(&imu).map_err(err)?;
                // A fix is used at the first IMU row at or after its time (as in
                // navigation), i.e. up to one IMU interval late.
                let mut st = None;
                for f in self.pending.drain(..) {
                    st = Some(s.gnss(&f).map_err(err)?);
                }
                st
            }
        };
        let Some(st) = status else { return Ok(None) };
        self.last = Some((t, st));
        if st.phase != AlignPhase::Aligned {
            return Ok(None);
        }
        let fine = match engine {
            Engine::Quay(q) => q.fine(),
            Engine::Sea(s) => s.fine(),
        };
        let Some(f) = fine else { return Ok(None) };
        let sol = f.solution();
        let a = f.ship_attitude();
        let initial = InitialConfig {
            lat_deg: sol.lat / DEG,
            lon_deg: sol.lon / DEG,
            h_m: sol.h,
            heading_deg: a.heading / DEG,
            pitch_deg: a.pitch / DEG,
            roll_deg: a.roll / DEG,
            ve_mps: sol.v_n.x,
            vn_mps: sol.v_n.y,
            vu_mps: sol.v_n.z,
            // How it was aligned: `Quay` starts moored (`RunConfig::may_moor`).
            align: self.mode,
        };
        Ok(Some(AlignedStart { t_s: t, initial, status: st, handover: f.handover() }))
    }

    /// The error for data that ended before the alignment finished.
    #[must_use]
    pub fn not_finished(&self) -> AlignPhaseError {
        if self.engine.is_none() {
            return AlignPhaseError::NoFix { t_s: self.t_first.unwrap_or(f64::NAN) };
        }
        let (t_s, st) = self.last.unwrap_or((
            f64::NAN,
            AlignStatus {
                phase: AlignPhase::Coarse,
                t: f64::NAN,
                sigma_heading: f64::INFINITY,
                sigma_level: [f64::INFINITY; 2],
            },
        ));
        AlignPhaseError::NotFinished { t_s, phase: st.phase, sigma_heading_deg: st.sigma_heading / DEG }
    }
}

/// The alignment stage of a run, as the in-process navigator and the integrator
/// daemon both drive it: the measurements that arrive while aligning, the
/// alignment, and the hand-over to the navigation. GNSS fixes go to the
/// alignment at the first IMU sample at or after their time (`crate::merge`);
/// those not yet due when it finishes, and every log sample, go to the
/// navigation ([`NavigationStart`]).
#[derive(Debug)]
pub struct AlignmentStage {
    phase: AlignmentPhase,
    /// The run's configuration; the aligned state replaces its `[initial]`.
    cfg: RunConfig,
    /// GNSS fixes not yet due at the last IMU sample.
    gnss: VecDeque<GnssFix>,
    /// Log samples received while aligning.
    log: Vec<LogSpeed>,
}

/// Where the navigation starts after the alignment.
#[derive(Debug, Clone)]
pub struct NavigationStart {
    /// The navigation's configuration: `[initial]` is the aligned state, and the
    /// filter's initial attitude σ is the aligned attitude's σ (not the
    /// `[estimator]` prior: with a 1° heading prior the filter re-learns the
    /// heading from GNSS and wanders by up to 1.6° for minutes, moored case of
    /// docs/alignment.md).
    pub cfg: RunConfig,
    /// How it was aligned (`quay` or `sea`).
    pub mode: AlignMode,
    /// Where the position came from.
    pub position: PositionSource,
    /// The navigation starts moored (a quay alignment, `[moored] enabled`):
    /// zero-velocity and position-hold updates at the aligned position until the
    /// ship leaves (docs/alignment.md, "Moored").
    pub moored: bool,
    /// The aligned start (time, state, status, the alignment filter's estimates
    /// and covariance, which the navigation filter takes over).
    pub start: AlignedStart,
    /// GNSS fixes not yet due at the aligned sample, for the navigation.
    pub gnss: Vec<GnssFix>,
    /// Log samples received while aligning (the navigation counts those older
    /// than its first sample as unusable).
    pub log: Vec<LogSpeed>,
}

impl AlignmentStage {
    /// The stage for `cfg`, or `None` with `align = "given"`; `have_gnss`: a GNSS
    /// receiver is configured.
    ///
    /// # Errors
    /// An invalid `[estimator]` section (the alignment filter uses its noises); an
    /// alignment without a position and without GNSS.
    pub fn new(cfg: &RunConfig, have_gnss: bool) -> Result<Option<Self>, AlignPhaseError> {
        Ok(AlignmentPhase::new(cfg, have_gnss)?.map(|phase| Self {
            phase,
            cfg: cfg.clone(),
            gnss: VecDeque::new(),
            log: Vec::new(),
        }))
    }

    /// The alignment (mode, status).
    #[must_use]
    pub fn phase(&self) -> &AlignmentPhase {
        &self.phase
    }

    /// Events of the alignment so far (position source, `auto`'s decision).
    pub fn take_events(&mut self) -> Vec<Event> {
        self.phase.take_events()
    }

    /// A GNSS fix received.
    pub fn push_gnss(&mut self, fix: GnssFix) {
        self.gnss.push_back(fix);
    }

    /// A log sample received.
    pub fn push_log(&mut self, log: LogSpeed) {
        self.log.push(log);
    }

    /// One IMU sample, after the fixes due at it; `Some` when aligned at this
    /// sample: the navigation starts with it.
    ///
    /// # Errors
    /// The alignment refused the sample (the stage is unchanged and can go on).
    pub fn on_imu(&mut self, s: &ImuSample) -> Result<Option<NavigationStart>, AlignPhaseError> {
        let t = s.header.sensor_time_ns;
        while let Some(g) = self.gnss.pop_front_if(|g| crate::merge::due_ns(g.header.sensor_time_ns, t)) {
            self.phase.push_gnss_fix(&g);
        }
        let Some(start) = self.phase.on_imu_sample(s)? else { return Ok(None) };
        let mut cfg = self.cfg.clone();
        cfg.initial = start.initial;
        cfg.estimator.initial_attitude_sigma_deg = start.attitude_sigma_deg();
        let mode = self.phase.mode();
        Ok(Some(NavigationStart {
            moored: mode == AlignMode::Quay && cfg.moored.enabled,
            position: self.phase.position_source().unwrap_or(PositionSource::Config),
            cfg,
            mode,
            start,
            gnss: self.gnss.drain(..).collect(),
            log: std::mem::take(&mut self.log),
        }))
    }
}
