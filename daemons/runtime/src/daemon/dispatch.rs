//! What the loop does at each wake-up, the same for both kinds of node (port
//! inputs in a WaitSet, or a paced source): the node's callback, and around it the
//! stale flag, the health counters and report, and the input connections.

use super::node::{Cx, Node};
use super::report::Reporter;
use crate::event_loop::{Flow, Input, Wake, WatchdogInputs};
use crate::signals::Signals;

/// The parts of the daemon a wake-up uses.
pub(super) struct Parts<'a, 'p> {
    pub(super) report: &'a mut Reporter,
    pub(super) signals: &'a Signals,
    pub(super) inputs: &'a [&'p dyn Input],
    pub(super) main: WatchdogInputs,
}

impl<'p> Parts<'_, 'p> {
    /// Handle `wake` for `node`. An input wake-up clears the stale flag of a main
    /// input (a paced node's loop does that itself, only when data came).
    pub(super) fn dispatch<N: Node<'p>>(&mut self, node: &mut N, wake: Wake) -> Result<Flow, N::Error> {
        let main = self.main;
        match wake {
            Wake::Input(i) => {
                let flow = node.on_input(i, &mut self.cx());
                if !self.inputs.is_empty() {
                    self.report.arrived(main, i);
                }
                flow
            }
            Wake::Stalled(i) => {
                self.report.stalled(main, i);
                node.on_stall(i, &mut self.cx());
                Ok(Flow::Continue)
            }
            Wake::Tick => {
                self.report.count(node.totals());
                self.report.tick();
                // A publisher that appeared since the last tick (a restarted
                // daemon): connect now rather than at the next receive.
                for input in self.inputs {
                    if let Err(e) = input.connect() {
                        tracing::warn!("{e}");
                    }
                }
                node.on_tick(&mut self.cx())?;
                Ok(Flow::Continue)
            }
            Wake::Reload => {
                node.on_reload(&mut self.cx());
                Ok(Flow::Continue)
            }
        }
    }

    fn cx(&mut self) -> Cx<'_> {
        Cx { health: &mut self.report.health, signals: self.signals }
    }

    /// A paced node's source delivered: clears the stale flag.
    pub(super) fn source_delivered(&mut self) {
        self.report.arrived(self.main, 0);
    }
}
