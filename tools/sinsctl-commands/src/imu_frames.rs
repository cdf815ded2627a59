//! `sinsctl imu-frames`: recorded IMU data as binary IMU frames (docs/imu-frame.md)
//! and back, and the replay of a frame file at its recorded timing to a serial port
//! or UDP, so that an installation's IMU input (`sinsd-imu` with
//! `[source] kind = "imu-frame"`) can be tested with recorded data.
//!
//! * [`encode_recording`]: a recording's IMU stream (`imu.csv` or `.sinsrec`) →
//!   a file of concatenated 76-byte frames, one per row, sequence 0, 1, …, sensor
//!   time `t_s + origin` in integer ns (the frame's clock is unsigned);
//! * [`decode_frames`]: such a file (or a capture of a real IMU's line) → `imu.csv`,
//!   through the same splitter and sequence tracker as `sinsd-imu`, every error
//!   counted;
//! * [`replay_frames`]: a frame file sent frame by frame at its sensor-time
//!   intervals (× 1/speed) to a serial device or a UDP address.
//!
//! Times survive the round trip exactly: a CSV time with at most 9 decimals is an
//! integer number of ns (`shared_types::units::seconds_to_ns`, as the ingest path
//! converts it), the frame holds that integer, and `ns / 1e9` is the double nearest
//! the decimal again (pipeline/src/convert.rs). The increments are f64 in the frame,
//! so they are bit-identical.

use std::io::{BufWriter, Read, Write};
use std::net::{SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Context;
use imu_frame::{Frame, SeqEvent, SequenceCounters, SequenceTracker, Splitter, Status, TEMPERATURE_ABSENT};
use recording::ImuRow;
use shared_types::units::{ns_to_seconds, seconds_to_ns};

/// How rows become frames.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EncodeOptions {
    /// Added to every row time to make the frame's sensor time [s] (frames carry
    /// unsigned ns: a recording with negative times needs a positive origin).
    pub origin_s: f64,
    /// Status bits of every frame (e.g. `Status::SIMULATED`).
    pub status: u32,
}

/// What [`encode_recording`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EncodeSummary {
    /// Frames written.
    pub frames: u64,
    /// Sensor time of the first and the last frame [ns, frame clock].
    pub span_ns: Option<(u64, u64)>,
}

/// The frame file of the IMU stream of recording `dir` (CSV or binary).
///
/// # Errors
/// The recording cannot be read (the error names its file and line), a row's time
/// plus the origin is negative or beyond the frame's clock, `out` exists or cannot
/// be written.
pub fn encode_recording(dir: &Path, out: &Path, opts: &EncodeOptions) -> anyhow::Result<EncodeSummary> {
    anyhow::ensure!(opts.origin_s.is_finite(), "--origin-s {} is not a number of seconds", opts.origin_s);
    anyhow::ensure!(
        Status(opts.status).unknown() == 0,
        "status {:#x} has bits that frame version 1 does not define",
        opts.status
    );
    let streams = recording::binary::open_sensor_streams(dir, None)
        .with_context(|| format!("recording {}", dir.display()))?;
    let file = create_new(out)?;
    let mut w = BufWriter::new(file);
    let origin_ns = seconds_to_ns(opts.origin_s);
    let mut summary = EncodeSummary { frames: 0, span_ns: None };
    for (k, row) in streams.imu.enumerate() {
        let row = row.with_context(|| format!("IMU stream of {}", dir.display()))?;
        let t = seconds_to_ns(row.t_s)
            .checked_add(origin_ns)
            .and_then(|t| u64::try_from(t).ok())
            .with_context(|| {
                format!(
                    "IMU row {} (t = {} s): t + origin {} s is before the frame clock's zero \
                     (frames carry unsigned ns); give a larger --origin-s",
                    k + 1,
                    row.t_s,
                    opts.origin_s
                )
            })?;
        let f = Frame {
            // The counter wraps at 2^32 by definition (docs/imu-frame.md): truncation.
            sequence: k as u32,
            sensor_time_ns: t,
            status: Status(opts.status),
            temperature_cdeg: TEMPERATURE_ABSENT,
            delta_angle: row.dtheta_rad,
            delta_velocity: row.dv_mps,
        };
        w.write_all(&imu_frame::encode(&f)).with_context(|| format!("writing {}", out.display()))?;
        summary.frames += 1;
        summary.span_ns = Some((summary.span_ns.map_or(t, |s| s.0), t));
    }
    w.flush().with_context(|| format!("writing {}", out.display()))?;
    Ok(summary)
}

/// What [`decode_frames`] found and wrote.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DecodeSummary {
    /// The splitter's counters (frames, bytes, errors per kind).
    pub counters: imu_frame::Counters,
    /// Lost, repeated frames and counter restarts.
    pub sequence: SequenceCounters,
    /// Rows written to `imu.csv`.
    pub rows: u64,
    /// Frames with the gyro or accelerometer fault bit: not written (the CSV has no
    /// flags, and `sinsctl run` would integrate the unusable increment); the
    /// integrator bridges the missing sample as a lost frame.
    pub faulted: u64,
    /// Frames with other status bits set (saturation, temperature, unknown), written.
    pub flagged: u64,
    /// Repeated frames (same counter as the previous one): not written.
    pub repeated: u64,
    /// Frames whose time is not after the previous row's (not written: `imu.csv`
    /// times increase), or before the origin by more than i64 ns.
    pub time_rejected: u64,
}

/// `DIR/imu.csv` of the frames in `file` (bytes that are not frames are skipped and
/// counted); the row time is the frame's sensor time minus `origin_s`.
///
/// # Errors
/// `file` cannot be read, `DIR/imu.csv` exists or cannot be written, or the file
/// holds no frame.
pub fn decode_frames(file: &Path, out_dir: &Path, origin_s: f64) -> anyhow::Result<DecodeSummary> {
    anyhow::ensure!(origin_s.is_finite(), "--origin-s {origin_s} is not a number of seconds");
    let mut input = std::fs::File::open(file).with_context(|| format!("cannot open {}", file.display()))?;
    std::fs::create_dir_all(out_dir).with_context(|| format!("cannot create {}", out_dir.display()))?;
    let csv = out_dir.join("imu.csv");
    let mut w = recording::ImuWriter::from_writer(&csv, BufWriter::new(create_new(&csv)?), &[] as &[&str])?;
    let origin_ns = i128::from(seconds_to_ns(origin_s));
    let mut s = DecodeSummary::default();
    let mut seq = SequenceTracker::new();
    let mut last_ns: Option<i128> = None;
    let mut splitter = Splitter::new();
    let mut frames = Vec::new();
    let mut buf = vec![0_u8; 1 << 16];
    let mut write_err: Option<anyhow::Error> = None;
    let mut take = |frames: &mut Vec<Frame>, s: &mut DecodeSummary| {
        for f in frames.drain(..) {
            if write_err.is_some() {
                return;
            }
            if seq.push(f.sequence) == SeqEvent::Repeat {
                s.repeated += 1;
                continue;
            }
            if f.status.has(Status::GYRO_FAULT) || f.status.has(Status::ACCEL_FAULT) {
                s.faulted += 1;
                continue;
            }
            s.flagged += u64::from(f.status.0 & !Status::SIMULATED != 0);
            let t = i128::from(f.sensor_time_ns) - origin_ns;
            let Ok(t_ns) = i64::try_from(t) else {
                s.time_rejected += 1;
                continue;
            };
            if last_ns.is_some_and(|l| t <= l) {
                s.time_rejected += 1;
                continue;
            }
            last_ns = Some(t);
            let row =
                ImuRow { t_s: ns_to_seconds(t_ns), dtheta_rad: f.delta_angle, dv_mps: f.delta_velocity };
            match w.write(&row) {
                Ok(()) => s.rows += 1,
                Err(e) => write_err = Some(e.into()),
            }
        }
    };
    loop {
        let n = match input.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e).with_context(|| format!("reading {}", file.display())),
        };
        splitter.feed(&buf[..n], |r| {
            if let Ok(f) = r {
                frames.push(f);
            }
        });
        take(&mut frames, &mut s);
    }
    splitter.finish(|r| {
        if let Ok(f) = r {
            frames.push(f);
        }
    });
    take(&mut frames, &mut s);
    if let Some(e) = write_err {
        return Err(e);
    }
    w.flush()?;
    s.counters = *splitter.counters();
    s.sequence = seq.counters;
    anyhow::ensure!(s.counters.frames > 0, "{}: no IMU frame in {} bytes", file.display(), s.counters.bytes);
    Ok(s)
}

/// Where [`replay_frames`] sends the frames.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Destination {
    /// A serial device (8N1) at a baud rate.
    Serial {
        /// Device path.
        device: String,
        /// Baud rate.
        baud: u32,
    },
    /// One datagram per frame to this address.
    Udp(SocketAddr),
}

/// What [`replay_frames`] sent.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ReplaySummary {
    /// Frames sent.
    pub frames: u64,
    /// Bytes of the file that were not frames (skipped).
    pub skipped_bytes: u64,
    /// Largest lateness of a frame behind its schedule [s].
    pub max_late_s: f64,
    /// Wall time of the replay [s].
    pub wall_s: f64,
}

/// Send the frames of `file` to `dest`, frame k at `start + (t_k − t_0) / speed`
/// (`speed` 0: as fast as the destination takes them). A frame whose time goes
/// back is sent at once (the receiver reports the step). Frames are re-encoded
/// from their decoded fields, which gives their bytes back (the CRC checked them).
///
/// # Errors
/// The file cannot be read or holds no frame; the destination cannot be opened; a
/// write or send fails.
pub fn replay_frames(file: &Path, dest: &Destination, speed: f64) -> anyhow::Result<ReplaySummary> {
    anyhow::ensure!(speed.is_finite() && speed >= 0.0, "--speed {speed} is not ≥ 0");
    let bytes = std::fs::read(file).with_context(|| format!("cannot read {}", file.display()))?;
    let mut splitter = Splitter::new();
    let mut frames = Vec::new();
    splitter.datagram(&bytes, |r| {
        if let Ok(f) = r {
            frames.push(f);
        }
    });
    anyhow::ensure!(!frames.is_empty(), "{}: no IMU frame in {} bytes", file.display(), bytes.len());
    enum Out {
        Serial(Box<dyn serialport::SerialPort>),
        Udp(UdpSocket, SocketAddr),
    }
    let mut out = match dest {
        Destination::Serial { device, baud } => Out::Serial(
            serialport::new(device, *baud)
                .timeout(Duration::from_secs(1))
                .open()
                .with_context(|| format!("cannot open serial port {device} at {baud} Bd"))?,
        ),
        Destination::Udp(to) => {
            let bind: SocketAddr = if to.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" }.parse()?;
            Out::Udp(UdpSocket::bind(bind).context("UDP socket")?, *to)
        }
    };
    let t0 = frames[0].sensor_time_ns;
    let start = Instant::now();
    let mut s =
        ReplaySummary { skipped_bytes: splitter.counters().skipped_bytes, ..ReplaySummary::default() };
    for f in &frames {
        if speed > 0.0 {
            let due =
                start + Duration::from_secs_f64(f.sensor_time_ns.saturating_sub(t0) as f64 * 1e-9 / speed);
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            } else {
                s.max_late_s = s.max_late_s.max((now - due).as_secs_f64());
            }
        }
        let b = imu_frame::encode(f);
        match &mut out {
            Out::Serial(p) => p.write_all(&b).context("serial write")?,
            Out::Udp(sock, to) => {
                sock.send_to(&b, *to).with_context(|| format!("UDP send to {to}"))?;
            }
        }
        s.frames += 1;
    }
    if let Out::Serial(p) = &mut out {
        p.flush().context("serial flush")?;
    }
    s.wall_s = start.elapsed().as_secs_f64();
    Ok(s)
}

/// Create `path`, refusing to overwrite (as `import-nmea` does).
fn create_new(path: &Path) -> anyhow::Result<std::fs::File> {
    std::fs::OpenOptions::new().write(true).create_new(true).open(path).with_context(|| {
        if path.exists() {
            format!("{} exists (not overwritten)", path.display())
        } else {
            format!("cannot create {}", path.display())
        }
    })
}

/// `sinsctl imu-frames` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// A recording's IMU stream (imu.csv or .sinsrec) → a file of frames.
    Encode {
        /// Recording directory.
        dir: PathBuf,
        /// The frame file to write (not overwritten).
        #[arg(long)]
        out: PathBuf,
        /// Added to the row times to make the frames' sensor time [s] (must make
        /// every time ≥ 0).
        #[arg(long, default_value_t = 0.0)]
        origin_s: f64,
        /// Set the SIMULATED status bit in every frame.
        #[arg(long)]
        simulated: bool,
    },
    /// A file of frames (or a capture of an IMU line) → DIR/imu.csv.
    Decode {
        /// The frame file.
        file: PathBuf,
        /// Output directory (its imu.csv is not overwritten).
        #[arg(long)]
        out: PathBuf,
        /// Subtracted from the frames' sensor time to make the row times [s].
        #[arg(long, default_value_t = 0.0)]
        origin_s: f64,
    },
    /// Send a frame file at its recorded timing to a serial port or a UDP address.
    Replay {
        /// The frame file.
        file: PathBuf,
        /// Serial device (8N1).
        #[arg(long, conflicts_with = "udp", required_unless_present = "udp")]
        serial: Option<String>,
        /// Serial baud rate (sinsd-imu's default).
        #[arg(long, default_value_t = 460_800)]
        baud: u32,
        /// UDP destination HOST:PORT (one datagram per frame).
        #[arg(long)]
        udp: Option<SocketAddr>,
        /// 1 = recorded timing, N = N× faster, 0 = as fast as possible.
        #[arg(long, default_value_t = 1.0)]
        speed: f64,
    },
}

/// Run a subcommand and print what it did.
///
/// # Errors
/// As the functions above.
pub fn main(action: Action) -> anyhow::Result<()> {
    match action {
        Action::Encode { dir, out, origin_s, simulated } => {
            let status = if simulated { Status::SIMULATED } else { 0 };
            let s = encode_recording(&dir, &out, &EncodeOptions { origin_s, status })?;
            let span = s.span_ns.map_or(0.0, |(a, b)| (b - a) as f64 * 1e-9);
            println!(
                "{} frames ({} bytes, {span:.3} s of sensor time) into {}",
                s.frames,
                s.frames * imu_frame::FRAME_LEN as u64,
                out.display()
            );
        }
        Action::Decode { file, out, origin_s } => {
            let s = decode_frames(&file, &out, origin_s)?;
            let c = &s.counters;
            println!(
                "{}: {} bytes, {} frames -> {} rows in {}",
                file.display(),
                c.bytes,
                c.frames,
                s.rows,
                out.join("imu.csv").display()
            );
            for (k, v) in [
                ("skipped_bytes", c.skipped_bytes),
                ("truncated_bytes", c.truncated_bytes),
                ("lost_frames", s.sequence.lost),
                ("counter_restarts", s.sequence.restarts),
                ("repeated_frames_dropped", s.repeated),
                ("faulted_frames_dropped", s.faulted),
                ("flagged_frames_kept", s.flagged),
                ("time_not_increasing_dropped", s.time_rejected),
            ]
            .into_iter()
            .chain(imu_frame::ErrorKind::ALL.iter().map(|k| (k.name(), c.of(*k))))
            {
                if v > 0 {
                    println!("  {k} = {v}");
                }
            }
        }
        Action::Replay { file, serial, baud, udp, speed } => {
            let dest = match (serial, udp) {
                (Some(device), None) => Destination::Serial { device, baud },
                (None, Some(a)) => Destination::Udp(a),
                _ => anyhow::bail!("give one of --serial DEVICE or --udp HOST:PORT"),
            };
            let s = replay_frames(&file, &dest, speed)?;
            println!(
                "{} frames sent in {:.3} s (latest {:.1} ms behind schedule; {} bytes skipped)",
                s.frames,
                s.wall_s,
                s.max_late_s * 1e3,
                s.skipped_bytes
            );
        }
    }
    Ok(())
}
