//! Why bytes did not make a frame.

/// The kinds of frame errors (one counter each in [`crate::Counters`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// Bytes before a sync word (one error per run of skipped bytes).
    Garbage,
    /// A sync word followed by a version this decoder does not know.
    UnknownVersion,
    /// A sync word followed by a length that is not the version's frame length.
    BadLength,
    /// A complete frame whose CRC-32 does not match.
    BadCrc,
    /// A frame cut short: the end of a datagram or of the stream inside a frame.
    Truncated,
}

impl ErrorKind {
    /// Number of kinds.
    pub const COUNT: usize = 5;
    /// Every kind, in counter order.
    pub const ALL: [Self; Self::COUNT] =
        [Self::Garbage, Self::UnknownVersion, Self::BadLength, Self::BadCrc, Self::Truncated];

    /// Index of the kind's counter.
    #[must_use]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// A short name for logs and reports.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Garbage => "garbage",
            Self::UnknownVersion => "unknown_version",
            Self::BadLength => "bad_length",
            Self::BadCrc => "bad_crc",
            Self::Truncated => "truncated",
        }
    }
}

/// One frame error, with what was seen.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// Bytes skipped while looking for a sync word.
    #[error("{skipped} byte(s) of garbage before a sync word")]
    Garbage {
        /// How many bytes were skipped.
        skipped: usize,
    },
    /// Unknown version byte.
    #[error("frame version {version} is not supported (this decoder reads version {})", crate::VERSION)]
    UnknownVersion {
        /// The version byte.
        version: u8,
    },
    /// Wrong length byte.
    #[error("frame length {length} is not the {} bytes of version {}", crate::FRAME_LEN, crate::VERSION)]
    BadLength {
        /// The length byte.
        length: u8,
    },
    /// CRC mismatch.
    #[error("CRC-32 mismatch: frame says {stated:#010x}, bytes give {computed:#010x}")]
    BadCrc {
        /// The CRC in the frame.
        stated: u32,
        /// The CRC of the frame's bytes.
        computed: u32,
    },
    /// Too few bytes.
    #[error("frame truncated: {have} of {} bytes", crate::FRAME_LEN)]
    Truncated {
        /// Bytes present.
        have: usize,
    },
}

impl FrameError {
    /// The error's kind.
    #[must_use]
    pub const fn kind(&self) -> ErrorKind {
        match self {
            Self::Garbage { .. } => ErrorKind::Garbage,
            Self::UnknownVersion { .. } => ErrorKind::UnknownVersion,
            Self::BadLength { .. } => ErrorKind::BadLength,
            Self::BadCrc { .. } => ErrorKind::BadCrc,
            Self::Truncated { .. } => ErrorKind::Truncated,
        }
    }
}
