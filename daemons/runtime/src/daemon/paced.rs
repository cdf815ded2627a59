//! The loop of a paced node ([`super::Inputs::Paced`]): no iceoryx2 input to
//! block on, so the node's source sets the pace (a recording's sample times, a
//! transport's read timeout), and between two calls the loop does what the
//! WaitSet's attachments do for a port node: signals, watchdog, tick, stall.
//!
//! The node publishes everything its source has at each call, so the loop's
//! housekeeping costs once per pause, never per sample.

use std::time::{Duration, Instant};

use super::Schedule;
use super::dispatch::Parts;
use super::node::Node;
use crate::event_loop::{Exit, Flow, Wake, WatchdogInputs};
use crate::systemd::{Systemd, WatchdogGate};

/// The pause when the node names no instant.
const DEFAULT_PAUSE: Duration = Duration::from_millis(10);
/// The longest pause: signals, watchdog and tick are seen at least this often.
const MAX_PAUSE: Duration = Duration::from_millis(100);

/// Run `node` until it stops, a stop signal arrives or a callback fails.
pub(super) fn run<'p, N: Node<'p>>(
    node: &mut N,
    parts: &mut Parts<'_, 'p>,
    systemd: &Systemd,
    schedule: Schedule,
) -> Result<Exit, N::Error> {
    let tick = schedule.timing.tick();
    let half_watchdog = systemd.watchdog_period().map(|p| p / 2);
    let mut gate = WatchdogGate::new(parts.main == WatchdogInputs::Liveness);
    let start = Instant::now();
    let mut next_tick = start + tick;
    let mut next_ping = half_watchdog.map(|h| start + h);
    let mut stall_at = start + schedule.stall_timeout;
    let mut delivered = node.totals().inputs;
    loop {
        if parts.dispatch(node, Wake::Input(0))? == Flow::Stop {
            return Ok(Exit::Requested);
        }
        let now = Instant::now();
        let total = node.totals().inputs;
        if total != delivered {
            delivered = total;
            gate.input_seen();
            parts.source_delivered();
            stall_at = now + schedule.stall_timeout;
        }
        let pause = node.due().map_or(DEFAULT_PAUSE, |due| due.saturating_duration_since(now));
        std::thread::sleep(pause.min(MAX_PAUSE));
        let requests = parts.signals.take();
        if requests.stop {
            tracing::info!("stop signal received");
            return Ok(Exit::Signal);
        }
        if requests.reload {
            tracing::info!("SIGHUP: reload requested");
            parts.dispatch(node, Wake::Reload)?;
        }
        let now = Instant::now();
        if let (Some(half), Some(at)) = (half_watchdog, next_ping)
            && now >= at
        {
            if gate.ping_due() {
                systemd.watchdog();
            }
            next_ping = Some(now + half);
        }
        if now >= next_tick {
            next_tick = now + tick;
            parts.dispatch(node, Wake::Tick)?;
        }
        if now >= stall_at {
            stall_at = now + schedule.stall_timeout;
            tracing::debug!("source stalled");
            parts.dispatch(node, Wake::Stalled(0))?;
        }
    }
}
