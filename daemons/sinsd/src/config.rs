//! The daemon configuration file (`--config FILE.toml`), common to the six daemons.
//!
//! ```toml
//! timing = "realtime"            # or "lockstep" (replay and tests, docs/daemons.md)
//! nav = "nav.toml"               # integrator, estimator, supervisor: the navigation
//!                                # config of `sinsctl run` (docs/nav-toml.md), relative
//!                                # to this file
//! stall_timeout_s = 1.0          # input silence after which the daemon reports stalled
//! state_file = "/var/lib/sinsd/estimator.state"  # estimator, integrator: restart state
//! [sensors]                      # which references the ship has (default: both)
//! gnss = true
//! log = true
//! [ipc]                          # iceoryx2 config file, prefix, root path
//! [log]                          # level, journald
//! [source]                       # ingest daemons only
//! kind = "inject"                # fed by `sinsctl replay`; or "recording" with
//!                                # dir = "...", speed = 1.0 (0 = as fast as possible);
//!                                # or "nmea" (sinsd-gnss, sinsd-log; docs/nmea.md):
//!                                # transport = "udp" | "tcp" | "serial" | "file",
//!                                # address = "0.0.0.0:10110" (udp bind, tcp server),
//!                                # multicast = "239.192.0.1", interface = "10.0.0.2",
//!                                # device = "/dev/ttyS0", baud = 4800, path = "x.nmea",
//!                                # speed = 1.0 (file), latency_s = 0.05, stale_after_s = 0.5
//!                                # or "imu-frame" (sinsd-imu; docs/imu-frame.md):
//!                                # transport = "serial" | "udp" | "tcp", device, baud =
//!                                # 460800, address, multicast, interface, latency_s = 0,
//!                                # max_slew_ppm = 100
//! ```

use std::path::{Path, PathBuf};

use pipeline::RunConfig;
use runtime::{ConfigError, IpcConfig, LogConfig};
use serde::Deserialize;

/// How the daemons are paced.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Timing {
    /// Live: safe overflow everywhere, the integrator never waits.
    #[default]
    Realtime,
    /// Replay: back-pressure, the integrator holds at each filter epoch until the
    /// correction arrives; bit-identical to `sinsctl run`.
    Lockstep,
}

/// Which external references the ship has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// A GNSS receiver (observation mode possible).
    #[serde(default = "yes")]
    pub gnss: bool,
    /// A water-speed log (autonomous mode possible).
    #[serde(default = "yes")]
    pub log: bool,
}

fn yes() -> bool {
    true
}

impl Default for Sensors {
    fn default() -> Self {
        Self { gnss: true, log: true }
    }
}

/// Where an ingest daemon gets its data.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum SourceConfig {
    /// The injection service of the stream (`sinsctl replay` publishes there).
    Inject,
    /// A recording directory (CSV or `.sinsrec`, docs/formats.md).
    Recording {
        /// The directory (relative to the config file).
        dir: PathBuf,
        /// Replay speed: 1 = real time, N = N× faster, 0 = as fast as possible.
        #[serde(default = "one")]
        speed: f64,
    },
    /// NMEA 0183 sentences from a transport (sinsd-gnss, sinsd-log).
    Nmea(NmeaSourceConfig),
    /// Binary IMU frames from a transport (sinsd-imu; docs/imu-frame.md).
    #[serde(rename = "imu-frame")]
    ImuFrame(ImuFrameSourceConfig),
}

fn one() -> f64 {
    1.0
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

/// `[source] kind = "nmea"`: sentences from a receiver or log (docs/nmea.md).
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
    pub multicast: Option<std::net::Ipv4Addr>,
    /// UDP multicast: the interface address to join on (default: any).
    #[serde(default)]
    pub interface: Option<std::net::Ipv4Addr>,
    /// Serial: the device.
    #[serde(default)]
    pub device: Option<String>,
    /// Serial: baud rate (default 4800, IEC 61162-1; 38400 for IEC 61162-2).
    #[serde(default = "default_baud")]
    pub baud: u32,
    /// File: the log (relative to the config file).
    #[serde(default)]
    pub path: Option<PathBuf>,
    /// File: replay speed, 1 = recorded timing, 0 = as fast as possible.
    #[serde(default = "one")]
    pub speed: f64,
    /// Sensor latency subtracted from the receipt time [s] (sensor time = receipt − latency).
    #[serde(default)]
    pub latency_s: f64,
    /// GNSS: an epoch later than the usual receipt − UTC lag by this much is stale [s].
    #[serde(default = "default_stale")]
    pub stale_after_s: f64,
}

fn default_baud() -> u32 {
    4800
}

fn default_stale() -> f64 {
    0.5
}

impl NmeaSourceConfig {
    /// Check the keys the transport needs; the message names the key.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let need = |v: bool, key: &'static str| {
            if v { Ok(()) } else { Err((key, format!("is required for transport {:?}", self.transport))) }
        };
        match self.transport {
            NmeaTransport::Udp | NmeaTransport::Tcp => {
                need(self.address.is_some(), "source.address")?;
                if let Some(a) = &self.address
                    && a.parse::<std::net::SocketAddr>().is_err()
                {
                    return Err(("source.address", format!("{a:?} is not an IP address and port")));
                }
            }
            NmeaTransport::Serial => need(self.device.is_some(), "source.device")?,
            NmeaTransport::File => need(self.path.is_some(), "source.path")?,
        }
        if !(self.latency_s.is_finite() && (0.0..=10.0).contains(&self.latency_s)) {
            return Err(("source.latency_s", format!("{} is not in [0, 10] s", self.latency_s)));
        }
        if !(self.stale_after_s.is_finite() && self.stale_after_s > 0.0) {
            return Err((
                "source.stale_after_s",
                format!("{} is not a positive number of seconds", self.stale_after_s),
            ));
        }
        if !(self.speed.is_finite() && self.speed >= 0.0) {
            return Err(("source.speed", format!("{} is not ≥ 0", self.speed)));
        }
        if self.baud == 0 {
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

/// `[source] kind = "imu-frame"`: binary IMU frames (docs/imu-frame.md).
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
    pub multicast: Option<std::net::Ipv4Addr>,
    /// UDP multicast: the interface address to join on (default: any).
    #[serde(default)]
    pub interface: Option<std::net::Ipv4Addr>,
    /// Serial: the device.
    #[serde(default)]
    pub device: Option<String>,
    /// Serial: baud rate (default 460 800: a 76-byte frame at 100 Hz needs 76 000 Bd
    /// of 8N1, 200 Hz 152 000; the margin covers bursts).
    #[serde(default = "default_frame_baud")]
    pub baud: u32,
    /// Transport latency subtracted from the receipt time before the IMU-clock
    /// offset is estimated [s].
    #[serde(default)]
    pub latency_s: f64,
    /// Largest rate at which the IMU-clock offset follows the measured delay [ppm]
    /// (default 100: covers a ±50 ppm crystal against the host clock).
    #[serde(default = "default_slew")]
    pub max_slew_ppm: f64,
}

fn default_frame_baud() -> u32 {
    460_800
}

fn default_slew() -> f64 {
    100.0
}

impl ImuFrameSourceConfig {
    /// Check the keys the transport needs; the message names the key.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        match self.transport {
            FrameTransport::Udp | FrameTransport::Tcp => match &self.address {
                None => {
                    return Err((
                        "source.address",
                        format!("is required for transport {:?}", self.transport),
                    ));
                }
                Some(a) if a.parse::<std::net::SocketAddr>().is_err() => {
                    return Err(("source.address", format!("{a:?} is not an IP address and port")));
                }
                Some(_) => {}
            },
            FrameTransport::Serial if self.device.is_none() => {
                return Err(("source.device", "is required for transport Serial".into()));
            }
            FrameTransport::Serial => {}
        }
        if !(self.latency_s.is_finite() && (0.0..=10.0).contains(&self.latency_s)) {
            return Err(("source.latency_s", format!("{} is not in [0, 10] s", self.latency_s)));
        }
        if !(self.max_slew_ppm.is_finite() && self.max_slew_ppm > 0.0 && self.max_slew_ppm <= 10_000.0) {
            return Err(("source.max_slew_ppm", format!("{} is not in (0, 10000] ppm", self.max_slew_ppm)));
        }
        if self.baud == 0 {
            return Err(("source.baud", "0 is not a baud rate".into()));
        }
        Ok(())
    }
}

fn default_stall() -> f64 {
    1.0
}

/// The file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DaemonConfig {
    /// Pacing.
    #[serde(default)]
    pub timing: Timing,
    /// The navigation config (integrator, estimator, supervisor).
    #[serde(default)]
    pub nav: Option<PathBuf>,
    /// Input silence after which the daemon reports its input stale [s].
    #[serde(default = "default_stall")]
    pub stall_timeout_s: f64,
    /// Restart state (estimator, integrator).
    #[serde(default)]
    pub state_file: Option<PathBuf>,
    /// References present.
    #[serde(default)]
    pub sensors: Sensors,
    /// iceoryx2.
    #[serde(default)]
    pub ipc: IpcConfig,
    /// Logging.
    #[serde(default)]
    pub log: LogConfig,
    /// Ingest source.
    #[serde(default)]
    pub source: Option<SourceConfig>,
    /// `sinsd-nmea-out`: the sentences, rates and outputs.
    #[serde(default)]
    pub output: Option<crate::nmea_out::OutputConfig>,
    /// `sinsd-supervisor`: the maneuver advisor (docs/advisor.md).
    #[serde(default)]
    pub advisor: crate::run::advisor::AdvisorConfig,
    /// Where the file was read from (paths in it are relative to its directory).
    #[serde(skip)]
    pub path: PathBuf,
}

impl DaemonConfig {
    /// Read and check `path`.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let mut c: Self = runtime::load_toml(path)?;
        c.path = path.to_path_buf();
        if !(c.stall_timeout_s.is_finite() && c.stall_timeout_s > 0.0) {
            return Err(ConfigError::Invalid {
                file: path.to_path_buf(),
                key: "stall_timeout_s",
                message: format!("{} is not a positive number of seconds", c.stall_timeout_s),
            });
        }
        if let Some(SourceConfig::Recording { speed, .. }) = &c.source
            && !(speed.is_finite() && *speed >= 0.0)
        {
            return Err(ConfigError::Invalid {
                file: path.to_path_buf(),
                key: "source.speed",
                message: format!("{speed} is not ≥ 0 (0 = as fast as possible)"),
            });
        }
        if let Some(SourceConfig::Nmea(n)) = &c.source
            && let Err((key, message)) = n.check()
        {
            return Err(ConfigError::Invalid { file: path.to_path_buf(), key, message });
        }
        if let Some(SourceConfig::ImuFrame(n)) = &c.source
            && let Err((key, message)) = n.check()
        {
            return Err(ConfigError::Invalid { file: path.to_path_buf(), key, message });
        }
        Ok(c)
    }

    /// A path of the file, relative to the file's directory.
    #[must_use]
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() { p.to_path_buf() } else { self.path.parent().unwrap_or(Path::new(".")).join(p) }
    }

    /// The navigation config named by `nav` (required for this daemon).
    pub fn nav_config(&self) -> anyhow::Result<RunConfig> {
        let Some(nav) = &self.nav else {
            anyhow::bail!(
                "{}: key `nav` (the navigation config file) is required for this daemon",
                self.path.display()
            )
        };
        let p = self.resolve(nav);
        Ok(RunConfig::from_file(&p)?)
    }

    /// Does the filter run (as `sinsctl run` decides it: enabled and a reference)?
    #[must_use]
    pub fn filter_on(&self, nav: &RunConfig) -> bool {
        nav.filter.enabled && (self.sensors.gnss || self.sensors.log)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<DaemonConfig, ConfigError> {
        let dir = tempfile::tempdir().expect("tmp");
        let p = dir.path().join("d.toml");
        std::fs::write(&p, text).expect("write");
        DaemonConfig::load(&p)
    }

    #[test]
    fn defaults_and_sources() -> Result<(), ConfigError> {
        let c = parse("")?;
        assert_eq!((c.timing, c.sensors, c.source), (Timing::Realtime, Sensors::default(), None));
        let c = parse("timing = \"lockstep\"\n[source]\nkind = \"recording\"\ndir = \"rec\"\nspeed = 0\n")?;
        assert_eq!(c.timing, Timing::Lockstep);
        assert!(matches!(c.source, Some(SourceConfig::Recording { speed, .. }) if speed == 0.0));
        assert!(c.resolve(Path::new("rec")).ends_with("rec") && c.resolve(Path::new("rec")).is_absolute());
        Ok(())
    }

    #[test]
    fn bad_values_name_the_key() {
        let e = parse("stall_timeout_s = -1\n").expect_err("negative");
        assert!(e.to_string().contains("stall_timeout_s"), "{e}");
        let e = parse("[source]\nkind = \"serial\"\n").expect_err("unknown kind");
        assert!(e.to_string().contains("serial"), "{e}");
        let e = parse("[source]\nkind = \"recording\"\ndir = \"r\"\nspeed = -2\n").expect_err("speed");
        assert!(e.to_string().contains("source.speed"), "{e}");
    }

    #[test]
    fn nmea_sources() -> Result<(), ConfigError> {
        let c = parse(
            "[source]\nkind = \"nmea\"\ntransport = \"udp\"\naddress = \"0.0.0.0:10110\"\nmulticast = \"239.192.0.1\"\nlatency_s = 0.05\n",
        )?;
        let Some(SourceConfig::Nmea(n)) = c.source else { panic!("not nmea") };
        assert_eq!(
            (n.transport, n.multicast, n.latency_s, n.baud),
            (NmeaTransport::Udp, Some(std::net::Ipv4Addr::new(239, 192, 0, 1)), 0.05, 4800)
        );
        for (text, key) in [
            ("transport = \"udp\"\n", "source.address"),
            ("transport = \"tcp\"\naddress = \"receiver:2000\"\n", "source.address"),
            ("transport = \"serial\"\n", "source.device"),
            ("transport = \"file\"\n", "source.path"),
            ("transport = \"file\"\npath = \"x\"\nlatency_s = -1\n", "source.latency_s"),
        ] {
            let e = parse(&format!("[source]\nkind = \"nmea\"\n{text}")).expect_err(text);
            assert!(e.to_string().contains(key), "{text}: {e}");
        }
        let e = parse("[source]\nkind = \"nmea\"\ntransport = \"udp\"\naddress = \"0.0.0.0:1\"\nbogus = 1\n")
            .expect_err("unknown key");
        assert!(e.to_string().contains("bogus"), "{e}");
        Ok(())
    }

    #[test]
    fn imu_frame_sources() -> Result<(), ConfigError> {
        let c = parse("[source]\nkind = \"imu-frame\"\ntransport = \"serial\"\ndevice = \"/dev/ttyS1\"\n")?;
        let Some(SourceConfig::ImuFrame(n)) = c.source else { panic!("not imu-frame") };
        assert_eq!(
            (n.transport, n.baud, n.latency_s, n.max_slew_ppm),
            (FrameTransport::Serial, 460_800, 0.0, 100.0)
        );
        for (text, key) in [
            ("transport = \"udp\"\n", "source.address"),
            ("transport = \"tcp\"\naddress = \"imu:2000\"\n", "source.address"),
            ("transport = \"serial\"\n", "source.device"),
            ("transport = \"serial\"\ndevice = \"x\"\nmax_slew_ppm = 0\n", "source.max_slew_ppm"),
            ("transport = \"serial\"\ndevice = \"x\"\nlatency_s = 11\n", "source.latency_s"),
            ("transport = \"serial\"\ndevice = \"x\"\nbaud = 0\n", "source.baud"),
        ] {
            let e = parse(&format!("[source]\nkind = \"imu-frame\"\n{text}")).expect_err(text);
            assert!(e.to_string().contains(key), "{text}: {e}");
        }
        let e =
            parse("[source]\nkind = \"imu-frame\"\ntransport = \"file\"\npath = \"x\"\n").expect_err("file");
        assert!(e.to_string().contains("file"), "{e}");
        Ok(())
    }
}
