//! The node of an ingest daemon: its source's messages through the checks to the
//! publisher, served by the runtime's loop (the injection service as a port
//! input, every other source paced by itself).

use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use runtime::{CommonArgs, Cx, Exit, Flow, Inputs, Message, Publisher, Subscriber, Totals, WatchdogInputs};

use super::ports::{InjectIn, Out};
use shared_types::messages::Header;

use super::streams::{Kind, Stream};
use super::{Checker, InjectSource, Poll, RecordingSource, Source, StampDt};
use crate::config;
use crate::daemon::{BadConfig, Daemon, launch};

/// Checks and publishes what a source yields.
struct Pump<'a, M: Message> {
    checker: Checker,
    out: &'a dyn Out<M>,
    /// Messages the source delivered (published or dropped by the checks).
    delivered: u64,
    ended: bool,
    last_warning: Option<Instant>,
}

/// What the source had.
enum Pumped {
    /// Nothing more now: wait, until the instant if given.
    Wait(Option<Instant>),
    /// The stream ended.
    End,
}

impl<M: Message + StampDt + Default> Pump<'_, M> {
    fn publish<S: Stream<Msg = M>>(&mut self, mut m: M) -> anyhow::Result<()> {
        self.delivered += 1;
        match self.checker.check::<S>(&m) {
            Ok(dt) => {
                m.stamp_dt(dt);
                self.out.send(m)?;
            }
            Err(why) => {
                // One warning per second at most: a sensor spewing garbage must not
                // flood the journal; the counters in the final report are exact.
                if self.last_warning.is_none_or(|w| w.elapsed() > Duration::from_secs(1)) {
                    self.last_warning = Some(Instant::now());
                    tracing::warn!(
                        stream = S::NAME,
                        t_ns = m.header().sensor_time_ns,
                        ?why,
                        dropped = self.checker.dropped(),
                        "sample dropped"
                    );
                }
            }
        }
        Ok(())
    }

    /// Everything the source has now.
    fn pump<S: Stream<Msg = M>>(&mut self, src: &mut dyn Source<M>) -> anyhow::Result<Pumped> {
        loop {
            match src.poll()? {
                Poll::Ready(m) => self.publish::<S>(m)?,
                Poll::Wait(until) => {
                    self.out.flush()?;
                    return Ok(Pumped::Wait(until));
                }
                Poll::End => {
                    self.end()?;
                    return Ok(Pumped::End);
                }
            }
        }
    }

    /// Tell the consumers the stream ended (a lockstep integrator stops waiting for it).
    fn end(&mut self) -> anyhow::Result<()> {
        if !self.ended {
            self.ended = true;
            let mut m = M::default();
            m.header_mut().set(Header::END_OF_STREAM, true);
            self.out.send(m)?;
        }
        Ok(self.out.flush()?)
    }
}

/// The entry point of the ingest daemon of stream `S`.
pub fn body<S: Stream>(name: &'static str, args: &CommonArgs) -> ExitCode {
    launch(name, args, start::<S>)
}

/// Open the source and serve it.
///
/// Lockstep: the IMU in batches (out, and in from the injection service;
/// `Stream::lockstep_out`), GNSS and log one message each.
fn start<S: Stream>(d: &mut Daemon<config::Ingest<S>>) -> anyhow::Result<()> {
    let batch_out = if d.lockstep() { S::lockstep_out(d.node(), &d.ports())? } else { None };
    let out: Box<dyn Out<S::Msg>> = match batch_out {
        Some(out) => out,
        None => Box::new(Publisher::<S::Msg>::create(d.node(), &d.ports())?),
    };
    let out = &*out;
    let inject: Option<Box<dyn InjectIn<S::Msg>>> = match S::kind(&d.cfg.source) {
        Kind::Inject => match if d.lockstep() { S::lockstep_inject(d.node(), &d.ports())? } else { None } {
            Some(batched) => Some(batched),
            None => Some(Box::new(Subscriber::<S::Msg>::create_on(d.node(), &d.ports(), S::INJECT)?)),
        },
        Kind::Recording(_) | Kind::Live => None,
    };
    let (source, status, wait_for_consumer): (Box<dyn Source<S::Msg> + '_>, String, bool) =
        match (S::kind(&d.cfg.source), &inject) {
            (Kind::Inject, Some(input)) => (
                Box::new(InjectSource::new(&**input)),
                format!("publishing {} from the injection service {}", S::NAME, S::INJECT.service),
                false,
            ),
            (Kind::Recording(r), _) => {
                let dir = d.resolve(&r.dir);
                let messages = S::read(&dir)
                    .with_context(|| format!("{} stream of recording {}", S::NAME, dir.display()))?;
                let status = format!("publishing {} from {}", S::NAME, dir.display());
                (Box::new(RecordingSource::new(messages, r.speed)), status, d.lockstep())
            }
            _ => {
                let (source, what) = S::live(&d.cfg.source, &d.file).map_err(BadConfig)?;
                (source, format!("publishing {} from {what}", S::NAME), false)
            }
        };
    let mut node = Ingest::<S> {
        source,
        inject: inject.as_deref(),
        pump: Pump { checker: Checker::default(), out, delivered: 0, ended: false, last_warning: None },
        lockstep: d.lockstep(),
        wait_for_consumer,
        due: None,
        status,
    };
    d.serve(&mut node)?;
    Ok(())
}

/// The node of an ingest daemon.
struct Ingest<'p, S: Stream> {
    source: Box<dyn Source<S::Msg> + 'p>,
    /// The injection service, the one source the loop waits on.
    inject: Option<&'p dyn InjectIn<S::Msg>>,
    pump: Pump<'p, S::Msg>,
    lockstep: bool,
    /// A lockstep recording waits for its consumer before the first sample.
    wait_for_consumer: bool,
    due: Option<Instant>,
    status: String,
}

impl<'p, S: Stream> runtime::Node<'p> for Ingest<'p, S> {
    type Error = anyhow::Error;

    fn inputs(&self) -> Inputs<'p> {
        match self.inject {
            Some(input) => Inputs::Ports(vec![input as &dyn runtime::Input]),
            None => Inputs::Paced,
        }
    }

    fn main_inputs(&self) -> WatchdogInputs {
        if S::STEADY { WatchdogInputs::Any } else { WatchdogInputs::Liveness }
    }

    fn status(&self) -> String {
        self.status.clone()
    }

    /// A publisher cannot see whether its consumer has connected its end (runtime
    /// `Publisher::send`): a lockstep recording waits for one, then gives it time to.
    fn prepare(&mut self, cx: &mut Cx<'_>) -> anyhow::Result<Flow> {
        if self.wait_for_consumer {
            while self.pump.out.subscribers() == 0 {
                if cx.stop_requested() {
                    return Ok(Flow::Stop);
                }
                std::thread::sleep(Duration::from_millis(10));
            }
            std::thread::sleep(Duration::from_millis(500));
        }
        Ok(Flow::Continue)
    }

    /// Everything the source has now. The end of the stream stops a paced
    /// source, and the injection service in lockstep (in real time a new replay
    /// may follow).
    fn on_input(&mut self, _input: usize, _cx: &mut Cx<'_>) -> anyhow::Result<Flow> {
        match self.pump.pump::<S>(self.source.as_mut())? {
            Pumped::Wait(until) => {
                self.due = until;
                Ok(Flow::Continue)
            }
            Pumped::End if self.inject.is_none() || self.lockstep => Ok(Flow::Stop),
            Pumped::End => Ok(Flow::Continue),
        }
    }

    fn due(&self) -> Option<Instant> {
        self.due
    }

    fn totals(&self) -> Totals {
        Totals {
            inputs: self.pump.delivered,
            outputs: self.pump.out.sent(),
            drops: self.pump.checker.dropped() + self.inject.map_or(0, InjectIn::drops),
            gate_rejections: 0,
        }
    }

    fn finish(&mut self, _exit: Exit, _cx: &mut Cx<'_>) -> anyhow::Result<()> {
        self.source.report();
        let c = &self.pump.checker;
        tracing::info!(
            published = self.pump.out.sent(),
            dropped_non_finite = c.non_finite,
            dropped_time = c.time_not_increasing,
            gaps = c.gaps,
            "{} stream done",
            S::NAME
        );
        Ok(())
    }
}
