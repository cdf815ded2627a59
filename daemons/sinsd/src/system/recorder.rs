//! The recorder of a system run: the integrator's navigation states, the
//! supervisor's maneuver states and the estimator's estimates joined into the rows
//! of `nav.csv` and `estimates.csv` by the same [`OutputJoin`] as `sinsctl run`.
//!
//! Join rule (docs/daemons.md): the row of navigation sample k needs the maneuver
//! state of sample k, and shows the estimates of the epochs before sample k. In
//! lockstep the estimator publishes an epoch's estimates before its correction,
//! and the integrator publishes sample k+1 only after that correction: so when
//! sample k+1 has been received, every estimate it must show has been delivered
//! to this recorder's queue — drained after the navigation states, it is there.
//!
//! Lockstep: navigation and maneuver states come in batches (`NavStateBatch`,
//! `ManeuverStateBatch`, one per filter epoch; issue 19), handed out item by
//! item (runtime `ItemSubscriber`), so the join is the same code.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use iceoryx2::prelude::Node;
use pipeline::{NavSink, OutputJoin};
use runtime::{
    EventLoop, Exit, Flow, Input, ItemSubscriber, LoopOptions, PortConfig, Signals, Subscriber, Svc, Systemd,
    Wake,
};
use shared_types::messages::{Estimates, Header, ManeuverState, ManeuverStateBatch, NavState, NavStateBatch};

/// A run ended by SIGTERM or SIGINT before its streams ended.
#[derive(Debug, Clone, Copy, thiserror::Error)]
#[error("stopped by SIGTERM or SIGINT before the end of the recording")]
pub struct StoppedBySignal;

/// The three subscriptions of a recorder (create them before the daemons start).
#[derive(Debug)]
pub struct Recorder {
    nav: ItemSubscriber<NavStateBatch>,
    man: ItemSubscriber<ManeuverStateBatch>,
    est: Subscriber<Estimates>,
    spin: Option<Duration>,
}

/// What a recording run saw.
#[derive(Debug, Clone, Copy, Default)]
pub struct Recorded {
    /// Navigation samples joined.
    pub samples: u64,
    /// Estimates received.
    pub estimates: u64,
    /// Messages lost (sequence gaps), which a lockstep run must not have.
    pub drops: u64,
    /// Last sample time [s].
    pub last_t_s: f64,
}

impl Recorder {
    /// Subscribe.
    pub fn new(node: &Node<Svc>, ports: &PortConfig) -> anyhow::Result<Self> {
        let lockstep = ports.delivery == runtime::Delivery::Backpressure;
        let (nav, man) = if lockstep {
            (ItemSubscriber::batched(node, ports)?, ItemSubscriber::batched(node, ports)?)
        } else {
            (
                ItemSubscriber::Each(Subscriber::create(node, ports)?),
                ItemSubscriber::Each(Subscriber::create(node, ports)?),
            )
        };
        Ok(Self {
            nav,
            man,
            est: Subscriber::create(node, ports)?,
            // Lockstep: poll a little before sleeping, as the daemons do.
            spin: lockstep.then_some(Duration::from_micros(300)),
        })
    }

    /// The inputs, for the start-up handshake.
    #[must_use]
    pub fn inputs(&self) -> [&dyn Input; 3] {
        [&self.nav, &self.man, &self.est]
    }

    /// Join until every stream ended (or a stop signal), writing rows into `sink`.
    /// `progress(t_s)` is called about once a second; an error from it (a daemon
    /// died) ends the run. A stop signal ends it with [`StoppedBySignal`] (the rows
    /// before it are written).
    pub fn run(
        &self,
        mut join: OutputJoin,
        sink: &mut impl NavSink,
        signals: Option<&Signals>,
        mut progress: impl FnMut(f64) -> anyhow::Result<()>,
    ) -> anyhow::Result<Recorded> {
        let mut navs: VecDeque<NavState> = VecDeque::new();
        let mut mans: VecDeque<ManeuverState> = VecDeque::new();
        let mut ests: VecDeque<Estimates> = VecDeque::new();
        let (mut nav_end, mut man_end, mut est_end) = (false, false, false);
        let mut rec = Recorded::default();
        let mut error: Option<anyhow::Error> = None;
        let mut last_progress = Instant::now();
        let ev = EventLoop::new(LoopOptions {
            tick: Some(Duration::from_millis(2)),
            spin: self.spin,
            ..LoopOptions::default()
        })?;
        let inputs = self.inputs();
        let systemd = Systemd::from_env();
        let exit = ev.run(&inputs, signals, &systemd, |wake| {
            if let Wake::Tick = wake {
                for i in &inputs {
                    let _ = i.connect();
                }
            }
            let r = (|| -> anyhow::Result<()> {
                // Navigation first, then estimates and maneuvers (join rule above).
                self.nav.drain(|n| {
                    if n.header.has(Header::END_OF_STREAM) {
                        nav_end = true;
                    } else {
                        navs.push_back(n);
                    }
                })?;
                self.est.drain(|e| {
                    if e.header.has(Header::END_OF_STREAM) {
                        est_end = true;
                    } else {
                        rec.estimates += 1;
                        ests.push_back(e);
                    }
                })?;
                self.man.drain(|m| {
                    if m.header.has(Header::END_OF_STREAM) {
                        man_end = true;
                    } else {
                        mans.push_back(m);
                    }
                })?;
                while let Some(n) = navs.front().copied() {
                    // Maneuver states older than this sample belong to nothing we
                    // will write (cannot happen in lockstep; real time may drop).
                    while mans.front().is_some_and(|m| m.nav_sequence < n.header.sequence) {
                        mans.pop_front();
                    }
                    let Some(m) = mans.front().copied() else { break };
                    if m.nav_sequence != n.header.sequence {
                        // The supervisor lost this sample's state: write it without.
                        navs.pop_front();
                        continue;
                    }
                    while ests.front().is_some_and(|e| e.header.sensor_time_ns < n.header.sensor_time_ns) {
                        if let Some(e) = ests.pop_front() {
                            join.on_estimates(&e);
                        }
                    }
                    navs.pop_front();
                    mans.pop_front();
                    let (nav_row, est_row) = join.on_sample(&n, &m);
                    if let Some(r) = nav_row {
                        sink.nav(&r)?;
                    }
                    if let Some(r) = est_row {
                        sink.estimates(&r)?;
                    }
                    rec.samples += 1;
                    rec.last_t_s = pipeline::convert::time_s(&n.header);
                }
                Ok(())
            })();
            if let Err(e) = r {
                error = Some(e);
                return Flow::Stop;
            }
            if last_progress.elapsed() > Duration::from_secs(1) {
                last_progress = Instant::now();
                if let Err(e) = progress(rec.last_t_s) {
                    error = Some(e);
                    return Flow::Stop;
                }
            }
            if nav_end && man_end && est_end && navs.is_empty() { Flow::Stop } else { Flow::Continue }
        })?;
        rec.drops = self.nav.drops() + self.man.drops() + self.est.drops();
        if let Some(e) = error {
            return Err(e);
        }
        if exit == Exit::Signal {
            return Err(StoppedBySignal.into());
        }
        Ok(rec)
    }
}
