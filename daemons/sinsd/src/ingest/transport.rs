//! Byte transports of the NMEA sources: UDP (unicast or multicast), TCP client
//! (reconnecting), serial (`serialport`, built without libudev) and file replay at
//! the recorded timing. Each read waits at most [`READ_TIMEOUT`] so the daemon's
//! loop keeps ticking (watchdog, health, signals).

use std::io::{BufRead, BufReader, Read};
use std::net::{Ipv4Addr, SocketAddr, TcpStream, UdpSocket};
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Context;

/// The longest a read blocks.
pub const READ_TIMEOUT: Duration = Duration::from_millis(20);

/// What one read gave.
#[derive(Debug, PartialEq, Eq)]
pub enum Chunk {
    /// Stream bytes (TCP, serial): lines may continue in the next chunk.
    Bytes(usize),
    /// One UDP datagram (may carry the IEC 61162-450 header).
    Datagram(usize),
    /// One line of a replayed file, with its receipt time from the prefix [s].
    Line(usize),
    /// Nothing within the timeout.
    Nothing,
    /// The stream ended (end of the replayed file).
    End,
}

/// A transport.
pub enum Transport {
    /// UDP socket.
    Udp(UdpSocket),
    /// TCP client: reconnects after a drop, every `retry`.
    Tcp {
        /// Server.
        addr: SocketAddr,
        /// The connection, if up.
        stream: Option<TcpStream>,
        /// Next connection attempt.
        next_try: Instant,
    },
    /// Serial port.
    Serial(Box<dyn serialport::SerialPort>),
    /// File replay: lines, paced by their prefix times at `speed` (0 = as fast as possible).
    File {
        /// The file.
        reader: BufReader<std::fs::File>,
        /// Replay speed.
        speed: f64,
        /// (wall start, first prefix time).
        clock: Option<(Instant, f64)>,
        /// A line read but not yet due.
        pending: Option<Vec<u8>>,
    },
}

impl std::fmt::Debug for Transport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Transport::Udp(_) => "Transport::Udp",
            Transport::Tcp { .. } => "Transport::Tcp",
            Transport::Serial(_) => "Transport::Serial",
            Transport::File { .. } => "Transport::File",
        })
    }
}

/// How long a TCP client waits between connection attempts.
const TCP_RETRY: Duration = Duration::from_secs(2);

impl Transport {
    /// UDP bound to `bind`; with `multicast`, the group joined on `interface`
    /// (IEC 61162-450 multicast groups are 239.192.0.1–64).
    pub fn udp(
        bind: SocketAddr,
        multicast: Option<Ipv4Addr>,
        interface: Option<Ipv4Addr>,
    ) -> anyhow::Result<Self> {
        let s = UdpSocket::bind(bind).with_context(|| format!("cannot bind UDP {bind}"))?;
        if let Some(group) = multicast {
            s.join_multicast_v4(&group, &interface.unwrap_or(Ipv4Addr::UNSPECIFIED))
                .with_context(|| format!("cannot join multicast group {group}"))?;
        }
        s.set_read_timeout(Some(READ_TIMEOUT))?;
        Ok(Transport::Udp(s))
    }

    /// TCP client of `addr` (connects on first read, reconnects after a drop).
    #[must_use]
    pub fn tcp(addr: SocketAddr) -> Self {
        Transport::Tcp { addr, stream: None, next_try: Instant::now() }
    }

    /// Serial port `device` at `baud`, 8N1.
    pub fn serial(device: &str, baud: u32) -> anyhow::Result<Self> {
        let p = serialport::new(device, baud)
            .timeout(READ_TIMEOUT)
            .open()
            .with_context(|| format!("cannot open serial port {device} at {baud} Bd"))?;
        Ok(Transport::Serial(p))
    }

    /// Replay of `path` at `speed`.
    pub fn file(path: &Path, speed: f64) -> anyhow::Result<Self> {
        let f = std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
        Ok(Transport::File { reader: BufReader::new(f), speed, clock: None, pending: None })
    }

    /// Read into `buf` (cleared first).
    pub fn read(&mut self, buf: &mut Vec<u8>) -> anyhow::Result<Chunk> {
        buf.clear();
        match self {
            Transport::Udp(s) => {
                buf.resize(65_536, 0);
                match s.recv(buf) {
                    Ok(n) => {
                        buf.truncate(n);
                        Ok(Chunk::Datagram(n))
                    }
                    Err(e) if would_block(&e) => Ok(Chunk::Nothing),
                    Err(e) => Err(e.into()),
                }
            }
            Transport::Tcp { addr, stream, next_try } => {
                if stream.is_none() {
                    if Instant::now() < *next_try {
                        std::thread::sleep(READ_TIMEOUT);
                        return Ok(Chunk::Nothing);
                    }
                    *next_try = Instant::now() + TCP_RETRY;
                    match TcpStream::connect_timeout(addr, Duration::from_millis(500)) {
                        Ok(s) => {
                            s.set_read_timeout(Some(READ_TIMEOUT))?;
                            tracing::info!(%addr, "NMEA TCP connected");
                            *stream = Some(s);
                        }
                        Err(e) => {
                            tracing::warn!(%addr, "NMEA TCP connect failed: {e}");
                            return Ok(Chunk::Nothing);
                        }
                    }
                }
                let Some(s) = stream.as_mut() else { return Ok(Chunk::Nothing) };
                buf.resize(4096, 0);
                match s.read(buf) {
                    Ok(0) => {
                        tracing::warn!(%addr, "NMEA TCP server closed the connection");
                        *stream = None;
                        Ok(Chunk::Nothing)
                    }
                    Ok(n) => {
                        buf.truncate(n);
                        Ok(Chunk::Bytes(n))
                    }
                    Err(e) if would_block(&e) => Ok(Chunk::Nothing),
                    Err(e) => {
                        tracing::warn!(%addr, "NMEA TCP read failed: {e}");
                        *stream = None;
                        Ok(Chunk::Nothing)
                    }
                }
            }
            Transport::Serial(p) => {
                buf.resize(4096, 0);
                match p.read(buf) {
                    Ok(n) => {
                        buf.truncate(n);
                        Ok(if n == 0 { Chunk::Nothing } else { Chunk::Bytes(n) })
                    }
                    Err(e) if would_block(&e) => Ok(Chunk::Nothing),
                    Err(e) => Err(e.into()),
                }
            }
            Transport::File { reader, speed, clock, pending } => {
                let line = match pending.take() {
                    Some(l) => l,
                    None => {
                        let mut l = Vec::new();
                        if reader.read_until(b'\n', &mut l)? == 0 {
                            return Ok(Chunk::End);
                        }
                        while matches!(l.last(), Some(b'\n' | b'\r')) {
                            l.pop();
                        }
                        l
                    }
                };
                if *speed > 0.0
                    && let (Some(Ok(t)), _) = nmea0183::import::split_prefix(&line)
                {
                    let (start, t0) = *clock.get_or_insert((Instant::now(), t));
                    let due = start + Duration::from_secs_f64(((t - t0) / *speed).max(0.0));
                    let now = Instant::now();
                    if now < due {
                        std::thread::sleep((due - now).min(READ_TIMEOUT));
                        if Instant::now() < due {
                            *pending = Some(line);
                            return Ok(Chunk::Nothing);
                        }
                    }
                }
                let n = line.len();
                *buf = line;
                Ok(Chunk::Line(n))
            }
        }
    }
}

fn would_block(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut | std::io::ErrorKind::Interrupted
    )
}
