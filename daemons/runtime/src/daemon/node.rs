//! The [`Node`] trait: what one daemon does, as callbacks of the one loop
//! ([`super::Daemon::serve`]), which owns everything else (tick, stall, reload,
//! health, watchdog, signals, shutdown).

use std::time::Instant;

use crate::event_loop::{Exit, Flow, Input, LoopError, WatchdogInputs};
use crate::health::HealthReporter;
use crate::signals::Signals;

/// What the loop waits on for a node.
pub enum Inputs<'p> {
    /// iceoryx2 subscribers: the loop blocks in a WaitSet on their listeners and
    /// calls [`Node::on_input`] with the index of the one that woke it (and once
    /// for each at start, so that what arrived before is read).
    Ports(Vec<&'p dyn Input>),
    /// A source the node reads itself, without iceoryx2 (a recording, a serial
    /// line, a socket with a read timeout): the loop calls [`Node::on_input`]`(0)`,
    /// then sleeps until [`Node::due`] (at most 100 ms), then does its
    /// housekeeping and calls it again.
    Paced,
}

impl std::fmt::Debug for Inputs<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Ports(v) => f.debug_list().entries(v.iter().map(|i| i.service())).finish(),
            Self::Paced => f.write_str("Paced"),
        }
    }
}

/// What a node counted since it started; the loop turns the totals into the
/// rates and counters of its 1 Hz `Health` report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Totals {
    /// Input messages processed.
    pub inputs: u64,
    /// Output messages published.
    pub outputs: u64,
    /// Inputs lost (sequence gaps, samples refused by a check, failed sends).
    pub drops: u64,
    /// Measurements rejected by the filter's gates.
    pub gate_rejections: u64,
}

/// What a callback may use besides its node.
#[derive(Debug)]
pub struct Cx<'a> {
    /// The health report: flags (`DEGRADED`) and the last error.
    pub health: &'a mut HealthReporter,
    pub(super) signals: &'a Signals,
}

impl Cx<'_> {
    /// A stop signal arrived (and is consumed). For [`Node::prepare`], which runs
    /// before the loop; inside the loop the loop itself handles signals.
    pub fn stop_requested(&mut self) -> bool {
        self.signals.take().stop
    }
}

/// One daemon's behaviour. Its ports live outside it (`'p`): the loop holds their
/// listeners for the whole run while it calls the node mutably.
pub trait Node<'p> {
    /// The node's error (anyhow's at the daemon edge).
    type Error: From<LoopError> + std::fmt::Display;

    /// What the loop waits on.
    fn inputs(&self) -> Inputs<'p>;

    /// The inputs whose publishers must exist before the daemon reports ready in
    /// lockstep (back-pressure holds only for a connected subscriber, runtime
    /// `Publisher::send`). Default: every port input.
    fn handshake(&self) -> Vec<&'p dyn Input> {
        match self.inputs() {
            Inputs::Ports(v) => v,
            Inputs::Paced => Vec::new(),
        }
    }

    /// The inputs that must flow: they feed the systemd watchdog, and their stall
    /// (or their arrival) sets (or clears) `Health::INPUT_STALE`. With
    /// [`WatchdogInputs::Liveness`] the watchdog is fed while the loop runs and a
    /// stall of any input is reported.
    fn main_inputs(&self) -> WatchdogInputs {
        WatchdogInputs::Any
    }

    /// The READY status text (`systemctl status`) and the log line at start.
    fn status(&self) -> String;

    /// After the handshake, before READY: a node's own start-up wait (a lockstep
    /// source waits for its consumer). [`Flow::Stop`]: a stop signal came first.
    fn prepare(&mut self, _cx: &mut Cx<'_>) -> Result<Flow, Self::Error> {
        Ok(Flow::Continue)
    }

    /// Input `input` may have data (a paced node: its source may have data).
    /// [`Flow::Stop`] ends the loop (a lockstep node at the end of its stream).
    fn on_input(&mut self, input: usize, cx: &mut Cx<'_>) -> Result<Flow, Self::Error>;

    /// A paced node: when it wants [`Node::on_input`] again (`None`: after 10 ms).
    fn due(&self) -> Option<Instant> {
        None
    }

    /// At every loop tick, after the loop's own work (health, connections).
    fn on_tick(&mut self, _cx: &mut Cx<'_>) -> Result<(), Self::Error> {
        Ok(())
    }

    /// Input `input` delivered nothing for the stall timeout (repeats while it
    /// stays silent), after the loop set the stale flag if it is a main input.
    fn on_stall(&mut self, _input: usize, _cx: &mut Cx<'_>) {}

    /// SIGHUP. The default keeps the configuration: a node reconfigured mid-voyage
    /// (e.g. the filter's error model under its covariance) would not be the node
    /// its state was built by, so a change needs a restart.
    fn on_reload(&mut self, _cx: &mut Cx<'_>) {
        tracing::info!("SIGHUP: the configuration is kept (restart the daemon to change it)");
    }

    /// What the node counted since start.
    fn totals(&self) -> Totals;

    /// After the loop ended without error (a stop signal, or [`Flow::Stop`]):
    /// publish what is still due, log the final counts.
    fn finish(&mut self, _exit: Exit, _cx: &mut Cx<'_>) -> Result<(), Self::Error> {
        Ok(())
    }
}
