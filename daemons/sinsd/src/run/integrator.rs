//! `sinsd-integrator`: the strapdown integrator (pipeline::IntegratorNode) at the
//! IMU rate. Publishes a `NavState` per IMU sample, a `FilterEpoch` where a GNSS
//! fix or log sample is due (or in a long gap), and applies each `Correction`.
//!
//! Real time: never waits; a correction is applied when it arrives (the errors
//! it removes change little in the milliseconds since its epoch).
//! Lockstep: before integrating a sample it waits until it knows every GNSS fix
//! and log sample due at or before it (the next one has arrived, or the stream
//! ended), and after a filter epoch it holds until that epoch's correction has
//! arrived — the in-process order of `sinsctl run`, hence the same bits. The
//! lockstep IMU samples come in batches (`ImuBatch`) and the `NavState`s go out
//! in batches (`NavStateBatch`), each ended at a filter epoch and before the
//! integrator waits (issue 19: one message per epoch instead of per sample).
//!
//! With `[initial] align = "quay" | "sea"` (docs/alignment.md) the samples first go
//! to the alignment (`pipeline::alignment_phase::AlignmentStage`, the stage the
//! in-process navigator runs, with its hand-over): the
//! `NavState`s are published with mode `Aligning`, no valid bit and the alignment's
//! σ, an `AlignmentState` at each phase change and once a second; when the σ
//! criteria are met the navigation node starts at that sample from the aligned
//! state (its `NavState` sequence continues the aligning ones).

use std::collections::VecDeque;
use std::path::PathBuf;
use std::process::ExitCode;

use pipeline::alignment_phase::AlignmentStage;
use runtime::{
    CommonArgs, Cx, Flow, Input, Inputs, ItemPublisher, ItemSubscriber, Publisher, Subscriber, Totals,
    WatchdogInputs,
};
use shared_types::messages::{
    AlignmentPhase, AlignmentState, Correction, FilterEpoch, GnssFix, Header, ImuBatch, ImuSample, LogSpeed,
    NavMode, NavState, NavStateBatch,
};

use super::wake;
use crate::config::{self, Sensors};
use crate::daemon::{BadConfig, Daemon, launch};

/// Real time: `NavState`s per notification of the sparse event service (sinsd-web's
/// wake-ups: 10 Hz at 100 Hz; the supervisor has its own batches, run/wake.rs).
pub const NAV_SPARSE_EVERY: u32 = 10;

/// Most IMU samples the lockstep integrator holds before integrating them (41 s
/// at 100 Hz; the measurements it receives reach one past the newest).
const LOCKSTEP_IMU_QUEUE: usize = 4096;

/// The daemon's entry point.
pub fn body(name: &'static str, args: &CommonArgs) -> ExitCode {
    launch(name, args, start)
}

/// Build the integrator from its config and serve it.
fn start(d: &mut Daemon<config::Integrator>) -> anyhow::Result<()> {
    let nav_cfg = config::nav_config(&d.file, &d.cfg.nav).map_err(BadConfig)?;
    let sensors = d.cfg.sensors;
    let filter_on = sensors.filter_on(&nav_cfg);
    let initial_sigma = if filter_on {
        Some(pipeline::EstimatorNode::initial_sigma(&nav_cfg).map_err(|e| BadConfig(e.into()))?)
    } else {
        None
    };
    let ports = Ports::open(d)?;
    let mut node = pipeline::IntegratorNode::new(&nav_cfg, filter_on, sensors.gnss, initial_sigma);
    let state_file = d.cfg.state_file.as_deref().map(|f| d.resolve(f));
    let resumed_at = resume(&mut node, state_file.as_ref());
    // A restarted integrator continues its saved solution (caught up from the IMU
    // history) instead of re-aligning.
    let aligning = match AlignmentStage::new(&nav_cfg, sensors.gnss).map_err(|e| BadConfig(e.into()))? {
        Some(stage) if resumed_at.is_none() => Some(Aligning { stage, published: 0, reported: None }),
        _ => None,
    };
    let mut it = Integrator::new(&ports, node, aligning, filter_on, sensors, d.lockstep(), state_file);
    it.resumed_at_ns = resumed_at;
    it.resumed_correction = it.node.last_correction();
    d.serve(&mut it)?;
    Ok(())
}

/// Resume the saved solution, if there is one; its sensor time [ns] if resumed.
fn resume(node: &mut pipeline::IntegratorNode, state_file: Option<&PathBuf>) -> Option<i64> {
    let f = state_file?;
    let state = crate::persist::load::<pipeline::persist::IntegratorState>(f)?;
    let t_ns = shared_types::units::seconds_to_ns(state.t_s);
    tracing::warn!(
        file = %f.display(),
        t_s = state.t_s,
        "resuming from the saved solution: the IMU samples after it come from the IMU publisher's history"
    );
    node.resume_from(state);
    Some(t_ns)
}

/// The integrator's ports (the node borrows them; the loop holds their listeners).
struct Ports {
    nav_out: ItemPublisher<NavStateBatch>,
    epoch_out: Publisher<FilterEpoch>,
    align_out: Publisher<AlignmentState>,
    imu_in: ItemSubscriber<ImuBatch>,
    gnss_in: Subscriber<GnssFix>,
    log_in: Subscriber<LogSpeed>,
    corr_in: Subscriber<Correction>,
}

impl Ports {
    fn open(d: &Daemon<config::Integrator>) -> anyhow::Result<Self> {
        let (node, ports) = (d.node(), d.ports());
        // Real time: attitude consumers are woken per sample, the supervisor once
        // per `NAV_BATCH_EVERY` samples (run/wake.rs), sinsd-web once per 10
        // samples (sparse notifier).
        // Lockstep: batches of `NavState`s, of IMU samples in (issue 19).
        let (nav_out, imu_in) = if d.lockstep() {
            (ItemPublisher::batched(node, &ports)?, ItemSubscriber::batched(node, &ports)?)
        } else {
            (
                ItemPublisher::Each(
                    Publisher::<NavState>::create(node, &ports)?
                        .with_sparse_notifier(node, &ports, NAV_SPARSE_EVERY)?
                        .with_batch_notifier(node, &ports, wake::NAV_BATCH_EVENT, wake::NAV_BATCH_EVERY)?,
                ),
                ItemSubscriber::Each(Subscriber::create(node, &ports)?),
            )
        };
        Ok(Self {
            nav_out,
            epoch_out: Publisher::create(node, &ports)?,
            align_out: Publisher::create(node, &ports)?,
            imu_in,
            gnss_in: Subscriber::create(node, &ports)?,
            log_in: Subscriber::create(node, &ports)?,
            corr_in: Subscriber::create(node, &ports)?,
        })
    }
}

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
    have_log: bool,
    lockstep: bool,
    imu: VecDeque<ImuSample>,
    imu_ended: bool,
    /// IMU samples received (the health report's input rate).
    imu_received: u64,
    gnss: Watermark,
    log: Watermark,
    waiting: Option<FilterEpoch>,
    in_sample: bool,
    done: bool,
    rejected_imu: u64,
    /// The `IMU sample refused` warning, once per `LOG_INTERVAL_S` of sensor time.
    refused_log: RefusedLog,
    nav_out: &'a ItemPublisher<NavStateBatch>,
    epoch_out: &'a Publisher<FilterEpoch>,
    align_out: &'a Publisher<AlignmentState>,
    imu_in: &'a ItemSubscriber<ImuBatch>,
    gnss_in: &'a Subscriber<GnssFix>,
    log_in: &'a Subscriber<LogSpeed>,
    corr_in: &'a Subscriber<Correction>,
    state_file: Option<PathBuf>,
    /// A correction was applied: save the state once this wake-up's `NavState`s
    /// are out (the file write is not on the 100 Hz path's latency).
    save_due: bool,
    last_saved_ns: Option<i64>,
    /// At most one fsynced save per wall second (persist.rs).
    durable: crate::persist::DurableEvery,
    /// Sensor time of the resumed state: samples and measurements at or before it
    /// (the IMU history, the GNSS and log history of one) are in it already.
    resumed_at_ns: Option<i64>,
    /// IMU samples of the history skipped for that reason.
    skipped_imu: u64,
    /// The last correction in the resumed state: it, and any older, come again
    /// from the correction service's history and are in the state already.
    resumed_correction: Option<(i64, u64)>,
}

impl<'a> runtime::Node<'a> for Integrator<'a> {
    type Error = anyhow::Error;

    fn inputs(&self) -> Inputs<'a> {
        Inputs::Ports(vec![self.imu_in, self.corr_in, self.gnss_in, self.log_in])
    }

    /// The IMU, and with the filter the corrections and the measurements the ship has.
    fn handshake(&self) -> Vec<&'a dyn Input> {
        let mut wait_for: Vec<&'a dyn Input> = vec![self.imu_in];
        if self.filter_on {
            wait_for.push(self.corr_in);
            if self.have_gnss {
                wait_for.push(self.gnss_in);
            }
            if self.have_log {
                wait_for.push(self.log_in);
            }
        }
        wait_for
    }

    /// The IMU stream (corrections, fixes and log samples come at 1 Hz or not at all).
    fn main_inputs(&self) -> WatchdogInputs {
        WatchdogInputs::Only(0)
    }

    fn status(&self) -> String {
        if self.filter_on { "integrating, filter epochs on" } else { "integrating free inertial" }.to_string()
    }

    /// Every input at every wake-up, in both timing modes. Reading only the woken
    /// input in real time failed the 30x real-time test twice (heading 80 σ, then
    /// 1565 σ from batch; docs/benchmarks.md, "Daemon performance, 2026-12-20");
    /// the cause is not found yet.
    fn on_input(&mut self, _input: usize, _cx: &mut Cx<'_>) -> anyhow::Result<Flow> {
        self.receive_and_integrate()?;
        Ok(if self.done && self.lockstep { Flow::Stop } else { Flow::Continue })
    }

    fn totals(&self) -> Totals {
        Totals {
            inputs: self.imu_received,
            outputs: self.nav_out.sent(),
            drops: self.imu_in.drops() + self.gnss_in.drops() + self.log_in.drops() + self.corr_in.drops(),
            gate_rejections: 0,
        }
    }
}

impl<'a> Integrator<'a> {
    fn new(
        ports: &'a Ports,
        node: pipeline::IntegratorNode,
        aligning: Option<Aligning>,
        filter_on: bool,
        sensors: Sensors,
        lockstep: bool,
        state_file: Option<PathBuf>,
    ) -> Self {
        Self {
            node,
            aligning,
            sequence_offset: 0,
            filter_on,
            have_gnss: sensors.gnss,
            have_log: sensors.log,
            lockstep,
            imu: VecDeque::new(),
            imu_ended: false,
            imu_received: 0,
            gnss: Watermark { ended: !(filter_on && sensors.gnss), ..Watermark::default() },
            log: Watermark { ended: !(filter_on && sensors.log), ..Watermark::default() },
            waiting: None,
            in_sample: false,
            done: false,
            rejected_imu: 0,
            refused_log: RefusedLog::default(),
            nav_out: &ports.nav_out,
            epoch_out: &ports.epoch_out,
            align_out: &ports.align_out,
            imu_in: &ports.imu_in,
            gnss_in: &ports.gnss_in,
            log_in: &ports.log_in,
            corr_in: &ports.corr_in,
            state_file,
            save_due: false,
            last_saved_ns: None,
            durable: crate::persist::DurableEvery::default(),
            resumed_at_ns: None,
            skipped_imu: 0,
            resumed_correction: None,
        }
    }

    /// Lockstep: corrections first (they unblock a held epoch), then the IMU,
    /// then the measurements (they move the watermarks); all before integrating.
    /// Real time: the IMU and the measurements, the integration, then the
    /// corrections.
    ///
    /// Lockstep: at most [`LOCKSTEP_IMU_QUEUE`] samples held here, and the
    /// measurements only as far as they need (to one past the newest), so neither
    /// this queue nor the node's (`MAX_QUEUED_MEASUREMENTS`, the oldest dropped)
    /// grows while a fast replay runs ahead (a 2 h lockstep run lost the fixes past
    /// 4096 and held the whole IMU stream); the rest waits in the subscribers,
    /// back-pressure on the ingest daemons. Loop until nothing more can be
    /// received (the integration waits for a correction, a measurement or the IMU).
    fn receive_and_integrate(&mut self) -> anyhow::Result<()> {
        // Lockstep: the correction first, it releases the held epoch. Real time:
        // after this wake-up's samples are integrated and their `NavState`s
        // published, so that the attitude consumers are not kept waiting by it
        // (the correction's own work, its state save); the next sample is the
        // first it corrects, 10 ms later, which the errors it removes do not
        // notice (docs/daemons.md, "Two timing modes").
        if self.lockstep {
            self.apply_corrections()?;
        }
        loop {
            let got_imu = self.receive_imu()?;
            let horizon = (self.lockstep && !self.imu_ended)
                .then(|| self.imu.back().map_or(i64::MIN, |s| s.header.sensor_time_ns));
            let got_gnss = self.receive_gnss(horizon)?;
            let got_log = self.receive_log(horizon)?;
            self.imu_received += got_imu as u64;
            self.integrate()?;
            if !self.lockstep || got_imu + got_gnss + got_log == 0 {
                break;
            }
        }
        self.nav_out.flush()?;
        self.epoch_out.flush()?;
        self.align_out.flush()?;
        if !self.lockstep {
            self.apply_corrections()?;
        }
        if std::mem::take(&mut self.save_due) {
            self.save_state_now()?;
        }
        Ok(())
    }

    fn apply_corrections(&mut self) -> anyhow::Result<()> {
        let mut corrections = Vec::new();
        self.corr_in.drain(|c| corrections.push(c))?;
        for c in &corrections {
            self.on_correction(c)?;
        }
        Ok(())
    }

    fn receive_imu(&mut self) -> anyhow::Result<usize> {
        let room = if self.lockstep { LOCKSTEP_IMU_QUEUE.saturating_sub(self.imu.len()) } else { usize::MAX };
        let input = self.imu_in;
        let resumed_at = self.resumed_at_ns;
        let mut skipped = 0;
        let n = receive_n(input, room, |s| {
            if s.header.has(Header::END_OF_STREAM) {
                self.imu_ended = true;
            } else if resumed_at.is_some_and(|r| s.header.sensor_time_ns <= r) {
                skipped += 1;
            } else {
                self.imu.push_back(s);
            }
        })?;
        if skipped > 0 {
            if self.skipped_imu == 0 {
                tracing::info!(
                    skipped,
                    "IMU history before the resumed state skipped (integrated before the restart)"
                );
            }
            self.skipped_imu += skipped;
        }
        Ok(n)
    }

    fn receive_gnss(&mut self, horizon: Option<i64>) -> anyhow::Result<usize> {
        let input = self.gnss_in;
        let resumed_at = self.resumed_at_ns;
        Ok(receive_up_to(input, horizon, self.gnss.latest_ns, |g| {
            if g.header.has(Header::END_OF_STREAM) {
                self.gnss.ended = true;
                return;
            }
            self.gnss.latest_ns = Some(g.header.sensor_time_ns);
            if resumed_at.is_some_and(|r| g.header.sensor_time_ns <= r) {
                // Paired before the restart (due at a sample at or before the state).
                return;
            }
            if let Some(a) = self.aligning.as_mut() {
                a.stage.push_gnss(g);
            } else if self.filter_on && self.have_gnss && !self.node.push_gnss(g) {
                tracing::warn!(t_ns = g.header.sensor_time_ns, "GNSS fix out of order, skipped");
            }
        })?)
    }

    fn receive_log(&mut self, horizon: Option<i64>) -> anyhow::Result<usize> {
        let input = self.log_in;
        let use_log = self.filter_on && self.have_log;
        let resumed_at = self.resumed_at_ns;
        Ok(receive_up_to(input, horizon, self.log.latest_ns, |l| {
            if l.header.has(Header::END_OF_STREAM) {
                self.log.ended = true;
                return;
            }
            self.log.latest_ns = Some(l.header.sensor_time_ns);
            if resumed_at.is_some_and(|r| l.header.sensor_time_ns <= r) {
                return;
            }
            if let Some(a) = self.aligning.as_mut().filter(|_| use_log) {
                a.stage.push_log(l);
            } else if use_log && !self.node.push_log(l) {
                tracing::warn!(t_ns = l.header.sensor_time_ns, "log sample out of order, skipped");
            }
        })?)
    }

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
        if self.resumed_correction.is_some_and(|r| (c.header.sensor_time_ns, c.nav_sequence) <= r) {
            tracing::info!(nav_sequence = c.nav_sequence, "correction already in the resumed state, skipped");
            return Ok(());
        }
        if !self.node.apply(c) {
            tracing::warn!(nav_sequence = c.nav_sequence, "correction with a non-finite value refused");
        }
        // The corrected state before this wake-up ends: a restart must not lose
        // a correction the estimator counts as applied. Saved after the sample
        // that arrived with it is integrated and published (`receive_and_integrate`):
        // the file write took the correction's sample, 1.3 % of all, off the
        // latency of the others (docs/benchmarks.md, "Latency breakdown").
        self.save_due = true;
        Ok(())
    }

    /// Integrate what can be integrated now: the epochs due at the last sample,
    /// then the queued samples, until an epoch's correction or a measurement is
    /// awaited (lockstep) or the queue is empty.
    fn integrate(&mut self) -> anyhow::Result<()> {
        while self.waiting.is_none() && !self.done {
            if self.in_sample {
                if self.publish_next_epoch()? {
                    continue;
                }
                self.in_sample = false;
            }
            let Some(s) = self.imu.front().copied() else {
                if self.imu_ended {
                    self.end_of_stream()?;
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
            self.navigate(&s)?;
        }
        Ok(())
    }

    /// The next filter epoch due at the current sample, published; `false` if none.
    fn publish_next_epoch(&mut self) -> anyhow::Result<bool> {
        let Some(mut e) = self.node.next_epoch() else { return Ok(false) };
        e.nav_sequence = e.nav_sequence.wrapping_add(self.sequence_offset);
        if self.lockstep {
            // The batch ends with the epoch's own sample: the supervisor's
            // maneuver state of it, which the estimator waits for, follows at once.
            self.nav_out.flush()?;
        }
        self.epoch_out.send_keep_sequence(e)?;
        if self.lockstep {
            self.waiting = Some(e);
        }
        // A restart must not request this epoch a second time.
        self.save_state_now()?;
        Ok(true)
    }

    /// One sample through the navigation node: its `NavState`, or a refusal.
    fn navigate(&mut self, s: &ImuSample) -> anyhow::Result<()> {
        let t = s.header.sensor_time_ns;
        let result = self.node.on_imu(s);
        // The node's IMU fault events (gaps bridged, long gaps, unusable samples,
        // restarts: docs/faults-imu.md), logged as the estimator logs its mode and
        // integrity events; one per fault, not per sample.
        for ev in self.node.take_events() {
            tracing::info!(t_s = ev.t_s, kind = ev.kind, "{}", ev.detail);
        }
        match result {
            Ok(mut nav) => {
                nav.header.sequence = nav.header.sequence.wrapping_add(self.sequence_offset);
                self.nav_out.send_keep_sequence(nav)?;
                self.in_sample = true;
                self.save_state(t)?;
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
        Ok(())
    }

    /// The state a restart resumes from, now (after an epoch or a correction:
    /// about twice a second at 1 Hz epochs).
    fn save_state_now(&mut self) -> anyhow::Result<()> {
        if let Some(f) = &self.state_file
            && let Some(state) = self.node.save()
        {
            crate::persist::save_with(f, &state, false)?;
        }
        Ok(())
    }

    /// Once a second of sensor time: the state a restart resumes from.
    fn save_state(&mut self, t: i64) -> anyhow::Result<()> {
        if let Some(f) = &self.state_file
            && self.last_saved_ns.is_none_or(|l| t.saturating_sub(l) >= 1_000_000_000)
            && let Some(state) = self.node.save()
        {
            self.last_saved_ns = Some(t);
            self.durable.save(f, &state)?;
        }
        Ok(())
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
        // The position's source and `auto`'s decision (events.csv in `sinsctl run`).
        for ev in a.stage.take_events() {
            tracing::info!(t_s = ev.t_s, kind = ev.kind, "{}", ev.detail);
        }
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

    /// The IMU stream ended: tell the consumers (a lockstep system then stops).
    fn end_of_stream(&mut self) -> anyhow::Result<()> {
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

/// Receive at most `max` messages.
fn receive_n<B: runtime::Batch>(
    input: &ItemSubscriber<B>,
    max: usize,
    mut f: impl FnMut(B::Item),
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
