//! The ingest daemons (`sinsd-imu`, `sinsd-gnss`, `sinsd-log`): a [`Source`] of
//! messages, the checks every sample passes ([`Checker`]), and the publisher.
//!
//! A source is a small trait so that each interface plugs in the same way: a
//! recording directory ([`RecordingSource`], paced at real time, N× or as fast as
//! possible), the injection service that `sinsctl replay` feeds
//! ([`InjectSource`]), NMEA 0183 from UDP, TCP, serial or a logged file
//! ([`nmea::NmeaSource`], docs/nmea.md) and binary IMU frames
//! ([`imu_frame::FrameSource`], docs/imu-frame.md). The injection service is an
//! iceoryx2 input the loop waits on; the others pace themselves
//! (`runtime::Inputs::Paced`).

pub mod imu_frame;
pub mod nmea;
mod node;
pub mod ports;
mod streams;
pub mod transport;

use std::time::{Duration, Instant};

use runtime::Message;
use shared_types::messages::{GnssFix, Header, ImuSample, LogSpeed};

pub use node::body;
pub use streams::{Gnss, Imu, Kind, Log, Stream};

/// What a source has now.
#[derive(Debug)]
pub enum Poll<M> {
    /// A message.
    Ready(M),
    /// Nothing yet: wait for the source's input, or until the instant.
    Wait(Option<Instant>),
    /// The stream ended (end of a recording or an END_OF_STREAM from the injector).
    End,
}

/// A source of sensor messages.
pub trait Source<M> {
    /// The next message, without blocking.
    fn poll(&mut self) -> anyhow::Result<Poll<M>>;
    /// Log what the source counted (at the end of the run).
    fn report(&self) {}
}

/// A recording's messages of one stream.
type Messages<M> = Box<dyn Iterator<Item = anyhow::Result<M>>>;

/// A recording directory, paced.
pub struct RecordingSource<M> {
    messages: Option<Messages<M>>,
    speed: f64,
    clock: Option<(Instant, i64)>,
    pending: Option<M>,
}

impl<M> std::fmt::Debug for RecordingSource<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordingSource").field("speed", &self.speed).finish()
    }
}

impl<M: Message> RecordingSource<M> {
    /// `speed`: 1 real time, N× faster, 0 as fast as possible.
    pub fn new(messages: Option<Messages<M>>, speed: f64) -> Self {
        Self { messages, speed, clock: None, pending: None }
    }
}

impl<M: Message> Source<M> for RecordingSource<M> {
    fn poll(&mut self) -> anyhow::Result<Poll<M>> {
        let m = match self.pending.take() {
            Some(m) => m,
            None => match self.messages.as_mut().and_then(Iterator::next) {
                None => return Ok(Poll::End),
                Some(m) => m?,
            },
        };
        if self.speed > 0.0 {
            let t = m.header().sensor_time_ns;
            let (start, t0) = *self.clock.get_or_insert((Instant::now(), t));
            let due = start + Duration::from_secs_f64((t - t0) as f64 * 1e-9 / self.speed);
            if Instant::now() < due {
                self.pending = Some(m);
                return Ok(Poll::Wait(Some(due)));
            }
        }
        Ok(Poll::Ready(m))
    }
}

/// The injection service of a stream (its subscriber is owned by the daemon's
/// loop, which waits on it).
pub struct InjectSource<'a, M: Message> {
    input: &'a dyn ports::InjectIn<M>,
}

impl<M: Message> std::fmt::Debug for InjectSource<'_, M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InjectSource").field("service", &self.input.service()).finish()
    }
}

impl<'a, M: Message> InjectSource<'a, M> {
    /// Read from `input`.
    pub fn new(input: &'a dyn ports::InjectIn<M>) -> Self {
        Self { input }
    }
}

impl<M: Message> Source<M> for InjectSource<'_, M> {
    fn poll(&mut self) -> anyhow::Result<Poll<M>> {
        Ok(match self.input.receive()? {
            Some(m) if m.header().has(Header::END_OF_STREAM) => Poll::End,
            Some(m) => Poll::Ready(m),
            None => Poll::Wait(None),
        })
    }
}

/// Why a sample was not published.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reject {
    /// A number is NaN or infinite.
    NonFinite,
    /// Its time is not after the previous sample's.
    TimeNotIncreasing,
}

/// The checks every sample passes before it is published; counts what it finds.
#[derive(Debug, Default, Clone, Copy)]
pub struct Checker {
    last_ns: Option<i64>,
    nominal_dt_ns: Option<i64>,
    /// Samples dropped with a non-finite value.
    pub non_finite: u64,
    /// Samples dropped because time did not increase.
    pub time_not_increasing: u64,
    /// Gaps longer than 1.5 nominal intervals (the samples around them are kept;
    /// the integrator bridges a gap up to `[imu] max_dt_s` and refuses longer ones).
    pub gaps: u64,
}

impl Checker {
    /// Check one sample of stream `S`; on success `dt_ns` is what to stamp.
    pub fn check<S: Stream>(&mut self, m: &S::Msg) -> Result<i64, Reject> {
        if !S::finite(m) {
            self.non_finite += 1;
            return Err(Reject::NonFinite);
        }
        let t = m.header().sensor_time_ns;
        let dt = match self.last_ns {
            Some(p) if t <= p => {
                self.time_not_increasing += 1;
                return Err(Reject::TimeNotIncreasing);
            }
            Some(p) => t - p,
            None => 0,
        };
        if dt > 0 {
            match self.nominal_dt_ns {
                Some(n) if dt * 2 > n * 3 => self.gaps += 1,
                Some(_) => {}
                None => self.nominal_dt_ns = Some(dt),
            }
        }
        self.last_ns = Some(t);
        Ok(dt)
    }

    /// Total samples dropped.
    #[must_use]
    pub fn dropped(&self) -> u64 {
        self.non_finite + self.time_not_increasing
    }
}

/// Stamp `dt_ns` where the message has one (IMU).
pub trait StampDt {
    /// Set the interval since the previous sample.
    fn stamp_dt(&mut self, dt_ns: i64);
}
impl StampDt for ImuSample {
    fn stamp_dt(&mut self, dt_ns: i64) {
        self.dt_ns = dt_ns;
    }
}
impl StampDt for GnssFix {
    fn stamp_dt(&mut self, _: i64) {}
}
impl StampDt for LogSpeed {
    fn stamp_dt(&mut self, _: i64) {}
}
