//! What the page shows, as a pure state machine over the messages: the newest
//! solution, maneuver state, estimates, advice and log speed, each daemon's
//! health, the alarms (IMO A.821 / ISO 22090 sense: heading or attitude invalid,
//! degraded, sensor lost) with the events they raise and clear, and one hour
//! of σ and drift history. [`Board::snapshot`] is the JSON of `/api/state` and
//! of each SSE update; [`Board::history_json`] that of `/api/history`.
//!
//! No I/O and no clock: every call gets the time ([`Now`]), so the tests drive it
//! with the times they choose.

use std::collections::VecDeque;

use serde::Serialize;
use shared_types::messages::{
    Advice, AidingMode, Estimates, Health, LogSpeed, ManeuverState, NavMode, NavState, TIME_NONE_NS,
    TurnEventKind, TurnSense,
};

/// The six daemons of the system: always listed, "not running" until they report.
pub const EXPECTED: [&str; 6] = sinsd::system::launch::DAEMONS;

/// Seconds of sensor time the history keeps (the plot's last hour).
pub const HISTORY_S: f64 = 3600.0;
/// One history point per this much sensor time [s].
pub const HISTORY_STEP_S: f64 = 1.0;
/// Events kept for the page.
pub const EVENTS_KEPT: usize = 50;

const NS: f64 = 1e9;
/// rad/s → °/h.
const RAD_S_TO_DEG_H: f64 = 180.0 / std::f64::consts::PI * 3600.0;
/// m/s² → µg (standard gravity 9.80665 m/s², as the project's reports).
const MPS2_TO_UG: f64 = 1e6 / 9.80665;
/// m/s → knots (1852 m / 3600 s).
const MPS_TO_KN: f64 = 3600.0 / 1852.0;

/// The time of a call: monotonic for ages, UTC for the event list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Now {
    /// CLOCK_MONOTONIC [ns] (the clock of `Header::publish_time_ns`).
    pub mono_ns: i64,
    /// UTC [ms since 1970].
    pub wall_ms: i64,
}

impl Now {
    /// The clocks now.
    #[must_use]
    pub fn read() -> Self {
        let wall_ms = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| i64::try_from(d.as_millis()).unwrap_or(i64::MAX));
        Self { mono_ns: runtime::clock::monotonic_ns(), wall_ms }
    }
}

/// Severity, in the bridge alert sense (IMO MSC.302(87)): an alarm needs action
/// now, a warning attention, a caution is information that matters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// Immediate attention (heading invalid, sensor lost).
    Alarm,
    /// Degraded (a stale input, a large σ, an invalid position).
    Warning,
    /// Information (aligning, autonomous mode).
    Caution,
    /// A plain event (turn, mode change).
    Info,
}

/// An active alarm.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alarm {
    /// Stable id (`sensor-lost:sinsd-gnss`).
    pub id: String,
    /// Severity.
    pub severity: Severity,
    /// What the page shows.
    pub text: String,
    /// Raised at [UTC ms].
    pub since_ms: i64,
}

/// One line of the event list.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// Counts up from 1.
    pub seq: u64,
    /// When the daemon saw it [UTC ms].
    pub wall_ms: i64,
    /// Sensor time of the message that caused it [s], if any.
    pub t_s: Option<f64>,
    /// Severity.
    pub severity: Severity,
    /// Text.
    pub text: String,
}

/// One daemon's row.
#[derive(Debug, Clone)]
struct DaemonRow {
    name: String,
    health: Option<Health>,
    seen_ns: i64,
    pids: Vec<u32>,
    restarts: u32,
}

/// The JSON of one daemon's health.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DaemonJson {
    /// Name.
    pub name: String,
    /// `ok`, `stale` (no report for `stale_after_s`), `input stale`, `degraded`,
    /// `stopped` (its last report said STOPPING), `not running` (never reported).
    pub state: &'static str,
    /// Process id.
    pub pid: Option<u32>,
    /// Restarts seen (a new pid under the same name).
    pub restarts: u32,
    /// Age of its last report [s].
    pub age_s: Option<f64>,
    /// Uptime [s].
    pub uptime_s: Option<f64>,
    /// Input rate [Hz].
    pub in_hz: Option<f64>,
    /// Output rate [Hz].
    pub out_hz: Option<f64>,
    /// Inputs lost or refused since start.
    pub drops: Option<u64>,
    /// Measurements rejected by the gates since start.
    pub gated: Option<u64>,
    /// Its last error text (empty: none).
    pub last_error: String,
}

/// The solution, in the units the bridge reads.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NavJson {
    /// Sensor time [s].
    pub t_s: f64,
    /// Age of the newest sample at this daemon [s].
    pub age_s: f64,
    /// `observation`, `autonomous`, `aligning`, `initialising`, `fault`, `no aiding`.
    pub mode: &'static str,
    /// Heading [°], pitch, roll (bow up, starboard down positive; shared-types conventions).
    pub heading_deg: Option<f64>,
    /// Pitch [°].
    pub pitch_deg: Option<f64>,
    /// Roll [°].
    pub roll_deg: Option<f64>,
    /// Rate of turn K̇ [°/min], positive to starboard.
    pub rot_deg_min: Option<f64>,
    /// Heading 1σ [°].
    pub sigma_heading_deg: Option<f64>,
    /// Pitch 1σ [°] (level σ rotated to the ship axes, nmea-out's `level_sigmas`).
    pub sigma_pitch_deg: Option<f64>,
    /// Roll 1σ [°].
    pub sigma_roll_deg: Option<f64>,
    /// Rate of turn 1σ [°/min]: the gyro drift σ (Estimates) projected on the vertical.
    pub sigma_rot_deg_min: Option<f64>,
    /// Latitude [°].
    pub lat_deg: Option<f64>,
    /// Longitude [°].
    pub lon_deg: Option<f64>,
    /// Horizontal position 1σ [m].
    pub sigma_pos_m: Option<f64>,
    /// Speed over ground [kn].
    pub sog_kn: Option<f64>,
    /// Course over ground [°].
    pub cog_deg: Option<f64>,
    /// Speed through the water (log, along the bow) [kn].
    pub stw_kn: Option<f64>,
    /// Validity bits.
    pub valid: Valid,
}

/// The `NavState::*_VALID` bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Valid {
    /// Pitch and roll.
    pub attitude: bool,
    /// Heading.
    pub heading: bool,
    /// Velocity.
    pub velocity: bool,
    /// Position.
    pub position: bool,
}

/// Turn flag and estimation window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ManeuverJson {
    /// The detector's turn flag.
    pub turning: bool,
    /// `starboard`, `port` or `unknown` (of the current or last turn).
    pub sense: &'static str,
    /// Turns detected since the supervisor started.
    pub turns: u32,
    /// Smoothed rate of turn [°/min].
    pub rate_smoothed_deg_min: Option<f64>,
    /// The estimation window is open (from the advice; `None` before any).
    pub window_open: Option<bool>,
    /// Sensor time left in the open window [s].
    pub window_remaining_s: Option<f64>,
    /// Drifts and biases frozen (Estimates flag).
    pub sensor_errors_frozen: Option<bool>,
}

/// The advisor's recommendation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AdviceJson {
    /// What the page says.
    pub text: String,
    /// Decision time [s].
    pub t_s: f64,
    /// Best heading change [°], positive to starboard; 0 = keep the course.
    pub angle_deg: Option<f64>,
    /// Its turn rate [°/s].
    pub rate_deg_s: Option<f64>,
    /// Delay to the turn [s].
    pub delay_s: Option<f64>,
    /// RMS heading σ over the horizon with the best candidate [°].
    pub sigma_best_deg: Option<f64>,
    /// The same, straight on [°].
    pub sigma_straight_deg: Option<f64>,
}

/// Filter estimates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EstimatesJson {
    /// Epoch time [s].
    pub t_s: f64,
    /// Gyro drifts x, y, z [°/h].
    pub drift_deg_h: [Option<f64>; 3],
    /// Their 1σ [°/h].
    pub drift_sigma_deg_h: [Option<f64>; 3],
    /// Accelerometer biases x, y, z [µg].
    pub bias_ug: [Option<f64>; 3],
    /// Their 1σ [µg].
    pub bias_sigma_ug: [Option<f64>; 3],
    /// Updates accepted.
    pub updates_accepted: u32,
    /// Gate rejections: GNSS position, GNSS velocity, log, height.
    pub gated: [u32; 4],
}

/// The JSON of `/api/state` and of each SSE update.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Snapshot {
    /// Snapshot counter.
    pub seq: u64,
    /// UTC [ms].
    pub wall_ms: i64,
    /// The solution.
    pub nav: Option<NavJson>,
    /// Turn flag and window.
    pub maneuver: ManeuverJson,
    /// The filter.
    pub estimates: Option<EstimatesJson>,
    /// The advisor.
    pub advice: Option<AdviceJson>,
    /// Every daemon seen or expected.
    pub daemons: Vec<DaemonJson>,
    /// Active alarms, most severe first.
    pub alarms: Vec<Alarm>,
    /// The last [`EVENTS_KEPT`] events, newest last.
    pub events: Vec<Event>,
    /// History points so far (the page appends `history_last` when it grows).
    pub history_seq: u64,
    /// The newest history point.
    pub history_last: Option<HistoryPoint>,
}

/// One second of history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HistoryPoint {
    /// Sensor time [s].
    pub t: f64,
    /// Heading, pitch, roll 1σ [°].
    pub sigma_deg: [Option<f64>; 3],
    /// Gyro drift estimates x, y, z [°/h].
    pub drift_deg_h: [Option<f64>; 3],
}

/// The board.
#[derive(Debug, Clone)]
pub struct Board {
    stale_after_ns: i64,
    heading_sigma_warn_deg: f64,
    started_ns: i64,
    nav: Option<(NavState, i64)>,
    maneuver: Option<ManeuverState>,
    estimates: Option<Estimates>,
    advice: Option<Advice>,
    log: Option<LogSpeed>,
    daemons: Vec<DaemonRow>,
    alarms: Vec<Alarm>,
    events: VecDeque<Event>,
    event_seq: u64,
    history: VecDeque<HistoryPoint>,
    history_seq: u64,
    snapshot_seq: u64,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn sensor_s(ns: i64) -> Option<f64> {
    (ns != TIME_NONE_NS).then(|| ns as f64 / NS)
}

impl Board {
    /// An empty board started at `now`: daemons silent for `stale_after_s` are
    /// stale; heading σ above `heading_sigma_warn_deg` is a warning.
    #[must_use]
    pub fn new(stale_after_s: f64, heading_sigma_warn_deg: f64, now: Now) -> Self {
        Self {
            stale_after_ns: (stale_after_s * NS) as i64,
            heading_sigma_warn_deg,
            started_ns: now.mono_ns,
            nav: None,
            maneuver: None,
            estimates: None,
            advice: None,
            log: None,
            daemons: EXPECTED
                .iter()
                .map(|n| DaemonRow {
                    name: (*n).to_string(),
                    health: None,
                    seen_ns: TIME_NONE_NS,
                    pids: Vec::new(),
                    restarts: 0,
                })
                .collect(),
            alarms: Vec::new(),
            events: VecDeque::new(),
            event_seq: 0,
            history: VecDeque::new(),
            history_seq: 0,
            snapshot_seq: 0,
        }
    }

    fn event(&mut self, now: Now, t_s: Option<f64>, severity: Severity, text: String) {
        self.event_seq += 1;
        if self.events.len() == EVENTS_KEPT {
            self.events.pop_front();
        }
        self.events.push_back(Event { seq: self.event_seq, wall_ms: now.wall_ms, t_s, severity, text });
    }

    /// A navigation sample.
    pub fn on_nav(&mut self, n: &NavState, now: Now) {
        if n.header.has(shared_types::messages::Header::END_OF_STREAM) {
            return;
        }
        let before = self.nav.map(|(p, _)| mode_name(&p));
        let after = mode_name(n);
        if before.is_some_and(|b| b != after) {
            let t = sensor_s(n.header.sensor_time_ns);
            self.event(now, t, Severity::Info, format!("mode: {} → {after}", before.unwrap_or("-")));
        }
        self.nav = Some((*n, now.mono_ns));
        let t = n.header.sensor_time_ns as f64 / NS;
        if self.history.back().is_none_or(|p| t - p.t >= HISTORY_STEP_S || t < p.t) {
            let (sp, sr) = sinsd::nmea_out::compose::level_sigmas(n);
            let drift = self
                .estimates
                .map_or([None; 3], |e| [0, 1, 2].map(|i| finite(e.x[Estimates::GYRO + i] * RAD_S_TO_DEG_H)));
            if self.history.back().is_some_and(|p| t < p.t) {
                // Time went back (a new replay): the old hour is another voyage.
                self.history.clear();
            }
            while self.history.front().is_some_and(|p| t - p.t >= HISTORY_S) {
                self.history.pop_front();
            }
            self.history.push_back(HistoryPoint {
                t,
                sigma_deg: [finite(n.sigma_heading.to_degrees()), sp, sr],
                drift_deg_h: drift,
            });
            self.history_seq += 1;
        }
    }

    /// A maneuver state (turn events go to the event list).
    pub fn on_maneuver(&mut self, m: &ManeuverState, now: Now) {
        if m.header.has(shared_types::messages::Header::END_OF_STREAM) {
            return;
        }
        let t = sensor_s(m.header.sensor_time_ns);
        match m.event() {
            Ok(TurnEventKind::Started) => {
                self.event(now, t, Severity::Info, format!("turn to {} started", sense_name(m)));
            }
            Ok(TurnEventKind::Ended) => {
                let peak = finite(m.event_peak_rate.to_degrees() * 60.0)
                    .map_or(String::new(), |p| format!(" (peak {:.0}°/min)", p.abs()));
                self.event(now, t, Severity::Info, format!("turn to {} ended{peak}", sense_name(m)));
            }
            _ => {}
        }
        self.maneuver = Some(*m);
    }

    /// Filter estimates (a rise of a gate counter is an event).
    pub fn on_estimates(&mut self, e: &Estimates, now: Now) {
        if e.header.has(shared_types::messages::Header::END_OF_STREAM) {
            return;
        }
        if let Some(p) = self.estimates {
            let t = sensor_s(e.header.sensor_time_ns);
            for (what, a, b) in [
                ("GNSS position", p.gate_rejected_gnss_pos, e.gate_rejected_gnss_pos),
                ("GNSS velocity", p.gate_rejected_gnss_vel, e.gate_rejected_gnss_vel),
                ("log speed", p.gate_rejected_log, e.gate_rejected_log),
                ("height", p.gate_rejected_height, e.gate_rejected_height),
            ] {
                if b > a {
                    self.event(
                        now,
                        t,
                        Severity::Caution,
                        format!("{what} rejected by the gate ({b} so far)"),
                    );
                }
            }
        }
        self.estimates = Some(*e);
    }

    /// The advisor's recommendation.
    pub fn on_advice(&mut self, a: &Advice) {
        self.advice = Some(*a);
    }

    /// A log sample.
    pub fn on_log(&mut self, l: &LogSpeed) {
        if !l.header.has(shared_types::messages::Header::END_OF_STREAM) {
            self.log = Some(*l);
        }
    }

    /// A health report (a new pid under a known name is a restart).
    pub fn on_health(&mut self, h: &Health, now: Now) {
        let Ok(name) = h.daemon_name() else { return };
        let i = match self.daemons.iter().position(|d| d.name == name) {
            Some(i) => i,
            None => {
                self.daemons.push(DaemonRow {
                    name: name.to_string(),
                    health: None,
                    seen_ns: TIME_NONE_NS,
                    pids: Vec::new(),
                    restarts: 0,
                });
                self.daemons.len() - 1
            }
        };
        let row = &mut self.daemons[i];
        let restarted = row.health.is_some_and(|p| p.pid != h.pid);
        if restarted {
            row.restarts += 1;
        }
        if !row.pids.contains(&h.pid) {
            row.pids.push(h.pid);
        }
        row.health = Some(*h);
        row.seen_ns = now.mono_ns;
        if restarted {
            let (name, restarts, pid) = (row.name.clone(), row.restarts, h.pid);
            self.event(
                now,
                None,
                Severity::Warning,
                format!("{name} restarted (pid {pid}, restart {restarts})"),
            );
        }
    }

    fn daemon_state(&self, d: &DaemonRow, now: Now) -> &'static str {
        let Some(h) = d.health else { return "not running" };
        if h.header.has(Health::STOPPING) {
            "stopped"
        } else if now.mono_ns - d.seen_ns > self.stale_after_ns {
            "stale"
        } else if h.header.has(Health::INPUT_STALE) {
            "input stale"
        } else if h.header.has(Health::DEGRADED) {
            "degraded"
        } else {
            "ok"
        }
    }

    /// The alarm conditions now: (id, severity, text).
    fn conditions(&self, now: Now) -> Vec<(String, Severity, String)> {
        let mut c = Vec::new();
        let grace = now.mono_ns - self.started_ns > self.stale_after_ns;
        match self.nav {
            None if grace => c.push((
                "nav-lost".into(),
                Severity::Alarm,
                "no navigation solution received (integrator not running?)".into(),
            )),
            None => {}
            Some((n, seen)) => {
                let age = (now.mono_ns - seen) as f64 / NS;
                if age * NS > self.stale_after_ns as f64 {
                    c.push((
                        "nav-lost".into(),
                        Severity::Alarm,
                        format!("navigation solution lost: none for {age:.0} s"),
                    ));
                }
                let mode = n.mode();
                let aligning = matches!(mode, Ok(NavMode::Aligning | NavMode::Initialising));
                if matches!(mode, Ok(NavMode::Fault) | Err(_)) {
                    c.push((
                        "fault".into(),
                        Severity::Alarm,
                        "integrator fault: outputs are not valid".into(),
                    ));
                }
                if aligning {
                    c.push((
                        "aligning".into(),
                        Severity::Caution,
                        "aligning: heading and attitude not yet valid".into(),
                    ));
                } else {
                    if !n.header.has(NavState::HEADING_VALID) {
                        c.push(("heading-invalid".into(), Severity::Alarm, "heading invalid".into()));
                    }
                    if !n.header.has(NavState::ATTITUDE_VALID) {
                        c.push(("attitude-invalid".into(), Severity::Alarm, "pitch and roll invalid".into()));
                    }
                    if !n.header.has(NavState::POSITION_VALID) {
                        c.push(("position-invalid".into(), Severity::Warning, "position invalid".into()));
                    }
                }
                let sh = n.sigma_heading.to_degrees();
                if sh.is_finite() && sh > self.heading_sigma_warn_deg && !aligning {
                    c.push((
                        "heading-degraded".into(),
                        Severity::Warning,
                        format!("heading degraded: 1σ {sh:.2}° > {:.2}°", self.heading_sigma_warn_deg),
                    ));
                }
                if n.aiding() == Ok(AidingMode::Autonomous) && !aligning {
                    c.push((
                        "autonomous".into(),
                        Severity::Caution,
                        "autonomous mode: GNSS not in use, aided by the log".into(),
                    ));
                }
            }
        }
        for d in &self.daemons {
            let expected = EXPECTED.contains(&d.name.as_str());
            match self.daemon_state(d, now) {
                "not running" if expected && grace => {
                    c.push((format!("lost:{}", d.name), Severity::Alarm, format!("{} not running", d.name)));
                }
                "stale" => {
                    let age = (now.mono_ns - d.seen_ns) as f64 / NS;
                    c.push((
                        format!("lost:{}", d.name),
                        Severity::Alarm,
                        format!("{} lost: no report for {age:.0} s", d.name),
                    ));
                }
                "stopped" if expected => {
                    c.push((format!("lost:{}", d.name), Severity::Alarm, format!("{} stopped", d.name)));
                }
                "input stale" => c.push((
                    format!("stale:{}", d.name),
                    Severity::Warning,
                    format!("{}: input stale", d.name),
                )),
                "degraded" => c.push((
                    format!("degraded:{}", d.name),
                    Severity::Warning,
                    format!("{} degraded", d.name),
                )),
                _ => {}
            }
        }
        c
    }

    /// Raise the new conditions and clear the gone ones (each an event).
    fn update_alarms(&mut self, now: Now) {
        let conditions = self.conditions(now);
        let gone: Vec<Alarm> =
            self.alarms.iter().filter(|a| !conditions.iter().any(|c| c.0 == a.id)).cloned().collect();
        for a in gone {
            self.event(now, None, Severity::Info, format!("cleared: {}", a.text));
        }
        self.alarms.retain(|a| conditions.iter().any(|c| c.0 == a.id));
        for (id, severity, text) in conditions {
            match self.alarms.iter_mut().find(|a| a.id == id) {
                // The text may carry an age that grows; the alarm stays the same one.
                Some(a) => a.text = text,
                None => {
                    self.event(now, None, severity, text.clone());
                    self.alarms.push(Alarm { id, severity, text, since_ms: now.wall_ms });
                }
            }
        }
        self.alarms.sort_by(|a, b| a.severity.cmp(&b.severity).then_with(|| a.id.cmp(&b.id)));
    }

    /// The page's state now (alarms re-evaluated).
    pub fn snapshot(&mut self, now: Now) -> Snapshot {
        self.update_alarms(now);
        self.snapshot_seq += 1;
        let nav = self.nav.map(|(n, seen)| self.nav_json(&n, seen, now));
        Snapshot {
            seq: self.snapshot_seq,
            wall_ms: now.wall_ms,
            nav,
            maneuver: self.maneuver_json(),
            estimates: self.estimates.map(|e| estimates_json(&e)),
            advice: self
                .advice
                .filter(|a| a.candidates > 0 || a.header.has(Advice::TURNING))
                .map(|a| advice_json(&a)),
            daemons: self.daemons.iter().map(|d| self.daemon_json(d, now)).collect(),
            alarms: self.alarms.clone(),
            events: self.events.iter().cloned().collect(),
            history_seq: self.history_seq,
            history_last: self.history.back().copied(),
        }
    }

    /// `/api/history`: the kept points, oldest first.
    #[must_use]
    pub fn history(&self) -> Vec<HistoryPoint> {
        self.history.iter().copied().collect()
    }

    fn nav_json(&self, n: &NavState, seen: i64, now: Now) -> NavJson {
        let valid = Valid {
            attitude: n.header.has(NavState::ATTITUDE_VALID),
            heading: n.header.has(NavState::HEADING_VALID),
            velocity: n.header.has(NavState::VELOCITY_VALID),
            position: n.header.has(NavState::POSITION_VALID),
        };
        let (sp, sr) = sinsd::nmea_out::compose::level_sigmas(n);
        let [ve, vn, _] = n.v_n;
        let sog = finite(ve.hypot(vn) * MPS_TO_KN);
        let cog =
            finite(ve.atan2(vn).to_degrees().rem_euclid(360.0)).filter(|_| sog.is_some_and(|s| s > 0.05));
        // ROT error from the vertical gyro drift: σ_U² = Σ_i (C_b^n[U,i] σ_i)².
        let sigma_rot = self.estimates.and_then(|e| {
            let q = n.attitude_b_n()?;
            let c = q.to_rotation_matrix();
            let s2: f64 = (0..3).map(|i| (c[(2, i)] * e.sigma[Estimates::GYRO + i]).powi(2)).sum();
            finite(s2.sqrt().to_degrees() * 60.0)
        });
        NavJson {
            t_s: n.header.sensor_time_ns as f64 / NS,
            age_s: (now.mono_ns - seen) as f64 / NS,
            mode: mode_name(n),
            heading_deg: finite(n.heading.to_degrees()),
            pitch_deg: finite(n.pitch.to_degrees()),
            roll_deg: finite(n.roll.to_degrees()),
            rot_deg_min: finite(n.attitude_rates[0].to_degrees() * 60.0),
            sigma_heading_deg: finite(n.sigma_heading.to_degrees()),
            sigma_pitch_deg: sp,
            sigma_roll_deg: sr,
            sigma_rot_deg_min: sigma_rot,
            lat_deg: finite(n.lat.to_degrees()),
            lon_deg: finite(n.lon.to_degrees()),
            sigma_pos_m: finite(n.sigma_pos_n[0].hypot(n.sigma_pos_n[1])),
            sog_kn: sog,
            cog_deg: cog,
            stw_kn: self.log.and_then(|l| finite(l.v_long * MPS_TO_KN)),
            valid,
        }
    }

    fn maneuver_json(&self) -> ManeuverJson {
        let m = self.maneuver;
        let now_ns = self.nav.map(|(n, _)| n.header.sensor_time_ns);
        let window_open = self.advice.map(|a| a.window_open());
        let window_remaining_s = self.advice.and_then(|a| {
            (a.window_open() && a.window_end_ns != TIME_NONE_NS)
                .then(|| (a.window_end_ns - now_ns.unwrap_or(a.header.sensor_time_ns)) as f64 / NS)
                .map(|r| r.max(0.0))
        });
        ManeuverJson {
            turning: m.is_some_and(|m| m.in_turn()),
            sense: m.map_or("unknown", |m| sense_name(&m)),
            turns: m.map_or(0, |m| m.turns_detected),
            rate_smoothed_deg_min: m.and_then(|m| finite(m.heading_rate_smoothed.to_degrees() * 60.0)),
            window_open,
            window_remaining_s,
            sensor_errors_frozen: self.estimates.map(|e| e.header.has(Estimates::SENSOR_ERRORS_FROZEN)),
        }
    }

    fn daemon_json(&self, d: &DaemonRow, now: Now) -> DaemonJson {
        let h = d.health;
        DaemonJson {
            name: d.name.clone(),
            state: self.daemon_state(d, now),
            pid: h.map(|h| h.pid),
            restarts: d.restarts,
            age_s: h.map(|_| (now.mono_ns - d.seen_ns) as f64 / NS),
            uptime_s: h.map(|h| h.uptime_ns as f64 / NS),
            in_hz: h.and_then(|h| finite(h.input_rate_hz)),
            out_hz: h.and_then(|h| finite(h.output_rate_hz)),
            drops: h.map(|h| h.drops),
            gated: h.map(|h| h.gate_rejections),
            last_error: h.and_then(|h| h.last_error_text().ok().map(str::to_string)).unwrap_or_default(),
        }
    }
}

fn estimates_json(e: &Estimates) -> EstimatesJson {
    let pick = |v: &[f64; 17], at: usize, k: f64| [0, 1, 2].map(|i| finite(v[at + i] * k));
    EstimatesJson {
        t_s: e.header.sensor_time_ns as f64 / NS,
        drift_deg_h: pick(&e.x, Estimates::GYRO, RAD_S_TO_DEG_H),
        drift_sigma_deg_h: pick(&e.sigma, Estimates::GYRO, RAD_S_TO_DEG_H),
        bias_ug: pick(&e.x, Estimates::ACCEL, MPS2_TO_UG),
        bias_sigma_ug: pick(&e.sigma, Estimates::ACCEL, MPS2_TO_UG),
        updates_accepted: e.updates_accepted,
        gated: [
            e.gate_rejected_gnss_pos,
            e.gate_rejected_gnss_vel,
            e.gate_rejected_log,
            e.gate_rejected_height,
        ],
    }
}

fn advice_json(a: &Advice) -> AdviceJson {
    let angle = finite(a.best_angle.to_degrees());
    let rate = finite(a.best_rate.to_degrees());
    let delay = (a.best_delay_ns != TIME_NONE_NS).then(|| a.best_delay_ns as f64 / NS);
    let best = finite(a.heading_sigma_rms_best.to_degrees());
    let straight = finite(a.heading_sigma_rms_straight.to_degrees());
    let text = if a.header.has(Advice::TURNING) {
        "turning: no advice until the turn ends".to_string()
    } else {
        match angle {
            Some(x) if x.abs() >= 0.5 => {
                let side = if x > 0.0 { "starboard" } else { "port" };
                let when = delay
                    .filter(|d| *d >= 1.0)
                    .map_or("now".to_string(), |d| format!("in {:.0} min", d / 60.0));
                let gain = match (best, straight) {
                    (Some(b), Some(s)) => format!(": heading 1σ {b:.3}° instead of {s:.3}°"),
                    _ => String::new(),
                };
                format!("turn {:.0}° to {side} at {:.2}°/s {when}{gain}", x.abs(), rate.unwrap_or(f64::NAN))
            }
            Some(_) => "keep the course: no turn buys accuracy now".to_string(),
            None => "no advice".to_string(),
        }
    };
    AdviceJson {
        text,
        t_s: a.header.sensor_time_ns as f64 / NS,
        angle_deg: angle,
        rate_deg_s: rate,
        delay_s: delay,
        sigma_best_deg: best,
        sigma_straight_deg: straight,
    }
}

/// The page's mode word: the integrator's mode, and the filter's aiding while navigating.
#[must_use]
pub fn mode_name(n: &NavState) -> &'static str {
    match n.mode() {
        Ok(NavMode::Initialising) => "initialising",
        Ok(NavMode::Aligning) => "aligning",
        Ok(NavMode::Fault) | Err(_) => "fault",
        Ok(NavMode::Navigating) => match n.aiding() {
            Ok(AidingMode::Observation) => "observation",
            Ok(AidingMode::Autonomous) => "autonomous",
            Ok(AidingMode::Moored) => "moored",
            _ => "no aiding",
        },
    }
}

fn sense_name(m: &ManeuverState) -> &'static str {
    match m.sense() {
        Ok(TurnSense::Starboard) => "starboard",
        Ok(TurnSense::Port) => "port",
        _ => "unknown",
    }
}

#[cfg(test)]
mod tests;
