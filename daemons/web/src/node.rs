//! The web daemon's node: six subscribers, each message into the [`Board`]
//! (behind a mutex the HTTP thread locks for a few microseconds per update).
//! iceoryx2 ports are `!Send`, so they live on the daemon's own thread, in the
//! runtime's loop, like every other daemon's; the HTTP server runs on a thread
//! of its own ([`crate::http`]) and never touches a port.
//!
//! The 100 Hz `NavState` is read from the integrator's sparse notifier (one
//! wake-up per 10 samples, as the supervisor), so the web daemon costs the 100 Hz
//! path one more subscriber queue and no wake-up per sample.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use runtime::{Cx, Exit, Flow, Inputs, Subscriber, Totals, WatchdogInputs};
use shared_types::messages::{Advice, Estimates, Health, LogSpeed, ManeuverState, NavState};

use crate::board::{Board, Now};

/// Index of the health input: the watchdog's input (below).
const HEALTH: usize = 3;

/// The ports (created on the daemon's thread, outside the node: the loop holds
/// their listeners while it calls the node).
#[derive(Debug)]
pub struct Ports {
    /// `NavState`, sparse (10 Hz wake-ups).
    pub nav: Subscriber<NavState>,
    /// `ManeuverState` (the supervisor notifies once per batch).
    pub maneuver: Subscriber<ManeuverState>,
    /// `Estimates` (1 Hz).
    pub estimates: Subscriber<Estimates>,
    /// `Health` of every daemon (this one's own among them).
    pub health: Subscriber<Health>,
    /// `Advice` (about once a minute).
    pub advice: Subscriber<Advice>,
    /// `LogSpeed` (speed through the water).
    pub log: Subscriber<LogSpeed>,
}

impl Ports {
    /// Open the six subscribers with the real-time port settings.
    pub fn create(node: &iceoryx2::prelude::Node<runtime::Svc>) -> Result<Self, runtime::PortError> {
        let rt = runtime::PortConfig::realtime();
        Ok(Self {
            nav: Subscriber::create_sparse(node, &rt)?,
            maneuver: Subscriber::create(node, &rt)?,
            estimates: Subscriber::create(node, &rt)?,
            health: Subscriber::create(node, &rt)?,
            advice: Subscriber::create(node, &rt)?,
            log: Subscriber::create(node, &rt)?,
        })
    }
}

/// The node.
#[derive(Debug)]
pub struct WebNode<'p> {
    ports: &'p Ports,
    board: Arc<Mutex<Board>>,
    received: u64,
    receive_errors: u64,
    server: Option<Arc<AtomicBool>>,
}

impl<'p> WebNode<'p> {
    /// Over `ports`, writing into `board`.
    #[must_use]
    pub fn new(ports: &'p Ports, board: Arc<Mutex<Board>>) -> Self {
        Self { ports, board, received: 0, receive_errors: 0, server: None }
    }

    /// Stop the loop with an error when this flag turns false (the HTTP thread ended).
    #[must_use]
    pub fn with_server_flag(mut self, alive: Arc<AtomicBool>) -> Self {
        self.server = Some(alive);
        self
    }

    fn drain_all(&mut self) {
        let now = Now::read();
        // Copy out of shared memory first, then hold the lock only for the board.
        let mut nav = Vec::new();
        let mut man = Vec::new();
        let mut est = Vec::new();
        let mut health = Vec::new();
        let mut advice = None;
        let mut log = None;
        let p = self.ports;
        let results = [
            p.nav.drain(|m| nav.push(m)),
            p.maneuver.drain(|m| man.push(m)),
            p.estimates.drain(|m| est.push(m)),
            p.health.drain(|m| health.push(m)),
            p.advice.drain(|m| advice = Some(m)),
            p.log.drain(|m| log = Some(m)),
        ];
        for r in results {
            match r {
                Ok(n) => self.received += n as u64,
                // Not fatal to a display: logged, and the next wake-up reads again.
                Err(e) => {
                    self.receive_errors += 1;
                    tracing::warn!("{e}");
                }
            }
        }
        let Ok(mut b) = self.board.lock() else { return };
        for m in &man {
            b.on_maneuver(m, now);
        }
        for e in &est {
            b.on_estimates(e, now);
        }
        for n in &nav {
            b.on_nav(n, now);
        }
        for h in &health {
            b.on_health(h, now);
        }
        if let Some(a) = advice {
            b.on_advice(&a);
        }
        if let Some(l) = log {
            b.on_log(&l);
        }
    }
}

impl<'p> runtime::Node<'p> for WebNode<'p> {
    type Error = anyhow::Error;

    fn inputs(&self) -> Inputs<'p> {
        let p = self.ports;
        Inputs::Ports(vec![&p.nav, &p.maneuver, &p.estimates, &p.health, &p.advice, &p.log])
    }

    /// The watchdog is fed by the health topic, which carries at least this
    /// daemon's own 1 Hz report: systemd restarts a web daemon whose loop hangs,
    /// not one whose integrator stopped — the page must stay up to show that alarm.
    fn main_inputs(&self) -> WatchdogInputs {
        WatchdogInputs::Only(HEALTH)
    }

    fn status(&self) -> String {
        "serving the status page".to_string()
    }

    fn on_input(&mut self, _input: usize, _cx: &mut Cx<'_>) -> anyhow::Result<Flow> {
        self.drain_all();
        Ok(Flow::Continue)
    }

    fn on_tick(&mut self, _cx: &mut Cx<'_>) -> anyhow::Result<()> {
        // What came without a wake-up (the tail of a sparse batch).
        self.drain_all();
        if self.server.as_ref().is_some_and(|a| !a.load(Ordering::Relaxed)) {
            anyhow::bail!("the HTTP server thread ended");
        }
        Ok(())
    }

    fn totals(&self) -> Totals {
        let p = self.ports;
        Totals {
            inputs: self.received,
            outputs: 0,
            drops: p.nav.drops()
                + p.maneuver.drops()
                + p.estimates.drops()
                + p.health.drops()
                + p.advice.drops()
                + p.log.drops()
                + self.receive_errors,
            gate_rejections: 0,
        }
    }

    fn finish(&mut self, _exit: Exit, _cx: &mut Cx<'_>) -> anyhow::Result<()> {
        tracing::info!(messages = self.received, "sinsd-web done");
        Ok(())
    }
}
