//! The three sensor streams of the ingest daemons: their messages, their
//! `[source]`, their injection topics, how each is read from a recording and
//! which live interface it has (NMEA for GNSS and log, binary frames for the IMU).

use std::path::Path;

use anyhow::Context;
use recording::binary::open_sensor_streams;
use runtime::{ConfigError, Message, Timing};
use serde::de::DeserializeOwned;
use shared_types::messages::{GnssFix, ImuSample, LogSpeed};
use shared_types::services::{INJECT_GNSS, INJECT_IMU, INJECT_LOG, Topic};

use super::ports::{InjectIn, Out};
use super::{Messages, Source, StampDt, imu_frame, nmea, transport};
use crate::config::{
    self, FrameTransport, ImuFrameSourceConfig, ImuSource, MeasurementSource, NmeaSourceConfig,
    NmeaTransport, RecordingSource as RecordingConfig,
};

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
    /// Lockstep: the output in batches, if the stream has them (the IMU's 100 Hz;
    /// GNSS and log at 1 Hz keep one message each). `None`: one message per sample.
    fn lockstep_out(
        _node: &iceoryx2::prelude::Node<runtime::Svc>,
        _ports: &runtime::PortConfig,
    ) -> Result<Option<Box<dyn Out<Self::Msg>>>, runtime::PortError> {
        Ok(None)
    }
    /// Lockstep: the injection service in batches, if the stream has them.
    fn lockstep_inject(
        _node: &iceoryx2::prelude::Node<runtime::Svc>,
        _ports: &runtime::PortConfig,
    ) -> Result<Option<Box<dyn InjectIn<Self::Msg>>>, runtime::PortError> {
        Ok(None)
    }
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
    fn lockstep_out(
        node: &iceoryx2::prelude::Node<runtime::Svc>,
        ports: &runtime::PortConfig,
    ) -> Result<Option<Box<dyn Out<ImuSample>>>, runtime::PortError> {
        super::ports::imu_batch_out(node, ports).map(Some)
    }
    fn lockstep_inject(
        node: &iceoryx2::prelude::Node<runtime::Svc>,
        ports: &runtime::PortConfig,
    ) -> Result<Option<Box<dyn InjectIn<ImuSample>>>, runtime::PortError> {
        super::ports::imu_batch_inject(node, ports).map(Some)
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
        // A NaN v_U is "not given" (NMEA has none; docs/nmea.md "Vertical velocity");
        // so are a NaN h and (v_E, v_N) with their NO_HEIGHT / NO_VELOCITY flags (issue 16).
        let given = |v: f64, absent: bool| if absent { v.is_nan() } else { v.is_finite() };
        let (no_h, no_v) =
            (m.header.flags & GnssFix::NO_HEIGHT != 0, m.header.flags & GnssFix::NO_VELOCITY != 0);
        m.lat.is_finite()
            && m.lon.is_finite()
            && given(m.h, no_h)
            && given(m.v_n[0], no_v)
            && given(m.v_n[1], no_v)
            && !m.v_n[2].is_infinite()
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
