//! The long-voyage study (docs/faults.md "The 72-hour voyage"): the simulator
//! streams a scenario straight into the in-process navigator (`pipeline::Navigator`,
//! the driver of `sinsctl run`), with no recording on disk — 72 h at 100 Hz is 26 M IMU rows, 1.5 GB even in the
//! binary format. The navigation rows are scored against the truth as they come,
//! so memory holds nothing that grows with the voyage, and the process's resident
//! memory (`/proc/self/status` VmRSS) is sampled at chosen hours.
//!
//! Pairing: the simulator gives, per epoch, IMU then truth then GNSS and log
//! (`sim::RecordSink`); the navigator holds each IMU row until the next one
//! arrives, after every measurement of its epoch (`pipeline::merge`: a
//! measurement is used at the first IMU sample at or after its time).
//!
//! Used by the `sinsd-voyage` binary (the full 72 h, `cargo run --release -p
//! e2e-tests --bin sinsd-voyage`) and by `tests/voyage_short.rs` (2 h).

use std::collections::{BTreeMap, VecDeque};

use anyhow::Context;
use pipeline::config::RunConfig;
use pipeline::{EstimatesOutput, Event, NavOutput, NavSink, Navigator, RunCounters, RunError};
use recording::{GnssRow, ImuRow, LogRow, NavRow, SensorTruthRow};
use shared_types::earth::radii;
use sim::{RecordSink, Scenario, SinkError};

/// Events that are detections of an injected GNSS fault (part A's monitor).
pub const GNSS_DETECTIONS: [&str; 3] = ["gnss_jump", "gnss_untrusted", "gnss_stale"];
/// Events that are detections of an injected log fault.
pub const LOG_DETECTIONS: [&str; 2] = ["log_isolated", "log_lost"];

/// One GNSS outage of the scenario, scored.
#[derive(Debug, Clone, Copy, Default)]
pub struct OutageScore {
    /// Start and end [s].
    pub window_s: [f64; 2],
    /// Largest horizontal position error in the outage [m].
    pub max_error_m: f64,
    /// Horizontal error at its end [m].
    pub end_error_m: f64,
    /// The filter's horizontal 1σ (DRMS) at its end [m].
    pub end_sigma_m: f64,
    /// Largest error / σ at the same row in the outage (consistency: ≲ 3).
    pub max_error_over_sigma: f64,
}

/// The scored voyage.
#[derive(Debug, Clone, Default)]
pub struct VoyageReport {
    /// Simulated hours.
    pub hours: f64,
    /// IMU rows simulated and IMU samples the navigator integrated (+1: the first
    /// sets the start).
    pub imu_rows: u64,
    /// The navigator's counters.
    pub counters: RunCounters,
    /// GNSS and log rows simulated.
    pub gnss_rows: u64,
    /// Log rows simulated.
    pub log_rows: u64,
    /// Navigation rows written, and those scored against a truth row.
    pub nav_rows: u64,
    /// Rows scored.
    pub scored_rows: u64,
    /// VmRSS [kB] at the requested hours of sensor time.
    pub rss_kb: Vec<(f64, u64)>,
    /// Each GNSS outage.
    pub outages: Vec<OutageScore>,
    /// Largest horizontal error while GNSS was available and not under an
    /// injected GNSS fault, after the first 10 min [m].
    pub max_error_with_gnss_m: f64,
    /// Heading error RMS and max after the first hour [deg].
    pub heading_rms_deg: f64,
    /// Max |heading error| after the first hour [deg].
    pub heading_max_deg: f64,
    /// Max |pitch| or |roll| error after the first hour [deg].
    pub level_max_deg: f64,
    /// Events by kind.
    pub events: BTreeMap<String, u64>,
    /// Detection events outside every injected fault window (+ `DETECTION_GRACE_S`).
    pub false_alarms: Vec<Event>,
    /// Injected faults (kind, start) with no detection event in their window.
    pub missed: Vec<(String, f64)>,
}

/// A detection up to this long after the end of a fault window counts for it [s]
/// (a windowed test fires when the window holds enough of the fault).
pub const DETECTION_GRACE_S: f64 = 120.0;

/// Scores navigation rows against the truth as they come ([`NavSink`]); shared by
/// the in-process study and the daemons' run (`crate::voyage_daemons`).
pub(crate) struct Scorer<'a> {
    scenario: &'a Scenario,
    truth: VecDeque<NavRow>,
    report: VoyageReport,
    sum_heading2: f64,
    n_heading: u64,
    events: Vec<Event>,
}

fn in_windows(t: f64, w: &[[f64; 2]]) -> bool {
    w.iter().any(|[a, b]| (*a..=*b).contains(&t))
}

impl<'a> Scorer<'a> {
    /// A scorer of `scenario` with no truth yet ([`Scorer::push_truth`]).
    pub(crate) fn new(scenario: &'a Scenario) -> Self {
        let report = VoyageReport {
            hours: scenario.duration_s / 3600.0,
            outages: scenario
                .gnss
                .outages
                .iter()
                .filter(|w| w[0] < scenario.duration_s)
                .map(|w| OutageScore { window_s: *w, ..Default::default() })
                .collect(),
            ..VoyageReport::default()
        };
        Self { scenario, truth: VecDeque::new(), report, sum_heading2: 0.0, n_heading: 0, events: Vec::new() }
    }

    /// A truth row (in time order, before the navigation rows of its time).
    pub(crate) fn push_truth(&mut self, r: NavRow) {
        self.truth.push_back(r);
    }

    /// The report so far (counts to be filled by the caller), after scoring the
    /// detections.
    pub(crate) fn into_report(mut self) -> VoyageReport {
        self.finish();
        self.report
    }

    fn gnss_fault_windows(&self) -> Vec<[f64; 2]> {
        let f = &self.scenario.faults;
        let mut w: Vec<[f64; 2]> = f.gnss_jump.iter().map(|j| [j.start_s, j.end_s]).collect();
        w.extend(f.gnss_ramp.iter().map(|r| [r.start_s, r.end_s]));
        w.extend(f.gnss_repeat.iter().map(|r| [r.start_s, r.end_s]));
        w
    }

    fn log_fault_windows(&self) -> Vec<[f64; 2]> {
        let f = &self.scenario.faults;
        let mut w: Vec<[f64; 2]> = f.log_stuck.iter().map(|r| [r.start_s, r.end_s]).collect();
        w.extend(f.log_dropout.iter().map(|r| [r.start_s, r.end_s]));
        w.extend(f.log_noise.iter().map(|r| [r.start_s, r.end_s]));
        w.extend(f.log_bias.iter().map(|r| [r.start_s, r.end_s]));
        w.extend(f.log_scale.iter().map(|r| [r.start_s, r.end_s]));
        w
    }

    fn score(&mut self, o: &NavOutput) {
        let t = o.row.t_s;
        while self.truth.front().is_some_and(|r| r.t_s < t - 1e-6) {
            self.truth.pop_front();
        }
        let Some(tr) = self.truth.front().copied().filter(|r| (r.t_s - t).abs() <= 1e-6) else { return };
        self.report.scored_rows += 1;
        let lat = tr.lat_deg.to_radians();
        let r = radii(lat);
        let dn = (o.row.lat_deg - tr.lat_deg).to_radians() * (r.meridian + tr.h_m);
        let de = shared_types::conventions::wrap_pi((o.row.lon_deg - tr.lon_deg).to_radians())
            * (r.prime_vertical + tr.h_m)
            * lat.cos();
        let e = dn.hypot(de);
        let dh = (o.row.heading_deg - tr.heading_deg + 540.0).rem_euclid(360.0) - 180.0;
        let level = (o.row.pitch_deg - tr.pitch_deg).abs().max((o.row.roll_deg - tr.roll_deg).abs());
        if t >= 3600.0 {
            self.sum_heading2 += dh * dh;
            self.n_heading += 1;
            self.report.heading_max_deg = self.report.heading_max_deg.max(dh.abs());
            self.report.level_max_deg = self.report.level_max_deg.max(level);
        }
        let outages = &self.scenario.gnss.outages;
        if let Some(k) = outages.iter().position(|[a, b]| (*a..=*b).contains(&t))
            && k < self.report.outages.len()
        {
            let s = &mut self.report.outages[k];
            s.max_error_m = s.max_error_m.max(e);
            s.end_error_m = e;
            s.end_sigma_m = o.position_sigma_m;
            if o.position_sigma_m > 0.0 {
                s.max_error_over_sigma = s.max_error_over_sigma.max(e / o.position_sigma_m);
            }
        } else if t >= 600.0 && !in_windows(t, &self.gnss_fault_windows()) {
            // After an outage the first fixes pull the position back: skip 10 min.
            let recovering = outages.iter().any(|[_, b]| t > *b && t < b + 600.0);
            if !recovering {
                self.report.max_error_with_gnss_m = self.report.max_error_with_gnss_m.max(e);
            }
        }
    }

    fn finish(&mut self) {
        self.report.heading_rms_deg = (self.sum_heading2 / self.n_heading.max(1) as f64).sqrt();
        let grace = |w: &[[f64; 2]]| w.iter().map(|[a, b]| [*a, b + DETECTION_GRACE_S]).collect::<Vec<_>>();
        let (gw, lw) = (grace(&self.gnss_fault_windows()), grace(&self.log_fault_windows()));
        for e in &self.events {
            let (gnss, log) = (GNSS_DETECTIONS.contains(&e.kind), LOG_DETECTIONS.contains(&e.kind));
            if (gnss && !in_windows(e.t_s, &gw)) || (log && !in_windows(e.t_s, &lw)) {
                self.report.false_alarms.push(e.clone());
            }
        }
        for (kinds, windows, name) in [(&GNSS_DETECTIONS[..], gw, "gnss"), (&LOG_DETECTIONS[..], lw, "log")] {
            for [a, b] in windows {
                if a >= self.scenario.duration_s {
                    continue;
                }
                let hit = self.events.iter().any(|e| kinds.contains(&e.kind) && (a..=b).contains(&e.t_s));
                if !hit {
                    self.report.missed.push((name.to_string(), a));
                }
            }
        }
    }
}

impl NavSink for Scorer<'_> {
    fn nav(&mut self, out: &NavOutput) -> anyhow::Result<()> {
        self.report.nav_rows += 1;
        self.score(out);
        Ok(())
    }
    fn estimates(&mut self, _: &EstimatesOutput) -> anyhow::Result<()> {
        Ok(())
    }
    fn event(&mut self, ev: &Event) -> anyhow::Result<()> {
        *self.report.events.entry(ev.kind.to_string()).or_default() += 1;
        // Turns and mode changes are many but bounded (a few per hour); keep the
        // detections only.
        if GNSS_DETECTIONS.contains(&ev.kind) || LOG_DETECTIONS.contains(&ev.kind) {
            self.events.push(ev.clone());
        }
        Ok(())
    }
}

/// The simulator's records into the navigator (`pipeline::Navigator` holds each
/// IMU row until the measurements of its instant have arrived), the outputs to
/// the scorer, VmRSS sampled as the sensor time passes the hours asked for.
struct Stream<'a> {
    nav: Navigator,
    scorer: Scorer<'a>,
    rss_at_s: VecDeque<f64>,
}

impl Stream<'_> {
    fn sample_rss(&mut self) {
        let Some(t) = self.nav.time() else { return };
        while self.rss_at_s.front().is_some_and(|h| t >= *h) {
            let h = self.rss_at_s.pop_front().unwrap_or_default();
            self.scorer.report.rss_kb.push((h / 3600.0, vm_rss_kb().unwrap_or(0)));
        }
    }
}

fn sink_error(e: RunError) -> SinkError {
    SinkError::Other(Box::new(e))
}

impl RecordSink for Stream<'_> {
    fn imu(&mut self, r: &ImuRow) -> Result<(), SinkError> {
        self.scorer.report.imu_rows += 1;
        self.nav.push_imu(*r, &mut self.scorer).map_err(sink_error)?;
        self.sample_rss();
        Ok(())
    }
    fn gnss(&mut self, r: &GnssRow) -> Result<(), SinkError> {
        self.scorer.report.gnss_rows += 1;
        self.nav.push_gnss(pipeline::convert::gnss_fix(r));
        Ok(())
    }
    fn log(&mut self, r: &LogRow) -> Result<(), SinkError> {
        self.scorer.report.log_rows += 1;
        self.nav.push_log(pipeline::convert::log_speed(r));
        Ok(())
    }
    fn truth(&mut self, r: &NavRow) -> Result<(), SinkError> {
        self.scorer.truth.push_back(*r);
        Ok(())
    }
    fn sensor_truth(&mut self, _: &SensorTruthRow) -> Result<(), SinkError> {
        Ok(())
    }
}

/// Resident memory of this process [kB] (`/proc/self/status` VmRSS).
#[must_use]
pub fn vm_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The run configuration `sinsctl simulate` writes for `scenario` (true initial
/// state), with `extra` TOML appended.
///
/// # Errors
/// An invalid scenario or `extra`.
pub fn voyage_config(scenario: &Scenario, extra: &str) -> anyhow::Result<RunConfig> {
    // Only the first truth row is needed: simulate one second.
    let head = Scenario { duration_s: 1.0, ..scenario.clone() };
    let rec = crate::simulate_in_memory(&head)?;
    crate::run_config(&rec, scenario, extra)
}

/// Simulate `scenario` into the navigator configured by `cfg` and score it;
/// VmRSS is sampled when the sensor time passes each of `rss_at_hours`.
///
/// # Errors
/// The simulator's or the navigator's.
pub fn run_voyage(scenario: &Scenario, cfg: RunConfig, rss_at_hours: &[f64]) -> anyhow::Result<VoyageReport> {
    anyhow::ensure!(scenario.truth_rate_hz > 0.0, "the voyage needs truth rows to score against");
    let nav = Navigator::new(cfg, scenario.gnss.enabled, scenario.log.enabled)?;
    let scorer = Scorer::new(scenario);
    let mut s = Stream { nav, scorer, rss_at_s: rss_at_hours.iter().map(|h| h * 3600.0).collect() };
    sim::simulate(scenario, &mut s).context("simulation")?;
    s.nav.finish(&mut s.scorer)?;
    s.sample_rss();
    s.scorer.report.counters = s.nav.counters();
    Ok(s.scorer.into_report())
}

impl std::fmt::Display for VoyageReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "voyage: {:.1} h", self.hours)?;
        writeln!(
            f,
            "rows: IMU {} simulated, {} integrated (+1 start); GNSS {} / {} received; log {} / {} received; nav rows {} ({} scored)",
            self.imu_rows,
            self.counters.imu_samples,
            self.gnss_rows,
            self.counters.gnss_fixes,
            self.log_rows,
            self.counters.log_samples,
            self.nav_rows,
            self.scored_rows
        )?;
        for (h, kb) in &self.rss_kb {
            writeln!(f, "VmRSS at {h:.2} h: {kb} kB")?;
        }
        writeln!(f, "| GNSS outage [h] | max error [m] | error at end [m] | σ at end [m] | max error/σ |")?;
        writeln!(f, "|---|---|---|---|---|")?;
        for o in &self.outages {
            writeln!(
                f,
                "| {:.2}–{:.2} | {:.0} | {:.0} | {:.0} | {:.2} |",
                o.window_s[0] / 3600.0,
                o.window_s[1] / 3600.0,
                o.max_error_m,
                o.end_error_m,
                o.end_sigma_m,
                o.max_error_over_sigma
            )?;
        }
        writeln!(
            f,
            "max horizontal error with GNSS (outside faults, 10 min after outages): {:.1} m",
            self.max_error_with_gnss_m
        )?;
        writeln!(
            f,
            "heading error after 1 h: RMS {:.4}°, max {:.4}°; level max {:.4}°",
            self.heading_rms_deg, self.heading_max_deg, self.level_max_deg
        )?;
        writeln!(f, "false alarms: {}; missed detections: {}", self.false_alarms.len(), self.missed.len())?;
        for e in &self.false_alarms {
            writeln!(f, "  false alarm {} at {:.0} s: {}", e.kind, e.t_s, e.detail)?;
        }
        for (k, t) in &self.missed {
            writeln!(f, "  missed {k} fault starting {t:.0} s")?;
        }
        write!(f, "events:")?;
        for (k, n) in &self.events {
            write!(f, " {k}={n}")?;
        }
        writeln!(f)
    }
}
