//! From bytes to sentences: the splitter, the framing and the sentence decoders
//! chained, with every failure counted by kind. Nothing here panics on any input
//! (fuzzed, see `fuzz/`).

use std::time::{Duration, Instant};

use crate::error::{Error, ErrorKind};
use crate::frame::{ReadOptions, parse_frame_with, sentence_starts};
use crate::iec450;
use crate::sentence::{Decoded, Sentence};
use crate::splitter::{LineSplitter, Piece};

/// Decode one line (no line end) that starts with `$` or a tag block, with the
/// default [`ReadOptions`].
pub fn decode_line(line: &[u8]) -> Result<Decoded, Error> {
    decode_line_with(line, &ReadOptions::default()).map(|(d, _)| d)
}

/// Decode one line with `opts`; also returns whether it was long / had no checksum.
pub fn decode_line_with(line: &[u8], opts: &ReadOptions) -> Result<(Decoded, (bool, bool)), Error> {
    let frame = parse_frame_with(line, opts)?;
    let sentence = Sentence::from_frame(&frame)?;
    Ok((
        Decoded { talker: frame.address.talker, tags: frame.tags, sentence },
        (frame.long, frame.checksum_missing),
    ))
}

/// Sentences decoded and failures by kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    /// Sentences decoded.
    pub sentences: u64,
    /// Failures, indexed by [`ErrorKind::index`].
    pub errors: [u64; ErrorKind::COUNT],
    /// Sentences decoded that were longer than the standard's 80 characters.
    pub long_sentences: u64,
    /// Sentences decoded without a checksum ([`ReadOptions::accept_missing_checksum`]).
    pub missing_checksum: u64,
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
    opts: ReadOptions,
}

impl Decoder {
    /// A new decoder with the default [`ReadOptions`].
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// A new decoder reading with `opts`.
    #[must_use]
    pub fn with_options(opts: ReadOptions) -> Self {
        Self { opts, ..Self::default() }
    }

    /// What it has counted.
    #[must_use]
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// Stream bytes (serial, TCP, plain UDP): lines may span calls.
    pub fn feed(&mut self, bytes: &[u8], mut on: impl FnMut(Result<Decoded, Error>)) {
        let (counters, opts) = (&mut self.counters, &self.opts);
        self.splitter.feed(bytes, |p| line(p, opts, counters, &mut on));
    }

    /// One UDP datagram. With the IEC 61162-450 header it is self-contained (a line
    /// pending from before is dropped, its last line needs no line end); without it,
    /// the datagram continues the stream (sentences split across datagrams join).
    pub fn datagram(&mut self, datagram: &[u8], mut on: impl FnMut(Result<Decoded, Error>)) {
        let (is_450, payload) = iec450::strip_header(datagram);
        let (counters, opts) = (&mut self.counters, &self.opts);
        if is_450 {
            if self.splitter.pending() > 0 {
                // Counted as a truncated line: the datagram that should have ended it never came.
                let e = Err(Error::NoChecksum);
                counters.count(&e);
                on(e);
            }
            self.splitter.reset();
            self.splitter.feed(payload, |p| line(p, opts, counters, &mut on));
            self.splitter.finish(|p| line(p, opts, counters, &mut on));
        } else {
            self.splitter.feed(payload, |p| line(p, opts, counters, &mut on));
        }
    }

    /// One complete line (no line end), e.g. from a file read line by line.
    pub fn line(&mut self, bytes: &[u8], mut on: impl FnMut(Result<Decoded, Error>)) {
        line(Piece::Line(bytes), &self.opts, &mut self.counters, &mut on);
    }

    /// End of stream: decode a last line without line end.
    pub fn finish(&mut self, mut on: impl FnMut(Result<Decoded, Error>)) {
        let (counters, opts) = (&mut self.counters, &self.opts);
        self.splitter.finish(|p| line(p, opts, counters, &mut on));
    }
}

fn line(
    p: Piece<'_>,
    opts: &ReadOptions,
    counters: &mut Counters,
    on: &mut impl FnMut(Result<Decoded, Error>),
) {
    let bytes = match p {
        Piece::Line([]) => return,
        Piece::Line(l) => l,
        Piece::Overlong(n) => {
            let e = Err(Error::TooLong { len: n, max: crate::splitter::MAX_LINE });
            counters.count(&e);
            return on(e);
        }
    };
    let mut emit = |r: Result<Decoded, Error>, counters: &mut Counters| {
        counters.count(&r);
        on(r);
    };
    // Each `$`/`!` starts a sentence (both are reserved): sentences whose line end
    // was lost are each decoded; bytes before the first start, and a piece cut off
    // by the next start before its checksum, are garbage.
    let starts: Vec<usize> = sentence_starts(bytes).collect();
    let Some(&first) = starts.first() else { return emit(Err(Error::NoStart), counters) };
    if first > 0 {
        emit(Err(Error::Garbage(first)), counters);
    }
    for (i, &start) in starts.iter().enumerate() {
        let end = starts.get(i + 1).copied().unwrap_or(bytes.len());
        let piece = &bytes[start..end];
        let last = i + 1 == starts.len();
        if !last && !piece.contains(&b'*') {
            // Cut off by the next sentence: never accepted without its checksum.
            emit(Err(Error::Garbage(piece.len())), counters);
            continue;
        }
        let r = decode_line_with(piece, opts).map(|(d, (long, no_sum))| {
            counters.long_sentences += u64::from(long);
            counters.missing_checksum += u64::from(no_sum);
            d
        });
        emit(r, counters);
    }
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
