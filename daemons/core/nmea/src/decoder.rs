//! From bytes to sentences: the splitter, the framing and the sentence decoders
//! chained, with every failure counted by kind. Nothing here panics on any input
//! (fuzzed, see `fuzz/`).

use std::time::{Duration, Instant};

use crate::error::{Error, ErrorKind};
use crate::frame::{parse_frame, sentence_start};
use crate::iec450;
use crate::sentence::{Decoded, Sentence};
use crate::splitter::{LineSplitter, Piece};

/// Decode one line (no line end) that starts with `$` or a tag block.
pub fn decode_line(line: &[u8]) -> Result<Decoded, Error> {
    let frame = parse_frame(line)?;
    let sentence = Sentence::from_frame(&frame)?;
    Ok(Decoded { talker: frame.address.talker, tags: frame.tags, sentence })
}

/// Sentences decoded and failures by kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    /// Sentences decoded.
    pub sentences: u64,
    /// Failures, indexed by [`ErrorKind::index`].
    pub errors: [u64; ErrorKind::COUNT],
}

impl Counters {
    /// Count of one kind.
    #[must_use]
    pub fn of(&self, k: ErrorKind) -> u64 {
        self.errors[k.index()]
    }

    /// All malformed input (every kind except [`ErrorKind::Unsupported`], which is
    /// a well-formed sentence this codec does not read).
    #[must_use]
    pub fn malformed(&self) -> u64 {
        ErrorKind::ALL.iter().filter(|k| **k != ErrorKind::Unsupported).map(|k| self.of(*k)).sum()
    }

    fn count(&mut self, r: &Result<Decoded, Error>) {
        match r {
            Ok(_) => self.sentences += 1,
            Err(e) => self.errors[e.kind().index()] += 1,
        }
    }
}

/// A byte stream decoder: feed it what the transport delivers.
#[derive(Debug, Default)]
pub struct Decoder {
    splitter: LineSplitter,
    counters: Counters,
}

impl Decoder {
    /// A new decoder.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// What it has counted.
    #[must_use]
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// Stream bytes (serial, TCP, plain UDP): lines may span calls.
    pub fn feed(&mut self, bytes: &[u8], mut on: impl FnMut(Result<Decoded, Error>)) {
        let counters = &mut self.counters;
        self.splitter.feed(bytes, |p| line(p, counters, &mut on));
    }

    /// One UDP datagram. With the IEC 61162-450 header it is self-contained (a line
    /// pending from before is dropped, its last line needs no line end); without it,
    /// the datagram continues the stream (sentences split across datagrams join).
    pub fn datagram(&mut self, datagram: &[u8], mut on: impl FnMut(Result<Decoded, Error>)) {
        let (is_450, payload) = iec450::strip_header(datagram);
        let counters = &mut self.counters;
        if is_450 {
            if self.splitter.pending() > 0 {
                // Counted as a truncated line: the datagram that should have ended it never came.
                let e = Err(Error::NoChecksum);
                counters.count(&e);
                on(e);
            }
            self.splitter.reset();
            self.splitter.feed(payload, |p| line(p, counters, &mut on));
            self.splitter.finish(|p| line(p, counters, &mut on));
        } else {
            self.splitter.feed(payload, |p| line(p, counters, &mut on));
        }
    }

    /// One complete line (no line end), e.g. from a file read line by line.
    pub fn line(&mut self, bytes: &[u8], mut on: impl FnMut(Result<Decoded, Error>)) {
        line(Piece::Line(bytes), &mut self.counters, &mut on);
    }

    /// End of stream: decode a last line without line end.
    pub fn finish(&mut self, mut on: impl FnMut(Result<Decoded, Error>)) {
        let counters = &mut self.counters;
        self.splitter.finish(|p| line(p, counters, &mut on));
    }
}

fn line(p: Piece<'_>, counters: &mut Counters, on: &mut impl FnMut(Result<Decoded, Error>)) {
    let bytes = match p {
        Piece::Line([]) => return,
        Piece::Line(l) => l,
        Piece::Overlong(n) => {
            let e = Err(Error::TooLong(n));
            counters.count(&e);
            return on(e);
        }
    };
    let r = match sentence_start(bytes) {
        None => Err(Error::NoStart),
        Some(0) => decode_line(bytes),
        Some(start) => {
            let g = Err(Error::Garbage(start));
            counters.count(&g);
            on(g);
            decode_line(&bytes[start..])
        }
    };
    counters.count(&r);
    on(r);
}

/// Rate limit for logging malformed input: at most one message per kind per
/// interval, with the number suppressed since the last one.
#[derive(Debug, Clone)]
pub struct LogLimiter {
    interval: Duration,
    last: [Option<Instant>; ErrorKind::COUNT],
    suppressed: [u64; ErrorKind::COUNT],
}

impl LogLimiter {
    /// One message per kind per `interval`.
    #[must_use]
    pub fn new(interval: Duration) -> Self {
        Self { interval, last: [None; ErrorKind::COUNT], suppressed: [0; ErrorKind::COUNT] }
    }

    /// `Some(n)` if an error of `kind` seen at `now` should be logged (`n` of that
    /// kind were suppressed since the previous message), `None` to stay quiet.
    pub fn admit(&mut self, kind: ErrorKind, now: Instant) -> Option<u64> {
        let i = kind.index();
        match self.last[i] {
            Some(t) if now.saturating_duration_since(t) < self.interval => {
                self.suppressed[i] += 1;
                None
            }
            _ => {
                self.last[i] = Some(now);
                Some(std::mem::take(&mut self.suppressed[i]))
            }
        }
    }
}
