//! The error type of the binary format. Every variant names the file; every
//! content error names the 0-based record index and the byte offset in the
//! file where the fault is, so a damaged recording can be inspected with a hex
//! dump. `anyhow` takes it as is (it is `std::error::Error + Send + Sync`).

use std::path::{Path, PathBuf};

use super::header::StreamKind;

/// An error while opening, reading or writing a binary recording file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BinaryError {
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
    /// Reading failed part-way (an OS error, not a short file).
    #[error("{}: byte {offset}: read error: {source}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// Offset where the failed read started.
        offset: u64,
        /// The OS error.
        source: std::io::Error,
    },
    /// Writing failed.
    #[error("{}: write error: {source}", file.display())]
    Write {
        /// The file.
        file: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file does not start with the magic bytes (not a `.sinsrec` file).
    #[error("{}: not a sinsrec file (magic bytes {found:02x?}, expected {expected:02x?})", file.display())]
    BadMagic {
        /// The file.
        file: PathBuf,
        /// The first bytes found (fewer than 8 if the file is shorter).
        found: Vec<u8>,
        /// The magic bytes of the format.
        expected: [u8; 8],
    },
    /// The major format version is not one this reader knows.
    #[error(
        "{}: format version {found_major}.{found_minor} is not supported (this reader reads {supported_major}.x, up to {supported_major}.{supported_minor} fully)",
        file.display()
    )]
    UnsupportedVersion {
        /// The file.
        file: PathBuf,
        /// Major version in the file.
        found_major: u16,
        /// Minor version in the file.
        found_minor: u16,
        /// The major version this reader reads.
        supported_major: u16,
        /// The newest minor version this reader knows.
        supported_minor: u16,
    },
    /// The header is inconsistent (length out of range, bad field, CRC).
    #[error("{}: byte {offset}: corrupt header: {reason}", file.display())]
    BadHeader {
        /// The file.
        file: PathBuf,
        /// Offset of the faulty header field.
        offset: u64,
        /// What is wrong.
        reason: String,
    },
    /// The file holds another stream than the reader expects (e.g. GNSS records
    /// opened with the IMU reader), or an unknown stream kind.
    #[error("{}: stream kind {found} in the header, expected {expected}", file.display())]
    WrongKind {
        /// The file.
        file: PathBuf,
        /// The kind the reader reads.
        expected: StreamKind,
        /// The kind code found.
        found: u16,
    },
    /// The record size in the header is not the size of this kind's record.
    #[error("{}: record size {found} bytes in the header, {} records are {expected} bytes", file.display(), kind.name())]
    WrongRecordSize {
        /// The file.
        file: PathBuf,
        /// The stream kind.
        kind: StreamKind,
        /// The size this reader knows.
        expected: u16,
        /// The size in the header.
        found: u16,
    },
    /// The header's field-list hash is not that of this kind's field list:
    /// the record layout differs although the size matches.
    #[error("{}: field list hash {found:#010x} in the header, {} layout is {expected:#010x}", file.display(), kind.name())]
    WrongFieldList {
        /// The file.
        file: PathBuf,
        /// The stream kind.
        kind: StreamKind,
        /// Hash of this reader's field list.
        expected: u32,
        /// Hash in the header.
        found: u32,
    },
    /// A block announces more records than the header's block size allows.
    #[error("{}: record {record} (byte {offset}): block announces {count} records, at most {max} allowed", file.display())]
    BadBlockCount {
        /// The file.
        file: PathBuf,
        /// Index of the block's first record.
        record: u64,
        /// Offset of the block's count field.
        offset: u64,
        /// The count found.
        count: u32,
        /// The header's records per block.
        max: u32,
    },
    /// A block's CRC-32 does not match its content: its records are not
    /// yielded (none of them can be trusted); the blocks before were.
    #[error(
        "{}: record {record} (byte {offset}): CRC mismatch in block {block} (stored {stored:#010x}, computed {computed:#010x})",
        file.display()
    )]
    CrcMismatch {
        /// The file.
        file: PathBuf,
        /// 0-based block index.
        block: u64,
        /// Index of the block's first record.
        record: u64,
        /// Offset of the block (its count field).
        offset: u64,
        /// CRC stored in the file.
        stored: u32,
        /// CRC of the bytes read.
        computed: u32,
    },
    /// The file ends inside a block, or without the end marker that
    /// `finish()` writes (the writer died): the records of the complete
    /// blocks before were yielded.
    #[error("{}: record {record} (byte {offset}): truncated: {reason}", file.display())]
    Truncated {
        /// The file.
        file: PathBuf,
        /// Index of the first record not read.
        record: u64,
        /// Offset where the file ends short.
        offset: u64,
        /// What was expected there.
        reason: &'static str,
    },
    /// The end marker's record count is not the number of records read.
    #[error("{}: byte {offset}: end marker says {stated} records, the file holds {found}", file.display())]
    CountMismatch {
        /// The file.
        file: PathBuf,
        /// Offset of the end marker.
        offset: u64,
        /// Count in the end marker.
        stated: u64,
        /// Records read.
        found: u64,
    },
    /// Bytes follow the end marker.
    #[error("{}: byte {offset}: data after the end marker", file.display())]
    TrailingData {
        /// The file.
        file: PathBuf,
        /// Offset of the first extra byte.
        offset: u64,
    },
    /// A required field is NaN or infinite, or an optional one is infinite.
    #[error("{}: record {record} (byte {offset}): field {field}: {value} is not finite", file.display())]
    NotFinite {
        /// The file.
        file: PathBuf,
        /// 0-based record index.
        record: u64,
        /// Offset of the field.
        offset: u64,
        /// Field name (the CSV column name).
        field: &'static str,
        /// The value read.
        value: f64,
    },
    /// A GNSS presence flag disagrees with its σ field (flag set and NaN, or
    /// flag clear and a number).
    #[error("{}: record {record} (byte {offset}): field {field}: presence flag disagrees with the value {value}", file.display())]
    FlagMismatch {
        /// The file.
        file: PathBuf,
        /// 0-based record index.
        record: u64,
        /// Offset of the flags field.
        offset: u64,
        /// The optional field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// `t_s` is not strictly greater than on the previous record.
    #[error("{}: record {record} (byte {offset}): field t_s: time {time} is not after the previous record's {previous}", file.display())]
    TimeNotIncreasing {
        /// The file.
        file: PathBuf,
        /// 0-based record index.
        record: u64,
        /// Offset of the record.
        offset: u64,
        /// Time on the previous record \[s\].
        previous: f64,
        /// Time on this record \[s\].
        time: f64,
    },
    /// A writer was given NaN/inf in a required field, ±inf in an optional
    /// one, or a time not after the previous row's: refused at the source.
    #[error("{}: record {record}: field {field}: refusing to write {value} ({reason})", file.display())]
    BadValue {
        /// The file.
        file: PathBuf,
        /// Index the record would have had.
        record: u64,
        /// The field.
        field: &'static str,
        /// The refused value.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A writer was given creation info that does not fit the header.
    #[error("{}: invalid header content: {reason}", file.display())]
    BadCreationInfo {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

impl BinaryError {
    /// The file the error is about.
    #[must_use]
    pub fn file(&self) -> &Path {
        match self {
            Self::Open { file, .. }
            | Self::MissingFile { file }
            | Self::Read { file, .. }
            | Self::Write { file, .. }
            | Self::BadMagic { file, .. }
            | Self::UnsupportedVersion { file, .. }
            | Self::BadHeader { file, .. }
            | Self::WrongKind { file, .. }
            | Self::WrongRecordSize { file, .. }
            | Self::WrongFieldList { file, .. }
            | Self::BadBlockCount { file, .. }
            | Self::CrcMismatch { file, .. }
            | Self::Truncated { file, .. }
            | Self::CountMismatch { file, .. }
            | Self::TrailingData { file, .. }
            | Self::NotFinite { file, .. }
            | Self::FlagMismatch { file, .. }
            | Self::TimeNotIncreasing { file, .. }
            | Self::BadValue { file, .. }
            | Self::BadCreationInfo { file, .. } => file,
        }
    }

    /// The 0-based index of the record at fault, if the error is about one
    /// (for a block error: the block's first record).
    #[must_use]
    pub fn record(&self) -> Option<u64> {
        match self {
            Self::BadBlockCount { record, .. }
            | Self::CrcMismatch { record, .. }
            | Self::Truncated { record, .. }
            | Self::NotFinite { record, .. }
            | Self::FlagMismatch { record, .. }
            | Self::TimeNotIncreasing { record, .. }
            | Self::BadValue { record, .. } => Some(*record),
            _ => None,
        }
    }

    /// The byte offset in the file where the fault is, if known.
    #[must_use]
    pub fn offset(&self) -> Option<u64> {
        match self {
            Self::Read { offset, .. }
            | Self::BadHeader { offset, .. }
            | Self::BadBlockCount { offset, .. }
            | Self::CrcMismatch { offset, .. }
            | Self::Truncated { offset, .. }
            | Self::CountMismatch { offset, .. }
            | Self::TrailingData { offset, .. }
            | Self::NotFinite { offset, .. }
            | Self::FlagMismatch { offset, .. }
            | Self::TimeNotIncreasing { offset, .. } => Some(*offset),
            _ => None,
        }
    }
}
