//! `sinsd-supervisor`: the turn detector on every navigation sample
//! (pipeline::SupervisorNode, method.md "Maneuver flag"), publishing one
//! `ManeuverState` per `NavState`, and the maneuver advisor (docs/advisor.md).
//!
//! Real time: woken once per 20 `NavState`s (runtime `Subscriber::create_batched`
//! on the integrator's `detector` batch notifier, run/wake.rs), not per sample:
//! the detector smooths the heading rate over minutes (five 15 s lags) and its
//! turn flag feeds a 1 Hz filter, so 0.2 s of delay changes nothing, while a
//! wake-up per sample would cost ≈ 0.5 % of a core (docs/benchmarks.md).
//! Lockstep: reads the integrator's `NavStateBatch`es (one per filter epoch)
//! and answers each with one `ManeuverStateBatch` (issue 19), as fast as the
//! replay runs.

use std::process::ExitCode;
use std::time::Duration;

use runtime::{
    CommonArgs, Cx, Delivery, Exit, Flow, Input, Inputs, ItemPublisher, ItemSubscriber, PortConfig,
    Publisher, Subscriber, Totals, WatchdogInputs,
};
use shared_types::messages::{
    Advice, Covariance, Header, ManeuverState, ManeuverStateBatch, NavMode, NavState, NavStateBatch,
};

use super::advisor::Advisor;
use super::wake;
use crate::config;
use crate::daemon::{BadConfig, Daemon, launch};

/// How long a lockstep supervisor waits for the advice still being computed when
/// the stream ends (one advice costs ≈ 0.6 s of CPU in a release build, tens of
/// seconds in a debug build on a loaded machine). The launcher waits longer for
/// a lockstep system to exit (`system::LOCKSTEP_EXIT_TIMEOUT`), so a late advice
/// is given up by the supervisor, not killed with it.
pub const ADVICE_AT_END: Duration = Duration::from_secs(30);

/// The daemon's entry point.
pub fn body(name: &'static str, args: &CommonArgs) -> ExitCode {
    launch(name, args, start)
}

/// Build the detector (and the advisor) from the config and serve them.
fn start(d: &mut Daemon<config::Supervisor>) -> anyhow::Result<()> {
    let nav_cfg = config::nav_config(&d.file, &d.cfg.nav).map_err(BadConfig)?;
    let node = pipeline::SupervisorNode::new(nav_cfg.maneuver, nav_cfg.filter.sideslip_lag_time_constant_s)
        .map_err(|e| BadConfig(e.into()))?;
    let ports = Ports::open(d)?;
    let advisor = if d.cfg.advisor.enabled {
        Some(Advisor::start(&d.cfg.advisor, &nav_cfg).map_err(BadConfig)?)
    } else {
        None
    };
    let mut sup = Supervisor {
        node,
        ports: &ports,
        advisor,
        lockstep: d.lockstep(),
        last_nav: None,
        last_man: None,
        ended: false,
        received: 0,
    };
    d.serve(&mut sup)?;
    Ok(())
}

/// The supervisor's ports.
struct Ports {
    out: ItemPublisher<ManeuverStateBatch>,
    input: ItemSubscriber<NavStateBatch>,
    /// The advisor's input and output (only with the advisor: a covariance
    /// subscriber that is never drained would, in lockstep (back-pressure), block
    /// the estimator after 256 covariances).
    advisory: Option<(Subscriber<Covariance>, Publisher<Advice>)>,
}

impl Ports {
    fn open(d: &Daemon<config::Supervisor>) -> anyhow::Result<Self> {
        let (node, ports) = (d.node(), d.ports());
        // One notification per batch read (the flush after each drain), not per
        // message: the estimator wakes once per batch.
        // Lockstep: one batch out per batch read (issue 19).
        let (out, input) = if d.lockstep() {
            (ItemPublisher::batched(node, &ports)?, ItemSubscriber::batched(node, &ports)?)
        } else {
            (
                ItemPublisher::Each(Publisher::create(
                    node,
                    &PortConfig { notify_every: u32::MAX, ..ports },
                )?),
                ItemSubscriber::Each(Subscriber::create_batched(node, &ports, wake::NAV_BATCH_EVENT)?),
            )
        };
        let advisory = if d.cfg.advisor.enabled {
            // Advisory topics never hold the replay back: safe overflow in both
            // timing modes (the estimator's covariance publisher agrees).
            let advisory = PortConfig { delivery: Delivery::SafeOverflow, ..ports };
            Some((Subscriber::create(node, &advisory)?, Publisher::create(node, &advisory)?))
        } else {
            None
        };
        Ok(Self { out, input, advisory })
    }
}

struct Supervisor<'p> {
    node: pipeline::SupervisorNode,
    ports: &'p Ports,
    advisor: Option<Advisor>,
    lockstep: bool,
    last_nav: Option<NavState>,
    last_man: Option<ManeuverState>,
    ended: bool,
    received: u64,
}

impl<'p> runtime::Node<'p> for Supervisor<'p> {
    type Error = anyhow::Error;

    fn inputs(&self) -> Inputs<'p> {
        let p = self.ports;
        let mut inputs: Vec<&'p dyn Input> = vec![&p.input];
        if let Some((covariance_in, _)) = &p.advisory {
            inputs.push(covariance_in);
        }
        Inputs::Ports(inputs)
    }

    /// Covariances come once a minute of sensor time, and only with the filter on.
    fn handshake(&self) -> Vec<&'p dyn Input> {
        vec![&self.ports.input]
    }

    /// The navigation stream (covariances come once a minute of sensor time).
    fn main_inputs(&self) -> WatchdogInputs {
        WatchdogInputs::Only(0)
    }

    fn status(&self) -> String {
        "detecting turns".to_string()
    }

    fn on_input(&mut self, _input: usize, cx: &mut Cx<'_>) -> anyhow::Result<Flow> {
        self.detect(cx)?;
        self.ports.out.flush()?;
        if let (Some(a), Some((covariance_in, _))) = (self.advisor.as_mut(), &self.ports.advisory) {
            covariance_in.drain(|c| {
                if !c.header.has(Header::END_OF_STREAM) {
                    a.on_covariance(&c);
                }
            })?;
            a.maybe_request(self.last_nav.as_ref(), self.last_man.as_ref());
        }
        self.publish_advice(false)?;
        Ok(if self.ended && self.lockstep { Flow::Stop } else { Flow::Continue })
    }

    fn on_tick(&mut self, _cx: &mut Cx<'_>) -> anyhow::Result<()> {
        // Hand the last Advice to a late joiner (`sinsctl status`).
        if let Some((_, advice_out)) = &self.ports.advisory {
            let _ = advice_out.update_connections();
        }
        self.publish_advice(false)
    }

    fn totals(&self) -> Totals {
        Totals {
            inputs: self.received,
            outputs: self.ports.out.sent(),
            drops: self.ports.input.drops(),
            gate_rejections: 0,
        }
    }

    /// The end of a lockstep replay: its last advice is published before the daemon stops.
    fn finish(&mut self, _exit: Exit, _cx: &mut Cx<'_>) -> anyhow::Result<()> {
        if self.ended && self.lockstep { self.publish_advice(true) } else { Ok(()) }
    }
}

impl Supervisor<'_> {
    /// The turn detector on every queued navigation sample.
    fn detect(&mut self, cx: &mut Cx<'_>) -> anyhow::Result<()> {
        let mut error = None;
        let n = self.ports.input.drain(|nav| {
            if self.ended || error.is_some() {
                return;
            }
            if let Err(e) = self.on_nav(&nav, cx) {
                error = Some(e);
            }
        })?;
        self.received += n as u64;
        error.map_or(Ok(()), Err)
    }

    fn on_nav(&mut self, nav: &NavState, cx: &mut Cx<'_>) -> anyhow::Result<()> {
        if nav.header.has(Header::END_OF_STREAM) {
            self.ended = true;
            let mut m = ManeuverState::default();
            m.header.set(Header::END_OF_STREAM, true);
            m.header.sequence = u64::MAX;
            self.ports.out.send(m)?;
            return Ok(());
        }
        // Aligning, no attitude yet: nothing to detect (the navigation starts
        // after the alignment, as in `sinsctl run`; the recorder writes no row for
        // these samples).
        if nav.mode() == Ok(NavMode::Aligning) && !nav.attitude_rates[0].is_finite() {
            return Ok(());
        }
        match self.node.on_nav(nav) {
            Ok((m, event)) => {
                self.last_nav = Some(*nav);
                self.last_man = Some(m);
                if let Some(ev) = event {
                    tracing::info!(?ev, "turn event");
                }
                self.ports.out.send_keep_sequence(m)?;
            }
            Err(e) => cx.health.error(2, &e.to_string()),
        }
        Ok(())
    }

    /// Publish the advice the worker has finished (`at_end`: also what it is
    /// still computing, waiting at most [`ADVICE_AT_END`]).
    fn publish_advice(&mut self, at_end: bool) -> anyhow::Result<()> {
        let (Some(a), Some((_, advice_out))) = (self.advisor.as_mut(), &self.ports.advisory) else {
            return Ok(());
        };
        let mut done = a.results();
        if at_end {
            done.extend(a.finish(ADVICE_AT_END));
        }
        for advice in done {
            advice_out.send(advice)?;
            advice_out.flush()?;
        }
        Ok(())
    }
}
