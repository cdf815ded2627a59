//! The binary IMU frame source of `sinsd-imu` (docs/imu-frame.md): bytes from a
//! [`Transport`] (serial, UDP, TCP), split into frames by `imu_frame::Splitter`,
//! mapped to `ImuSample`s.
//!
//! Time. Every chunk is stamped on receipt with CLOCK_MONOTONIC, the clock the NMEA
//! sources stamp GNSS and log with. The sample's time is the IMU's own sensor time
//! mapped onto that clock, `t = t_imu + offset`, not the receipt time: reads batch
//! frames (a serial driver hands over several at once), and stamping them on
//! receipt would put several samples at one instant. The offset is the smallest
//! `receipt − latency − t_imu` seen (the frame that waited least in buffers is the
//! best estimate of the transport delay; the classic one-way minimum-delay
//! estimator, e.g. Mills, "Computer Network Time Synchronization", ch. 3):
//! [`ClockMap`] starts from the first frame's delay and follows the minimum of each
//! window of `WINDOW_NS` at a bounded slew (`max_slew_ppm`), so that the intervals
//! between samples stay the IMU's to within that rate and a drifting IMU crystal is
//! still followed. Nothing is held back at the start: in real time the integrator
//! pairs GNSS and log measurements with the IMU sample of their arrival, and a
//! held-back second of samples would pair the first fixes wrongly, whereas the first
//! frame's excess delay (µs on a serial line, ms on a loaded network) shifts the
//! time base by that much only — 5 mm at 5 m/s per ms — and decays at the slew rate.
//! A jump larger than `RESEAT_NS` (an IMU restart, a clock step) re-seats the offset
//! and is reported.
//!
//! Deadband. The minimum delay of a window is itself noisy: over a pty on the
//! loaded test machine it moved between 57 and 121 µs from one 1 s window to the
//! next (tests/tests/interfaces_serial_udp.rs, measured from the daemon's row
//! times). Chasing it moved every sample time by tens of µs back and forth, and
//! each time the mapped times fell a few µs below the first sample's, the
//! decimated outputs (a row at the first sample at or after each slot of a grid
//! anchored at the first sample, `pipeline::OutputClock`, 0.5 µs tolerance) landed
//! one sample late. So the offset moves only while the window minimum is more than
//! [`DEADBAND_NS`] away, and then only to the edge of the band: a time-tag error of
//! at most 200 µs (1 mm at 5 m/s, nothing in attitude), in exchange for a time base
//! that stays put unless the clocks really drift apart (a 30 ppm crystal crosses
//! the band in 7 s and is then followed at the band's edge).
//!
//! Faults are never silent: status bits (gyro/accel fault and saturation,
//! temperature), unknown status bits, lost and repeated frames, counter restarts and
//! every splitter error are counted and logged at most once per kind per 10 s;
//! fault and saturation bits also travel in the sample's flags (the integrator
//! refuses a faulted sample, `ImuSample::is_usable`). Repeated frames are dropped.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use imu_frame::{ErrorKind, Frame, SeqEvent, SequenceTracker, Splitter, Status};
use shared_types::messages::{Header, ImuSample};

use super::transport::{Chunk, Transport};
use super::{Poll, Source};

/// Interval of the rate-limited warnings.
const LOG_INTERVAL: Duration = Duration::from_secs(10);
/// Window of each minimum-delay estimate (sensor time).
pub const WINDOW_NS: i64 = 1_000_000_000;
/// An offset change larger than this is a clock step, not drift: re-seat at once.
pub const RESEAT_NS: i64 = 100_000_000;
/// The offset does not follow a window minimum closer than this (its noise; see
/// the module documentation).
pub const DEADBAND_NS: i64 = 200_000;

/// Status bits copied into `ImuSample::header.flags` (same bit positions).
const FLAG_BITS: u32 = Status::GYRO_SATURATED
    | Status::ACCEL_SATURATED
    | Status::GYRO_FAULT
    | Status::ACCEL_FAULT
    | Status::SIMULATED;

/// Maps the IMU clock onto CLOCK_MONOTONIC (see the module documentation).
#[derive(Debug, Clone)]
pub struct ClockMap {
    max_slew: f64,
    offset: Option<i64>,
    /// Target of the slew: the last window's minimum delay.
    target: i64,
    window_start: Option<i64>,
    window_min: i64,
    /// Fractional nanoseconds of slew carried to the next sample.
    carry: f64,
    last_imu: Option<i64>,
    /// Times the offset was re-seated.
    pub reseats: u64,
}

impl ClockMap {
    /// A map that follows the minimum delay at most at `max_slew_ppm`.
    #[must_use]
    pub fn new(max_slew_ppm: f64) -> Self {
        Self {
            max_slew: max_slew_ppm * 1e-6,
            offset: None,
            target: 0,
            window_start: None,
            window_min: i64::MAX,
            carry: 0.0,
            last_imu: None,
            reseats: 0,
        }
    }

    /// The offset (`None` before the first frame).
    #[must_use]
    pub fn offset(&self) -> Option<i64> {
        self.offset
    }

    /// One frame: its IMU time and `receipt − latency` (both ns). Returns the new
    /// offset if it was set (first frame) or re-seated with this frame.
    pub fn observe(&mut self, imu_ns: i64, arrival_ns: i64) -> Option<i64> {
        let d = arrival_ns.saturating_sub(imu_ns);
        let start = *self.window_start.get_or_insert(imu_ns);
        self.window_min = self.window_min.min(d);
        let elapsed = imu_ns.saturating_sub(start);
        let interval = self.last_imu.map_or(0, |p| imu_ns.saturating_sub(p).max(0));
        self.last_imu = Some(imu_ns);
        let Some(offset) = self.offset else {
            self.offset = Some(d);
            self.target = d;
            return self.offset;
        };
        if !(0..WINDOW_NS).contains(&elapsed) {
            self.close_window(imu_ns);
        }
        // A frame earlier than the offset allows by more than the step limit, or a
        // window minimum far from it: a clock step.
        if (self.target - offset).abs() > RESEAT_NS || offset - d > RESEAT_NS {
            self.reseats += 1;
            self.target = d.min(self.target);
            self.offset = Some(d);
            self.window_start = Some(imu_ns);
            self.window_min = d;
            return self.offset;
        }
        let excess = (self.target - offset).abs() - DEADBAND_NS;
        if excess <= 0 {
            self.carry = 0.0;
            return None;
        }
        let step = (self.max_slew * interval as f64 + self.carry).min(excess as f64);
        let whole = step.floor();
        self.carry = step - whole;
        let whole = whole as i64;
        self.offset = Some(if self.target >= offset { offset + whole } else { offset - whole });
        None
    }

    fn close_window(&mut self, imu_ns: i64) {
        self.target = self.window_min;
        self.window_min = i64::MAX;
        self.window_start = Some(imu_ns);
    }
}

/// What the source counted besides the splitter and the sequence tracker.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StatusCounts {
    /// Frames with the gyro fault bit.
    pub gyro_fault: u64,
    /// Frames with the accelerometer fault bit.
    pub accel_fault: u64,
    /// Frames with a gyro saturation.
    pub gyro_saturated: u64,
    /// Frames with an accelerometer saturation.
    pub accel_saturated: u64,
    /// Frames with the temperature fault bit.
    pub temperature_fault: u64,
    /// Frames with status bits version 1 does not define.
    pub unknown_status: u64,
    /// Frames whose sensor time does not fit an i64 of nanoseconds (dropped).
    pub time_out_of_range: u64,
}

/// The kinds of warnings, one rate limit each.
#[derive(Debug, Clone, Copy)]
enum Warn {
    Frame(ErrorKind),
    Gap,
    Repeat,
    Restart,
    Reseat,
    Status,
}

impl Warn {
    const COUNT: usize = ErrorKind::COUNT + 5;
    fn index(self) -> usize {
        match self {
            Warn::Frame(k) => k.index(),
            Warn::Gap => ErrorKind::COUNT,
            Warn::Repeat => ErrorKind::COUNT + 1,
            Warn::Restart => ErrorKind::COUNT + 2,
            Warn::Reseat => ErrorKind::COUNT + 3,
            Warn::Status => ErrorKind::COUNT + 4,
        }
    }
}

#[derive(Debug)]
struct Limiter {
    last: [Option<Instant>; Warn::COUNT],
    suppressed: [u64; Warn::COUNT],
}

impl Limiter {
    fn admit(&mut self, w: Warn) -> Option<u64> {
        let i = w.index();
        match self.last[i] {
            Some(t) if t.elapsed() < LOG_INTERVAL => {
                self.suppressed[i] += 1;
                None
            }
            _ => {
                self.last[i] = Some(Instant::now());
                Some(std::mem::take(&mut self.suppressed[i]))
            }
        }
    }
}

/// The binary IMU frame source.
#[derive(Debug)]
pub struct FrameSource {
    transport: Transport,
    splitter: Splitter,
    /// The sequence counter's history (public for the report and the tests).
    pub sequence: SequenceTracker,
    /// The IMU-clock map.
    pub clock: ClockMap,
    /// Status counts.
    pub status: StatusCounts,
    latency_ns: i64,
    limiter: Limiter,
    buf: Vec<u8>,
    ready: VecDeque<ImuSample>,
}

impl FrameSource {
    /// A source on `transport`; `latency_s` is subtracted from the receipt time.
    #[must_use]
    pub fn new(transport: Transport, latency_s: f64, max_slew_ppm: f64) -> Self {
        Self {
            transport,
            splitter: Splitter::new(),
            sequence: SequenceTracker::new(),
            clock: ClockMap::new(max_slew_ppm),
            status: StatusCounts::default(),
            latency_ns: (latency_s * 1e9).round() as i64,
            limiter: Limiter { last: [None; Warn::COUNT], suppressed: [0; Warn::COUNT] },
            buf: Vec::new(),
            ready: VecDeque::new(),
        }
    }

    /// The splitter's counters.
    #[must_use]
    pub fn counters(&self) -> &imu_frame::Counters {
        self.splitter.counters()
    }

    fn warn(&mut self, w: Warn, what: std::fmt::Arguments<'_>) {
        if let Some(suppressed) = self.limiter.admit(w) {
            tracing::warn!(suppressed, "IMU frame input: {what}");
        }
    }

    fn handle(&mut self, chunk: &Chunk) {
        let arrival = runtime::clock::monotonic_ns().saturating_sub(self.latency_ns);
        let mut frames = Vec::new();
        let mut errors = Vec::new();
        let mut on = |r: Result<Frame, imu_frame::FrameError>| match r {
            Ok(f) => frames.push(f),
            Err(e) => errors.push(e),
        };
        let buf = std::mem::take(&mut self.buf);
        match chunk {
            Chunk::Datagram(_) => self.splitter.datagram(&buf, &mut on),
            Chunk::Bytes(_) | Chunk::Line(_) => self.splitter.feed(&buf, &mut on),
            Chunk::Nothing | Chunk::End => {}
        }
        self.buf = buf;
        for e in errors {
            self.warn(Warn::Frame(e.kind()), format_args!("{e}"));
        }
        for f in frames {
            self.frame(f, arrival);
        }
    }

    fn frame(&mut self, f: Frame, arrival: i64) {
        match self.sequence.push(f.sequence) {
            SeqEvent::First | SeqEvent::Next => {}
            SeqEvent::Repeat => {
                self.warn(Warn::Repeat, format_args!("frame {} repeated, dropped", f.sequence));
                return;
            }
            SeqEvent::Gap { lost } => self.warn(
                Warn::Gap,
                format_args!("{lost} frame(s) lost before frame {} (the increments are missing)", f.sequence),
            ),
            SeqEvent::Restart { from, to } => {
                self.warn(Warn::Restart, format_args!("sequence counter went back from {from} to {to}"));
            }
        }
        let s = f.status;
        let c = &mut self.status;
        for (bit, n) in [
            (Status::GYRO_FAULT, &mut c.gyro_fault),
            (Status::ACCEL_FAULT, &mut c.accel_fault),
            (Status::GYRO_SATURATED, &mut c.gyro_saturated),
            (Status::ACCEL_SATURATED, &mut c.accel_saturated),
            (Status::TEMPERATURE_FAULT, &mut c.temperature_fault),
        ] {
            *n += u64::from(s.has(bit));
        }
        c.unknown_status += u64::from(s.unknown() != 0);
        if s.0 & !Status::SIMULATED != 0 {
            self.warn(
                Warn::Status,
                format_args!("frame {} status {:#010x} ({})", f.sequence, s.0, describe(s)),
            );
        }
        let Ok(imu_ns) = i64::try_from(f.sensor_time_ns) else {
            self.status.time_out_of_range += 1;
            self.warn(Warn::Status, format_args!("frame {}: sensor time beyond i64 ns, dropped", f.sequence));
            return;
        };
        let first = self.clock.offset().is_none();
        match self.clock.observe(imu_ns, arrival) {
            Some(offset) if first => {
                tracing::info!(offset_ns = offset, "IMU clock offset set (IMU time + offset = monotonic)");
            }
            Some(offset) => {
                self.warn(
                    Warn::Reseat,
                    format_args!("IMU clock offset re-seated to {offset} ns (clock step)"),
                );
            }
            None => {}
        }
        let offset = self.clock.offset().unwrap_or_default();
        self.ready.push_back(sample(&f, offset));
    }
}

fn describe(s: Status) -> String {
    let mut v = Vec::new();
    for (bit, name) in [
        (Status::GYRO_FAULT, "gyro fault"),
        (Status::ACCEL_FAULT, "accel fault"),
        (Status::GYRO_SATURATED, "gyro saturated"),
        (Status::ACCEL_SATURATED, "accel saturated"),
        (Status::TEMPERATURE_FAULT, "temperature out of range"),
    ] {
        if s.has(bit) {
            v.push(name);
        }
    }
    if s.unknown() != 0 {
        v.push("unknown bits");
    }
    v.join(", ")
}

/// The sample of a frame at `t_imu + offset` (`dt_ns` is stamped by the checker).
fn sample(f: &Frame, offset: i64) -> ImuSample {
    let t = (f.sensor_time_ns as i64).saturating_add(offset);
    let h = Header { sensor_time_ns: t, flags: f.status.0 & FLAG_BITS, ..Header::default() };
    ImuSample::new(h, f.delta_angle, f.delta_velocity, 0)
}

impl Source<ImuSample> for FrameSource {
    fn report(&self) {
        let c = self.splitter.counters();
        let q = &self.sequence.counters;
        let s = &self.status;
        tracing::info!(
            frames = c.frames,
            bytes = c.bytes,
            garbage = c.of(ErrorKind::Garbage),
            bad_crc = c.of(ErrorKind::BadCrc),
            bad_header = c.of(ErrorKind::UnknownVersion) + c.of(ErrorKind::BadLength),
            truncated = c.of(ErrorKind::Truncated),
            lost = q.lost,
            gaps = q.gaps,
            repeats = q.repeats,
            restarts = q.restarts,
            gyro_fault = s.gyro_fault,
            accel_fault = s.accel_fault,
            gyro_saturated = s.gyro_saturated,
            accel_saturated = s.accel_saturated,
            temperature_fault = s.temperature_fault,
            unknown_status = s.unknown_status,
            clock_reseats = self.clock.reseats,
            offset_ns = self.clock.offset(),
            "IMU frame source done"
        );
    }

    fn poll(&mut self) -> anyhow::Result<Poll<ImuSample>> {
        loop {
            if let Some(m) = self.ready.pop_front() {
                return Ok(Poll::Ready(m));
            }
            let chunk = self.transport.read(&mut self.buf)?;
            match chunk {
                Chunk::Nothing => return Ok(Poll::Wait(Some(Instant::now()))),
                Chunk::End => return Ok(Poll::End),
                c => self.handle(&c),
            }
        }
    }
}
