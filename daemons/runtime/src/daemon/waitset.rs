//! The loop of a node with port inputs ([`super::Inputs::Ports`]): one blocking
//! [`EventLoop`] over their listeners (with the stall deadline), the signal
//! self-pipe, the tick and the watchdog interval; each wake-up goes through the
//! shared dispatch.

use super::Schedule;
use super::dispatch::Parts;
use super::node::Node;
use crate::event_loop::{EventLoop, Exit, Flow, LoopOptions};
use crate::systemd::Systemd;

/// Run `node` until it stops, a stop signal arrives or a callback fails.
pub(super) fn run<'p, N: Node<'p>>(
    node: &mut N,
    parts: &mut Parts<'_, 'p>,
    systemd: &Systemd,
    schedule: Schedule,
) -> Result<Exit, N::Error> {
    let ev = EventLoop::new(LoopOptions {
        stall_timeout: Some(schedule.stall_timeout),
        tick: Some(schedule.timing.tick()),
        watchdog: parts.main,
        spin: schedule.timing.spin(),
    })?;
    let (inputs, signals) = (parts.inputs, parts.signals);
    let mut error = None;
    let exit = ev.run(inputs, Some(signals), systemd, |wake| {
        parts.dispatch(node, wake).unwrap_or_else(|e| {
            error = Some(e);
            Flow::Stop
        })
    })?;
    error.map_or(Ok(exit), Err)
}
