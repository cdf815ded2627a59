//! `[source]` of the ingest daemons: where a sensor stream comes from. The IMU
//! daemon reads binary frames, the GNSS and log daemons NMEA sentences; both read
//! recordings and the injection service of `sinsctl replay`.
//!
//! ```toml
//! [source]
//! kind = "inject"                # fed by `sinsctl replay`
//! # kind = "recording"           # dir = "...", speed = 1.0 (0 = as fast as possible)
//! # kind = "nmea"                # sinsd-gnss, sinsd-log (docs/nmea.md):
//! #   transport = "udp" | "tcp" | "serial" | "file"
//! #   address = "0.0.0.0:10110"  # udp (bind), tcp (server)
//! #   multicast = "239.192.0.1", interface = "10.0.0.2"   # udp
//! #   device = "/dev/ttyS0", baud = 4800                  # serial
//! #   path = "x.nmea", speed = 1.0                        # file
//! #   latency_s = 0.05
//! #   stale_after_s = 0.5        # sinsd-gnss only (the epoch assembler)
//! # kind = "imu-frame"           # sinsd-imu (docs/imu-frame.md):
//! #   transport = "serial" | "udp" | "tcp"
//! #   device, baud = 460800 (serial); address (udp, tcp); multicast, interface (udp)
//! #   latency_s = 0, max_slew_ppm = 100
//! ```
//!
//! A key the chosen transport does not use is refused (it would be ignored).

use std::net::{Ipv4Addr, SocketAddr};
use std::path::{Path, PathBuf};

use runtime::ConfigError;
use serde::Deserialize;

use super::{Timing, invalid};

/// `[source]` of `sinsd-imu`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum ImuSource {
    /// The injection service of the stream (`sinsctl replay` publishes there).
    Inject,
    /// A recording directory.
    Recording(RecordingSource),
    /// Binary IMU frames from a transport (docs/imu-frame.md).
    #[serde(rename = "imu-frame")]
    ImuFrame(ImuFrameSourceConfig),
}

/// `[source]` of `sinsd-gnss` and `sinsd-log`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum MeasurementSource {
    /// The injection service of the stream (`sinsctl replay` publishes there).
    Inject,
    /// A recording directory.
    Recording(RecordingSource),
    /// NMEA 0183 sentences from a transport (docs/nmea.md).
    Nmea(NmeaSourceConfig),
}

/// `kind = "recording"`: a recording directory (CSV or `.sinsrec`, docs/formats.md).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingSource {
    /// The directory (relative to the config file).
    pub dir: PathBuf,
    /// Replay speed: 1 = real time, N = N× faster, 0 = as fast as possible.
    #[serde(default = "one")]
    pub speed: f64,
}

fn one() -> f64 {
    1.0
}

impl RecordingSource {
    fn check(&self, file: &Path) -> Result<(), ConfigError> {
        if !(self.speed.is_finite() && self.speed >= 0.0) {
            return Err(invalid(
                file,
                "source.speed",
                format!("{} is not ≥ 0 (0 = as fast as possible)", self.speed),
            ));
        }
        Ok(())
    }
}

/// A live source reads a sensor as it talks: it needs real time.
fn live_needs_realtime(file: &Path, timing: Timing, what: &str) -> Result<(), ConfigError> {
    if timing.lockstep() {
        return Err(invalid(file, "timing", format!("{what} is live input: it needs timing = \"realtime\"")));
    }
    Ok(())
}

impl ImuSource {
    /// Check the values and the keys the kind and transport use.
    pub fn check(&self, timing: Timing, file: &Path) -> Result<(), ConfigError> {
        match self {
            Self::Inject => Ok(()),
            Self::Recording(r) => r.check(file),
            Self::ImuFrame(f) => {
                live_needs_realtime(file, timing, "an IMU frame source")?;
                f.check().map_err(|(key, message)| invalid(file, key, message))
            }
        }
    }
}

impl MeasurementSource {
    /// Check the values and the keys the kind and transport use; `gnss`: the
    /// GNSS daemon (only it assembles epochs, `stale_after_s`).
    pub fn check(&self, timing: Timing, file: &Path, gnss: bool) -> Result<(), ConfigError> {
        match self {
            Self::Inject => Ok(()),
            Self::Recording(r) => r.check(file),
            Self::Nmea(n) => {
                live_needs_realtime(file, timing, "an NMEA source")?;
                if !gnss && n.stale_after_s.is_some() {
                    return Err(invalid(
                        file,
                        "source.stale_after_s",
                        "is a key of sinsd-gnss (its epoch assembler); the log's sentences are \
                         used as they arrive"
                            .into(),
                    ));
                }
                n.check().map_err(|(key, message)| invalid(file, key, message))
            }
        }
    }
}

/// How an NMEA source receives its bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NmeaTransport {
    /// UDP datagrams (plain NMEA or IEC 61162-450), unicast or multicast.
    Udp,
    /// TCP client of a server that streams sentences.
    Tcp,
    /// A serial line.
    Serial,
    /// A logged file replayed at its prefixes' timing (docs/nmea.md).
    File,
}

/// `kind = "nmea"`: sentences from a receiver or log (docs/nmea.md).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NmeaSourceConfig {
    /// The transport.
    pub transport: NmeaTransport,
    /// UDP: address to bind (`0.0.0.0:10110`); TCP: the server.
    #[serde(default)]
    pub address: Option<String>,
    /// UDP: multicast group to join.
    #[serde(default)]
    pub multicast: Option<Ipv4Addr>,
    /// UDP multicast: the interface address to join on (default: any).
    #[serde(default)]
    pub interface: Option<Ipv4Addr>,
    /// Serial: the device.
    #[serde(default)]
    pub device: Option<String>,
    /// Serial: baud rate (default 4800, IEC 61162-1; 38400 for IEC 61162-2).
    #[serde(default)]
    pub baud: Option<u32>,
    /// File: the log (relative to the config file).
    #[serde(default)]
    pub path: Option<PathBuf>,
    /// File: replay speed, 1 = recorded timing (default), 0 = as fast as possible.
    #[serde(default)]
    pub speed: Option<f64>,
    /// Sensor latency subtracted from the receipt time [s] (sensor time = receipt − latency).
    #[serde(default)]
    pub latency_s: f64,
    /// GNSS: an epoch later than the usual receipt − UTC lag by this much is stale
    /// [s] (default 0.5).
    #[serde(default)]
    pub stale_after_s: Option<f64>,
}

impl NmeaSourceConfig {
    /// The serial baud rate.
    #[must_use]
    pub fn baud(&self) -> u32 {
        self.baud.unwrap_or(4800)
    }

    /// The file replay speed.
    #[must_use]
    pub fn speed(&self) -> f64 {
        self.speed.unwrap_or(1.0)
    }

    /// The GNSS staleness limit [s].
    #[must_use]
    pub fn stale_after_s(&self) -> f64 {
        self.stale_after_s.unwrap_or(0.5)
    }

    /// Check the keys the transport needs and uses; the message names the key.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        use NmeaTransport::{File, Serial, Tcp, Udp};
        let t = self.transport;
        let uses = |transports: &[NmeaTransport]| transports.contains(&t);
        only_for(t, self.address.is_some(), uses(&[Udp, Tcp]), "source.address", "udp, tcp")?;
        only_for(t, self.multicast.is_some(), uses(&[Udp]), "source.multicast", "udp")?;
        only_for(t, self.device.is_some(), uses(&[Serial]), "source.device", "serial")?;
        only_for(t, self.baud.is_some(), uses(&[Serial]), "source.baud", "serial")?;
        only_for(t, self.path.is_some(), uses(&[File]), "source.path", "file")?;
        only_for(t, self.speed.is_some(), uses(&[File]), "source.speed", "file")?;
        check_interface(self.interface, self.multicast)?;
        match t {
            Udp | Tcp => check_address(self.address.as_deref(), t)?,
            Serial => required(self.device.is_some(), "source.device", t)?,
            File => required(self.path.is_some(), "source.path", t)?,
        }
        if !(self.latency_s.is_finite() && (0.0..=10.0).contains(&self.latency_s)) {
            return Err(("source.latency_s", format!("{} is not in [0, 10] s", self.latency_s)));
        }
        let stale = self.stale_after_s();
        if !(stale.is_finite() && stale > 0.0) {
            return Err(("source.stale_after_s", format!("{stale} is not a positive number of seconds")));
        }
        let speed = self.speed();
        if !(speed.is_finite() && speed >= 0.0) {
            return Err(("source.speed", format!("{speed} is not ≥ 0")));
        }
        if self.baud == Some(0) {
            return Err(("source.baud", "0 is not a baud rate".into()));
        }
        Ok(())
    }
}

/// How an IMU frame source receives its bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrameTransport {
    /// UDP datagrams of whole frames, unicast or multicast.
    Udp,
    /// TCP client of a server that streams frames.
    Tcp,
    /// A serial line.
    Serial,
}

/// `kind = "imu-frame"`: binary IMU frames (docs/imu-frame.md).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuFrameSourceConfig {
    /// The transport.
    pub transport: FrameTransport,
    /// UDP: address to bind; TCP: the server.
    #[serde(default)]
    pub address: Option<String>,
    /// UDP: multicast group to join.
    #[serde(default)]
    pub multicast: Option<Ipv4Addr>,
    /// UDP multicast: the interface address to join on (default: any).
    #[serde(default)]
    pub interface: Option<Ipv4Addr>,
    /// Serial: the device.
    #[serde(default)]
    pub device: Option<String>,
    /// Serial: baud rate (default 460 800: a 76-byte frame at 100 Hz needs 76 000 Bd
    /// of 8N1, 200 Hz 152 000; the margin covers bursts).
    #[serde(default)]
    pub baud: Option<u32>,
    /// Transport latency subtracted from the receipt time before the IMU-clock
    /// offset is estimated [s].
    #[serde(default)]
    pub latency_s: f64,
    /// Largest rate at which the IMU-clock offset follows the measured delay [ppm]
    /// (default 100: covers a ±50 ppm crystal against the host clock).
    #[serde(default = "default_slew")]
    pub max_slew_ppm: f64,
}

fn default_slew() -> f64 {
    100.0
}

impl ImuFrameSourceConfig {
    /// The serial baud rate.
    #[must_use]
    pub fn baud(&self) -> u32 {
        self.baud.unwrap_or(460_800)
    }

    /// Check the keys the transport needs and uses; the message names the key.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        use FrameTransport::{Serial, Tcp, Udp};
        let t = self.transport;
        let t_nmea = match t {
            Udp => NmeaTransport::Udp,
            Tcp => NmeaTransport::Tcp,
            Serial => NmeaTransport::Serial,
        };
        only_for(t_nmea, self.address.is_some(), t != Serial, "source.address", "udp, tcp")?;
        only_for(t_nmea, self.multicast.is_some(), t == Udp, "source.multicast", "udp")?;
        only_for(t_nmea, self.device.is_some(), t == Serial, "source.device", "serial")?;
        only_for(t_nmea, self.baud.is_some(), t == Serial, "source.baud", "serial")?;
        check_interface(self.interface, self.multicast)?;
        match t {
            Udp | Tcp => check_address(self.address.as_deref(), t_nmea)?,
            Serial => required(self.device.is_some(), "source.device", t_nmea)?,
        }
        if !(self.latency_s.is_finite() && (0.0..=10.0).contains(&self.latency_s)) {
            return Err(("source.latency_s", format!("{} is not in [0, 10] s", self.latency_s)));
        }
        if !(self.max_slew_ppm.is_finite() && self.max_slew_ppm > 0.0 && self.max_slew_ppm <= 10_000.0) {
            return Err(("source.max_slew_ppm", format!("{} is not in (0, 10000] ppm", self.max_slew_ppm)));
        }
        if self.baud == Some(0) {
            return Err(("source.baud", "0 is not a baud rate".into()));
        }
        Ok(())
    }
}

/// A key that only some transports use, given for another.
fn only_for(
    t: NmeaTransport,
    given: bool,
    used: bool,
    key: &'static str,
    users: &str,
) -> Result<(), (&'static str, String)> {
    if given && !used {
        let name = format!("{t:?}").to_lowercase();
        return Err((key, format!("is a key of transport {users}, not of {name} (it would be ignored)")));
    }
    Ok(())
}

fn required(given: bool, key: &'static str, t: NmeaTransport) -> Result<(), (&'static str, String)> {
    if given {
        Ok(())
    } else {
        Err((key, format!("is required for transport {}", format!("{t:?}").to_lowercase())))
    }
}

fn check_address(address: Option<&str>, t: NmeaTransport) -> Result<(), (&'static str, String)> {
    let Some(a) = address else { return required(false, "source.address", t) };
    if a.parse::<SocketAddr>().is_err() {
        return Err(("source.address", format!("{a:?} is not an IP address and port")));
    }
    Ok(())
}

/// `interface` chooses where a multicast group is joined: without a group it
/// would be ignored.
fn check_interface(
    interface: Option<Ipv4Addr>,
    multicast: Option<Ipv4Addr>,
) -> Result<(), (&'static str, String)> {
    if interface.is_some() && multicast.is_none() {
        return Err(("source.interface", "needs source.multicast (the group joined on it)".into()));
    }
    Ok(())
}
