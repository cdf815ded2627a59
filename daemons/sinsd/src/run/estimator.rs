//! `sinsd-estimator`: the 17-state filter and the estimation schedule
//! (pipeline::EstimatorNode): at each `FilterEpoch` from the integrator, after
//! the maneuver states of the navigation samples up to the epoch's, one epoch;
//! publishes the estimates, then the correction.
//!
//! Lockstep: an epoch waits until the maneuver state of its own navigation sample
//! has arrived (the in-process order). Real time: it uses the maneuver states
//! that have arrived. The supervisor is woken once per 10 navigation samples, so
//! they are at most ≈ 10 samples (0.1 s of sensor time) old, whatever the replay
//! speed; the turn detector smooths over minutes. (Waiting for the epoch's own
//! state instead delays each correction by up to a supervisor period, which at
//! 30× replay is several epochs: the realtime test then failed by 70 σ.)
//!
//! With `[initial] align = "quay" | "sea"` the filter is created when the
//! integrator's `AlignmentState` says aligned (it precedes the first epoch), with
//! the aligned attitude's σ as its attitude prior — what `sinsctl run` does.

use std::collections::VecDeque;
use std::time::Duration;

use runtime::{
    Delivery, EventLoop, Flow, Input, LoopOptions, PortConfig, Publisher, Subscriber, Wake, WatchdogInputs,
};
use shared_types::messages::{
    AlignmentPhase, AlignmentState, Correction, Covariance, Estimates, FilterEpoch, Header, Health,
    ManeuverState,
};

/// Sensor time between two `Covariance` messages for the supervisor's maneuver
/// advisor (docs/advisor.md): its advice looks hours ahead, a minute-old
/// covariance is current enough, and 2.3 KB a minute costs nothing.
pub const COVARIANCE_PERIOD_S: f64 = 60.0;

/// The daemon body.
pub fn run(d: &mut crate::Daemon) -> anyhow::Result<()> {
    let nav_cfg = d.cfg.nav_config().map_err(crate::BadConfig)?;
    let have_gnss = d.cfg.sensors.gnss;
    let mut node =
        Some(pipeline::EstimatorNode::new(&nav_cfg, have_gnss).map_err(|e| crate::BadConfig(e.into()))?);
    let state_file = d.state_file();
    let mut resumed = false;
    if let (Some(f), Some(n)) = (&state_file, node.as_mut())
        && let Some(state) = crate::persist::load::<pipeline::persist::EstimatorState>(f)
    {
        n.restore(&state).map_err(|e| anyhow::anyhow!("{}: {e}", f.display()))?;
        tracing::info!(file = %f.display(), t_s = state.t_s, "resumed the estimate and covariance");
        resumed = true;
    }
    // Aligning first (and not resuming): the filter waits for the aligned state.
    let aligning = nav_cfg.initial.align != pipeline::config::AlignMode::Given && !resumed;
    if aligning {
        node = None;
    }
    let ports = d.ports();
    let est_out = Publisher::<Estimates>::create(&d.node, &ports)?;
    // Advisory: safe overflow in both timing modes, as the supervisor's subscriber.
    let cov_out =
        Publisher::<Covariance>::create(&d.node, &PortConfig { delivery: Delivery::SafeOverflow, ..ports })?;
    let last_covariance_t = std::cell::Cell::new(f64::NEG_INFINITY);
    let corr_out = Publisher::<Correction>::create(&d.node, &ports)?;
    let epochs = Subscriber::<FilterEpoch>::create(&d.node, &ports)?;
    let maneuvers = Subscriber::<ManeuverState>::create(&d.node, &ports)?;
    let alignment = Subscriber::<AlignmentState>::create(&d.node, &ports)?;
    if !d.handshake(&[&epochs, &maneuvers])? {
        return Ok(());
    }
    d.ready("estimating");
    let lockstep = d.lockstep();
    let ev = EventLoop::new(LoopOptions {
        tick: Some(d.tick_period()),
        spin: d.spin(),
        stall_timeout: Some(Duration::from_secs_f64(d.cfg.stall_timeout_s.max(5.0))),
        watchdog: WatchdogInputs::Only(0),
        ..LoopOptions::default()
    })?;
    let inputs: Vec<&dyn Input> =
        if aligning { vec![&epochs, &maneuvers, &alignment] } else { vec![&epochs, &maneuvers] };
    let (signals, systemd, reporter) = (&d.signals, &d.systemd, &mut d.reporter);
    let mut pending_epochs: VecDeque<FilterEpoch> = VecDeque::new();
    let mut pending_maneuvers: VecDeque<ManeuverState> = VecDeque::new();
    let mut error: Option<anyhow::Error> = None;
    let mut ended = false;
    let step = |node: &mut Option<pipeline::EstimatorNode>,
                pending_epochs: &mut VecDeque<FilterEpoch>,
                pending_maneuvers: &mut VecDeque<ManeuverState>,
                reporter: &mut crate::daemon::Reporter|
     -> anyhow::Result<bool> {
        while let Some(req) = pending_epochs.front().copied() {
            if req.header.has(Header::END_OF_STREAM) {
                let mut e = Estimates::default();
                e.header.set(Header::END_OF_STREAM, true);
                est_out.send(e)?;
                let mut c = Correction::default();
                c.header.set(Header::END_OF_STREAM, true);
                corr_out.send(c)?;
                pending_epochs.pop_front();
                return Ok(true);
            }
            let Some(node) = node.as_mut() else {
                // Cannot happen in order (the aligned state is published before the
                // first epoch and drained first); reported, not silently absorbed.
                pending_epochs.pop_front();
                tracing::warn!(t_s = req.t_s, "filter epoch before the alignment finished: skipped");
                continue;
            };
            while let Some(m) = pending_maneuvers.front().copied() {
                if m.nav_sequence > req.nav_sequence {
                    break;
                }
                pending_maneuvers.pop_front();
                node.on_maneuver(&m);
            }
            if lockstep && node.maneuver_sequence() != Some(req.nav_sequence) {
                return Ok(false);
            }
            pending_epochs.pop_front();
            let r = node.on_epoch(&req)?;
            for ev in &r.events {
                tracing::info!(t_s = ev.t_s, kind = ev.kind, "{}", ev.detail);
            }
            // Estimates first: a recorder that sees the integrator's next sample
            // must already have the estimates of this epoch (docs/daemons.md).
            est_out.send_keep_sequence(r.estimates)?;
            corr_out.send_keep_sequence(r.correction)?;
            if req.t_s - last_covariance_t.get() >= COVARIANCE_PERIOD_S {
                last_covariance_t.set(req.t_s);
                cov_out.send(covariance_message(node, &r.estimates))?;
                cov_out.flush()?;
            }
            if let Some(f) = &state_file {
                crate::persist::save(f, &node.save(req.t_s))?;
            }
            reporter.health.outputs(1);
            reporter.health.set_gate_rejections(node.counters().gate_rejections);
        }
        Ok(false)
    };
    ev.run(&inputs, Some(signals), systemd, |wake| {
        match wake {
            Wake::Input(_) => {
                // The alignment first: its aligned state precedes the first epoch.
                let aligned = alignment.drain(|a| {
                    if node.is_none() && a.phase() == Ok(AlignmentPhase::Aligned) {
                        let mut cfg = nav_cfg.clone();
                        cfg.estimator.initial_attitude_sigma_deg = [
                            a.sigma_level_n[0].to_degrees(),
                            a.sigma_level_n[1].to_degrees(),
                            a.sigma_heading.to_degrees(),
                        ];
                        let started = pipeline::EstimatorNode::new(&cfg, have_gnss).and_then(|mut n| {
                            n.take_over(a.gyro_drift_b, a.accel_bias_b, &a.covariance).map(|()| n)
                        });
                        match started {
                            Ok(n) => {
                                tracing::info!(
                                    sigma_heading_deg = a.sigma_heading.to_degrees(),
                                    "aligned: the filter starts"
                                );
                                node = Some(n);
                            }
                            Err(e) => error = Some(anyhow::anyhow!("aligned start: {e}")),
                        }
                    }
                });
                if let Err(e) = aligned {
                    error = Some(e.into());
                }
                let drained = maneuvers
                    .drain(|m| {
                        if !m.header.has(Header::END_OF_STREAM) {
                            pending_maneuvers.push_back(m);
                        }
                    })
                    .and_then(|_| epochs.drain(|e| pending_epochs.push_back(e)));
                match drained {
                    Ok(n) => reporter.health.inputs(n as u64),
                    Err(e) => error = Some(e.into()),
                }
                let stepped = step(&mut node, &mut pending_epochs, &mut pending_maneuvers, reporter)
                    .and_then(|end| {
                        est_out.flush()?;
                        corr_out.flush()?;
                        Ok(end)
                    });
                match stepped {
                    Ok(true) => ended = true,
                    Ok(false) => {}
                    Err(e) => error = Some(e),
                }
                reporter.health.set_flag(Health::INPUT_STALE, false);
            }
            Wake::Stalled(_) => reporter.health.set_flag(Health::INPUT_STALE, true),
            Wake::Tick => {
                reporter.health.set_drops(epochs.drops() + maneuvers.drops());
                reporter.tick();
                let _ = epochs.connect();
                let _ = maneuvers.connect();
            }
            Wake::Reload => {
                tracing::info!("SIGHUP: the filter keeps its configuration (restart to change it)")
            }
        }
        if error.is_some() || (ended && lockstep) { Flow::Stop } else { Flow::Continue }
    })?;
    error.map_or(Ok(()), Err)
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
