//! Line splitting for the CSV readers: one reused buffer, no allocation per
//! line, physical line numbers, comments / blank lines / CR / BOM handled here
//! so the field parser only ever sees content lines.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use crate::error::RecordingError;

/// Capacity of the reader's buffer: large reads keep the system-call cost per
/// row negligible next to number parsing.
const BUFFER_BYTES: usize = 256 * 1024;

/// Longest accepted line. Real rows are ~150 bytes; the limit only exists so
/// that a file without newlines (garbage, a binary) fails instead of being
/// buffered whole into memory.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// The UTF-8 byte-order mark some spreadsheet programs put at the start.
const BOM: &[u8] = b"\xEF\xBB\xBF";

/// Yields the content lines of a file (comments, blank lines, the line break
/// and a leading BOM removed) with their 1-based physical line numbers.
#[derive(Debug)]
pub(crate) struct LineSource<R> {
    reader: BufReader<R>,
    buf: Vec<u8>,
    file: PathBuf,
    line: u64,
    /// Blank lines skipped so far, and the first one's number.
    blank_lines: u64,
    first_blank_line: Option<u64>,
    /// Drop (and record) a last line without a line break instead of returning it.
    drop_unterminated: bool,
    /// The line number of a dropped unterminated last line.
    dropped_unterminated: Option<u64>,
    /// Bytes of the line returned last in place, consumed at the next call.
    pending: usize,
}

impl<R: Read> LineSource<R> {
    /// Wraps `reader`; `file` is the name used in errors.
    pub(crate) fn new(file: PathBuf, reader: R) -> Self {
        Self {
            reader: BufReader::with_capacity(BUFFER_BYTES, reader),
            buf: Vec::with_capacity(256),
            file,
            line: 0,
            blank_lines: 0,
            first_blank_line: None,
            drop_unterminated: false,
            dropped_unterminated: None,
            pending: 0,
        }
    }

    /// From now on, a last line without a line break is dropped (recorded in
    /// [`LineSource::dropped_unterminated`]) instead of returned: a recorder that
    /// stopped mid-row leaves a line whose last number may be cut short.
    pub(crate) fn drop_unterminated_last_line(&mut self) {
        self.drop_unterminated = true;
    }

    /// Line number of the unterminated last line dropped, if any.
    pub(crate) fn dropped_unterminated(&self) -> Option<u64> {
        self.dropped_unterminated
    }

    /// Blank lines skipped so far and the first one's line number.
    pub(crate) fn blank_lines(&self) -> (u64, Option<u64>) {
        (self.blank_lines, self.first_blank_line)
    }

    /// The file name used in errors.
    pub(crate) fn file(&self) -> &Path {
        &self.file
    }

    /// Physical number of the line returned last (0 before the first).
    pub(crate) fn line(&self) -> u64 {
        self.line
    }

    /// The next content line, or `None` at the end of the file.
    ///
    /// A line that lies whole in the reader's buffer (all but one per 256 KiB)
    /// is returned in place, without copying it out (docs/benchmarks.md, issue
    /// 22); a line that straddles the buffer's end, or the unterminated last
    /// one, is assembled in `buf`.
    pub(crate) fn next_line(&mut self) -> Result<Option<&[u8]>, RecordingError> {
        loop {
            if self.pending > 0 {
                self.reader.consume(self.pending);
                self.pending = 0;
            }
            self.line += 1;
            let newline = {
                let avail = self.reader.fill_buf().map_err(|source| RecordingError::Read {
                    file: self.file.clone(),
                    line: self.line,
                    source,
                })?;
                if avail.is_empty() {
                    return Ok(None);
                }
                memchr::memchr(b'\n', avail)
            };
            let (start, end, terminated, in_place) = match newline {
                // The buffer (256 KiB) is below MAX_LINE_BYTES: no length check needed.
                Some(i) => {
                    self.pending = i + 1;
                    let (start, end) = content_range(&self.reader.buffer()[..i], self.line);
                    (start, end, true, true)
                }
                None => {
                    let (end, terminated) = self.read_copied()?;
                    let (start, end) = content_range(&self.buf[..end], self.line);
                    (start, end, terminated, false)
                }
            };
            let content = if in_place { &self.reader.buffer()[start..end] } else { &self.buf[start..end] };
            match classify(content) {
                Skip::Blank => {
                    self.blank_lines += 1;
                    self.first_blank_line.get_or_insert(self.line);
                    continue;
                }
                Skip::Comment => continue,
                Skip::No => {}
            }
            if !terminated && self.drop_unterminated {
                self.dropped_unterminated = Some(self.line);
                return Ok(None);
            }
            return Ok(Some(if in_place {
                &self.reader.buffer()[start..end]
            } else {
                &self.buf[start..end]
            }));
        }
    }

    /// The slow path: the current line copied into `buf` (without its `\n`);
    /// returns its length and whether it ended with a line break.
    fn read_copied(&mut self) -> Result<(usize, bool), RecordingError> {
        self.buf.clear();
        // `take` bounds how much one line may buffer; +1 so that a line of
        // exactly MAX_LINE_BYTES followed by '\n' still fits.
        let limit = MAX_LINE_BYTES as u64 + 1;
        let n = (&mut self.reader)
            .take(limit)
            .read_until(b'\n', &mut self.buf)
            .map_err(|source| RecordingError::Read { file: self.file.clone(), line: self.line, source })?;
        let end = self.buf.len();
        if n > 0 && self.buf[end - 1] == b'\n' {
            return Ok((end - 1, true));
        }
        if n as u64 == limit {
            return Err(RecordingError::LineTooLong {
                file: self.file.clone(),
                line: self.line,
                limit: MAX_LINE_BYTES,
            });
        }
        Ok((end, false))
    }
}

/// The content of a line without its `\r` and, on line 1, a leading BOM.
fn content_range(line: &[u8], number: u64) -> (usize, usize) {
    let mut end = line.len();
    if end > 0 && line[end - 1] == b'\r' {
        end -= 1;
    }
    let start = if number == 1 && line[..end].starts_with(BOM) { BOM.len() } else { 0 };
    (start, end)
}

/// Whether a line is skipped, and why.
enum Skip {
    /// Only spaces and tabs (or nothing).
    Blank,
    /// A whole-line comment: the first non-blank byte is `#`.
    Comment,
    /// A content line.
    No,
}

fn classify(line: &[u8]) -> Skip {
    match line.iter().find(|&&b| b != b' ' && b != b'\t') {
        None => Skip::Blank,
        Some(&b'#') => Skip::Comment,
        Some(_) => Skip::No,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(input: &[u8]) -> Vec<(u64, Vec<u8>)> {
        let mut src = LineSource::new("t.csv".into(), input);
        let mut out = Vec::new();
        while let Ok(Some(l)) = src.next_line() {
            let l = l.to_vec();
            out.push((src.line(), l));
        }
        out
    }

    #[test]
    fn comments_blank_crlf_bom_and_numbering() {
        // Expected values written by hand from the input.
        let got = lines(b"\xEF\xBB\xBFa,b\r\n# c\n\n  \t\n1,2\r\n  # indented comment\n3,4");
        assert_eq!(got, vec![(1, b"a,b".to_vec()), (5, b"1,2".to_vec()), (7, b"3,4".to_vec())]);
    }

    #[test]
    fn lines_across_buffer_refills_are_whole() {
        // Expected lines from a plain split: 1 MiB of rows of varying length, so
        // lines straddle the 256 KiB buffer's end at many offsets (slow path),
        // with CRLF, comments and blank lines mixed in.
        let mut data = Vec::new();
        let mut expected = Vec::new();
        let mut line: u64 = 0;
        let mut blanks = 0;
        while data.len() < 4 * BUFFER_BYTES + 1000 {
            line += 1;
            let text = match line % 7 {
                0 => String::new(),
                3 => "# comment".to_owned(),
                _ => format!("{line},{}", "9".repeat((line % 97) as usize)),
            };
            let eol = if line % 5 == 0 { "\r\n" } else { "\n" };
            data.extend_from_slice(text.as_bytes());
            data.extend_from_slice(eol.as_bytes());
            if line % 7 == 0 {
                blanks += 1;
            } else if line % 7 != 3 {
                expected.push((line, text.into_bytes()));
            }
        }
        let got = lines(&data);
        assert_eq!(got.len(), expected.len());
        assert!(
            got == expected,
            "first difference at {:?}",
            got.iter().zip(&expected).position(|(a, b)| a != b)
        );
        let mut src = LineSource::new("t.csv".into(), &data[..]);
        while let Ok(Some(_)) = src.next_line() {}
        assert_eq!(src.blank_lines(), (blanks, Some(7)));
    }

    #[test]
    fn too_long_line_is_an_error_not_a_buffer() {
        let mut data = vec![b'1'; MAX_LINE_BYTES + 10];
        data.push(b'\n');
        let mut src = LineSource::new("t.csv".into(), &data[..]);
        let err = src.next_line().err();
        assert!(matches!(err, Some(RecordingError::LineTooLong { line: 1, .. })), "{err:?}");
    }

    #[test]
    fn line_of_exactly_the_limit_is_accepted() {
        let mut data = vec![b'1'; MAX_LINE_BYTES];
        data.push(b'\n');
        let mut src = LineSource::new("t.csv".into(), &data[..]);
        let got = src.next_line().ok().flatten().map(<[u8]>::len);
        assert_eq!(got, Some(MAX_LINE_BYTES));
    }
}
