//! `sinsd-supervisor`: the turn detector on every navigation sample
//! (pipeline::SupervisorNode, method.md "Maneuver flag"), publishing one
//! `ManeuverState` per `NavState`.
//!
//! Real time: woken once per 10 `NavState`s (runtime `Subscriber::create_sparse`
//! on the integrator's sparse notifier), not per sample: the detector smooths the
//! heading rate over minutes (five 15 s lags) and its turn flag feeds a 1 Hz
//! filter, so 0.1 s of delay changes nothing, while a wake-up per sample would
//! cost ≈ 0.5 % of a core (docs/benchmarks.md). Lockstep: woken per batch of 64
//! and at each epoch, as fast as the replay runs.

use std::time::Duration;

use runtime::{
    Delivery, EventLoop, Flow, Input, LoopOptions, PortConfig, Publisher, Subscriber, Wake, WatchdogInputs,
};
use shared_types::messages::{Advice, Covariance, Header, ManeuverState, NavMode, NavState};

/// The daemon body.
pub fn run(d: &mut crate::Daemon) -> anyhow::Result<()> {
    let nav_cfg = d.cfg.nav_config().map_err(crate::BadConfig)?;
    let mut node =
        pipeline::SupervisorNode::new(nav_cfg.maneuver, nav_cfg.filter.sideslip_lag_time_constant_s)
            .map_err(|e| crate::BadConfig(e.into()))?;
    let ports = d.ports();
    // One notification per batch read (the flush after each drain), not per
    // message: the estimator wakes once per batch.
    let out = Publisher::<ManeuverState>::create(&d.node, &PortConfig { notify_every: u32::MAX, ..ports })?;
    let input = if d.lockstep() {
        Subscriber::<NavState>::create(&d.node, &ports)?
    } else {
        Subscriber::<NavState>::create_sparse(&d.node, &ports)?
    };
    // The covariance subscriber exists only with the advisor: one that is never
    // drained would, in lockstep (back-pressure), block the estimator after 256
    // covariances.
    let advisor_ports = if d.cfg.advisor.enabled {
        // Advisory topics never hold the replay back: safe overflow in both
        // timing modes (the estimator's covariance publisher agrees).
        let advisory = PortConfig { delivery: Delivery::SafeOverflow, ..ports };
        Some((
            Subscriber::<Covariance>::create(&d.node, &advisory)?,
            Publisher::<Advice>::create(&d.node, &advisory)?,
        ))
    } else {
        None
    };
    let mut advisor = if d.cfg.advisor.enabled {
        Some(super::advisor::Advisor::start(&d.cfg.advisor, &nav_cfg).map_err(crate::BadConfig)?)
    } else {
        None
    };
    let mut last_nav: Option<NavState> = None;
    let mut last_man: Option<ManeuverState> = None;
    if !d.handshake(&[&input])? {
        return Ok(());
    }
    d.ready("detecting turns");
    let lockstep = d.lockstep();
    let ev = EventLoop::new(LoopOptions {
        tick: Some(d.tick_period()),
        spin: d.spin(),
        stall_timeout: Some(Duration::from_secs_f64(d.cfg.stall_timeout_s)),
        // The navigation stream is the one that must flow (covariances come once
        // a minute of sensor time).
        watchdog: WatchdogInputs::Only(0),
        ..LoopOptions::default()
    })?;
    let inputs: Vec<&dyn Input> = match &advisor_ports {
        Some((covariance_in, _)) => vec![&input, covariance_in],
        None => vec![&input],
    };
    let (signals, systemd, reporter) = (&d.signals, &d.systemd, &mut d.reporter);
    let mut error = None;
    let mut ended = false;
    let mut out_counted = 0_u64;
    ev.run(&inputs, Some(signals), systemd, |wake| {
        match wake {
            Wake::Input(_) => {
                let r = input.drain(|nav| {
                    if ended {
                        return;
                    }
                    if nav.header.has(Header::END_OF_STREAM) {
                        ended = true;
                        let mut m = ManeuverState::default();
                        m.header.set(Header::END_OF_STREAM, true);
                        m.header.sequence = u64::MAX;
                        if let Err(e) = out.send(m) {
                            error = Some(e.into());
                        }
                        return;
                    }
                    // Aligning, no attitude yet: nothing to detect (the navigation
                    // starts after the alignment, as in `sinsctl run`; the recorder
                    // writes no row for these samples).
                    if nav.mode() == Ok(NavMode::Aligning) && !nav.attitude_rates[0].is_finite() {
                        return;
                    }
                    match node.on_nav(&nav) {
                        Ok((m, event)) => {
                            last_nav = Some(nav);
                            last_man = Some(m);
                            if let Some(ev) = event {
                                tracing::info!(?ev, "turn event");
                            }
                            if let Err(e) = out.send_keep_sequence(m) {
                                error = Some(e.into());
                            }
                        }
                        Err(e) => reporter.health.error(2, &e.to_string()),
                    }
                });
                match r.and_then(|n| out.flush().map(|()| n)) {
                    Ok(n) => reporter.health.inputs(n as u64),
                    Err(e) => error = Some(e.into()),
                }
                if let (Some(a), Some((covariance_in, _))) = (advisor.as_mut(), &advisor_ports) {
                    let drained = covariance_in.drain(|c| {
                        if !c.header.has(Header::END_OF_STREAM) {
                            a.on_covariance(&c);
                        }
                    });
                    if let Err(e) = drained {
                        error = Some(e.into());
                    }
                    a.maybe_request(last_nav.as_ref(), last_man.as_ref());
                }
                reporter.health.set_flag(shared_types::messages::Health::INPUT_STALE, false);
            }
            Wake::Stalled(0) => reporter.health.set_flag(shared_types::messages::Health::INPUT_STALE, true),
            Wake::Stalled(_) => {}
            Wake::Tick => {
                reporter.health.outputs(out.sent() - out_counted);
                out_counted = out.sent();
                reporter.health.set_drops(input.drops());
                reporter.tick();
                let _ = input.connect();
                // Hand the last Advice to a late joiner (`sinsctl status`).
                if let Some((_, advice_out)) = &advisor_ports {
                    let _ = advice_out.update_connections();
                }
            }
            Wake::Reload => {
                tracing::info!("SIGHUP: the detector keeps its configuration (restart to change it)")
            }
        }
        if let (Some(a), Some((_, advice_out))) = (advisor.as_mut(), &advisor_ports) {
            let mut done = a.results();
            if ended && lockstep {
                done.extend(a.finish(Duration::from_secs(30)));
            }
            for advice in done {
                if let Err(e) = advice_out.send(advice).and_then(|_| advice_out.flush()) {
                    error = Some(e.into());
                }
            }
        }
        if error.is_some() || (ended && lockstep) { Flow::Stop } else { Flow::Continue }
    })?;
    error.map_or(Ok(()), Err)
}
