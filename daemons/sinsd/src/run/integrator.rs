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

use std::collections::VecDeque;
use std::time::Duration;

use runtime::{EventLoop, Flow, Input, LoopOptions, Publisher, Subscriber, Wake, WatchdogInputs};
use shared_types::messages::{
    Correction, FilterEpoch, GnssFix, Header, Health, ImuSample, LogSpeed, NavState,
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
    /// Every message with a time ≤ `t_ns` (+1 ns, the pairing tolerance) has arrived.
    fn covers(&self, t_ns: i64) -> bool {
        self.ended || self.latest_ns.is_some_and(|l| l > t_ns + 1)
    }
}

struct Integrator<'a> {
    node: pipeline::IntegratorNode,
    lockstep: bool,
    imu: VecDeque<ImuSample>,
    imu_ended: bool,
    gnss: Watermark,
    log: Watermark,
    waiting: Option<FilterEpoch>,
    in_sample: bool,
    done: bool,
    rejected_imu: u64,
    nav_out: &'a Publisher<NavState>,
    epoch_out: &'a Publisher<FilterEpoch>,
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
                    Some(e) => {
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
            match self.node.on_imu(&s) {
                Ok(nav) => {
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
                    tracing::warn!(t_ns = t, "IMU sample refused: {e}");
                }
            }
        }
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
    if let Some(f) = &state_file
        && let Some(state) = crate::persist::load::<pipeline::persist::IntegratorState>(f)
    {
        tracing::warn!(
            file = %f.display(),
            t_s = state.t_s,
            "resuming from the saved solution: published as not valid (mode Aligning) until re-aligned"
        );
        node.resume_from(state);
    }
    let mut it = Integrator {
        node,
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
                let r = (|| -> anyhow::Result<()> {
                    // Corrections first (they unblock a held epoch), then the
                    // measurements (they move the watermarks), then the IMU.
                    let mut corrections = Vec::new();
                    corr_in.drain(|c| corrections.push(c))?;
                    for c in &corrections {
                        it.on_correction(c)?;
                    }
                    gnss_in.drain(|g| {
                        if g.header.has(Header::END_OF_STREAM) {
                            it.gnss.ended = true;
                        } else {
                            it.gnss.latest_ns = Some(g.header.sensor_time_ns);
                            if filter_on && sensors.gnss && !it.node.push_gnss(g) {
                                tracing::warn!(
                                    t_ns = g.header.sensor_time_ns,
                                    "GNSS fix out of order, skipped"
                                );
                            }
                        }
                    })?;
                    log_in.drain(|l| {
                        if l.header.has(Header::END_OF_STREAM) {
                            it.log.ended = true;
                        } else {
                            it.log.latest_ns = Some(l.header.sensor_time_ns);
                            if filter_on && sensors.log && !it.node.push_log(l) {
                                tracing::warn!(
                                    t_ns = l.header.sensor_time_ns,
                                    "log sample out of order, skipped"
                                );
                            }
                        }
                    })?;
                    let n = imu_in.drain(|s| {
                        if s.header.has(Header::END_OF_STREAM) {
                            it.imu_ended = true;
                        } else {
                            it.imu.push_back(s);
                        }
                    })?;
                    reporter.health.inputs(n as u64);
                    it.run()?;
                    nav_out.flush()?;
                    epoch_out.flush()?;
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
