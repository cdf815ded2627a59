//! The ingest daemons (`sinsd-imu`, `sinsd-gnss`, `sinsd-log`): a [`Source`] of
//! messages, the checks every sample passes ([`Checker`]), and the publisher.
//!
//! A source is a small trait so that real sensor interfaces (serial, UDP, NMEA;
//! a later issue) plug in beside the two of today: a recording directory
//! ([`RecordingSource`], paced at real time, N× or as fast as possible) and the
//! injection service that `sinsctl replay` feeds ([`InjectSource`]), and NMEA 0183
//! from UDP, TCP, serial or a logged file ([`nmea::NmeaSource`], docs/nmea.md).

pub mod imu_frame;
pub mod nmea;
pub mod transport;

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Context;
use recording::binary::open_sensor_streams;
use runtime::{EventLoop, Flow, Input, LoopOptions, Message, Publisher, Subscriber, Wake, WatchdogInputs};
use shared_types::messages::{GnssFix, Header, ImuSample, LogSpeed};
use shared_types::services::{INJECT_GNSS, INJECT_IMU, INJECT_LOG, Topic};

use crate::config::{FrameTransport, ImuFrameSourceConfig, NmeaSourceConfig, NmeaTransport, SourceConfig};
use crate::daemon::{BadConfig, Daemon};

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
    /// The iceoryx2 input to wait on, for sources fed by another process.
    fn input(&self) -> Option<&dyn Input> {
        None
    }
    /// Log what the source counted (at the end of the run).
    fn report(&self) {}
}

/// One sensor stream: its message, its injection topic, how to read it from a
/// recording and what makes a sample unusable.
pub trait Stream: 'static {
    /// The message.
    type Msg: Message + Default + StampDt;
    /// `imu`, `gnss`, `log`.
    const NAME: &'static str;
    /// Where `sinsctl replay` publishes it.
    const INJECT: Topic;
    /// The stream's messages in a recording (`None`: the recording has none).
    fn read(dir: &Path) -> anyhow::Result<Option<Box<dyn Iterator<Item = anyhow::Result<Self::Msg>>>>>;
    /// Every number that must be finite is.
    fn finite(m: &Self::Msg) -> bool;
    /// An NMEA source of this stream (`None`: the stream has no NMEA sentences).
    fn nmea(_transport: transport::Transport, _cfg: &NmeaSourceConfig) -> Option<Box<dyn Source<Self::Msg>>> {
        None
    }
    /// A binary IMU frame source of this stream (`None`: not the IMU stream).
    fn frames(
        _transport: transport::Transport,
        _cfg: &ImuFrameSourceConfig,
    ) -> Option<Box<dyn Source<Self::Msg>>> {
        None
    }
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

type Messages<M> = Box<dyn Iterator<Item = anyhow::Result<M>>>;

impl Stream for Imu {
    type Msg = ImuSample;
    const NAME: &'static str = "imu";
    const INJECT: Topic = INJECT_IMU;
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
    fn frames(t: transport::Transport, cfg: &ImuFrameSourceConfig) -> Option<Box<dyn Source<ImuSample>>> {
        Some(Box::new(imu_frame::FrameSource::new(t, cfg.latency_s, cfg.max_slew_ppm)))
    }
}

impl Stream for Gnss {
    type Msg = GnssFix;
    const NAME: &'static str = "gnss";
    const INJECT: Topic = INJECT_GNSS;
    fn read(dir: &Path) -> anyhow::Result<Option<Messages<GnssFix>>> {
        let s = open_sensor_streams(dir, None)?;
        Ok(s.gnss.map(|g| Box::new(g.map(|r| Ok(pipeline::convert::gnss_fix(&r?)))) as Messages<GnssFix>))
    }
    fn finite(m: &GnssFix) -> bool {
        // A NaN v_U is "not given" (NMEA has none; docs/nmea.md "Vertical velocity").
        [m.lat, m.lon, m.h, m.v_n[0], m.v_n[1]].iter().all(|v| v.is_finite()) && !m.v_n[2].is_infinite()
    }
    fn nmea(t: transport::Transport, cfg: &NmeaSourceConfig) -> Option<Box<dyn Source<GnssFix>>> {
        Some(Box::new(nmea::NmeaSource::<GnssFix>::new(t, cfg.latency_s, cfg.stale_after_s)))
    }
}

impl Stream for Log {
    type Msg = LogSpeed;
    const NAME: &'static str = "log";
    const INJECT: Topic = INJECT_LOG;
    fn read(dir: &Path) -> anyhow::Result<Option<Messages<LogSpeed>>> {
        let s = open_sensor_streams(dir, None)?;
        Ok(s.log.map(|l| Box::new(l.map(|r| Ok(pipeline::convert::log_speed(&r?)))) as Messages<LogSpeed>))
    }
    fn finite(m: &LogSpeed) -> bool {
        m.v_long.is_finite()
    }
    fn nmea(t: transport::Transport, cfg: &NmeaSourceConfig) -> Option<Box<dyn Source<LogSpeed>>> {
        Some(Box::new(nmea::NmeaSource::<LogSpeed>::new(t, cfg.latency_s, cfg.stale_after_s)))
    }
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
    fn input(&self) -> Option<&dyn Input> {
        Some(self.input)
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
    ended: bool,
    last_warning: Option<Instant>,
}

impl<M: Message + StampDt + Default> Pump<'_, M> {
    fn publish<S: Stream<Msg = M>>(&mut self, mut m: M) -> anyhow::Result<()> {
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

    /// Everything the source has now; `true` once it ended.
    fn pump<S: Stream<Msg = M>>(&mut self, src: &mut dyn Source<M>) -> anyhow::Result<()> {
        loop {
            match src.poll()? {
                Poll::Ready(m) => self.publish::<S>(m)?,
                Poll::Wait(_) => return Ok(self.out.flush()?),
                Poll::End => return self.end(),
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

/// The ingest daemon of stream `S`.
pub fn run<S: Stream>(d: &mut Daemon) -> anyhow::Result<()>
where
    S::Msg: StampDt + Default,
{
    let source_cfg = d.cfg.source.clone().ok_or_else(|| {
        BadConfig(anyhow::anyhow!(
            "{}: the [source] table is required for sinsd-{}",
            d.cfg.path.display(),
            S::NAME
        ))
    })?;
    let out = Publisher::<S::Msg>::create(&d.node, &d.ports())?;
    let mut pump = Pump { checker: Checker::default(), out: &out, ended: false, last_warning: None };
    match &source_cfg {
        SourceConfig::Inject => {
            let input = Subscriber::<S::Msg>::create_on(&d.node, &d.ports(), S::INJECT)?;
            if !d.handshake(&[&input])? {
                return Ok(());
            }
            d.ready(&format!("publishing {} from the injection service {}", S::NAME, S::INJECT.service));
            event_driven::<S>(d, &input, &mut pump)?;
        }
        SourceConfig::Recording { dir, speed } => {
            let dir = d.cfg.resolve(dir);
            let messages = S::read(&dir)
                .with_context(|| format!("{} stream of recording {}", S::NAME, dir.display()))?;
            let mut source = RecordingSource::new(messages, *speed);
            if d.lockstep() {
                // A publisher cannot see whether its consumer has connected its end
                // (runtime Publisher::send): wait for one, then give it time to.
                while out.subscribers() == 0 {
                    if d.signals.take().stop {
                        return Ok(());
                    }
                    std::thread::sleep(Duration::from_millis(10));
                }
                std::thread::sleep(Duration::from_millis(500));
            }
            d.ready(&format!("publishing {} from {}", S::NAME, dir.display()));
            paced::<S>(d, &mut source, &mut pump)?;
        }
        SourceConfig::Nmea(cfg) => {
            if d.lockstep() {
                return Err(BadConfig(anyhow::anyhow!(
                    "{}: an NMEA source is live input: it needs timing = \"realtime\"",
                    d.cfg.path.display()
                ))
                .into());
            }
            let t = open_transport(d, cfg).map_err(BadConfig)?;
            let what = format!("{:?}", cfg.transport).to_lowercase();
            let Some(mut source) = S::nmea(t, cfg) else {
                return Err(BadConfig(anyhow::anyhow!(
                    "{}: sinsd-{} has no NMEA sentences (only sinsd-gnss and sinsd-log)",
                    d.cfg.path.display(),
                    S::NAME
                ))
                .into());
            };
            d.ready(&format!("publishing {} from NMEA over {what}", S::NAME));
            paced::<S>(d, source.as_mut(), &mut pump)?;
            source.report();
        }
        SourceConfig::ImuFrame(cfg) => {
            if d.lockstep() {
                return Err(BadConfig(anyhow::anyhow!(
                    "{}: an IMU frame source is live input: it needs timing = \"realtime\"",
                    d.cfg.path.display()
                ))
                .into());
            }
            let t = open_frame_transport(cfg).map_err(BadConfig)?;
            let what = format!("{:?}", cfg.transport).to_lowercase();
            let Some(mut source) = S::frames(t, cfg) else {
                return Err(BadConfig(anyhow::anyhow!(
                    "{}: sinsd-{} reads no IMU frames (only sinsd-imu does)",
                    d.cfg.path.display(),
                    S::NAME
                ))
                .into());
            };
            d.ready(&format!("publishing {} from binary IMU frames over {what}", S::NAME));
            paced::<S>(d, source.as_mut(), &mut pump)?;
            source.report();
        }
    }
    tracing::info!(
        published = out.sent(),
        dropped_non_finite = pump.checker.non_finite,
        dropped_time = pump.checker.time_not_increasing,
        gaps = pump.checker.gaps,
        "{} stream done",
        S::NAME
    );
    Ok(())
}

fn event_driven<S: Stream>(
    d: &mut Daemon,
    input: &Subscriber<S::Msg>,
    pump: &mut Pump<'_, S::Msg>,
) -> anyhow::Result<()>
where
    S::Msg: StampDt + Default,
{
    let ev = EventLoop::new(LoopOptions {
        tick: Some(d.tick_period()),
        spin: d.spin(),
        // GNSS and log may rightly fall silent for hours (an outage): only the IMU
        // stream keeps the watchdog fed; staleness of the others is in Health.
        watchdog: if S::NAME == "imu" { WatchdogInputs::Any } else { WatchdogInputs::Liveness },
        ..LoopOptions::default()
    })?;
    let lockstep = d.lockstep();
    let mut source = InjectSource::new(input);
    let mut error = None;
    let inputs: [&dyn Input; 1] = [input];
    let (signals, systemd, reporter) = (&d.signals, &d.systemd, &mut d.reporter);
    let mut counted = (0_u64, 0_u64);
    ev.run(&inputs, Some(signals), systemd, |wake| match wake {
        Wake::Input(_) => match pump.pump::<S>(&mut source) {
            Ok(()) if pump.ended && lockstep => Flow::Stop,
            Ok(()) => Flow::Continue,
            Err(e) => {
                error = Some(e);
                Flow::Stop
            }
        },
        Wake::Tick => {
            reporter.health.set_drops(pump.checker.dropped() + input.drops());
            let (received, sent) = (input.received(), pump.out.sent());
            reporter.health.inputs(received - counted.0);
            reporter.health.outputs(sent - counted.1);
            counted = (received, sent);
            reporter.tick();
            if let Err(e) = input.connect() {
                tracing::warn!("{e}");
            }
            Flow::Continue
        }
        Wake::Stalled(_) | Wake::Reload => Flow::Continue,
    })?;
    error.map_or(Ok(()), Err)
}

/// The transport of an NMEA source (paths relative to the config file).
fn open_transport(d: &Daemon, cfg: &NmeaSourceConfig) -> anyhow::Result<transport::Transport> {
    use transport::Transport;
    let addr = || -> anyhow::Result<std::net::SocketAddr> {
        let a = cfg.address.as_deref().unwrap_or_default();
        a.parse().with_context(|| format!("source.address {a:?} is not an IP address and port"))
    };
    match cfg.transport {
        NmeaTransport::Udp => Transport::udp(addr()?, cfg.multicast, cfg.interface),
        NmeaTransport::Tcp => Ok(Transport::tcp(addr()?)),
        NmeaTransport::Serial => Transport::serial(cfg.device.as_deref().unwrap_or_default(), cfg.baud),
        NmeaTransport::File => {
            let p = d.cfg.resolve(cfg.path.as_deref().unwrap_or(Path::new("")));
            Transport::file(&p, cfg.speed)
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
        FrameTransport::Serial => Transport::serial(cfg.device.as_deref().unwrap_or_default(), cfg.baud),
    }
}

fn paced<S: Stream>(
    d: &mut Daemon,
    source: &mut dyn Source<S::Msg>,
    pump: &mut Pump<'_, S::Msg>,
) -> anyhow::Result<()>
where
    S::Msg: StampDt + Default,
{
    loop {
        match source.poll()? {
            Poll::Ready(m) => pump.publish::<S>(m)?,
            Poll::Wait(until) => {
                pump.out.flush()?;
                let pause =
                    until.map_or(Duration::from_millis(10), |u| u.saturating_duration_since(Instant::now()));
                std::thread::sleep(pause.min(Duration::from_millis(100)));
                if d.signals.take().stop {
                    return Ok(());
                }
                d.systemd.watchdog();
                d.reporter.tick();
            }
            Poll::End => return pump.end(),
        }
    }
}
