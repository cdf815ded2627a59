//! `sinsd-nmea-out`: the navigation solution as NMEA 0183 for radar, ECDIS and
//! autopilots (docs/nmea.md, "Output"). Subscribes to `NavState` (100 Hz), writes
//! each configured sentence at its rate (heading up to 50 Hz) to UDP (unicast or
//! multicast, optionally with the IEC 61162-450 header and tag blocks) and/or a
//! serial port. Sentences due at the same sample go out in one datagram.
//!
//! ```toml
//! [output]
//! talker = "IN"                          # or "HE"
//! udp = "239.192.0.1:60001"              # destination (optional)
//! iec450_source = "IN0001"               # with it: UdPbC header + s:/n: tag blocks
//! serial = "/dev/ttyS1"                  # optional
//! baud = 38400
//! [output.rates_hz]                      # sentence = rate [Hz] (0 or absent: off)
//! HDT = 50.0
//! THS = 10.0
//! ROT = 10.0
//! PASHR = 10.0
//! ```
//!
//! `utc = "host_clock"` (default) or `"none"`: the time field of PASHR and GGA
//! (utc.rs: the host clock's UTC of the solution, null while the kernel reports
//! the clock unsynchronised).

pub mod compose;
pub mod utc;

use std::collections::BTreeMap;
use std::io::Write;
use std::net::{SocketAddr, UdpSocket};

use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use nmea0183::iec450::DatagramWriter;
use nmea0183::{Decimals, Talker};
use runtime::{CommonArgs, Cx, Exit, Flow, Inputs, ItemSubscriber, Subscriber, Totals};
use serde::Deserialize;
use shared_types::messages::{Header, NavState, NavStateBatch};

use crate::config;
use crate::daemon::{BadConfig, Daemon, launch};

use compose::{Kind, compose};
use utc::{HostUtc, UtcSource};

/// `[output]` of `sinsd-nmea-out`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Talker of the standard sentences (`IN`, `HE`).
    #[serde(default = "default_talker")]
    pub talker: String,
    /// Sentence name → rate [Hz].
    #[serde(default)]
    pub rates_hz: BTreeMap<String, f64>,
    /// UDP destination.
    #[serde(default)]
    pub udp: Option<String>,
    /// IEC 61162-450 source id (`IN0001`); without it plain NMEA datagrams.
    #[serde(default)]
    pub iec450_source: Option<String>,
    /// Serial device.
    #[serde(default)]
    pub serial: Option<String>,
    /// Serial baud rate (default 38 400, IEC 61162-2).
    #[serde(default)]
    pub baud: Option<u32>,
    /// Source of the UTC time fields (PASHR, GGA).
    #[serde(default)]
    pub utc: UtcSource,
}

fn default_talker() -> String {
    "IN".into()
}

/// The checked configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Talker.
    pub talker: Talker,
    /// Sentences and their intervals [ns].
    pub schedule: Vec<(Kind, i64)>,
}

impl OutputConfig {
    /// The serial baud rate.
    #[must_use]
    pub fn baud(&self) -> u32 {
        self.baud.unwrap_or(38_400)
    }

    /// Keys that only apply with another one: without it they would be ignored.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if self.baud.is_some() && self.serial.is_none() {
            return Err((
                "output.baud",
                "applies to the serial output: set output.serial or remove it".into(),
            ));
        }
        if self.iec450_source.is_some() && self.udp.is_none() {
            return Err((
                "output.iec450_source",
                "applies to the UDP output: set output.udp or remove it".into(),
            ));
        }
        Ok(())
    }

    /// Check names and rates; the error names the key.
    pub fn plan(&self) -> anyhow::Result<Plan> {
        let talker = Talker::new(&self.talker).with_context(|| {
            format!("output.talker {:?} is not two upper-case letters/digits", self.talker)
        })?;
        let mut schedule = Vec::new();
        for (name, &hz) in &self.rates_hz {
            let kind = Kind::from_name(name).with_context(|| {
                format!("output.rates_hz.{name}: not one of HDT THS ROT PASHR PRDID VTG GGA")
            })?;
            anyhow::ensure!(
                hz.is_finite() && (0.0..=100.0).contains(&hz),
                "output.rates_hz.{name} = {hz}: not in [0, 100] Hz"
            );
            if hz > 0.0 {
                schedule.push((kind, (1e9 / hz).round() as i64));
            }
        }
        anyhow::ensure!(!schedule.is_empty(), "output.rates_hz: no sentence enabled");
        anyhow::ensure!(
            self.udp.is_some() || self.serial.is_some(),
            "output: neither `udp` nor `serial` is set"
        );
        if let Some(u) = &self.udp {
            u.parse::<SocketAddr>()
                .with_context(|| format!("output.udp {u:?} is not an IP address and port"))?;
        }
        Ok(Plan { talker, schedule })
    }
}

/// Where the sentences go.
pub struct Sinks {
    udp: Option<(UdpSocket, SocketAddr, Option<DatagramWriter>)>,
    serial: Option<Box<dyn serialport::SerialPort>>,
    /// Sentences written.
    pub sent: u64,
}

impl std::fmt::Debug for Sinks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sinks")
            .field("udp", &self.udp.as_ref().map(|u| u.1))
            .field("sent", &self.sent)
            .finish()
    }
}

impl Sinks {
    /// Open the configured outputs.
    pub fn open(c: &OutputConfig) -> anyhow::Result<Self> {
        let udp = match &c.udp {
            Some(u) => {
                let to: SocketAddr = u.parse().with_context(|| format!("output.udp {u:?}"))?;
                let bind: SocketAddr = if to.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" }.parse()?;
                let s = UdpSocket::bind(bind).context("UDP socket")?;
                Some((s, to, c.iec450_source.as_deref().map(DatagramWriter::new)))
            }
            None => None,
        };
        let serial = match &c.serial {
            Some(dev) => Some(
                serialport::new(dev, c.baud())
                    .open()
                    .with_context(|| format!("cannot open serial port {dev} at {} Bd", c.baud()))?,
            ),
            None => None,
        };
        Ok(Self { udp, serial, sent: 0 })
    }

    /// Send sentences (each with its CR LF). A failed send is logged and counted
    /// by the caller, never fatal: consumers come and go.
    pub fn send(&mut self, sentences: &[String]) -> anyhow::Result<()> {
        if sentences.is_empty() {
            return Ok(());
        }
        if let Some((s, to, w)) = &mut self.udp {
            let refs: Vec<&str> = sentences.iter().map(String::as_str).collect();
            let d = match w {
                Some(w) => w.datagram(&refs, None)?,
                None => refs.concat().into_bytes(),
            };
            s.send_to(&d, *to).with_context(|| format!("UDP send to {to}"))?;
        }
        if let Some(p) = &mut self.serial {
            for s in sentences {
                p.write_all(s.as_bytes()).context("serial write")?;
            }
        }
        self.sent += sentences.len() as u64;
        Ok(())
    }
}

/// Which sentences are due at each solution (by its sensor time).
#[derive(Debug, Clone)]
pub struct Scheduler {
    plan: Plan,
    next_ns: Vec<Option<i64>>,
    decimals: Decimals,
}

impl Scheduler {
    /// For a plan.
    #[must_use]
    pub fn new(plan: Plan) -> Self {
        let n = plan.schedule.len();
        Self { plan, next_ns: vec![None; n], decimals: Decimals::default() }
    }

    /// The sentences due for `n` (UTC of the solution `utc`, when known), encoded.
    pub fn due(&mut self, n: &NavState, utc: Option<nmea0183::UtcTime>, out: &mut Vec<String>) {
        let t = n.header.sensor_time_ns;
        for (i, (kind, every)) in self.plan.schedule.iter().enumerate() {
            // A sentence is due at the first sample at or after its next slot; slots
            // stay on the grid k·every so rates do not drift with the IMU jitter.
            if self.next_ns[i].is_some_and(|next| t < next) {
                continue;
            }
            self.next_ns[i] = Some((t.div_euclid(*every) + 1) * every);
            let mut s = String::new();
            match compose(*kind, n, utc).encode(self.plan.talker, &self.decimals, &mut s) {
                Ok(()) => out.push(s),
                Err(e) => tracing::warn!(?kind, "sentence not written: {e}"),
            }
        }
    }
}

/// The daemon's entry point.
pub fn body(name: &'static str, args: &CommonArgs) -> ExitCode {
    launch(name, args, start)
}

/// Check the plan, open the outputs and serve.
fn start(d: &mut Daemon<config::NmeaOut>) -> anyhow::Result<()> {
    let plan = d.cfg.output.plan().map_err(|e| BadConfig(e.context(d.file.display().to_string())))?;
    let sinks = Sinks::open(&d.cfg.output).map_err(BadConfig)?;
    // Lockstep: the integrator's `NavStateBatch`es (issue 19).
    let input = if d.lockstep() {
        ItemSubscriber::<NavStateBatch>::batched(d.node(), &d.ports())?
    } else {
        ItemSubscriber::Each(Subscriber::<NavState>::create(d.node(), &d.ports())?)
    };
    let mut out = NmeaOut {
        input: &input,
        sched: Scheduler::new(plan),
        sinks,
        utc: HostUtc::new(d.cfg.output.utc),
        batch: Vec::new(),
        received: 0,
        failures: 0,
        last_warning: None,
    };
    d.serve(&mut out)?;
    Ok(())
}

/// The node: each navigation sample's due sentences to the sinks.
struct NmeaOut<'p> {
    input: &'p ItemSubscriber<NavStateBatch>,
    sched: Scheduler,
    sinks: Sinks,
    utc: HostUtc,
    batch: Vec<String>,
    received: u64,
    failures: u64,
    last_warning: Option<Instant>,
}

impl<'p> runtime::Node<'p> for NmeaOut<'p> {
    type Error = anyhow::Error;

    fn inputs(&self) -> Inputs<'p> {
        Inputs::Ports(vec![self.input])
    }

    fn status(&self) -> String {
        "writing NMEA".to_string()
    }

    fn on_input(&mut self, _input: usize, _cx: &mut Cx<'_>) -> anyhow::Result<Flow> {
        let n = self.input.drain(|nav| {
            if nav.header.has(Header::END_OF_STREAM) {
                return;
            }
            self.batch.clear();
            let utc = self.utc.of(nav.header.publish_time_ns);
            self.sched.due(&nav, utc, &mut self.batch);
            if let Err(e) = self.sinks.send(&self.batch) {
                // A failed send is counted, and logged once per 10 s: consumers
                // come and go.
                self.failures += 1;
                if self.last_warning.is_none_or(|w| w.elapsed() > Duration::from_secs(10)) {
                    self.last_warning = Some(Instant::now());
                    tracing::warn!(failures = self.failures, "{e:#}");
                }
            }
        });
        // A receive error is not fatal to an output-only daemon: logged, and the
        // next wake-up reads again.
        match n {
            Ok(n) => self.received += n as u64,
            Err(e) => tracing::warn!("{e}"),
        }
        Ok(Flow::Continue)
    }

    fn totals(&self) -> Totals {
        Totals {
            inputs: self.received,
            outputs: self.sinks.sent,
            drops: self.input.drops() + self.failures,
            gate_rejections: 0,
        }
    }

    fn finish(&mut self, _exit: Exit, _cx: &mut Cx<'_>) -> anyhow::Result<()> {
        tracing::info!(sentences = self.sinks.sent, send_failures = self.failures, "sinsd-nmea-out done");
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared_types::messages::{AidingMode, NavMode};

    #[test]
    fn fifty_hz_heading_from_a_100_hz_stream_over_udp() -> anyhow::Result<()> {
        let rx = UdpSocket::bind("127.0.0.1:0")?;
        rx.set_read_timeout(Some(std::time::Duration::from_secs(2)))?;
        let cfg = OutputConfig {
            talker: "HE".into(),
            rates_hz: [("HDT".to_string(), 50.0), ("PASHR".to_string(), 1.0), ("VTG".to_string(), 0.0)]
                .into(),
            udp: Some(rx.local_addr()?.to_string()),
            iec450_source: Some("HE0001".into()),
            serial: None,
            baud: None,
            utc: UtcSource::None,
        };
        let mut sched = Scheduler::new(cfg.plan()?);
        let mut sinks = Sinks::open(&cfg)?;
        let mut nav = NavState { heading: 123.456_f64.to_radians(), ..NavState::default() };
        nav.mode = NavMode::Navigating.as_raw();
        nav.aiding = AidingMode::Observation.as_raw();
        nav.header.flags = NavState::HEADING_VALID | NavState::ATTITUDE_VALID;
        let mut batch = Vec::new();
        let mut hdt = 0;
        // One second of 100 Hz samples.
        for k in 0..100 {
            nav.header.sensor_time_ns = k * 10_000_000;
            batch.clear();
            sched.due(&nav, None, &mut batch);
            hdt += batch.iter().filter(|s| s.starts_with("$HEHDT")).count();
            sinks.send(&batch)?;
        }
        assert_eq!(hdt, 50, "50 Hz of 100 Hz samples");
        // The first datagram: 61162-450 header, HDT and PASHR, decoded by our codec.
        let mut buf = [0_u8; 2048];
        let n = rx.recv(&mut buf)?;
        let mut dec = nmea0183::Decoder::new();
        let mut got = Vec::new();
        dec.datagram(&buf[..n], |r| got.push(r));
        assert!(buf.starts_with(b"UdPbC\0"));
        let ok: Vec<_> = got.into_iter().map(|r| r.expect("decodes")).collect();
        assert_eq!(ok.len(), 2);
        let nmea0183::Sentence::Hdt(h) = &ok[0].sentence else { panic!("{:?}", ok[0]) };
        assert!((h.heading_deg.expect("heading") - 123.46).abs() < 1e-9, "2 decimals");
        assert!(matches!(ok[1].sentence, nmea0183::Sentence::Pashr(_)));
        assert_eq!(ok[0].tags.as_ref().and_then(|t| t.source.clone()).as_deref(), Some("HE0001"));
        Ok(())
    }

    #[test]
    fn the_shipped_example_config_is_valid() -> anyhow::Result<()> {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../deploy/config/nmea-out.toml");
        let c: config::NmeaOut = config::load("sinsd-nmea-out", &p)?;
        let plan = c.output.plan()?;
        assert_eq!(plan.talker.as_str(), "IN");
        // HDT at 50 Hz = every 20 ms; PRDID at 0 Hz is off.
        assert!(plan.schedule.contains(&(Kind::Hdt, 20_000_000)));
        assert!(!plan.schedule.iter().any(|(k, _)| *k == Kind::Prdid));
        Ok(())
    }

    #[test]
    fn bad_configs_name_the_key() {
        let base = OutputConfig {
            talker: "IN".into(),
            rates_hz: [("HDT".to_string(), 10.0)].into(),
            udp: Some("127.0.0.1:1".into()),
            iec450_source: None,
            serial: None,
            baud: None,
            utc: UtcSource::None,
        };
        assert!(base.plan().is_ok() && base.check().is_ok());
        let serial_baud = OutputConfig { baud: Some(4800), ..base.clone() };
        assert_eq!(
            serial_baud.check().map_err(|e| e.0),
            Err("output.baud"),
            "a baud rate without a serial line"
        );
        for (c, key) in [
            (OutputConfig { talker: "in".into(), ..base.clone() }, "output.talker"),
            (
                OutputConfig { rates_hz: [("XYZ".to_string(), 1.0)].into(), ..base.clone() },
                "output.rates_hz.XYZ",
            ),
            (
                OutputConfig { rates_hz: [("HDT".to_string(), 500.0)].into(), ..base.clone() },
                "output.rates_hz.HDT",
            ),
            (OutputConfig { udp: None, ..base.clone() }, "neither"),
            (OutputConfig { udp: Some("host".into()), ..base.clone() }, "output.udp"),
        ] {
            let e = c.plan().expect_err(key);
            assert!(format!("{e:#}").contains(key), "{key}: {e:#}");
        }
    }
}
