//! The NMEA source of `sinsd-gnss` and `sinsd-log`: bytes from a [`Transport`],
//! decoded by the strict codec, mapped to `GnssFix` / `LogSpeed` (docs/nmea.md).
//!
//! Time: every chunk is stamped on receipt with CLOCK_MONOTONIC (the IMU's clock in
//! a live system); the sensor time is `receipt − latency_s`. A replayed file uses
//! its lines' prefix times instead (the recording's clock). A GNSS epoch takes the
//! receipt time of its first sentence. Malformed input is counted per kind and
//! logged at most once per kind per 10 s; it never becomes a measurement.

use std::time::{Duration, Instant};

use nmea0183::gnss::{EpochAssembler, NoSpeed, log_speed};
use nmea0183::{Decoder, ErrorKind, LogLimiter, Sentence};
use shared_types::messages::{GnssFix, LogSpeed};

use super::transport::{Chunk, Transport};
use super::{Poll, Source};

/// Interval of the rate-limited malformed-input warnings.
const LOG_INTERVAL: Duration = Duration::from_secs(10);

/// What the source dropped, besides the decoder's counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NmeaDrops {
    /// GNSS epochs that are no reference (no fix, dead reckoning) or have no
    /// position. (A DGPS fix whose course is blank at low speed is a fix: zero
    /// velocity with σ = its speed, issue 16.)
    pub not_reference: u64,
    /// GNSS fixes published.
    pub fixes: u64,
    /// … of which without height (`GnssFix::NO_HEIGHT`).
    pub fixes_no_height: u64,
    /// … of which without velocity (`GnssFix::NO_VELOCITY`).
    pub fixes_no_velocity: u64,
    /// Replayed comment lines (`#`) skipped.
    pub comment_lines: u64,
    /// Log sentences with status V.
    pub log_invalid: u64,
    /// Log sentences with a null speed or status.
    pub log_missing: u64,
}

/// Maps sentences to one stream's messages.
pub trait FromNmea: Sized {
    /// The messages `s` completes (sensor time = `receipt_s − latency_s`).
    fn take(state: &mut MapState, s: &Sentence, receipt_s: f64, latency_s: f64, out: &mut Vec<Self>);
    /// End of input: what is still being assembled.
    fn finish(_state: &mut MapState, _latency_s: f64, _out: &mut Vec<Self>) {}
}

/// State of the mapping (the GNSS epoch assembler, drop counters).
#[derive(Debug)]
pub struct MapState {
    /// GNSS epochs.
    pub assembler: EpochAssembler,
    /// Drops.
    pub drops: NmeaDrops,
}

fn ns(s: f64) -> i64 {
    (s * 1e9).round() as i64
}

fn publish(st: &mut MapState, fix: Option<GnssFix>, out: &mut Vec<GnssFix>) {
    let Some(f) = fix else {
        st.drops.not_reference += 1;
        return;
    };
    st.drops.fixes += 1;
    st.drops.fixes_no_height += u64::from(!f.has_height());
    st.drops.fixes_no_velocity += u64::from(!f.has_velocity());
    out.push(f);
}

impl FromNmea for GnssFix {
    fn take(st: &mut MapState, s: &Sentence, receipt_s: f64, latency_s: f64, out: &mut Vec<Self>) {
        for e in st.assembler.push(s, Some(receipt_s)) {
            let t = e.receipt_s.unwrap_or(receipt_s) - latency_s;
            publish(st, e.to_fix(ns(t)), out);
        }
    }
    fn finish(st: &mut MapState, latency_s: f64, out: &mut Vec<Self>) {
        if let Some(e) = st.assembler.finish() {
            let fix = e.receipt_s.and_then(|r| e.to_fix(ns(r - latency_s)));
            publish(st, fix, out);
        }
    }
}

impl FromNmea for LogSpeed {
    fn take(st: &mut MapState, s: &Sentence, receipt_s: f64, latency_s: f64, out: &mut Vec<Self>) {
        match log_speed(s) {
            Some(Ok(w)) => out.push(w.to_message(ns(receipt_s - latency_s))),
            Some(Err(NoSpeed::Invalid)) => st.drops.log_invalid += 1,
            Some(Err(NoSpeed::Missing)) => st.drops.log_missing += 1,
            None => {}
        }
    }
}

/// An NMEA source of messages `M`.
#[derive(Debug)]
pub struct NmeaSource<M> {
    transport: Transport,
    decoder: Decoder,
    /// Mapping state (public for the final report).
    pub map: MapState,
    latency_s: f64,
    limiter: LogLimiter,
    buf: Vec<u8>,
    ready: std::collections::VecDeque<M>,
    scratch: Vec<M>,
    ended: bool,
    lines_seen: u64,
}

impl<M: FromNmea> NmeaSource<M> {
    /// A source on `transport`.
    #[must_use]
    pub fn new(transport: Transport, latency_s: f64, stale_after_s: f64) -> Self {
        Self {
            transport,
            decoder: Decoder::new(),
            map: MapState { assembler: EpochAssembler::new(stale_after_s), drops: NmeaDrops::default() },
            latency_s,
            limiter: LogLimiter::new(LOG_INTERVAL),
            buf: Vec::new(),
            ready: std::collections::VecDeque::new(),
            scratch: Vec::new(),
            ended: false,
            lines_seen: 0,
        }
    }

    /// The decoder's counters.
    #[must_use]
    pub fn counters(&self) -> &nmea0183::Counters {
        self.decoder.counters()
    }

    fn handle(&mut self, chunk: Chunk) {
        let receipt_s = runtime::clock::monotonic_ns() as f64 * 1e-9;
        let (map, limiter, latency, scratch) =
            (&mut self.map, &mut self.limiter, self.latency_s, &mut self.scratch);
        let mut on = |r: Result<nmea0183::Decoded, nmea0183::Error>, t: f64| match r {
            Ok(d) => M::take(map, &d.sentence, t, latency, scratch),
            Err(e) if e.kind() == ErrorKind::Unsupported => {}
            Err(e) => {
                if let Some(suppressed) = limiter.admit(e.kind(), Instant::now()) {
                    tracing::warn!(kind = e.kind().name(), suppressed, "malformed NMEA input: {e}");
                }
            }
        };
        match chunk {
            Chunk::Datagram(_) => self.decoder.datagram(&self.buf, |r| on(r, receipt_s)),
            Chunk::Bytes(_) => self.decoder.feed(&self.buf, |r| on(r, receipt_s)),
            Chunk::Line(_) => {
                // A replayed line: cleaned as `import-nmea` does (BOM, CR, blanks,
                // `#` comments); its prefix is the receipt time (docs/nmea.md).
                self.lines_seen += 1;
                let Some(clean) = nmea0183::import::clean_line(&self.buf, self.lines_seen == 1) else {
                    self.map.drops.comment_lines += 1;
                    return;
                };
                let (prefix, rest) = nmea0183::import::split_prefix(clean);
                let t = match prefix {
                    Some(Ok(t)) => t,
                    _ => receipt_s,
                };
                self.decoder.line(rest, |r| on(r, t));
            }
            Chunk::Nothing | Chunk::End => {}
        }
        self.ready.extend(self.scratch.drain(..));
    }
}

impl<M: FromNmea> Source<M> for NmeaSource<M> {
    fn report(&self) {
        let c = self.decoder.counters();
        let t = &self.map.assembler.counters;
        let d = &self.map.drops;
        tracing::info!(
            sentences = c.sentences,
            malformed = c.malformed(),
            unsupported = c.of(ErrorKind::Unsupported),
            checksum_mismatch = c.of(ErrorKind::ChecksumMismatch),
            not_reference = d.not_reference,
            fixes = d.fixes,
            fixes_no_height = d.fixes_no_height,
            fixes_no_velocity = d.fixes_no_velocity,
            long_sentences = c.long_sentences,
            comment_lines = d.comment_lines,
            log_invalid = d.log_invalid,
            log_missing = d.log_missing,
            repeated_utc = t.repeated,
            backwards_utc = t.backwards,
            stale = t.stale,
            "NMEA source done"
        );
    }

    fn poll(&mut self) -> anyhow::Result<Poll<M>> {
        loop {
            if let Some(m) = self.ready.pop_front() {
                return Ok(Poll::Ready(m));
            }
            if self.ended {
                return Ok(Poll::End);
            }
            match self.transport.read(&mut self.buf)? {
                // The read already waited up to its timeout: come back at once.
                Chunk::Nothing => return Ok(Poll::Wait(Some(Instant::now()))),
                Chunk::End => {
                    self.decoder.finish(|_| {});
                    M::finish(&mut self.map, self.latency_s, &mut self.scratch);
                    self.ready.extend(self.scratch.drain(..));
                    self.ended = true;
                }
                c => self.handle(c),
            }
        }
    }
}
