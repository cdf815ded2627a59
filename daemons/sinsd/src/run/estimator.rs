//! `sinsd-estimator`: the 17-state filter and the estimation schedule
//! (pipeline::EstimatorNode): at each `FilterEpoch` from the integrator, after
//! the maneuver states of the navigation samples up to the epoch's, one epoch;
//! publishes the estimates, then the correction.
//!
//! Lockstep: an epoch waits until the maneuver state of its own navigation sample
//! has arrived (the in-process order). Real time: the estimator is woken by its
//! filter epochs only (run/wake.rs) and reads the maneuver states that have
//! arrived at each epoch and at each tick; the supervisor is woken once per 20
//! navigation samples, so they are at most ≈ 20 samples (0.2 s of sensor time)
//! old, whatever the replay speed; the turn detector smooths over minutes.
//! (Waiting for the epoch's own state instead makes each correction wait for a
//! second process: with the supervisor woken every 10 samples the 30× realtime
//! test failed by 70 σ; woken at each epoch and the estimator holding the epoch
//! for at most 50 ms, it failed by 0.47 σ at load 11, where the old daemons fail
//! by 0.33 σ: docs/decisions.md, "Wake-up rates".)
//!
//! With `[initial] align = "quay" | "sea"` the filter is created when the
//! integrator's `AlignmentState` says aligned (it precedes the first epoch), with
//! the aligned attitude's σ as its attitude prior — what `sinsctl run` does.

use std::collections::VecDeque;
use std::process::ExitCode;

use runtime::{
    CommonArgs, Cx, Delivery, Flow, Input, Inputs, ItemSubscriber, PortConfig, Publisher, Subscriber, Totals,
    WatchdogInputs,
};
use shared_types::messages::{
    AlignmentPhase, AlignmentState, Correction, Covariance, Estimates, FilterEpoch, Header, ManeuverState,
    ManeuverStateBatch,
};

use super::wake;
use crate::config;
use crate::daemon::{BadConfig, Daemon, launch};

/// Sensor time between two `Covariance` messages for the supervisor's maneuver
/// advisor (docs/advisor.md): its advice looks hours ahead, a minute-old
/// covariance is current enough, and 2.3 KB a minute costs nothing.
pub const COVARIANCE_PERIOD_S: f64 = 60.0;

/// The daemon's entry point.
pub fn body(name: &'static str, args: &CommonArgs) -> ExitCode {
    launch(name, args, start)
}

/// Build the estimator from its config and serve it.
fn start(d: &mut Daemon<config::Estimator>) -> anyhow::Result<()> {
    let nav_cfg = config::nav_config(&d.file, &d.cfg.nav).map_err(BadConfig)?;
    let have_gnss = d.cfg.sensors.gnss;
    let mut node = pipeline::EstimatorNode::new(&nav_cfg, have_gnss).map_err(|e| BadConfig(e.into()))?;
    let state_file = d.cfg.state_file.as_deref().map(|f| d.resolve(f));
    let mut resumed = false;
    if let Some(f) = &state_file
        && let Some(state) = crate::persist::load::<pipeline::persist::EstimatorState>(f)
    {
        node.restore(&state).map_err(|e| anyhow::anyhow!("{}: {e}", f.display()))?;
        tracing::info!(file = %f.display(), t_s = state.t_s, "resumed the estimate and covariance");
        resumed = true;
    }
    // Aligning first (and not resuming): the filter waits for the aligned state.
    let aligning = nav_cfg.initial.align != pipeline::config::AlignMode::Given && !resumed;
    let ports = Ports::open(d)?;
    let mut est = Estimator {
        node: (!aligning).then_some(node),
        aligning,
        filter_on: d.cfg.sensors.filter_on(&nav_cfg),
        nav_cfg,
        have_gnss,
        lockstep: d.lockstep(),
        state_file,
        durable: crate::persist::DurableEvery::default(),
        ports: &ports,
        pending_epochs: VecDeque::new(),
        pending_maneuvers: VecDeque::new(),
        last_covariance_t: f64::NEG_INFINITY,
        ended: false,
        epochs_received: 0,
        epochs_done: 0,
    };
    d.serve(&mut est)?;
    Ok(())
}

/// The estimator's ports.
struct Ports {
    est_out: Publisher<Estimates>,
    cov_out: Publisher<Covariance>,
    corr_out: Publisher<Correction>,
    epochs: Subscriber<FilterEpoch>,
    maneuvers: ItemSubscriber<ManeuverStateBatch>,
    alignment: Subscriber<AlignmentState>,
}

impl Ports {
    fn open(d: &Daemon<config::Estimator>) -> anyhow::Result<Self> {
        let (node, ports) = (d.node(), d.ports());
        Ok(Self {
            est_out: Publisher::create(node, &ports)?,
            // Advisory: safe overflow in both timing modes, as the supervisor's subscriber.
            cov_out: Publisher::create(node, &PortConfig { delivery: Delivery::SafeOverflow, ..ports })?,
            corr_out: Publisher::create(node, &ports)?,
            epochs: Subscriber::create(node, &ports)?,
            // Real time: read at each epoch and tick, never woken by them (run/wake.rs).
            // Lockstep: the supervisor's batches (issue 19).
            maneuvers: if d.lockstep() {
                ItemSubscriber::batched(node, &ports)?
            } else {
                ItemSubscriber::Each(Subscriber::create_batched(node, &ports, wake::READ_AT_EPOCH)?)
            },
            alignment: Subscriber::create(node, &ports)?,
        })
    }
}

struct Estimator<'p> {
    /// The filter; `None` until the alignment has finished.
    node: Option<pipeline::EstimatorNode>,
    aligning: bool,
    filter_on: bool,
    nav_cfg: pipeline::RunConfig,
    have_gnss: bool,
    lockstep: bool,
    state_file: Option<std::path::PathBuf>,
    /// At most one fsynced save per wall second (persist.rs).
    durable: crate::persist::DurableEvery,
    ports: &'p Ports,
    pending_epochs: VecDeque<FilterEpoch>,
    pending_maneuvers: VecDeque<ManeuverState>,
    last_covariance_t: f64,
    ended: bool,
    epochs_received: u64,
    epochs_done: u64,
}

impl<'p> runtime::Node<'p> for Estimator<'p> {
    type Error = anyhow::Error;

    fn inputs(&self) -> Inputs<'p> {
        let p = self.ports;
        // Real time: not woken by the maneuver states (read at each epoch).
        let mut inputs: Vec<&'p dyn Input> = vec![&p.epochs];
        if self.lockstep {
            inputs.push(&p.maneuvers);
        }
        if self.aligning {
            inputs.push(&p.alignment);
        }
        Inputs::Ports(inputs)
    }

    /// The alignment state is published once per phase: it may never come.
    fn handshake(&self) -> Vec<&'p dyn Input> {
        vec![&self.ports.epochs, &self.ports.maneuvers]
    }

    /// The filter epochs (the maneuver states follow the navigation stream).
    fn main_inputs(&self) -> WatchdogInputs {
        WatchdogInputs::Only(0)
    }

    fn status(&self) -> String {
        if self.filter_on { "estimating" } else { "idle: the filter is off ([filter] or [sensors])" }
            .to_string()
    }

    fn on_input(&mut self, _input: usize, _cx: &mut Cx<'_>) -> anyhow::Result<Flow> {
        // The alignment first: its aligned state precedes the first epoch.
        self.receive_alignment()?;
        self.receive()?;
        self.step()?;
        self.ports.est_out.flush()?;
        self.ports.corr_out.flush()?;
        Ok(if self.ended && self.lockstep { Flow::Stop } else { Flow::Continue })
    }

    /// Real time: the maneuver states are not attached to the loop; read them at
    /// the tick too, so that their queue never holds more than a tick's worth.
    fn on_tick(&mut self, _cx: &mut Cx<'_>) -> anyhow::Result<()> {
        if !self.lockstep {
            self.receive()?;
            self.step()?;
            self.ports.est_out.flush()?;
            self.ports.corr_out.flush()?;
        }
        Ok(())
    }

    fn totals(&self) -> Totals {
        let p = self.ports;
        Totals {
            inputs: self.epochs_received,
            outputs: self.epochs_done,
            drops: p.epochs.drops() + p.maneuvers.drops(),
            gate_rejections: self.node.as_ref().map_or(0, |n| n.counters().gate_rejections),
        }
    }
}

impl Estimator<'_> {
    /// The aligned state starts the filter.
    fn receive_alignment(&mut self) -> anyhow::Result<()> {
        let mut started = None;
        self.ports.alignment.drain(|a| {
            if self.node.is_none() && started.is_none() && a.phase() == Ok(AlignmentPhase::Aligned) {
                started = Some(self.start_aligned(&a));
            }
        })?;
        if let Some(n) = started {
            self.node = Some(n?);
        }
        Ok(())
    }

    /// The filter from the aligned state, with the aligned attitude's σ as its prior.
    fn start_aligned(&self, a: &AlignmentState) -> anyhow::Result<pipeline::EstimatorNode> {
        let mut cfg = self.nav_cfg.clone();
        cfg.estimator.initial_attitude_sigma_deg =
            [a.sigma_level_n[0].to_degrees(), a.sigma_level_n[1].to_degrees(), a.sigma_heading.to_degrees()];
        let mut started = pipeline::EstimatorNode::new(&cfg, self.have_gnss)
            .and_then(|mut n| n.take_over(a.gyro_drift_b, a.accel_bias_b, &a.covariance).map(|()| n))
            .map_err(|e| anyhow::anyhow!("aligned start: {e}"))?;
        // Moored after a quay alignment (pipeline::moored), as `Navigator`: with
        // `auto` the integrator aligned at the quay when the ship was at rest, and
        // the aligned velocity tells (zero at the quay, the ship's at sea).
        let quay = match cfg.initial.align {
            pipeline::config::AlignMode::Quay => true,
            pipeline::config::AlignMode::Auto => a.v_n[0].hypot(a.v_n[1]) < cfg.moored.departure_speed_mps,
            _ => false,
        };
        if quay && cfg.may_moor() {
            started.start_moored(cfg.moored, (a.lat, a.lon, a.h));
            tracing::info!(
                lat = a.lat.to_degrees(),
                lon = a.lon.to_degrees(),
                h_m = a.h,
                "moored at the aligned position"
            );
        }
        tracing::info!(sigma_heading_deg = a.sigma_heading.to_degrees(), "aligned: the filter starts");
        Ok(started)
    }

    /// Queue the maneuver states, then the epochs.
    fn receive(&mut self) -> anyhow::Result<()> {
        let p = self.ports;
        p.maneuvers.drain(|m| {
            if !m.header.has(Header::END_OF_STREAM) {
                self.pending_maneuvers.push_back(m);
            }
        })?;
        let n = p.epochs.drain(|e| self.pending_epochs.push_back(e))?;
        self.epochs_received += n as u64;
        Ok(())
    }

    /// Run the epochs that can run now (lockstep: each after its own sample's
    /// maneuver state).
    fn step(&mut self) -> anyhow::Result<()> {
        while let Some(req) = self.pending_epochs.front().copied() {
            if req.header.has(Header::END_OF_STREAM) {
                self.pending_epochs.pop_front();
                self.end_of_stream()?;
                return Ok(());
            }
            let Some(node) = self.node.as_mut() else {
                // Cannot happen in order (the aligned state is published before the
                // first epoch and drained first); reported, not silently absorbed.
                self.pending_epochs.pop_front();
                tracing::warn!(t_s = req.t_s, "filter epoch before the alignment finished: skipped");
                continue;
            };
            while let Some(m) = self.pending_maneuvers.front().copied() {
                if m.nav_sequence > req.nav_sequence {
                    break;
                }
                self.pending_maneuvers.pop_front();
                node.on_maneuver(&m);
            }
            if self.lockstep && node.maneuver_sequence() != Some(req.nav_sequence) {
                return Ok(());
            }
            self.pending_epochs.pop_front();
            self.epoch(&req)?;
        }
        Ok(())
    }

    /// One epoch: estimates, correction, now and then the covariance, the state file.
    fn epoch(&mut self, req: &FilterEpoch) -> anyhow::Result<()> {
        let Some(node) = self.node.as_mut() else { return Ok(()) };
        let p = self.ports;
        let r = node.on_epoch(req)?;
        for ev in &r.events {
            tracing::info!(t_s = ev.t_s, kind = ev.kind, "{}", ev.detail);
        }
        // Estimates first: a recorder that sees the integrator's next sample
        // must already have the estimates of this epoch (docs/daemons.md).
        p.est_out.send_keep_sequence(r.estimates)?;
        p.corr_out.send_keep_sequence(r.correction)?;
        if req.t_s - self.last_covariance_t >= COVARIANCE_PERIOD_S {
            self.last_covariance_t = req.t_s;
            p.cov_out.send(covariance_message(node, &r.estimates))?;
            p.cov_out.flush()?;
        }
        if let Some(f) = &self.state_file {
            self.durable.save(f, &node.save(req.t_s))?;
        }
        self.epochs_done += 1;
        Ok(())
    }

    /// The epochs ended: so do the estimates and corrections.
    fn end_of_stream(&mut self) -> anyhow::Result<()> {
        let mut e = Estimates::default();
        e.header.set(Header::END_OF_STREAM, true);
        self.ports.est_out.send(e)?;
        let mut c = Correction::default();
        c.header.set(Header::END_OF_STREAM, true);
        self.ports.corr_out.send(c)?;
        self.ended = true;
        Ok(())
    }
}

/// The advisor's view of the filter after an epoch: covariance, window, aiding.
fn covariance_message(node: &pipeline::EstimatorNode, estimates: &Estimates) -> Covariance {
    let mut m = Covariance {
        header: Header { sensor_time_ns: estimates.header.sensor_time_ns, ..Header::default() },
        ..Covariance::default()
    };
    m.p.copy_from_slice(node.estimator().covariance().as_slice());
    m.aiding = estimates.mode;
    if let Some(plan) = node.plan() {
        m.header.set(Covariance::WINDOW_OPEN, plan.window_open);
        if let Some(end) = plan.window_end_s {
            m.window_end_ns = shared_types::units::seconds_to_ns(end);
        }
    }
    m
}
