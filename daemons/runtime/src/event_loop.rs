//! The daemon's event loop: one blocking `WaitSet` over the input listeners, the
//! signal self-pipe, a stall deadline, a tick and the systemd watchdog pings.
//!
//! Nothing polls: the thread sleeps in `epoll`/`select` inside the WaitSet until a
//! notification, a signal byte or a timer is due (idle CPU ≈ 0). The loop consumes
//! listener notifications and the signal pipe itself before calling the handler,
//! because a WaitSet reports an unconsumed attachment again at once (busy loop).

use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::{CallbackProgression, SignalHandlingMode, WaitSet, WaitSetBuilder, WaitSetGuard};
use iceoryx2::waitset::WaitSetRunResult;

use crate::Svc;
use crate::message::Message;
use crate::port::{PortError, Subscriber};
use crate::signals::Signals;
use crate::systemd::{Systemd, WatchdogGate};

/// Something the loop can wait on: a subscriber's listener.
pub trait Input {
    /// The listener to attach.
    fn listener(&self) -> &Listener<Svc>;
    /// Consume pending notifications.
    fn consume_notifications(&self) -> Result<u64, PortError>;
    /// Service name, for logs.
    fn service(&self) -> &'static str;
    /// Publishers the input's service has now.
    fn publishers(&self) -> usize;
    /// Connect to the publishers that exist now (see [`Subscriber::connect`]).
    fn connect(&self) -> Result<(), PortError>;
    /// Samples are waiting (connects first).
    fn has_pending(&self) -> Result<bool, PortError>;
    /// Messages received so far (the lockstep poll tells a handler that read
    /// an input from one that left it waiting).
    fn received(&self) -> u64;
}

impl<T: Message> Input for Subscriber<T> {
    fn listener(&self) -> &Listener<Svc> {
        Subscriber::listener(self)
    }
    fn consume_notifications(&self) -> Result<u64, PortError> {
        Subscriber::consume_notifications(self)
    }
    fn service(&self) -> &'static str {
        self.topic().service
    }
    fn publishers(&self) -> usize {
        Subscriber::publishers(self)
    }
    fn connect(&self) -> Result<(), PortError> {
        Subscriber::connect(self)
    }
    fn has_pending(&self) -> Result<bool, PortError> {
        Subscriber::has_pending(self)
    }
    fn received(&self) -> u64 {
        Subscriber::received(self)
    }
}

/// Why the handler is called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// Input `i` (index into the inputs given to [`EventLoop::run`]) may have data:
    /// drain its subscriber. Also reported once per input at start.
    Input(usize),
    /// Input `i` delivered nothing for [`LoopOptions::stall_timeout`] (repeats every
    /// timeout while it stays silent).
    Stalled(usize),
    /// The [`LoopOptions::tick`] interval elapsed (health reports, timers).
    Tick,
    /// SIGHUP: reload what can be reloaded.
    Reload,
}

/// The handler's answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Keep running.
    Continue,
    /// Leave the loop ([`Exit::Requested`]).
    Stop,
}

/// Why [`EventLoop::run`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// SIGTERM or SIGINT.
    Signal,
    /// The handler returned [`Flow::Stop`].
    Requested,
}

/// The loop failed.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    /// The WaitSet could not be created, attached to or waited on.
    #[error("WaitSet: cannot {what}: {message}")]
    WaitSet {
        /// What was attempted.
        what: &'static str,
        /// iceoryx2's error.
        message: String,
    },
    /// Consuming an input's notifications failed.
    #[error(transparent)]
    Port(#[from] PortError),
    /// Lockstep start-up: inputs without a publisher after the handshake's timeout.
    #[error("lockstep: no publisher on {missing} after {after:?}")]
    Handshake {
        /// The services without a publisher.
        missing: String,
        /// How long the daemon waited.
        after: Duration,
    },
}

fn ws_err<E: std::fmt::Debug>(what: &'static str) -> impl FnOnce(E) -> LoopError {
    move |e| LoopError::WaitSet { what, message: format!("{e:?}") }
}

/// Timers of the loop.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoopOptions {
    /// Stall deadline of every input: [`Wake::Stalled`] when an input is silent this
    /// long. `None`: no deadline.
    pub stall_timeout: Option<Duration>,
    /// Period of [`Wake::Tick`]. `None`: no tick.
    pub tick: Option<Duration>,
    /// Which inputs keep the systemd watchdog fed.
    pub watchdog: WatchdogInputs,
    /// Before blocking, poll the inputs this long (yielding the CPU between polls).
    /// A WaitSet wake-up costs 50–100 µs on this kind of machine
    /// (docs/iceoryx2-notes.md); a lockstep replay that waits for a round trip at
    /// every filter epoch spends most of its time there. Only after a wake-up that
    /// delivered input: a wake-up by the tick alone blocks again at once. `None`
    /// in real time.
    pub spin: Option<Duration>,
}

/// Which inputs must flow for the loop to ping the systemd watchdog.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum WatchdogInputs {
    /// Any input (a daemon with one steady input stream).
    #[default]
    Any,
    /// Only input `i` (e.g. the 100 Hz stream of a daemon that also reads 1 Hz ones).
    Only(usize),
    /// None: ping while the loop runs (inputs that may rightly fall silent for hours,
    /// like GNSS during an outage; staleness is reported in `Health` instead).
    Liveness,
}

/// The loop (owns the WaitSet; attachments live for one [`EventLoop::run`]).
#[derive(Debug)]
pub struct EventLoop {
    waitset: WaitSet<Svc>,
    options: LoopOptions,
}

impl EventLoop {
    /// A WaitSet with iceoryx2's signal handling disabled (signal-hook owns signals).
    pub fn new(options: LoopOptions) -> Result<Self, LoopError> {
        let waitset = WaitSetBuilder::new()
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Svc>()
            .map_err(ws_err("create"))?;
        Ok(Self { waitset, options })
    }

    /// Run until a stop signal or until `on` returns [`Flow::Stop`].
    ///
    /// `on` is first called with [`Wake::Input`] for every input (drain what arrived
    /// before the listener was attached), then for every wake-up. The systemd
    /// watchdog (if `WATCHDOG_USEC` is set) is pinged at half its period, but only if
    /// an input woke the loop since the last ping (or if there are no inputs): a
    /// daemon whose input stream stalls stops pinging and systemd restarts it.
    /// EINTR (another signal interrupting the wait) just waits again.
    pub fn run(
        &self,
        inputs: &[&dyn Input],
        signals: Option<&Signals>,
        systemd: &Systemd,
        mut on: impl FnMut(Wake) -> Flow,
    ) -> Result<Exit, LoopError> {
        let ws = &self.waitset;
        let mut guards: Vec<WaitSetGuard<'_, '_, Svc>> = Vec::with_capacity(inputs.len());
        for input in inputs {
            let guard = match self.options.stall_timeout {
                Some(t) => ws.attach_deadline(input.listener(), t),
                None => ws.attach_notification(input.listener()),
            }
            .map_err(ws_err("attach an input listener"))?;
            guards.push(guard);
        }
        let signal_guard =
            signals.map(|s| ws.attach_notification(s)).transpose().map_err(ws_err("attach signals"))?;
        let tick_guard =
            self.options.tick.map(|t| ws.attach_interval(t)).transpose().map_err(ws_err("attach tick"))?;
        let watchdog = self.options.watchdog;
        let mut late_wakeups: u64 = 0;
        let mut gate = WatchdogGate::new(inputs.is_empty() || watchdog == WatchdogInputs::Liveness);
        let ping_guard = systemd
            .watchdog_period()
            .map(|p| ws.attach_interval(p / 2))
            .transpose()
            .map_err(ws_err("attach watchdog interval"))?;

        for i in 0..inputs.len() {
            if on(Wake::Input(i)) == Flow::Stop {
                return Ok(Exit::Requested);
            }
        }

        // Whether the last pass handled an input: only then does the loop poll
        // before blocking. A wake-up by the tick alone (an idle daemon: the GNSS
        // daemon of a replay without GNSS, the estimator between epochs) goes
        // straight back to sleep; polling after every tick kept each idle lockstep
        // daemon busy for `spin` out of every `tick` (300 µs of each 1 ms), on two
        // cores the CPU that the epoch's round trip waits for.
        let mut active = true;
        loop {
            if let Some(spin) = self.options.spin.filter(|_| active) {
                let until = std::time::Instant::now() + spin;
                let mut stop = false;
                // Inputs with data the handler left waiting (a lockstep integrator
                // holding IMU samples until its correction): not polled again until
                // some input is read. Polling them kept the daemon busy in
                // `consume_notifications` (a system call each) on the CPU that the
                // correction's round trip needs (docs/benchmarks.md, "Lockstep
                // batches": a quarter of all the run's CPU).
                let mut waiting = vec![false; inputs.len()];
                let received = |inputs: &[&dyn Input]| inputs.iter().map(|i| i.received()).sum::<u64>();
                while std::time::Instant::now() < until && !stop {
                    let mut handled = false;
                    for (i, input) in inputs.iter().enumerate() {
                        if !waiting[i] && input.has_pending()? {
                            input.consume_notifications()?;
                            if matches!(watchdog, WatchdogInputs::Any) || watchdog == WatchdogInputs::Only(i)
                            {
                                gate.input_seen();
                            }
                            let before = received(inputs);
                            if on(Wake::Input(i)) == Flow::Stop {
                                stop = true;
                                break;
                            }
                            if received(inputs) == before {
                                waiting[i] = true;
                            } else {
                                handled = true;
                                waiting.fill(false);
                            }
                        }
                    }
                    if !handled {
                        std::thread::yield_now();
                    }
                }
                if stop {
                    return Ok(Exit::Requested);
                }
            }
            active = false;
            let mut exit = None;
            let mut error = None;
            let result = ws.wait_and_process_once(|id| {
                let mut flow = Flow::Continue;
                for (i, guard) in guards.iter().enumerate() {
                    if id.has_event_from(guard) {
                        if let Err(e) = inputs[i].consume_notifications() {
                            error = Some(e);
                            return CallbackProgression::Stop;
                        }
                        if matches!(watchdog, WatchdogInputs::Any) || watchdog == WatchdogInputs::Only(i) {
                            gate.input_seen();
                        }
                        active = true;
                        flow = on(Wake::Input(i));
                    } else if id.has_missed_deadline(guard) {
                        tracing::debug!(service = inputs[i].service(), "input stalled");
                        flow = on(Wake::Stalled(i));
                    }
                }
                if let Some(g) = &signal_guard
                    && id.has_event_from(g)
                    && let Some(s) = signals
                {
                    let requests = s.take();
                    if requests.reload {
                        tracing::info!("SIGHUP: reload requested");
                        flow = on(Wake::Reload);
                    }
                    if requests.stop {
                        tracing::info!("stop signal received");
                        exit = Some(Exit::Signal);
                        return CallbackProgression::Stop;
                    }
                }
                if let Some(g) = &tick_guard
                    && id.has_event_from(g)
                {
                    flow = on(Wake::Tick);
                    // Safety net: samples waiting without a notification (a publisher
                    // batching its notifications stopped mid-batch, or a wake-up was
                    // lost) are handled at the next tick instead of never.
                    for (i, input) in inputs.iter().enumerate() {
                        if flow == Flow::Continue && input.has_pending().unwrap_or(false) {
                            late_wakeups += 1;
                            if late_wakeups.is_power_of_two() {
                                tracing::debug!(
                                    service = input.service(),
                                    late_wakeups,
                                    "samples found by the tick"
                                );
                            }
                            active = true;
                            flow = on(Wake::Input(i));
                        }
                    }
                }
                if let Some(g) = &ping_guard
                    && id.has_event_from(g)
                    && gate.ping_due()
                {
                    systemd.watchdog();
                }
                match flow {
                    Flow::Continue => CallbackProgression::Continue,
                    Flow::Stop => {
                        exit = Some(Exit::Requested);
                        CallbackProgression::Stop
                    }
                }
            });
            if let Some(e) = error {
                return Err(e.into());
            }
            if let Some(exit) = exit {
                return Ok(exit);
            }
            match result.map_err(ws_err("wait"))? {
                // EINTR: with iceoryx2's signal handling disabled, a signal that
                // interrupts the wait returns here; our handlers have already
                // written to the self-pipe if it was one of ours.
                WaitSetRunResult::Interrupt => tracing::debug!("wait interrupted (EINTR), waiting again"),
                WaitSetRunResult::AllEventsHandled => {}
                WaitSetRunResult::TerminationRequest => return Ok(Exit::Signal),
                WaitSetRunResult::StopRequest => return Ok(Exit::Requested),
            }
        }
    }
}
