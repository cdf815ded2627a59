//! A byte stream cut into frames (docs/imu-frame.md, "Splitting a stream").
//!
//! The splitter looks for the sync bytes, checks version and length as soon as the
//! 4-byte header is in, waits for the whole frame, and checks the CRC. After any
//! failure it moves on by one byte only, not by a frame length: the sync may have
//! been a false one inside garbage, and a real frame can start within the bytes of
//! the rejected one. A CRC-32 over 72 bytes lets a false sync through with
//! probability 2^-32 per candidate (the header checks cut that further).

use crate::layout::{FRAME_LEN, HEADER_LEN, SYNC, decode};
use crate::{ErrorKind, Frame, FrameError};

/// What a splitter has seen. Every byte fed is counted once: after
/// [`Splitter::finish`], `bytes == 76 · frames + skipped_bytes + truncated_bytes`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Bytes fed.
    pub bytes: u64,
    /// Frames decoded.
    pub frames: u64,
    /// Errors by kind (`ErrorKind::index`).
    pub errors: [u64; ErrorKind::COUNT],
    /// Bytes skipped while resynchronising (garbage and the bytes of rejected frames).
    pub skipped_bytes: u64,
    /// Bytes of frames cut short (end of a datagram or of the stream).
    pub truncated_bytes: u64,
}

impl Counters {
    /// Errors of one kind.
    #[must_use]
    pub const fn of(&self, kind: ErrorKind) -> u64 {
        self.errors[kind.index()]
    }

    /// Errors of every kind.
    #[must_use]
    pub fn total_errors(&self) -> u64 {
        self.errors.iter().sum()
    }
}

/// The streaming frame splitter.
#[derive(Debug, Default)]
pub struct Splitter {
    buf: Vec<u8>,
    counters: Counters,
    /// Bytes skipped since the last frame or error.
    run: usize,
    /// The current run follows a rejected frame: its bytes belong to that error
    /// and are not reported again as garbage.
    after_error: bool,
}

impl Splitter {
    /// An empty splitter.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// What it has counted.
    #[must_use]
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// Bytes held, waiting for the rest of a frame.
    #[must_use]
    pub fn pending(&self) -> usize {
        self.buf.len()
    }

    /// Feed stream bytes (serial, TCP); frames may continue in the next call.
    /// `on` gets every frame and every error, in stream order.
    pub fn feed(&mut self, bytes: &[u8], mut on: impl FnMut(Result<Frame, FrameError>)) {
        self.counters.bytes += bytes.len() as u64;
        self.buf.extend_from_slice(bytes);
        let used = self.split(&mut on);
        self.buf.drain(..used);
    }

    /// Feed one datagram (UDP): it holds whole frames; what is left at its end is a
    /// truncated frame or garbage, and is dropped.
    pub fn datagram(&mut self, bytes: &[u8], mut on: impl FnMut(Result<Frame, FrameError>)) {
        self.feed(bytes, &mut on);
        self.finish(on);
    }

    /// End of the stream: report what is left (a truncated frame, garbage).
    pub fn finish(&mut self, mut on: impl FnMut(Result<Frame, FrameError>)) {
        let rest = std::mem::take(&mut self.buf);
        if rest.len() >= 2 && rest[..2] == SYNC {
            self.end_run(&mut on);
            self.counters.truncated_bytes += rest.len() as u64;
            self.error(FrameError::Truncated { have: rest.len() }, &mut on);
        } else {
            // Only a lone first sync byte can be left otherwise.
            self.skip(rest.len());
            self.end_run(&mut on);
        }
        self.after_error = false;
    }

    fn error(&mut self, e: FrameError, on: &mut impl FnMut(Result<Frame, FrameError>)) {
        self.counters.errors[e.kind().index()] += 1;
        on(Err(e));
    }

    fn skip(&mut self, n: usize) {
        self.run += n;
        self.counters.skipped_bytes += n as u64;
    }

    /// A run of skipped bytes ends: report it as garbage unless it is the rest of
    /// a rejected frame.
    fn end_run(&mut self, on: &mut impl FnMut(Result<Frame, FrameError>)) {
        if self.run > 0 && !self.after_error {
            self.error(FrameError::Garbage { skipped: self.run }, on);
        }
        self.run = 0;
    }

    /// Split `self.buf`; returns how many leading bytes are done with.
    fn split(&mut self, on: &mut impl FnMut(Result<Frame, FrameError>)) -> usize {
        let buf = std::mem::take(&mut self.buf);
        let mut pos = 0;
        loop {
            let rest = &buf[pos..];
            let Some(i) = rest.windows(2).position(|w| w == SYNC) else {
                // No sync: all garbage, but a last byte 0xA5 may start one.
                let keep = usize::from(rest.last() == Some(&SYNC[0]));
                self.skip(rest.len() - keep);
                pos = buf.len() - keep;
                break;
            };
            if i > 0 {
                self.skip(i);
                pos += i;
            }
            let cand = &buf[pos..];
            if cand.len() < HEADER_LEN {
                break;
            }
            let need = FRAME_LEN;
            let header_ok = cand[2] == crate::VERSION && usize::from(cand[3]) == FRAME_LEN;
            if header_ok && cand.len() < need {
                break;
            }
            match decode(cand) {
                Ok(f) => {
                    self.end_run(on);
                    self.after_error = false;
                    self.counters.frames += 1;
                    on(Ok(f));
                    pos += need;
                }
                Err(e) => {
                    self.end_run(on);
                    self.error(e, on);
                    self.after_error = true;
                    self.skip(1);
                    pos += 1;
                }
            }
        }
        self.buf = buf;
        pos
    }
}
