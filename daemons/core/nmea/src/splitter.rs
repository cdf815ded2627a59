//! Cutting a byte stream (serial, TCP, UDP datagrams) into lines.
//!
//! A line ends at `<LF>`, `<CR>` or `<CR><LF>` (all three are seen in the field;
//! empty lines are skipped, so `<CR><LF>` is one line end). The bytes of a line may
//! arrive in any number of pieces: a sentence split across UDP datagrams or serial
//! reads is reassembled. A line longer than [`MAX_LINE`] is dropped up to its line
//! end and reported once as [`Piece::Overlong`], so a stream without line ends
//! cannot grow the buffer without bound.

/// The longest line kept: a tag block (≤ 80 characters + 2 backslashes) and an
/// 80-character sentence, with room for leading noise the decoder skips.
pub const MAX_LINE: usize = 256;

/// What the splitter found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Piece<'a> {
    /// A complete line, without its line end (never empty).
    Line(&'a [u8]),
    /// A line longer than [`MAX_LINE`] was dropped (its length in bytes).
    Overlong(usize),
}

/// Line splitter with a bounded buffer for the partial line.
#[derive(Debug, Default)]
pub struct LineSplitter {
    partial: Vec<u8>,
    /// Dropping an over-long line until its end; bytes dropped so far.
    skipping: Option<usize>,
}

impl LineSplitter {
    /// A new splitter.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Bytes of the line not yet terminated.
    #[must_use]
    pub fn pending(&self) -> usize {
        self.partial.len() + self.skipping.unwrap_or(0)
    }

    /// Consume received bytes, calling `on` for each complete line or dropped
    /// over-long line, in order. Complete lines inside `bytes` are passed without copying.
    pub fn feed(&mut self, bytes: &[u8], mut on: impl FnMut(Piece<'_>)) {
        let mut rest = bytes;
        while let Some(end) = rest.iter().position(|&b| b == b'\n' || b == b'\r') {
            let part = &rest[..end];
            rest = &rest[end + 1..];
            if let Some(skipped) = self.skipping.take() {
                on(Piece::Overlong(skipped + part.len()));
            } else if self.partial.is_empty() {
                if part.len() > MAX_LINE {
                    on(Piece::Overlong(part.len()));
                } else if !part.is_empty() {
                    on(Piece::Line(part));
                }
            } else if self.partial.len() + part.len() > MAX_LINE {
                on(Piece::Overlong(self.partial.len() + part.len()));
                self.partial.clear();
            } else {
                self.partial.extend_from_slice(part);
                on(Piece::Line(&self.partial));
                self.partial.clear();
            }
        }
        self.keep(rest);
    }

    /// End of stream: a last line without line end is passed on (a file's last line).
    pub fn finish(&mut self, mut on: impl FnMut(Piece<'_>)) {
        if let Some(skipped) = self.skipping.take() {
            on(Piece::Overlong(skipped));
        } else if !self.partial.is_empty() {
            on(Piece::Line(&self.partial));
        }
        self.partial.clear();
    }

    /// Drop the partial line (e.g. a 61162-450 datagram boundary, or a reconnect).
    pub fn reset(&mut self) {
        self.partial.clear();
        self.skipping = None;
    }

    fn keep(&mut self, part: &[u8]) {
        if let Some(skipped) = &mut self.skipping {
            *skipped += part.len();
        } else if self.partial.len() + part.len() > MAX_LINE {
            self.skipping = Some(self.partial.len() + part.len());
            self.partial.clear();
        } else {
            self.partial.extend_from_slice(part);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn split(chunks: &[&[u8]]) -> Vec<Result<Vec<u8>, usize>> {
        let mut s = LineSplitter::new();
        let mut out = Vec::new();
        for c in chunks {
            s.feed(c, |p| {
                out.push(match p {
                    Piece::Line(l) => Ok(l.to_vec()),
                    Piece::Overlong(n) => Err(n),
                });
            });
        }
        s.finish(|p| {
            out.push(match p {
                Piece::Line(l) => Ok(l.to_vec()),
                Piece::Overlong(n) => Err(n),
            });
        });
        out
    }

    #[test]
    fn line_ends_and_pieces() {
        let got = split(&[b"a\r\nb\nc\rd", b"e\r", b"\n", b"\n\nf"]);
        let want: Vec<Result<Vec<u8>, usize>> = vec![
            Ok(b"a".to_vec()),
            Ok(b"b".to_vec()),
            Ok(b"c".to_vec()),
            Ok(b"de".to_vec()),
            Ok(b"f".to_vec()),
        ];
        assert_eq!(got, want);
    }

    #[test]
    fn overlong_lines_are_dropped_once_and_the_next_line_survives() {
        let long = vec![b'x'; 300];
        let got = split(&[&long[..100], &long[100..], b"\r\nok\n"]);
        assert_eq!(got, vec![Err(300), Ok(b"ok".to_vec())]);
        let got = split(&[&long, b"\nok\n"]);
        assert_eq!(got, vec![Err(300), Ok(b"ok".to_vec())]);
        let exactly = vec![b'y'; MAX_LINE];
        assert_eq!(split(&[&exactly[..10], &exactly[10..], b"\n"]), vec![Ok(exactly.clone())]);
    }
}
