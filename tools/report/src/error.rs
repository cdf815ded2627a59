//! The one error type of the report. Every variant about an input names the
//! file; content errors also name the 1-based physical line and the column.

use std::path::PathBuf;

/// An error while reading the run and truth files or writing the report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A numeric input file is malformed (from the project's CSV engine; the
    /// message names file, line and column).
    #[error(transparent)]
    Recording(#[from] recording::RecordingError),
    /// A file could not be opened or read.
    #[error("{}: cannot read: {source}", file.display())]
    Open {
        /// The file.
        file: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file has no header line (it is empty or holds only comments).
    #[error("{}: no header line (the file is empty)", file.display())]
    NoHeader {
        /// The file.
        file: PathBuf,
    },
    /// The file has a header but no data row.
    #[error("{}: no data rows", file.display())]
    NoRows {
        /// The file.
        file: PathBuf,
    },
    /// A header field is empty or a name appears twice.
    #[error("{}:{line}: header: {reason}", file.display())]
    BadHeader {
        /// The file.
        file: PathBuf,
        /// The header line.
        line: u64,
        /// What is wrong.
        reason: String,
    },
    /// A column the report needs is not in the header.
    #[error("{}:{line}: column {column}: required column is missing from the header", file.display())]
    MissingColumn {
        /// The file.
        file: PathBuf,
        /// The header line.
        line: u64,
        /// The missing column.
        column: String,
    },
    /// A row has a different number of fields from the header.
    #[error("{}:{line}: row has {found} fields, header has {expected}", file.display())]
    FieldCount {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// Number of header columns.
        expected: usize,
        /// Number of fields in the row.
        found: usize,
    },
    /// A field the report uses is blank, not a number, or not finite.
    #[error("{}:{line}: column {column}: {text:?} is not a finite number", file.display())]
    NotANumber {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// The column.
        column: String,
        /// The field text (cut to 64 bytes).
        text: String,
    },
    /// `t_s` is not strictly greater than on the previous row.
    #[error("{}:{line}: column t_s: time {time} is not after the previous row's {previous}", file.display())]
    TimeNotIncreasing {
        /// The file.
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// Time on the previous row \[s\].
        previous: f64,
        /// Time on this row \[s\].
        time: f64,
    },
    /// A row's time lies outside the span of the reference (truth) file, so
    /// the truth cannot be interpolated there (no extrapolation, by design).
    #[error(
        "{}:{line}: column t_s: time {time} s is outside the span [{start}, {end}] s of {}",
        file.display(),
        reference.display()
    )]
    OutsideTruthSpan {
        /// The file whose row is outside (nav.csv or estimates.csv).
        file: PathBuf,
        /// The row's line.
        line: u64,
        /// The row's time \[s\].
        time: f64,
        /// The truth file.
        reference: PathBuf,
        /// First truth time \[s\].
        start: f64,
        /// Last truth time \[s\].
        end: f64,
    },
    /// The reference σ of a relative-σ curve is zero, negative or not finite.
    #[error("{}: column {column}: reference sigma {value} is not positive", file.display())]
    BadReferenceSigma {
        /// The file the σ comes from (estimates.csv), or the options.
        file: PathBuf,
        /// The σ column.
        column: String,
        /// The offending value.
        value: f64,
    },
    /// A user window in [`crate::ReportOptions`] is invalid.
    #[error("window {name:?} [{t0_s}, {t1_s}] s: {reason}")]
    BadWindow {
        /// The window's name.
        name: String,
        /// Start \[s\].
        t0_s: f64,
        /// End \[s\].
        t1_s: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// An output file could not be written.
    #[error("{}: cannot write: {source}", file.display())]
    Write {
        /// The file.
        file: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The summary could not be serialised.
    #[error("{}: cannot write JSON: {source}", file.display())]
    Json {
        /// The file.
        file: PathBuf,
        /// The serde_json error.
        source: serde_json::Error,
    },
    /// Drawing a plot failed.
    #[error("{}: cannot draw the plot: {message}", file.display())]
    Plot {
        /// The PNG file.
        file: PathBuf,
        /// The plotting backend's message.
        message: String,
    },
}
