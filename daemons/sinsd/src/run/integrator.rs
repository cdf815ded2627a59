//! `sinsd-integrator`: the strapdown integrator (pipeline::IntegratorNode) at the
//! IMU rate. Publishes a `NavState` per IMU sample, a `FilterEpoch` where a GNSS
//! fix or log sample is due (or in a long gap), and applies each `Correction`.
//!
//! Real time: never waits; a correction is applied when it arrives (the errors
//! it removes change little in the milliseconds since its epoch).
//! Lockstep: before integrating a sample it waits until it knows every GNSS fix
//! and log sample due at or before it (the next one has arrived, or the stream
//! ended), and after a filter epoch it holds until that epoch's correction has
//! arrived — the in-process order of `sinsctl run`, hence the same bits.
//!
//! With `[initial] align = "quay" | "sea"` (docs/alignment.md) the samples first go
//! to the alignment (`pipeline::alignment_phase::AlignmentStage`, the stage the
//! in-process navigator runs, with its hand-over): the
//! `NavState`s are published with mode `Aligning`, no valid bit and the alignment's
//! σ, an `AlignmentState` at each phase change and once a second; when the σ
//! criteria are met the navigation node starts at that sample from the aligned
//! state (its `NavState` sequence continues the aligning ones).

use std::collections::VecDeque;
use std::time::Duration;

use pipeline::alignment_phase::AlignmentStage;
use runtime::{EventLoop, Flow, Input, LoopOptions, Publisher, Subscriber, Wake, WatchdogInputs};
use shared_types::messages::{
    AlignmentPhase, AlignmentState, Correction, FilterEpoch, GnssFix, Header, Health, ImuSample, LogSpeed,
    NavMode, NavState,
};

/// What the integrator knows of a measurement stream.
#[derive(Debug, Default, Clone, Copy)]
struct Watermark {
    /// Time of the latest message received.
    latest_ns: Option<i64>,
    /// The stream ended (or the ship has no such sensor).
    ended: bool,
}

impl Watermark {
    /// Every message due at an IMU sample at `t_ns` (`pipeline::merge::due_ns`) has
    /// arrived: the stream ended or has a later one.
    fn covers(&self, t_ns: i64) -> bool {
        self.ended || self.latest_ns.is_some_and(|l| !pipeline::merge::due_ns(l, t_ns))
    }
}

/// The alignment before the navigation (`[initial] align = "quay" | "sea"`).
struct Aligning {
    /// The alignment, the measurements received while aligning, the hand-over.
    stage: AlignmentStage,
    /// `NavState`s published while aligning (the navigation's sequences follow).
    published: u64,
    /// Phase and sensor time of the last `AlignmentState` sent.
    reported: Option<(AlignmentPhase, i64)>,
}

struct Integrator<'a> {
    node: pipeline::IntegratorNode,
    aligning: Option<Aligning>,
    /// Added to the node's `NavState` sequences (the aligning samples came first).
    sequence_offset: u64,
    filter_on: bool,
    have_gnss: bool,
    lockstep: bool,
    imu: VecDeque<ImuSample>,
    imu_ended: bool,
    gnss: Watermark,
    log: Watermark,
    waiting: Option<FilterEpoch>,
    in_sample: bool,
    done: bool,
    rejected_imu: u64,
    /// The `IMU sample refused` warning, once per `LOG_INTERVAL_S` of sensor time.
    refused_log: RefusedLog,
    nav_out: &'a Publisher<NavState>,
    epoch_out: &'a Publisher<FilterEpoch>,
    align_out: &'a Publisher<AlignmentState>,
    state_file: Option<std::path::PathBuf>,
    last_saved_ns: Option<i64>,
}

impl Integrator<'_> {
    fn on_correction(&mut self, c: &Correction) -> anyhow::Result<()> {
        if c.header.has(Header::END_OF_STREAM) {
            return Ok(());
        }
        if let Some(w) = self.waiting {
            if (c.nav_sequence, c.header.sensor_time_ns) != (w.nav_sequence, w.header.sensor_time_ns) {
                anyhow::bail!(
                    "lockstep: correction for sample {} at {} ns while waiting for sample {} at {} ns",
                    c.nav_sequence,
                    c.header.sensor_time_ns,
                    w.nav_sequence,
                    w.header.sensor_time_ns
                );
            }
            self.waiting = None;
        }
        if !self.node.apply(c) {
            tracing::warn!(nav_sequence = c.nav_sequence, "correction with a non-finite value refused");
        }
        Ok(())
    }

    /// Integrate what can be integrated now.
    fn run(&mut self) -> anyhow::Result<()> {
        loop {
            if self.waiting.is_some() || self.done {
                return Ok(());
            }
            if self.in_sample {
                match self.node.next_epoch() {
                    Some(mut e) => {
                        e.nav_sequence = e.nav_sequence.wrapping_add(self.sequence_offset);
                        self.epoch_out.send_keep_sequence(e)?;
                        if self.lockstep {
                            self.waiting = Some(e);
                        }
                        continue;
                    }
                    None => self.in_sample = false,
                }
            }
            let Some(s) = self.imu.front().copied() else {
                if self.imu_ended {
                    self.finish()?;
                }
                return Ok(());
            };
            let t = s.header.sensor_time_ns;
            if self.lockstep && !(self.gnss.covers(t) && self.log.covers(t)) {
                return Ok(());
            }
            self.imu.pop_front();
            if self.aligning.is_some() && !self.align(&s)? {
                continue;
            }
            let result = self.node.on_imu(&s);
            // The node's IMU fault events (gaps bridged, long gaps, unusable
            // samples, restarts: docs/faults-imu.md), logged as the estimator logs
            // its mode and integrity events; one per fault, not per sample.
            for ev in self.node.take_events() {
                tracing::info!(t_s = ev.t_s, kind = ev.kind, "{}", ev.detail);
            }
            match result {
                Ok(mut nav) => {
                    nav.header.sequence = nav.header.sequence.wrapping_add(self.sequence_offset);
                    self.nav_out.send_keep_sequence(nav)?;
                    self.in_sample = true;
                    // Once a second of sensor time: the state a restart resumes from.
                    if let Some(f) = &self.state_file
                        && self.last_saved_ns.is_none_or(|l| t.saturating_sub(l) >= 1_000_000_000)
                        && let Some(state) = self.node.save()
                    {
                        self.last_saved_ns = Some(t);
                        crate::persist::save(f, &state)?;
                    }
                }
                Err(e) => {
                    // The state is kept; the sample is lost (and reported).
                    self.rejected_imu += 1;
                    if let Some(suppressed) = self.refused_log.admit(t) {
                        tracing::warn!(
                            t_ns = t,
                            refused = self.rejected_imu,
                            suppressed,
                            "IMU sample refused: {e}"
                        );
                    }
                }
            }
        }
    }

    /// One sample to the alignment; `true` when aligned at it (the navigation
    /// starts with this sample).
    fn align(&mut self, s: &ImuSample) -> anyhow::Result<bool> {
        let Some(a) = self.aligning.as_mut() else { return Ok(true) };
        let t = s.header.sensor_time_ns;
        let start = match a.stage.on_imu(s) {
            Ok(start) => start,
            Err(e) => {
                // As a refused navigation sample: lost and reported, the state kept.
                self.rejected_imu += 1;
                tracing::warn!(t_ns = t, "IMU sample refused by the alignment: {e}");
                return Ok(false);
            }
        };
        let Some(start) = start else {
            let status = a.stage.phase().status();
            let mut nav = NavState {
                header: Header { sensor_time_ns: t, sequence: a.published, ..Header::default() },
                ..NavState::default()
            };
            nav.set_mode(NavMode::Aligning);
            let phase = match status.map(|st| st.phase) {
                Some(alignment::AlignPhase::Aligning) => AlignmentPhase::Fine,
                Some(alignment::AlignPhase::Aligned) => AlignmentPhase::Aligned,
                _ => AlignmentPhase::Coarse,
            };
            let mut report = AlignmentState { header: nav.header, ..AlignmentState::default() };
            report.set_phase(phase);
            if let Some(st) = status.filter(|_| phase != AlignmentPhase::Coarse) {
                nav.sigma_heading = st.sigma_heading;
                nav.sigma_level_n = st.sigma_level;
                report.sigma_heading = st.sigma_heading;
                report.sigma_level_n = st.sigma_level;
            }
            self.nav_out.send_keep_sequence(nav)?;
            a.published += 1;
            // At each phase change and once a second of sensor time.
            if a.reported.is_none_or(|(p, tr)| p != phase || t.saturating_sub(tr) >= 1_000_000_000) {
                a.reported = Some((phase, t));
                self.align_out.send(report)?;
            }
            return Ok(false);
        };
        // Aligned at this sample: the navigation starts here from the aligned
        // state, its filter from the aligned attitude's σ (`NavigationStart::cfg`).
        let cfg = &start.cfg;
        let initial_sigma = if self.filter_on {
            Some(
                pipeline::EstimatorNode::initial_sigma(cfg)
                    .map_err(|e| anyhow::anyhow!("aligned start: {e}"))?,
            )
        } else {
            None
        };
        let mut node = pipeline::IntegratorNode::new(cfg, self.filter_on, self.have_gnss, initial_sigma);
        if self.filter_on {
            if self.have_gnss {
                for g in start.gnss.iter().copied() {
                    node.push_gnss(g);
                }
            }
            for l in start.log.iter().copied() {
                node.push_log(l);
            }
        }
        let (mode, start) = (start.mode, start.start);
        let i = &start.initial;
        let mut report = AlignmentState {
            header: Header { sensor_time_ns: t, ..Header::default() },
            sigma_heading: start.status.sigma_heading,
            sigma_level_n: start.status.sigma_level,
            lat: i.lat_deg.to_radians(),
            lon: i.lon_deg.to_radians(),
            h: i.h_m,
            v_n: [i.ve_mps, i.vn_mps, i.vu_mps],
            heading: i.heading_deg.to_radians(),
            pitch: i.pitch_deg.to_radians(),
            roll: i.roll_deg.to_radians(),
            gyro_drift_b: start.handover.gyro_drift_b.into(),
            accel_bias_b: start.handover.accel_bias_b.into(),
            ..AlignmentState::default()
        };
        report.covariance.copy_from_slice(start.handover.covariance.as_slice());
        report.set_phase(AlignmentPhase::Aligned);
        self.align_out.send(report)?;
        self.align_out.flush()?;
        let ev = start.event(mode);
        tracing::info!(t_s = ev.t_s, "aligned: {}", ev.detail);
        self.sequence_offset = a.published;
        self.node = node;
        self.aligning = None;
        Ok(true)
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        self.done = true;
        let mut n = NavState::default();
        n.header.set(Header::END_OF_STREAM, true);
        self.nav_out.send(n)?;
        let mut e = FilterEpoch::default();
        e.header.set(Header::END_OF_STREAM, true);
        self.epoch_out.send(e)?;
        tracing::info!("IMU stream ended");
        Ok(())
    }
}

/// Rate limit of the `IMU sample refused` warning: one line per
/// `pipeline::imu_faults::LOG_INTERVAL_S` of sensor time, with the number not
/// logged since (a stream of duplicates would otherwise log one line per sample).
#[derive(Debug, Default)]
struct RefusedLog {
    last_ns: Option<i64>,
    suppressed: u64,
}

impl RefusedLog {
    /// `Some(suppressed since the last line)` when a line may be logged at `t_ns`.
    fn admit(&mut self, t_ns: i64) -> Option<u64> {
        let interval_ns = shared_types::units::seconds_to_ns(pipeline::imu_faults::LOG_INTERVAL_S);
        // A time before the last line's (a restarted stream) re-opens the window.
        if self.last_ns.is_none_or(|l| t_ns.saturating_sub(l) >= interval_ns || t_ns < l) {
            self.last_ns = Some(t_ns);
            Some(std::mem::take(&mut self.suppressed))
        } else {
            self.suppressed = self.suppressed.saturating_add(1);
            None
        }
    }
}

/// Most IMU samples the lockstep integrator holds before integrating them (41 s
/// at 100 Hz; the measurements it receives reach one past the newest).
const LOCKSTEP_IMU_QUEUE: usize = 4096;

/// Receive at most `max` messages.
fn receive_n<T: runtime::Message>(
    input: &Subscriber<T>,
    max: usize,
    mut f: impl FnMut(T),
) -> Result<usize, runtime::PortError> {
    let mut n = 0;
    while n < max {
        let Some(m) = input.receive()? else { break };
        f(m);
        n += 1;
    }
    Ok(n)
}

/// Receive from a measurement stream whose latest time is `latest`; with
/// `horizon` (lockstep: the newest IMU time received) only while that is at or
/// before it + 1 ns, i.e. until the stream's watermark covers every IMU sample
/// received. `None`: everything queued.
fn receive_up_to<T: runtime::Message>(
    input: &Subscriber<T>,
    horizon: Option<i64>,
    mut latest: Option<i64>,
    mut f: impl FnMut(T),
) -> Result<usize, runtime::PortError> {
    let Some(newest) = horizon else { return input.drain(f) };
    let mut n = 0;
    while latest.is_none_or(|l| pipeline::merge::due_ns(l, newest)) {
        let Some(m) = input.receive()? else { break };
        if !m.header().has(Header::END_OF_STREAM) {
            latest = Some(m.header().sensor_time_ns);
        }
        f(m);
        n += 1;
    }
    Ok(n)
}

/// Real time: `NavState`s per notification of the sparse event service (the
/// supervisor's wake-ups: 10 Hz at 100 Hz).
pub const NAV_SPARSE_EVERY: u32 = 10;

/// The daemon body.
pub fn run(d: &mut crate::Daemon) -> anyhow::Result<()> {
    let nav_cfg = d.cfg.nav_config().map_err(crate::BadConfig)?;
    let filter_on = d.cfg.filter_on(&nav_cfg);
    let initial_sigma = if filter_on {
        Some(pipeline::EstimatorNode::initial_sigma(&nav_cfg).map_err(|e| crate::BadConfig(e.into()))?)
    } else {
        None
    };
    let ports = d.ports();
    // Real time: the supervisor is woken once per 10 samples (sparse notifier),
    // attitude consumers per sample.
    let nav_out = if d.lockstep() {
        Publisher::<NavState>::create(&d.node, &ports)?
    } else {
        Publisher::<NavState>::create(&d.node, &ports)?.with_sparse_notifier(
            &d.node,
            &ports,
            NAV_SPARSE_EVERY,
        )?
    };
    let epoch_out = Publisher::<FilterEpoch>::create(&d.node, &ports)?;
    let align_out = Publisher::<AlignmentState>::create(&d.node, &ports)?;
    let imu_in = Subscriber::<ImuSample>::create(&d.node, &ports)?;
    let gnss_in = Subscriber::<GnssFix>::create(&d.node, &ports)?;
    let log_in = Subscriber::<LogSpeed>::create(&d.node, &ports)?;
    let corr_in = Subscriber::<Correction>::create(&d.node, &ports)?;
    let sensors = d.cfg.sensors;
    let mut wait_for: Vec<&dyn Input> = vec![&imu_in];
    if filter_on {
        wait_for.push(&corr_in);
        if sensors.gnss {
            wait_for.push(&gnss_in);
        }
        if sensors.log {
            wait_for.push(&log_in);
        }
    }
    if !d.handshake(&wait_for)? {
        return Ok(());
    }
    let mut node = pipeline::IntegratorNode::new(&nav_cfg, filter_on, sensors.gnss, initial_sigma);
    let state_file = d.state_file();
    let mut resumed = false;
    if let Some(f) = &state_file
        && let Some(state) = crate::persist::load::<pipeline::persist::IntegratorState>(f)
    {
        tracing::warn!(
            file = %f.display(),
            t_s = state.t_s,
            "resuming from the saved solution: published as not valid (mode Aligning) until re-aligned"
        );
        node.resume_from(state);
        resumed = true;
    }
    // A restarted integrator resumes its saved solution instead of re-aligning.
    let aligning = match AlignmentStage::new(&nav_cfg).map_err(|e| crate::BadConfig(e.into()))? {
        Some(stage) if !resumed => Some(Aligning { stage, published: 0, reported: None }),
        _ => None,
    };
    let mut it = Integrator {
        node,
        aligning,
        sequence_offset: 0,
        filter_on,
        have_gnss: sensors.gnss,
        align_out: &align_out,
        state_file,
        last_saved_ns: None,
        lockstep: d.lockstep(),
        imu: VecDeque::new(),
        imu_ended: false,
        gnss: Watermark { ended: !(filter_on && sensors.gnss), ..Watermark::default() },
        log: Watermark { ended: !(filter_on && sensors.log), ..Watermark::default() },
        waiting: None,
        in_sample: false,
        done: false,
        rejected_imu: 0,
        refused_log: RefusedLog::default(),
        nav_out: &nav_out,
        epoch_out: &epoch_out,
    };
    d.ready(if filter_on { "integrating, filter epochs on" } else { "integrating free inertial" });
    let ev = EventLoop::new(LoopOptions {
        tick: Some(d.tick_period()),
        spin: d.spin(),
        stall_timeout: Some(Duration::from_secs_f64(d.cfg.stall_timeout_s)),
        watchdog: WatchdogInputs::Only(0),
        ..LoopOptions::default()
    })?;
    let inputs: [&dyn Input; 4] = [&imu_in, &corr_in, &gnss_in, &log_in];
    let (signals, systemd, reporter) = (&d.signals, &d.systemd, &mut d.reporter);
    let lockstep = d.cfg.timing == crate::Timing::Lockstep;
    let mut nav_counted = 0_u64;
    let mut error: Option<anyhow::Error> = None;
    ev.run(&inputs, Some(signals), systemd, |wake| {
        match wake {
            Wake::Input(_) => {
                // Every input at every wake-up, in both timing modes. Reading only
                // the woken input in real time failed the 30x real-time test twice
                // (heading 80 σ, then 1565 σ from batch; docs/benchmarks.md,
                // "Daemon performance, 2026-12-20"); the cause is not found yet.
                let drain = |_: usize| true;
                let r = (|| -> anyhow::Result<()> {
                    // Corrections first (they unblock a held epoch), then the IMU,
                    // then the measurements (they move the watermarks); all before
                    // integrating.
                    let mut corrections = Vec::new();
                    if drain(1) {
                        corr_in.drain(|c| corrections.push(c))?;
                    }
                    for c in &corrections {
                        it.on_correction(c)?;
                    }
                    // Lockstep: at most LOCKSTEP_IMU_QUEUE samples held here, and
                    // the measurements only as far as they need (to one past the
                    // newest), so neither this queue nor the node's
                    // (MAX_QUEUED_MEASUREMENTS, the oldest dropped) grows while a
                    // fast replay runs ahead (a 2 h lockstep run lost the fixes
                    // past 4096 and held the whole IMU stream); the rest waits in
                    // the subscribers, back-pressure on the ingest daemons. Loop
                    // until nothing more can be received (the integration waits
                    // for a correction, a measurement or the IMU).
                    let mut n = 0_usize;
                    loop {
                        let imu_room = if lockstep {
                            LOCKSTEP_IMU_QUEUE.saturating_sub(it.imu.len())
                        } else {
                            usize::MAX
                        };
                        let got_imu = if drain(0) {
                            receive_n(&imu_in, imu_room, |s| {
                                if s.header.has(Header::END_OF_STREAM) {
                                    it.imu_ended = true;
                                } else {
                                    it.imu.push_back(s);
                                }
                            })?
                        } else {
                            0
                        };
                        let horizon = (lockstep && !it.imu_ended)
                            .then(|| it.imu.back().map_or(i64::MIN, |s| s.header.sensor_time_ns));
                        let got_gnss = if drain(2) {
                            receive_up_to(&gnss_in, horizon, it.gnss.latest_ns, |g| {
                                if g.header.has(Header::END_OF_STREAM) {
                                    it.gnss.ended = true;
                                } else {
                                    it.gnss.latest_ns = Some(g.header.sensor_time_ns);
                                    if let Some(a) = it.aligning.as_mut() {
                                        a.stage.push_gnss(g);
                                    } else if filter_on && sensors.gnss && !it.node.push_gnss(g) {
                                        tracing::warn!(
                                            t_ns = g.header.sensor_time_ns,
                                            "GNSS fix out of order, skipped"
                                        );
                                    }
                                }
                            })?
                        } else {
                            0
                        };
                        let got_log = if drain(3) {
                            receive_up_to(&log_in, horizon, it.log.latest_ns, |l| {
                                if l.header.has(Header::END_OF_STREAM) {
                                    it.log.ended = true;
                                } else {
                                    it.log.latest_ns = Some(l.header.sensor_time_ns);
                                    if let Some(a) = it.aligning.as_mut().filter(|_| filter_on && sensors.log)
                                    {
                                        a.stage.push_log(l);
                                    } else if filter_on && sensors.log && !it.node.push_log(l) {
                                        tracing::warn!(
                                            t_ns = l.header.sensor_time_ns,
                                            "log sample out of order, skipped"
                                        );
                                    }
                                }
                            })?
                        } else {
                            0
                        };
                        n += got_imu;
                        it.run()?;
                        if !lockstep || got_imu + got_gnss + got_log == 0 {
                            break;
                        }
                    }
                    reporter.health.inputs(n as u64);
                    nav_out.flush()?;
                    epoch_out.flush()?;
                    align_out.flush()?;
                    Ok(())
                })();
                if let Err(e) = r {
                    error = Some(e);
                }
                reporter.health.set_flag(Health::INPUT_STALE, false);
            }
            Wake::Stalled(_) => reporter.health.set_flag(Health::INPUT_STALE, true),
            Wake::Tick => {
                let sent = nav_out.sent();
                reporter.health.outputs(sent - nav_counted);
                nav_counted = sent;
                reporter
                    .health
                    .set_drops(imu_in.drops() + gnss_in.drops() + log_in.drops() + corr_in.drops());
                reporter.tick();
                for i in &inputs {
                    let _ = i.connect();
                }
            }
            Wake::Reload => {
                tracing::info!("SIGHUP: the integrator keeps its configuration (restart to change it)")
            }
        }
        if error.is_some() || (it.done && lockstep) { Flow::Stop } else { Flow::Continue }
    })?;
    error.map_or(Ok(()), Err)
}
