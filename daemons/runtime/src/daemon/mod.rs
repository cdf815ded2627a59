//! One daemon's life, written once for every node: start (iceoryx2 node after
//! dead-node cleanup, signals, health publisher), the lockstep handshake, READY,
//! the loop ([`Daemon::serve`]: tick, stall, reload, health, watchdog, signals),
//! and the stop (STOPPING, the last health report). What the daemon itself does
//! is a [`Node`].
//!
//! ```text
//! start ─► handshake ─► Node::prepare ─► READY ─► loop ─► Node::finish ─► stop
//!                                                  │
//!   Wake::Input(i) ─► Node::on_input      (clears INPUT_STALE of a main input)
//!   Wake::Stalled(i) ─► Node::on_stall    (sets INPUT_STALE of a main input)
//!   Wake::Tick ─► totals → health, 1 Hz report, connect inputs, Node::on_tick
//!   Wake::Reload ─► Node::on_reload
//!   stop signal, Flow::Stop, an error ─► leave the loop
//! ```

mod dispatch;
pub mod node;
mod paced;
mod report;
mod waitset;

use std::time::{Duration, Instant};

use iceoryx2::config::Config as IoxConfig;
use iceoryx2::prelude::Node as IoxNode;
use shared_types::messages::{Health, TextTooLong};

use crate::Svc;
use crate::event_loop::{Exit, Flow, Input, LoopError};
use crate::health::HealthReporter;
use crate::node::{NodeError, create_node};
use crate::port::{PortConfig, PortError, Publisher};
use crate::signals::{SignalError, Signals};
use crate::systemd::Systemd;
use crate::timing::Timing;
use dispatch::Parts;
pub use node::{Cx, Inputs, Node, Totals};
use report::Reporter;

/// How long a lockstep daemon waits for its inputs' publishers.
const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(60);

/// The loop's timers, from the daemon's config.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// Pacing: tick, polling before blocking, lockstep handshake.
    pub timing: Timing,
    /// Input silence after which a main input counts as stalled.
    pub stall_timeout: Duration,
}

/// Starting a daemon failed.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    /// The iceoryx2 node.
    #[error(transparent)]
    Node(#[from] NodeError),
    /// The signal handlers.
    #[error(transparent)]
    Signals(#[from] SignalError),
    /// The health publisher.
    #[error(transparent)]
    Port(#[from] PortError),
    /// The daemon name does not fit a `Health` message.
    #[error(transparent)]
    Name(#[from] TextTooLong),
}

/// A running daemon's process-wide parts; its node is served by [`Daemon::serve`].
#[derive(Debug)]
pub struct Daemon {
    node: IoxNode<Svc>,
    signals: Signals,
    systemd: Systemd,
    report: Reporter,
}

impl Daemon {
    /// The iceoryx2 node `name` (after removing dead nodes' resources), the signal
    /// handlers and the health publisher. Call once per process.
    pub fn start(name: &str, iox: &IoxConfig) -> Result<Self, StartError> {
        let (node, cleanup) = create_node(name, iox)?;
        // The cleanup itself is one info line (`create_node`); after a crash of
        // the whole system every daemon finds the same dead nodes, and a warning
        // from each was the storm of issue 20. Only what could not be removed warns.
        if cleanup.failed > 0 {
            tracing::warn!(
                removed = cleanup.removed,
                failed = cleanup.failed,
                "resources of dead nodes left (another user's?)"
            );
        }
        let signals = Signals::register()?;
        let out = Publisher::<Health>::create(&node, &PortConfig::realtime())?;
        Ok(Self {
            report: Reporter::new(HealthReporter::new(name)?, out),
            node,
            signals,
            systemd: Systemd::from_env(),
        })
    }

    /// The iceoryx2 node, to create the node's ports on.
    #[must_use]
    pub fn node(&self) -> &IoxNode<Svc> {
        &self.node
    }

    /// Handshake, READY, the loop until a stop signal, [`Flow::Stop`] or an error,
    /// then [`Node::finish`]. Returns why the loop ended.
    pub fn serve<'p, N: Node<'p>>(&mut self, node: &mut N, schedule: Schedule) -> Result<Exit, N::Error> {
        if !self.handshake(&node.handshake(), schedule.timing)? {
            return Ok(Exit::Signal);
        }
        let mut cx = Cx { health: &mut self.report.health, signals: &self.signals };
        if node.prepare(&mut cx)? == Flow::Stop {
            return Ok(Exit::Signal);
        }
        self.ready(&node.status());
        let inputs = match node.inputs() {
            Inputs::Ports(v) => Some(v),
            Inputs::Paced => None,
        };
        let mut parts = Parts {
            report: &mut self.report,
            signals: &self.signals,
            inputs: inputs.as_deref().unwrap_or_default(),
            main: node.main_inputs(),
        };
        let exit = match inputs {
            Some(_) => waitset::run(node, &mut parts, &self.systemd, schedule)?,
            None => paced::run(node, &mut parts, &self.systemd, schedule)?,
        };
        node.finish(exit, &mut Cx { health: &mut self.report.health, signals: &self.signals })?;
        self.report.count(node.totals());
        Ok(exit)
    }

    /// In lockstep, wait until every input has a publisher and connect to it, so
    /// that back-pressure holds from the first message (runtime
    /// `Subscriber::connect`); `false` if a stop signal came first. In real time,
    /// connect to what exists and return at once (late publishers are picked up
    /// on receive and at every tick).
    fn handshake(&self, inputs: &[&dyn Input], timing: Timing) -> Result<bool, LoopError> {
        let deadline = Instant::now() + HANDSHAKE_TIMEOUT;
        loop {
            let mut missing = Vec::new();
            for i in inputs {
                if i.publishers() > 0 {
                    i.connect()?;
                } else {
                    missing.push(i.service());
                }
            }
            if missing.is_empty() || !timing.lockstep() {
                return Ok(true);
            }
            if self.signals.take().stop {
                return Ok(false);
            }
            if Instant::now() > deadline {
                return Err(LoopError::Handshake { missing: missing.join(", "), after: HANDSHAKE_TIMEOUT });
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// READY with `status`, and the first health report (a launcher waits for it).
    fn ready(&mut self, status: &str) {
        self.systemd.ready(status);
        tracing::info!("{status}");
        self.report.publish();
    }

    /// STOPPING, and the last health report flagged `STOPPING` (with `error`, the
    /// reason the daemon fails, as its last error).
    pub fn stop(&mut self, error: Option<&str>) {
        self.systemd.stopping();
        self.report.health.set_flag(Health::STOPPING, true);
        if let Some(e) = error {
            self.report.health.error(1, e);
        }
        self.report.publish();
    }
}
