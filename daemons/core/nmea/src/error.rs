//! Typed decoding errors. Every error says what was wrong and, for a field, which
//! sentence and which field (by its name in IEC 61162-1), so a log line is enough
//! to find the culprit. [`ErrorKind`] is the field-less class used for counting.

use thiserror::Error;

/// Why a line did not decode into a sentence.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum Error {
    /// The line is empty (after stripping the line end).
    #[error("empty line")]
    Empty,
    /// Bytes before the start delimiter `$` (or the tag block's `\`), e.g. line noise
    /// or the tail of a sentence whose line end was lost. Counted; the sentence after
    /// them is still decoded when it is complete.
    #[error("{0} garbage byte(s) before the start delimiter")]
    Garbage(usize),
    /// No `$` start delimiter at all.
    #[error("no `$` start delimiter")]
    NoStart,
    /// The sentence from `$` to the checksum is longer than the reader's limit
    /// (`max`, [`crate::frame::ReadOptions::max_len`]) or, when writing, than the
    /// standard's 80 (82 with `<CR><LF>`, IEC 61162-1 §7.3.1); or the line
    /// overflowed the splitter. Lengths count from `$` to the last checksum digit.
    #[error("sentence of {len} characters ($ to checksum) is longer than the {max} allowed")]
    TooLong {
        /// Its length.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// A byte outside printable ASCII (0x20..=0x7E) inside the sentence.
    #[error("byte 0x{byte:02X} at position {pos} is not printable ASCII")]
    NotPrintable {
        /// The byte.
        byte: u8,
        /// Its 0-based position in the sentence.
        pos: usize,
    },
    /// No `*hh` checksum: this codec requires it on every sentence.
    #[error("no checksum (`*hh` is mandatory)")]
    NoChecksum,
    /// The two characters after `*` are not hexadecimal digits.
    #[error("checksum field {0:?} is not two hexadecimal digits")]
    BadChecksumDigits(String),
    /// The checksum does not match the XOR of the characters between `$` and `*`.
    #[error("checksum mismatch: sentence says {stated:02X}, computed {computed:02X}")]
    ChecksumMismatch {
        /// The value after `*`.
        stated: u8,
        /// The XOR of the sentence body.
        computed: u8,
    },
    /// The address field is not a 2-character talker + 3-letter formatter, nor a
    /// proprietary `P…` address.
    #[error("address field {0:?} is neither talker + formatter (e.g. GPGGA) nor proprietary (P…)")]
    BadAddress(String),
    /// A tag block (`\…*hh\`) that is malformed: no closing `\`, no checksum, a bad
    /// checksum, an unknown or repeated parameter code, or a bad value.
    #[error("tag block: {0}")]
    TagBlock(String),
    /// A sentence formatter this codec does not decode (not an error of the line:
    /// counted separately, never logged as malformed).
    #[error("unsupported sentence {0}")]
    Unsupported(String),
    /// Too few or too many fields for the sentence.
    #[error("{sentence}: {found} data fields, expected {expected}")]
    FieldCount {
        /// Sentence formatter, e.g. `GGA`.
        sentence: &'static str,
        /// What the sentence has.
        found: usize,
        /// What the formatter needs (e.g. "14", "11 to 13").
        expected: &'static str,
    },
    /// A field whose text is not valid for it.
    #[error("{sentence} field {index} ({field}): {text:?} {why}")]
    Field {
        /// Sentence formatter, e.g. `GGA`.
        sentence: &'static str,
        /// 1-based field number after the address (IEC 61162-1 numbering).
        index: usize,
        /// The field's name, e.g. `latitude`.
        field: &'static str,
        /// The offending text.
        text: String,
        /// What is wrong, e.g. "is not a number".
        why: &'static str,
    },
}

/// The class of an [`Error`], for counters and rate-limited logs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ErrorKind {
    /// [`Error::Empty`].
    Empty,
    /// [`Error::Garbage`].
    Garbage,
    /// [`Error::NoStart`].
    NoStart,
    /// [`Error::TooLong`].
    TooLong,
    /// [`Error::NotPrintable`].
    NotPrintable,
    /// [`Error::NoChecksum`].
    NoChecksum,
    /// [`Error::BadChecksumDigits`].
    BadChecksumDigits,
    /// [`Error::ChecksumMismatch`].
    ChecksumMismatch,
    /// [`Error::BadAddress`].
    BadAddress,
    /// [`Error::TagBlock`].
    TagBlock,
    /// [`Error::Unsupported`].
    Unsupported,
    /// [`Error::FieldCount`].
    FieldCount,
    /// [`Error::Field`].
    Field,
}

impl ErrorKind {
    /// Every kind, in counter order.
    pub const ALL: [ErrorKind; 13] = [
        ErrorKind::Empty,
        ErrorKind::Garbage,
        ErrorKind::NoStart,
        ErrorKind::TooLong,
        ErrorKind::NotPrintable,
        ErrorKind::NoChecksum,
        ErrorKind::BadChecksumDigits,
        ErrorKind::ChecksumMismatch,
        ErrorKind::BadAddress,
        ErrorKind::TagBlock,
        ErrorKind::Unsupported,
        ErrorKind::FieldCount,
        ErrorKind::Field,
    ];
    /// Number of kinds.
    pub const COUNT: usize = Self::ALL.len();

    /// Index into a counter array.
    #[must_use]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Short name for logs and reports.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            ErrorKind::Empty => "empty",
            ErrorKind::Garbage => "garbage",
            ErrorKind::NoStart => "no_start",
            ErrorKind::TooLong => "too_long",
            ErrorKind::NotPrintable => "not_printable",
            ErrorKind::NoChecksum => "no_checksum",
            ErrorKind::BadChecksumDigits => "bad_checksum_digits",
            ErrorKind::ChecksumMismatch => "checksum_mismatch",
            ErrorKind::BadAddress => "bad_address",
            ErrorKind::TagBlock => "tag_block",
            ErrorKind::Unsupported => "unsupported",
            ErrorKind::FieldCount => "field_count",
            ErrorKind::Field => "field",
        }
    }
}

impl Error {
    /// The class of this error.
    #[must_use]
    pub const fn kind(&self) -> ErrorKind {
        match self {
            Error::Empty => ErrorKind::Empty,
            Error::Garbage(_) => ErrorKind::Garbage,
            Error::NoStart => ErrorKind::NoStart,
            Error::TooLong { .. } => ErrorKind::TooLong,
            Error::NotPrintable { .. } => ErrorKind::NotPrintable,
            Error::NoChecksum => ErrorKind::NoChecksum,
            Error::BadChecksumDigits(_) => ErrorKind::BadChecksumDigits,
            Error::ChecksumMismatch { .. } => ErrorKind::ChecksumMismatch,
            Error::BadAddress(_) => ErrorKind::BadAddress,
            Error::TagBlock(_) => ErrorKind::TagBlock,
            Error::Unsupported(_) => ErrorKind::Unsupported,
            Error::FieldCount { .. } => ErrorKind::FieldCount,
            Error::Field { .. } => ErrorKind::Field,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_index_their_position_in_all() {
        for (i, k) in ErrorKind::ALL.iter().enumerate() {
            assert_eq!(k.index(), i, "{k:?}");
        }
    }
}
