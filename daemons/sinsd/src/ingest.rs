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
pub mod transport;

use std::path::Path;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use recording::binary::open_sensor_streams;
use runtime::{
    CommonArgs, ConfigError, Cx, Exit, Flow, Inputs, Message, Publisher, Subscriber, Timing, Totals,
    WatchdogInputs,
};
use serde::de::DeserializeOwned;
use shared_types::messages::{GnssFix, Header, ImuSample, LogSpeed};
use shared_types::services::{INJECT_GNSS, INJECT_IMU, INJECT_LOG, Topic};

use crate::config::{
    self, FrameTransport, ImuFrameSourceConfig, ImuSource, MeasurementSource, NmeaSourceConfig,
    NmeaTransport, RecordingSource as RecordingConfig,
};
use crate::daemon::{BadConfig, Daemon, launch};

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

/// One sensor stream: its message, its `[source]`, its injection topic, how to
/// read it from a recording and what makes a sample unusable.
pub trait Stream: std::fmt::Debug + 'static {
    /// The message.
    type Msg: Message + Default + StampDt;
    /// The `[source]` table of this stream's daemon.
    type Source: DeserializeOwned + std::fmt::Debug + Clone;
    /// `imu`, `gnss`, `log`.
    const NAME: &'static str;
    /// Where `sinsctl replay` publishes it.
    const INJECT: Topic;
    /// A steady stream (the IMU's 100 Hz): only while it flows is the systemd
    /// watchdog fed. GNSS and log may rightly fall silent for hours (an outage):
    /// their daemons feed it while alive, and report the silence in `Health`.
    const STEADY: bool;
    /// The stream's messages in a recording (`None`: the recording has none).
    fn read(dir: &Path) -> anyhow::Result<Option<Messages<Self::Msg>>>;
    /// Every number that must be finite is.
    fn finite(m: &Self::Msg) -> bool;
    /// Check the `[source]` of a config file (`file`, for errors).
    fn check_source(src: &Self::Source, timing: Timing, file: &Path) -> Result<(), ConfigError>;
    /// What kind of source `src` is.
    fn kind(src: &Self::Source) -> Kind<'_>;
    /// Open a live source ([`Kind::Live`]): the source and what it reads, for the
    /// status (paths relative to the config file `file`).
    fn live(src: &Self::Source, file: &Path) -> anyhow::Result<Live<Self::Msg>>;
}

/// The kinds of source every stream has, and its live one.
#[derive(Debug, Clone, Copy)]
pub enum Kind<'a> {
    /// The injection service of `sinsctl replay`.
    Inject,
    /// A recording directory.
    Recording(&'a RecordingConfig),
    /// A sensor interface (NMEA, binary IMU frames).
    Live,
}

/// The IMU stream.
#[derive(Debug)]
pub struct Imu;
/// The GNSS stream.
#[derive(Debug)]
pub struct Gnss;
/// The log stream.
#[derive(Debug)]
pub struct Log;

/// A recording's messages of one stream.
type Messages<M> = Box<dyn Iterator<Item = anyhow::Result<M>>>;
/// A live source and what it reads (for the status).
type Live<M> = (Box<dyn Source<M>>, String);

impl Stream for Imu {
    type Msg = ImuSample;
    type Source = ImuSource;
    const NAME: &'static str = "imu";
    const INJECT: Topic = INJECT_IMU;
    const STEADY: bool = true;
    fn read(dir: &Path) -> anyhow::Result<Option<Messages<ImuSample>>> {
        let s = open_sensor_streams(dir, None)?;
        let mut previous = None;
        Ok(Some(Box::new(s.imu.map(move |r| {
            let r = r?;
            let m = pipeline::convert::imu_sample(&r, previous);
            previous = Some(r.t_s);
            Ok(m)
        }))))
    }
    /// Every IMU sample passes: a NaN or infinite increment is an unusable sample
    /// that the integrator node holds the state over, publishes as mode `Fault`
    /// and reports (docs/faults-imu.md), exactly as `sinsctl run` does with a
    /// `NaN` in `imu.csv`; dropping it here would make it a gap instead.
    fn finite(_: &ImuSample) -> bool {
        true
    }
    fn check_source(src: &ImuSource, timing: Timing, file: &Path) -> Result<(), ConfigError> {
        src.check(timing, file)
    }
    fn kind(src: &ImuSource) -> Kind<'_> {
        match src {
            ImuSource::Inject => Kind::Inject,
            ImuSource::Recording(r) => Kind::Recording(r),
            ImuSource::ImuFrame(_) => Kind::Live,
        }
    }
    fn live(src: &ImuSource, _file: &Path) -> anyhow::Result<Live<ImuSample>> {
        let ImuSource::ImuFrame(cfg) = src else { anyhow::bail!("not a live source") };
        let t = open_frame_transport(cfg)?;
        let what = format!("binary IMU frames over {}", format!("{:?}", cfg.transport).to_lowercase());
        Ok((Box::new(imu_frame::FrameSource::new(t, cfg.latency_s, cfg.max_slew_ppm)), what))
    }
}

impl Stream for Gnss {
    type Msg = GnssFix;
    type Source = MeasurementSource;
    const NAME: &'static str = "gnss";
    const INJECT: Topic = INJECT_GNSS;
    const STEADY: bool = false;
    fn read(dir: &Path) -> anyhow::Result<Option<Messages<GnssFix>>> {
        let s = open_sensor_streams(dir, None)?;
        Ok(s.gnss.map(|g| Box::new(g.map(|r| Ok(pipeline::convert::gnss_fix(&r?)))) as Messages<GnssFix>))
    }
    fn finite(m: &GnssFix) -> bool {
        // A NaN v_U is "not given" (NMEA has none; docs/nmea.md "Vertical velocity").
        [m.lat, m.lon, m.h, m.v_n[0], m.v_n[1]].iter().all(|v| v.is_finite()) && !m.v_n[2].is_infinite()
    }
    fn check_source(src: &MeasurementSource, timing: Timing, file: &Path) -> Result<(), ConfigError> {
        src.check(timing, file, true)
    }
    fn kind(src: &MeasurementSource) -> Kind<'_> {
        measurement_kind(src)
    }
    fn live(src: &MeasurementSource, file: &Path) -> anyhow::Result<Live<GnssFix>> {
        nmea_source::<GnssFix>(src, file)
    }
}

impl Stream for Log {
    type Msg = LogSpeed;
    type Source = MeasurementSource;
    const NAME: &'static str = "log";
    const INJECT: Topic = INJECT_LOG;
    const STEADY: bool = false;
    fn read(dir: &Path) -> anyhow::Result<Option<Messages<LogSpeed>>> {
        let s = open_sensor_streams(dir, None)?;
        Ok(s.log.map(|l| Box::new(l.map(|r| Ok(pipeline::convert::log_speed(&r?)))) as Messages<LogSpeed>))
    }
    fn finite(m: &LogSpeed) -> bool {
        m.v_long.is_finite()
    }
    fn check_source(src: &MeasurementSource, timing: Timing, file: &Path) -> Result<(), ConfigError> {
        src.check(timing, file, false)
    }
    fn kind(src: &MeasurementSource) -> Kind<'_> {
        measurement_kind(src)
    }
    fn live(src: &MeasurementSource, file: &Path) -> anyhow::Result<Live<LogSpeed>> {
        nmea_source::<LogSpeed>(src, file)
    }
}

fn measurement_kind(src: &MeasurementSource) -> Kind<'_> {
    match src {
        MeasurementSource::Inject => Kind::Inject,
        MeasurementSource::Recording(r) => Kind::Recording(r),
        MeasurementSource::Nmea(_) => Kind::Live,
    }
}

/// The NMEA source of a GNSS or log daemon.
fn nmea_source<M: nmea::FromNmea + 'static>(src: &MeasurementSource, file: &Path) -> anyhow::Result<Live<M>>
where
    nmea::NmeaSource<M>: Source<M>,
{
    let MeasurementSource::Nmea(cfg) = src else { anyhow::bail!("not a live source") };
    let t = open_transport(file, cfg)?;
    let what = format!("NMEA over {}", format!("{:?}", cfg.transport).to_lowercase());
    Ok((Box::new(nmea::NmeaSource::<M>::new(t, cfg.latency_s, cfg.stale_after_s())), what))
}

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
#[derive(Debug)]
pub struct InjectSource<'a, M: Message> {
    input: &'a Subscriber<M>,
}

impl<'a, M: Message> InjectSource<'a, M> {
    /// Read from `input`.
    pub fn new(input: &'a Subscriber<M>) -> Self {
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

/// Checks and publishes what a source yields.
struct Pump<'a, M: Message> {
    checker: Checker,
    out: &'a Publisher<M>,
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
fn start<S: Stream>(d: &mut Daemon<config::Ingest<S>>) -> anyhow::Result<()> {
    let out = Publisher::<S::Msg>::create(d.node(), &d.ports())?;
    let inject = match S::kind(&d.cfg.source) {
        Kind::Inject => Some(Subscriber::<S::Msg>::create_on(d.node(), &d.ports(), S::INJECT)?),
        Kind::Recording(_) | Kind::Live => None,
    };
    let (source, status, wait_for_consumer): (Box<dyn Source<S::Msg> + '_>, String, bool) =
        match (S::kind(&d.cfg.source), &inject) {
            (Kind::Inject, Some(input)) => (
                Box::new(InjectSource::new(input)),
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
        inject: inject.as_ref(),
        pump: Pump { checker: Checker::default(), out: &out, delivered: 0, ended: false, last_warning: None },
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
    inject: Option<&'p Subscriber<S::Msg>>,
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
            Some(input) => Inputs::Ports(vec![input]),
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
            drops: self.pump.checker.dropped() + self.inject.map_or(0, Subscriber::drops),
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

/// The transport of an NMEA source (paths relative to the config file `file`).
fn open_transport(file: &Path, cfg: &NmeaSourceConfig) -> anyhow::Result<transport::Transport> {
    use transport::Transport;
    let addr = || -> anyhow::Result<std::net::SocketAddr> {
        let a = cfg.address.as_deref().unwrap_or_default();
        a.parse().with_context(|| format!("source.address {a:?} is not an IP address and port"))
    };
    match cfg.transport {
        NmeaTransport::Udp => Transport::udp(addr()?, cfg.multicast, cfg.interface),
        NmeaTransport::Tcp => Ok(Transport::tcp(addr()?)),
        NmeaTransport::Serial => Transport::serial(cfg.device.as_deref().unwrap_or_default(), cfg.baud()),
        NmeaTransport::File => {
            let p = config::resolve(file, cfg.path.as_deref().unwrap_or(Path::new("")));
            Transport::file(&p, cfg.speed())
        }
    }
}

/// The transport of an IMU frame source.
fn open_frame_transport(cfg: &ImuFrameSourceConfig) -> anyhow::Result<transport::Transport> {
    use transport::Transport;
    let addr = || -> anyhow::Result<std::net::SocketAddr> {
        let a = cfg.address.as_deref().unwrap_or_default();
        a.parse().with_context(|| format!("source.address {a:?} is not an IP address and port"))
    };
    match cfg.transport {
        FrameTransport::Udp => Transport::udp(addr()?, cfg.multicast, cfg.interface),
        FrameTransport::Tcp => Ok(Transport::tcp(addr()?)),
        FrameTransport::Serial => Transport::serial(cfg.device.as_deref().unwrap_or_default(), cfg.baud()),
    }
}
