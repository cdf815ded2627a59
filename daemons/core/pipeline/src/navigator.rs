//! The in-process navigator: the one driver of a navigation run. `sinsctl run`,
//! the paper study, the voyage and fault tests and the advisor's Monte Carlo all
//! go through it; the daemons run its parts (the node chain's nodes, the
//! [`AlignmentStage`], the pairing rule of `crate::merge`, the filter-on rule
//! [`RunConfig::filter_on`]) one per process.
//!
//! It owns what decides what runs when:
//! * the **order**: rows come from a [`SensorSource`] (or are pushed one by one);
//!   each GNSS fix and log sample is queued as it arrives and used at the first
//!   IMU sample at or after its time. An IMU row is held until the next one
//!   arrives, so a producer may give the measurements of an instant after that
//!   instant's IMU row (the simulator does: IMU, truth, GNSS, log);
//! * the **alignment** with `[initial] align = "quay" | "sea"`: the rows go to
//!   the [`AlignmentStage`] until its σ criteria are met, then the navigation
//!   starts at that IMU row from the aligned state, and its filter takes over the
//!   alignment filter's estimates and covariance (docs/alignment.md);
//! * the **filter-on rule** ([`RunConfig::filter_on`]);
//! * the **error policy**: the node chain's (`crate::node_chain`); a bad source
//!   row stops the run after every row before it has been used, so nothing
//!   accepted is lost.

use recording::ImuRow;
use shared_types::messages::{GnssFix, LogSpeed};
use supervisor::Plan;

use crate::alignment_phase::{AlignPhaseError, AlignmentStage, NavigationStart};
use crate::config::RunConfig;
use crate::convert;
use crate::merge::{SensorRow, SensorSource, SourceError};
use crate::node_chain::NodeChain;
use crate::outputs::{NavError, NavSink, RunCounters};
use crate::supervisor_node::SupervisorNode;

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A row of the source could not be read (the source names file, line, column).
    #[error("{0}")]
    Source(SourceError),
    /// The alignment failed or did not finish.
    #[error(transparent)]
    Align(#[from] AlignPhaseError),
    /// The navigation failed (a configuration the libraries refused, a sink).
    #[error(transparent)]
    Nav(#[from] NavError),
}

#[derive(Debug)]
enum Stage {
    Aligning(Box<AlignmentStage>),
    Navigating(Box<NodeChain>),
}

/// The in-process navigator.
#[derive(Debug)]
pub struct Navigator {
    stage: Stage,
    have_gnss: bool,
    have_log: bool,
    filter_on: bool,
    /// The IMU row received last, not yet processed.
    held: Option<ImuRow>,
    /// Time of the IMU row before it (the sample's interval starts there).
    previous_t: Option<f64>,
}

impl Navigator {
    /// A navigator for a recording that has (or lacks) GNSS and log data.
    ///
    /// # Errors
    /// A configuration the libraries refuse.
    pub fn new(cfg: RunConfig, have_gnss: bool, have_log: bool) -> Result<Self, RunError> {
        let filter_on = cfg.filter_on(have_gnss, have_log);
        let stage = match AlignmentStage::new(&cfg, have_gnss)? {
            Some(a) => Stage::Aligning(Box::new(a)),
            None => Stage::Navigating(Box::new(NodeChain::new(&cfg, have_gnss, have_log)?)),
        };
        Ok(Self { stage, have_gnss, have_log, filter_on, held: None, previous_t: None })
    }

    /// A navigator for `source`'s streams.
    ///
    /// # Errors
    /// As [`Navigator::new`].
    pub fn for_source(cfg: RunConfig, source: &impl SensorSource) -> Result<Self, RunError> {
        Self::new(cfg, source.has_gnss(), source.has_log())
    }

    /// Whether the filter runs (and `estimates.csv` is written).
    #[must_use]
    pub fn has_filter(&self) -> bool {
        self.filter_on
    }

    /// Run every row of `source` and finish.
    ///
    /// # Errors
    /// A bad row (after every row before it has been used), an alignment that
    /// did not finish, a sink that failed.
    pub fn run(&mut self, source: &mut impl SensorSource, sink: &mut impl NavSink) -> Result<(), RunError> {
        while let Some(row) = source.next_row() {
            match row {
                Ok(row) => self.push(row, sink)?,
                Err(e) => {
                    // Keep what was computed: the held sample is complete (every
                    // measurement before the bad row has been given).
                    self.process_held(sink)?;
                    return Err(RunError::Source(e));
                }
            }
        }
        self.finish(sink)
    }

    /// One row.
    ///
    /// # Errors
    /// As [`Navigator::push_imu`].
    pub fn push(&mut self, row: SensorRow, sink: &mut impl NavSink) -> Result<(), RunError> {
        match row {
            SensorRow::Imu(r) => self.push_imu(r, sink),
            SensorRow::Gnss(r) => {
                self.push_gnss(convert::gnss_fix(&r));
                Ok(())
            }
            SensorRow::Log(r) => {
                self.push_log(convert::log_speed(&r));
                Ok(())
            }
        }
    }

    /// A GNSS fix (the message an ingest daemon publishes for a row).
    pub fn push_gnss(&mut self, fix: GnssFix) {
        match &mut self.stage {
            Stage::Aligning(a) => a.push_gnss(fix),
            Stage::Navigating(n) => n.push_gnss(fix),
        }
    }

    /// A log sample.
    pub fn push_log(&mut self, log: LogSpeed) {
        match &mut self.stage {
            Stage::Aligning(a) => a.push_log(log),
            Stage::Navigating(n) => n.push_log(log),
        }
    }

    /// An IMU row: the row held before it is processed now (every measurement due
    /// at it has arrived), this one is held.
    ///
    /// # Errors
    /// The alignment refused the held row, or the navigation failed.
    pub fn push_imu(&mut self, row: ImuRow, sink: &mut impl NavSink) -> Result<(), RunError> {
        self.process_held(sink)?;
        self.held = Some(row);
        Ok(())
    }

    /// Process the held row: the end of the data (or of what can be read).
    ///
    /// # Errors
    /// As [`Navigator::push_imu`], and the alignment did not finish.
    pub fn finish(&mut self, sink: &mut impl NavSink) -> Result<(), RunError> {
        self.process_held(sink)?;
        match &self.stage {
            Stage::Aligning(a) => Err(a.phase().not_finished().into()),
            Stage::Navigating(_) => Ok(()),
        }
    }

    fn process_held(&mut self, sink: &mut impl NavSink) -> Result<(), RunError> {
        let Some(row) = self.held.take() else { return Ok(()) };
        if let Stage::Aligning(a) = &mut self.stage {
            // Rows go in as the messages an ingest daemon would publish, so the
            // alignment daemon-side sees the same bits.
            let sample = convert::imu_sample(&row, self.previous_t);
            self.previous_t = Some(row.t_s);
            let start = a.on_imu(&sample)?;
            for ev in a.take_events() {
                sink.event(&ev).map_err(NavError::Output)?;
            }
            let Some(start) = start else { return Ok(()) };
            self.stage = Stage::Navigating(Box::new(self.hand_over(start, sink)?));
        }
        if let Stage::Navigating(n) = &mut self.stage {
            n.on_imu(&row, sink)?;
        }
        Ok(())
    }

    /// The navigation from an aligned start: the chain on the aligned
    /// configuration, the filter taking over the alignment filter's sensor errors
    /// and covariance, the measurements the alignment did not use.
    fn hand_over(&self, start: NavigationStart, sink: &mut impl NavSink) -> Result<NodeChain, RunError> {
        let mut chain = NodeChain::new(&start.cfg, self.have_gnss, self.have_log)?;
        let h = &start.start.handover;
        chain.take_over(h.gyro_drift_b.into(), h.accel_bias_b.into(), h.covariance.as_slice())?;
        sink.event(&start.start.event(start.mode)).map_err(NavError::Output)?;
        if start.moored && chain.estimator().is_some() {
            let i = &start.start.initial;
            let berth = (i.lat_deg.to_radians(), i.lon_deg.to_radians(), i.h_m);
            chain.start_moored(start.cfg.moored, berth);
            let m = &start.cfg.moored;
            sink.event(&crate::outputs::Event {
                t_s: start.start.t_s,
                kind: "moored_start",
                detail: format!(
                    "berth lat_deg={:.7} lon_deg={:.7} h_m={:.2} sigma_v_mps={};{} sigma_pos_m={};{}",
                    i.lat_deg,
                    i.lon_deg,
                    i.h_m,
                    m.velocity_sigma_horizontal_mps,
                    m.velocity_sigma_vertical_mps,
                    m.position_sigma_horizontal_m,
                    m.position_sigma_vertical_m
                ),
            })
            .map_err(NavError::Output)?;
        }
        for g in start.gnss {
            chain.push_gnss(g);
        }
        for l in start.log {
            chain.push_log(l);
        }
        Ok(chain)
    }

    fn chain(&self) -> Option<&NodeChain> {
        match &self.stage {
            Stage::Navigating(n) => Some(n),
            Stage::Aligning(_) => None,
        }
    }

    /// Counters so far.
    #[must_use]
    pub fn counters(&self) -> RunCounters {
        self.chain().map(NodeChain::counters).unwrap_or_default()
    }

    /// Measurements skipped because they were older than the first IMU sample.
    #[must_use]
    pub fn skipped_before_start(&self) -> u64 {
        self.chain().map_or(0, NodeChain::skipped_before_start)
    }

    /// The integrator, once the navigation has started.
    #[must_use]
    pub fn integrator(&self) -> Option<&integrator::Integrator> {
        self.chain().and_then(NodeChain::integrator)
    }

    /// Time of the last IMU sample processed by the navigation.
    #[must_use]
    pub fn time(&self) -> Option<f64> {
        self.chain().and_then(NodeChain::time)
    }

    /// The current filter plan (mode and mask), if the filter runs.
    #[must_use]
    pub fn plan(&self) -> Option<Plan> {
        self.chain().and_then(NodeChain::plan)
    }

    /// The estimator node, if the filter runs and the navigation has started.
    #[must_use]
    pub fn estimator_node(&self) -> Option<&crate::EstimatorNode> {
        self.chain().and_then(NodeChain::estimator_node)
    }

    /// The estimator, if the filter runs and the navigation has started.
    #[must_use]
    pub fn estimator(&self) -> Option<&estimator::Estimator> {
        self.chain().and_then(NodeChain::estimator)
    }

    /// The supervisor node, once the navigation has started.
    #[must_use]
    pub fn supervisor(&self) -> Option<&SupervisorNode> {
        self.chain().map(NodeChain::supervisor)
    }
}

#[cfg(test)]
mod tests {
    //! The driver's rules on a ship at rest, whose IMU increments are exact
    //! (Earth rate and gravity in ship axes, shared-types conventions: ENU, x
    //! starboard, y bow, z up, heading clockwise from north).
    use super::*;
    use crate::MemorySink;
    use crate::merge::merge_rows;
    use recording::{GnssRow, LogRow};
    use shared_types::earth::{OMEGA_E, gravity};

    const LAT_DEG: f64 = 59.9;
    const HEADING_DEG: f64 = 30.0;
    const RATE_HZ: f64 = 100.0;

    /// The increments of `n` samples at rest, level, at `HEADING_DEG`.
    fn at_rest(n: usize) -> Vec<ImuRow> {
        let (lat, psi) = (LAT_DEG.to_radians(), HEADING_DEG.to_radians());
        // Ship axes in ENU: starboard (cos ψ, −sin ψ, 0), bow (sin ψ, cos ψ, 0), up.
        let w_n = [0.0, OMEGA_E * lat.cos(), OMEGA_E * lat.sin()];
        let w_b = [psi.cos() * w_n[0] - psi.sin() * w_n[1], psi.sin() * w_n[0] + psi.cos() * w_n[1], w_n[2]];
        let dt = 1.0 / RATE_HZ;
        let g = gravity(lat, 0.0);
        (0..n)
            .map(|k| ImuRow {
                t_s: k as f64 / RATE_HZ,
                dtheta_rad: if k == 0 { [0.0; 3] } else { w_b.map(|w| w * dt) },
                dv_mps: if k == 0 { [0.0; 3] } else { [0.0, 0.0, g * dt] },
            })
            .collect()
    }

    fn fix(t_s: f64) -> GnssRow {
        GnssRow {
            t_s,
            lat_deg: LAT_DEG,
            lon_deg: 30.0,
            h_m: 0.0,
            v_enu_mps: [0.0; 3],
            sigma_pos_m: Some(3.0),
            sigma_vel_mps: Some(0.1),
        }
    }

    fn log(t_s: f64) -> LogRow {
        LogRow { t_s, v_long_mps: 0.0, v_trans_mps: Some(0.0) }
    }

    fn config(align: &str) -> RunConfig {
        // With an alignment only the position is given (the attitude and velocity
        // keys are refused then, docs/nav-toml.md).
        let state = if align == "given" {
            format!(
                "heading_deg = {HEADING_DEG}\npitch_deg = 0.0\nroll_deg = 0.0\nve_mps = 0.0\nvn_mps = 0.0\nvu_mps = 0.0\n"
            )
        } else {
            String::new()
        };
        let text = format!(
            "[initial]\nalign = \"{align}\"\nlat_deg = {LAT_DEG}\nlon_deg = 30.0\nh_m = 0.0\n{state}\
             [output]\nnav_rate_hz = 100.0\n"
        );
        RunConfig::from_toml_str(&text, "test nav.toml").expect("valid nav.toml")
    }

    /// Rows in the simulator's order: each instant's IMU row first, then its
    /// measurements (the order the driver's held row exists for).
    fn push_in_sim_order(nav: &mut Navigator, imu: &[ImuRow], gnss: &[GnssRow], sink: &mut MemorySink) {
        let mut g = gnss.iter().peekable();
        for r in imu {
            nav.push_imu(*r, sink).expect("sample");
            while let Some(f) = g.next_if(|f| f.t_s <= r.t_s) {
                nav.push(SensorRow::Gnss(*f), sink).expect("fix");
            }
        }
        nav.finish(sink).expect("finish");
    }

    #[test]
    fn measurements_after_their_instants_imu_row_give_the_run_of_the_time_merge() {
        // Expected: bit-identical outputs and the same epochs, because each fix is
        // queued before its IMU row is processed in both orders (10 fixes at 1 Hz,
        // one on each whole second, 0..=9 s).
        let imu = at_rest(1001);
        let gnss: Vec<GnssRow> = (0..10).map(|k| fix(f64::from(k))).collect();
        let mut merged = MemorySink::default();
        let mut a = Navigator::new(config("given"), true, false).expect("navigator");
        a.run(&mut merge_rows(&imu, Some(&gnss), None), &mut merged).expect("run");
        let mut pushed = MemorySink::default();
        let mut b = Navigator::new(config("given"), true, false).expect("navigator");
        push_in_sim_order(&mut b, &imu, &gnss, &mut pushed);
        assert_eq!(a.counters().gnss_fixes, 10);
        assert_eq!(b.counters().gnss_fixes, 10);
        assert_eq!(a.counters().filter_epochs, b.counters().filter_epochs);
        assert_eq!(merged.nav.len(), 1001);
        assert_eq!(merged.nav.len(), pushed.nav.len());
        for (x, y) in merged.nav.iter().zip(&pushed.nav) {
            assert_eq!(format!("{:?}", x.row), format!("{:?}", y.row));
        }
    }

    #[test]
    fn the_filter_runs_with_gnss_or_log_and_enabled_only() {
        for (gnss, log, enabled, on) in [
            (false, false, true, false),
            (true, false, true, true),
            (false, true, true, true),
            (true, true, false, false),
        ] {
            let mut cfg = config("given");
            cfg.filter.enabled = enabled;
            assert_eq!(cfg.filter_on(gnss, log), on, "gnss {gnss} log {log} enabled {enabled}");
            let nav = Navigator::new(cfg, gnss, log).expect("navigator");
            assert_eq!(nav.has_filter(), on);
            assert_eq!(nav.estimator().is_some(), on);
        }
    }

    #[test]
    fn a_bad_row_stops_the_run_after_every_row_before_it() {
        #[derive(Debug, thiserror::Error)]
        #[error("imu.csv line {0}: not a number")]
        struct Bad(usize);
        let imu = at_rest(200);
        let rows: Vec<Result<ImuRow, Bad>> =
            imu.iter().enumerate().map(|(k, r)| if k == 150 { Err(Bad(k + 2)) } else { Ok(*r) }).collect();
        let mut src = crate::TimeMerge::new(
            rows,
            None::<std::vec::IntoIter<Result<GnssRow, Bad>>>,
            None::<std::vec::IntoIter<Result<LogRow, Bad>>>,
        );
        let mut nav = Navigator::new(config("given"), false, false).expect("navigator");
        let mut sink = MemorySink::default();
        let err = nav.run(&mut src, &mut sink).expect_err("the bad row stops the run");
        assert_eq!(err.to_string(), "imu.csv line 152: not a number");
        // Rows 0..150 (the held row 149 included) are navigated and written.
        assert_eq!(sink.nav.len(), 150);
        assert_eq!(nav.time(), Some(1.49));
    }

    #[test]
    fn an_alignment_that_does_not_finish_is_an_error_naming_the_phase() {
        let imu = at_rest(300);
        let mut nav = Navigator::new(config("quay"), false, false).expect("navigator");
        let mut sink = MemorySink::default();
        let err = nav.run(&mut merge_rows(&imu, None, None), &mut sink).expect_err("3 s cannot align");
        assert!(matches!(err, RunError::Align(AlignPhaseError::NotFinished { .. })), "{err}");
        assert!(sink.nav.is_empty(), "no navigation row while aligning");
        assert!(nav.integrator().is_none());
    }

    #[test]
    fn the_quay_alignment_hands_over_at_its_sample_with_the_unused_measurements() {
        // 20 min at rest: the quay alignment finishes (docs/alignment.md: a few
        // minutes for the paper's IMU on exact data). A log sample before the
        // alignment ends is unusable (older than the navigation's first sample);
        // a fix after it is used by the navigation.
        let imu = at_rest(20 * 60 * 100 + 1);
        let logs = [log(1.0), log(1199.0)];
        let gnss = [fix(1199.5)];
        let mut nav = Navigator::new(config("quay"), true, true).expect("navigator");
        let mut sink = MemorySink::default();
        nav.run(&mut merge_rows(&imu, Some(&gnss), Some(&logs)), &mut sink).expect("aligns and runs");
        let aligned: Vec<_> = sink.events.iter().filter(|e| e.kind == "aligned").collect();
        assert_eq!(aligned.len(), 1, "{:?}", sink.events);
        let t_aligned = aligned[0].t_s;
        assert!(aligned[0].detail.starts_with("Quay "), "{}", aligned[0].detail);
        assert!(t_aligned > 1.0 && t_aligned < 1199.0, "aligned at {t_aligned} s");
        // The first navigation row is the aligned sample.
        assert_eq!(sink.nav.first().map(|o| o.row.t_s), Some(t_aligned));
        // The aligned heading: the increments are exact, so the alignment's
        // estimate is the true 30° up to rounding (measured 9e-11° at 420 s, with
        // the alignment's σ 0.18°); 1e-6° leaves room for other float orders.
        let h = sink.nav[0].row.heading_deg;
        eprintln!("aligned at {t_aligned} s: {}; first row heading {h}°", aligned[0].detail);
        assert!((h - HEADING_DEG).abs() < 1e-6, "heading {h}");
        let c = nav.counters();
        assert_eq!(nav.skipped_before_start(), 1, "the log sample at 1 s");
        assert_eq!(c.log_samples, 2);
        assert_eq!(c.gnss_fixes, 1);
    }

    #[test]
    fn without_a_position_the_first_fix_gives_it_and_the_run_stays_moored() {
        // 20 min at rest, align = "quay" without a position, fixes at 1 Hz from
        // 0.5 s at the true position. Expected: the alignment starts after the
        // first fix (event position_source naming it), the navigation starts
        // moored (event moored_start, nav mode 3) and stays so (at rest: no
        // moored_end), and the filter runs although only the fixes aid it.
        let imu = at_rest(20 * 60 * 100 + 1);
        let gnss: Vec<GnssRow> = (0..1200).map(|k| fix(0.5 + f64::from(k))).collect();
        let text = format!("[initial]\nalign = \"quay\"\n[output]\nnav_rate_hz = 1.0\n");
        let cfg = RunConfig::from_toml_str(&text, "test nav.toml").expect("valid");
        let mut nav = Navigator::new(cfg, true, false).expect("navigator");
        let mut sink = MemorySink::default();
        nav.run(&mut merge_rows(&imu, Some(&gnss), None), &mut sink).expect("aligns and runs");
        let kinds: Vec<&str> = sink.events.iter().map(|e| e.kind).collect();
        let source = sink.events.iter().find(|e| e.kind == "position_source").expect("position_source");
        assert!(source.detail.starts_with("gnss fix t_s=0.500 "), "{}", source.detail);
        assert!((source.t_s - 0.5).abs() < 1e-9, "the first IMU row at or after the fix: {}", source.t_s);
        assert!(kinds.contains(&"moored_start") && !kinds.contains(&"moored_end"), "{kinds:?}");
        let last = sink.nav.last().expect("rows");
        assert_eq!(last.mode, crate::outputs::NavMode::Moored);
        let m = nav.estimator_node().and_then(crate::EstimatorNode::moored).expect("moored");
        assert!(m.active() && m.nis()[0].count > 500, "zero-velocity updates {}", m.nis()[0].count);
        // Without GNSS and without a position the run refuses to start.
        let cfg = RunConfig::from_toml_str(&text, "test nav.toml").expect("valid");
        let e = Navigator::new(cfg, false, false).expect_err("no position");
        assert!(e.to_string().contains("needs a GNSS receiver"), "{e}");
    }

    #[test]
    fn a_fix_without_height_and_velocity_gives_the_position_and_auto_aligns_at_the_quay() {
        // A GLL-only receiver (docs/nmea.md): position, no height, no velocity.
        // Expected: the position comes from the first fix with the height of
        // [vertical] h_ref_m (12 m here), and `auto`, with no fix that has a
        // velocity in its first AUTO_GNSS_WAIT_S, aligns at the quay.
        let imu = at_rest(15 * 60 * 100 + 1);
        let gnss: Vec<GnssRow> = (0..900)
            .map(|k| GnssRow { h_m: f64::NAN, v_enu_mps: [f64::NAN; 3], ..fix(0.5 + f64::from(k)) })
            .collect();
        let text = "[initial]\nalign = \"auto\"\n[vertical]\nh_ref_m = 12.0\n[output]\nnav_rate_hz = 1.0\n";
        let cfg = RunConfig::from_toml_str(text, "test nav.toml").expect("valid");
        let mut nav = Navigator::new(cfg, true, false).expect("navigator");
        let mut sink = MemorySink::default();
        nav.run(&mut merge_rows(&imu, Some(&gnss), None), &mut sink).expect("aligns and runs");
        let detail = |kind: &str| {
            sink.events.iter().find(|e| e.kind == kind).map(|e| e.detail.clone()).unwrap_or_default()
        };
        assert!(
            detail("position_source").starts_with("gnss fix t_s=0.500 "),
            "{}",
            detail("position_source")
        );
        assert!(detail("position_source").ends_with("h_m=12.00"), "{}", detail("position_source"));
        assert!(
            detail("align_mode").starts_with("auto -> quay: no GNSS fix with a velocity"),
            "{}",
            detail("align_mode")
        );
        let last = sink.nav.last().expect("rows");
        assert_eq!(last.mode, crate::outputs::NavMode::Moored);
        // At rest and moored: the height stays at the reference within the
        // position hold's vertical σ (2 m, estimator/src/moored.rs), ×3.
        assert!((last.row.h_m - 12.0).abs() < 6.0, "h {}", last.row.h_m);
    }
}
