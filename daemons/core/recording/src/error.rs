//! The one error type of this crate. Every variant names the file; every
//! content error also names the 1-based physical line (comments and blank lines
//! count) and, where one column is at fault, the column by its header name.

use std::path::{Path, PathBuf};

/// Longest piece of offending field text kept in an error (the rest is cut) so
/// that a huge garbage field cannot make a huge error message.
pub(crate) const MAX_ERROR_TEXT: usize = 64;

/// An error while opening, reading or writing a recording file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordingError {
    /// The file could not be opened or created.
    #[error("{}: cannot open: {source}", file.display())]
    Open {
        /// The file.
        file: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A required file (or the recording directory) does not exist.
    #[error("{}: required file is missing", file.display())]
    MissingFile {
        /// The path that was looked for.
        file: PathBuf,
    },
    /// Reading failed part-way.
    #[error("{}:{line}: read error: {source}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// The line being read.
        line: u64,
        /// The OS error.
        source: std::io::Error,
    },
    /// A line is longer than the reader's limit (garbage or a missing newline).
    #[error("{}:{line}: line is longer than {limit} bytes", file.display())]
    LineTooLong {
        /// The file.
        file: PathBuf,
        /// The line.
        line: u64,
        /// The limit in bytes.
        limit: usize,
    },
    /// The file has no header line (it is empty, or holds only comments).
    #[error("{}:{line}: no header line (the file is empty)", file.display())]
    NoHeader {
        /// The file.
        file: PathBuf,
        /// The line after the last one (where the header was expected).
        line: u64,
    },
    /// The header line is not valid UTF-8.
    #[error("{}:{line}: the header is not valid UTF-8", file.display())]
    HeaderNotUtf8 {
        /// The file.
        file: PathBuf,
        /// The header line.
        line: u64,
    },
    /// A header field is empty (e.g. `t_s,,lat_deg`).
    #[error("{}:{line}: header field {position} has an empty column name", file.display())]
    EmptyColumnName {
        /// The file.
        file: PathBuf,
        /// The header line.
        line: u64,
        /// 1-based position of the empty name.
        position: usize,
    },
    /// A required column is not in the header.
    #[error("{}:{line}: column {column}: required column is missing from the header", file.display())]
    MissingColumn {
        /// The file.
        file: PathBuf,
        /// The header line.
        line: u64,
        /// The missing column.
        column: String,
    },
    /// A column name appears twice in the header.
    #[error("{}:{line}: column {column}: appears more than once in the header", file.display())]
    DuplicateColumn {
        /// The file.
        file: PathBuf,
        /// The header line.
        line: u64,
        /// The repeated column.
        column: String,
    },
    /// A row ends before the last header column.
    #[error("{}:{line}: column {column}: missing (row has {found} fields, header has {expected})", file.display())]
    TooFewFields {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// The first column without a field.
        column: String,
        /// Number of header columns.
        expected: usize,
        /// Number of fields in the row.
        found: usize,
    },
    /// A row has more fields than the header has columns.
    #[error("{}:{line}: row has {found} fields, header has {expected}", file.display())]
    TooManyFields {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// Number of header columns.
        expected: usize,
        /// Number of fields in the row.
        found: usize,
    },
    /// A field is not a decimal number.
    #[error("{}:{line}: column {column}: {text:?} is not a number", file.display())]
    NotANumber {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// The column.
        column: String,
        /// The field text (lossy UTF-8, cut to 64 bytes).
        text: String,
    },
    /// A field is NaN or infinite (written so, or overflowing f64).
    #[error("{}:{line}: column {column}: {text:?} is not finite", file.display())]
    NotFinite {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// The column.
        column: String,
        /// The field text (cut to 64 bytes).
        text: String,
    },
    /// A value outside its physical bounds (e.g. a latitude of 1e300).
    #[error("{}:{line}: column {column}: {value:e} is outside the physical bounds ({bounds})", file.display())]
    OutOfBounds {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// The column.
        column: String,
        /// The value read.
        value: f64,
        /// The bounds.
        bounds: &'static str,
    },
    /// A required field is empty.
    #[error("{}:{line}: column {column}: required field is blank", file.display())]
    BlankField {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// The column.
        column: String,
    },
    /// `t_s` is not strictly greater than on the previous row.
    #[error("{}:{line}: column {column}: time {time} is not after the previous row's {previous}", file.display())]
    TimeNotIncreasing {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// The time column (`t_s`).
        column: String,
        /// Time on the previous row \[s\].
        previous: f64,
        /// Time on this row \[s\].
        time: f64,
    },
    /// Writing failed.
    #[error("{}: write error: {source}", file.display())]
    Write {
        /// The file.
        file: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A writer was given a row whose length does not match its header.
    #[error("{}:{line}: row has {found} values, header has {expected}", file.display())]
    WrongRowLength {
        /// The file.
        file: PathBuf,
        /// The line the row would have been written to.
        line: u64,
        /// Number of header columns.
        expected: usize,
        /// Number of values given.
        found: usize,
    },
    /// A writer was given NaN/inf, or a time not after the previous row's:
    /// the file would not read back, so it is refused at the source.
    #[error("{}:{line}: column {column}: refusing to write {value} ({reason})", file.display())]
    BadValue {
        /// The file.
        file: PathBuf,
        /// The line the row would have been written to.
        line: u64,
        /// The column.
        column: String,
        /// The refused value.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// `t_s` beyond the nanosecond clock of the messages (i64 ns, ±292 years;
    /// [`crate::table::MAX_TIME_S`]): it could not be converted without overflow.
    #[error(
        "{}:{line}: column {column}: time {time:e} s is beyond the nanosecond clock (|t_s| ≤ {limit:e} s)",
        file.display()
    )]
    TimeOutOfRange {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// The time column (`t_s`).
        column: String,
        /// The time \[s\].
        time: f64,
        /// The largest accepted |t_s| \[s\].
        limit: f64,
    },
    /// A row of valid numbers that no sensor can produce (an IMU increment
    /// beyond the documented instrument limits, `imu_limits.rs`).
    #[error("{}:{line}: column {column}: {reason}", file.display())]
    Implausible {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// The column.
        column: String,
        /// The value.
        value: f64,
        /// Why, with the limit.
        reason: String,
    },
    /// A writer was given an invalid header (empty, duplicate or with a
    /// separator in a name) or a comment with a line break.
    #[error("{}: invalid header or comment: {reason}", file.display())]
    BadHeader {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

impl RecordingError {
    /// The file the error is about.
    #[must_use]
    pub fn file(&self) -> &Path {
        match self {
            Self::Open { file, .. }
            | Self::MissingFile { file }
            | Self::Read { file, .. }
            | Self::LineTooLong { file, .. }
            | Self::NoHeader { file, .. }
            | Self::HeaderNotUtf8 { file, .. }
            | Self::EmptyColumnName { file, .. }
            | Self::MissingColumn { file, .. }
            | Self::DuplicateColumn { file, .. }
            | Self::TooFewFields { file, .. }
            | Self::TooManyFields { file, .. }
            | Self::NotANumber { file, .. }
            | Self::NotFinite { file, .. }
            | Self::BlankField { file, .. }
            | Self::OutOfBounds { file, .. }
            | Self::TimeNotIncreasing { file, .. }
            | Self::TimeOutOfRange { file, .. }
            | Self::Implausible { file, .. }
            | Self::Write { file, .. }
            | Self::WrongRowLength { file, .. }
            | Self::BadValue { file, .. }
            | Self::BadHeader { file, .. } => file,
        }
    }

    /// The 1-based line, if the error is about one line.
    #[must_use]
    pub fn line(&self) -> Option<u64> {
        match self {
            Self::Read { line, .. }
            | Self::LineTooLong { line, .. }
            | Self::NoHeader { line, .. }
            | Self::HeaderNotUtf8 { line, .. }
            | Self::EmptyColumnName { line, .. }
            | Self::MissingColumn { line, .. }
            | Self::DuplicateColumn { line, .. }
            | Self::TooFewFields { line, .. }
            | Self::TooManyFields { line, .. }
            | Self::NotANumber { line, .. }
            | Self::NotFinite { line, .. }
            | Self::BlankField { line, .. }
            | Self::OutOfBounds { line, .. }
            | Self::TimeNotIncreasing { line, .. }
            | Self::TimeOutOfRange { line, .. }
            | Self::Implausible { line, .. }
            | Self::WrongRowLength { line, .. }
            | Self::BadValue { line, .. } => Some(*line),
            Self::Open { .. } | Self::MissingFile { .. } | Self::Write { .. } | Self::BadHeader { .. } => {
                None
            }
        }
    }

    /// The column (header name), if the error is about one column.
    #[must_use]
    pub fn column(&self) -> Option<&str> {
        match self {
            Self::MissingColumn { column, .. }
            | Self::DuplicateColumn { column, .. }
            | Self::TooFewFields { column, .. }
            | Self::NotANumber { column, .. }
            | Self::NotFinite { column, .. }
            | Self::BlankField { column, .. }
            | Self::OutOfBounds { column, .. }
            | Self::TimeNotIncreasing { column, .. }
            | Self::TimeOutOfRange { column, .. }
            | Self::Implausible { column, .. }
            | Self::BadValue { column, .. } => Some(column),
            _ => None,
        }
    }
}

/// Field text for an error message: lossy UTF-8, cut to [`MAX_ERROR_TEXT`] bytes.
pub(crate) fn error_text(bytes: &[u8]) -> String {
    let cut = &bytes[..bytes.len().min(MAX_ERROR_TEXT)];
    let mut s = String::from_utf8_lossy(cut).into_owned();
    if bytes.len() > MAX_ERROR_TEXT {
        s.push('…');
    }
    s
}
