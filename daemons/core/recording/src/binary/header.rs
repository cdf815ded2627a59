//! The file header: magic, format version, record layout, creation info.
//! Byte-by-byte layout in `docs/formats.md`, section "Binary recording".
//!
//! ```text
//! off len field
//!   0   8 magic 89 53 49 4E 53 52 45 43 ("\x89SINSREC")
//!   8   2 major version (u16)      10  2 minor version (u16)
//!  12   4 header length H (u32, bytes, includes the CRC at the end)
//!  16   2 stream kind (u16)        18  2 record size (u16, bytes)
//!  20   4 field-list hash (u32)    24  4 records per block (u32)
//!  28   4 reserved (u32, 0; ignored by readers)
//!  32   … optional fields: u16 tag, u16 length, bytes (unknown tags skipped)
//! H-4   4 CRC-32 of bytes 0..H-4
//! ```
//! All integers little-endian. Major, minor and H come first so that any
//! future major version can still be identified and refused by name.

use std::io::Read;
use std::path::Path;

use super::error::BinaryError;

/// Magic bytes: a non-ASCII first byte (so the file is never taken for text,
/// as in PNG) then `SINSREC`.
pub const MAGIC: [u8; 8] = [0x89, b'S', b'I', b'N', b'S', b'R', b'E', b'C'];
/// Major version written and read: a reader refuses any other major.
pub const VERSION_MAJOR: u16 = 1;
/// Minor version written. A reader accepts a newer minor of its major (a minor
/// may only add optional header fields and define reserved flag bits; record
/// layouts are fixed by the major). 1.1: GNSS flag bit 2, `vu_mps` not given.
pub const VERSION_MINOR: u16 = 1;
/// Size of the fixed part of the header (before the optional fields).
pub const FIXED_HEADER_BYTES: usize = 32;
/// Largest header accepted (bounds the allocation a corrupt length can cause).
pub const MAX_HEADER_BYTES: u32 = 64 * 1024;
/// Largest records-per-block accepted (bounds the block buffer: 64 Ki × 88 B).
pub const MAX_BLOCK_RECORDS: u32 = 65_536;
/// Records per block written by default: 4096 IMU records (229 KiB, 41 s at
/// 100 Hz) make the CRC and block framing cost < 0.2 % of the data.
pub const DEFAULT_BLOCK_RECORDS: u32 = 4096;

/// Optional-field tag: the writing tool and its version (UTF-8).
pub const TAG_TOOL: u16 = 1;
/// Optional-field tag: where the data came from (UTF-8, e.g. a scenario file).
pub const TAG_SOURCE: u16 = 2;
/// Optional-field tag: creation time, u64 seconds since the Unix epoch.
pub const TAG_CREATED_UNIX_S: u16 = 3;

/// The stream a file holds (one stream per file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StreamKind {
    /// IMU increments ([`crate::ImuRow`]).
    Imu,
    /// GNSS fixes ([`crate::GnssRow`]).
    Gnss,
    /// Water-speed log ([`crate::LogRow`]).
    Log,
}

impl StreamKind {
    /// The code in the header.
    #[must_use]
    pub const fn code(self) -> u16 {
        match self {
            Self::Imu => 1,
            Self::Gnss => 2,
            Self::Log => 3,
        }
    }

    /// The kind of a header code, `None` if unknown.
    #[must_use]
    pub const fn from_code(code: u16) -> Option<Self> {
        match code {
            1 => Some(Self::Imu),
            2 => Some(Self::Gnss),
            3 => Some(Self::Log),
            _ => None,
        }
    }

    /// A lower-case name for messages.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Imu => "imu",
            Self::Gnss => "gnss",
            Self::Log => "log",
        }
    }

    /// The file name inside a recording directory (`imu.sinsrec`, …).
    #[must_use]
    pub const fn file_name(self) -> &'static str {
        match self {
            Self::Imu => "imu.sinsrec",
            Self::Gnss => "gnss.sinsrec",
            Self::Log => "log.sinsrec",
        }
    }
}

impl std::fmt::Display for StreamKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.name(), self.code())
    }
}

/// Creation info a writer puts in the header (all optional).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CreationInfo {
    /// Writing tool and version, e.g. `sinsctl 0.1.0`.
    pub tool: Option<String>,
    /// Origin of the data, e.g. `sim scenarios/paper.toml` or `csv rec/imu.csv`.
    pub source: Option<String>,
    /// Creation time, seconds since the Unix epoch.
    pub created_unix_s: Option<u64>,
}

impl CreationInfo {
    /// `tool` = this crate's name and version, creation time = now.
    #[must_use]
    pub fn now(source: impl Into<String>) -> Self {
        let created =
            std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).ok().map(|d| d.as_secs());
        Self {
            tool: Some(format!("{} {}", env!("CARGO_PKG_NAME"), env!("CARGO_PKG_VERSION"))),
            source: Some(source.into()),
            created_unix_s: created,
        }
    }
}

/// A decoded header.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// Major format version.
    pub major: u16,
    /// Minor format version.
    pub minor: u16,
    /// The stream.
    pub kind: StreamKind,
    /// Bytes per record.
    pub record_size: u16,
    /// CRC-32 of the field-list text of the layout (see [`super::BinaryKind::FIELD_LIST`]).
    pub field_hash: u32,
    /// Most records in one block.
    pub block_records: u32,
    /// Creation info found.
    pub info: CreationInfo,
    /// Optional fields with tags this reader does not know (tag, bytes).
    pub unknown_fields: Vec<(u16, Vec<u8>)>,
    /// Total header length in bytes (where the first block starts).
    pub len: u32,
}

/// Encodes a header for a writer.
pub(crate) fn encode(
    file: &Path,
    kind: StreamKind,
    record_size: u16,
    field_hash: u32,
    block_records: u32,
    info: &CreationInfo,
) -> Result<Vec<u8>, BinaryError> {
    let mut h = Vec::with_capacity(128);
    h.extend_from_slice(&MAGIC);
    h.extend_from_slice(&VERSION_MAJOR.to_le_bytes());
    h.extend_from_slice(&VERSION_MINOR.to_le_bytes());
    h.extend_from_slice(&0u32.to_le_bytes()); // length, patched below
    h.extend_from_slice(&kind.code().to_le_bytes());
    h.extend_from_slice(&record_size.to_le_bytes());
    h.extend_from_slice(&field_hash.to_le_bytes());
    h.extend_from_slice(&block_records.to_le_bytes());
    h.extend_from_slice(&0u32.to_le_bytes());
    let mut tlv = |tag: u16, bytes: &[u8]| -> Result<(), BinaryError> {
        let len = u16::try_from(bytes.len()).map_err(|_| BinaryError::BadCreationInfo {
            file: file.to_path_buf(),
            reason: format!("optional field {tag} is {} bytes, at most 65535", bytes.len()),
        })?;
        h.extend_from_slice(&tag.to_le_bytes());
        h.extend_from_slice(&len.to_le_bytes());
        h.extend_from_slice(bytes);
        Ok(())
    };
    if let Some(t) = &info.tool {
        tlv(TAG_TOOL, t.as_bytes())?;
    }
    if let Some(s) = &info.source {
        tlv(TAG_SOURCE, s.as_bytes())?;
    }
    if let Some(c) = info.created_unix_s {
        tlv(TAG_CREATED_UNIX_S, &c.to_le_bytes())?;
    }
    let total = h.len() + 4;
    let len = u32::try_from(total).ok().filter(|&l| l <= MAX_HEADER_BYTES).ok_or_else(|| {
        BinaryError::BadCreationInfo {
            file: file.to_path_buf(),
            reason: format!("header would be {total} bytes, at most {MAX_HEADER_BYTES}"),
        }
    })?;
    h[12..16].copy_from_slice(&len.to_le_bytes());
    let crc = crc32fast::hash(&h);
    h.extend_from_slice(&crc.to_le_bytes());
    Ok(h)
}

pub(crate) fn u16_at(b: &[u8], at: usize) -> u16 {
    let mut a = [0u8; 2];
    a.copy_from_slice(&b[at..at + 2]);
    u16::from_le_bytes(a)
}

pub(crate) fn u32_at(b: &[u8], at: usize) -> u32 {
    let mut a = [0u8; 4];
    a.copy_from_slice(&b[at..at + 4]);
    u32::from_le_bytes(a)
}

pub(crate) fn u64_at(b: &[u8], at: usize) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[at..at + 8]);
    u64::from_le_bytes(a)
}

/// Reads as many bytes as the source has, up to `buf.len()`; returns the count
/// (short only at the end of the input).
pub(crate) fn read_full<R: Read>(r: &mut R, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

/// Reads and checks the header. The checks are in the order that gives the
/// most useful message: magic, major version, length, CRC, then the fields.
pub(crate) fn read<R: Read>(file: &Path, r: &mut R) -> Result<Header, BinaryError> {
    let read_err = |offset: u64| move |source| BinaryError::Read { file: file.to_path_buf(), offset, source };
    let bad = |offset: usize, reason: String| BinaryError::BadHeader {
        file: file.to_path_buf(),
        offset: offset as u64,
        reason,
    };
    let mut pre = [0u8; 16];
    let n = read_full(r, &mut pre).map_err(read_err(0))?;
    if n < 8 || pre[..8] != MAGIC {
        return Err(BinaryError::BadMagic {
            file: file.to_path_buf(),
            found: pre[..n.min(8)].to_vec(),
            expected: MAGIC,
        });
    }
    if n < 16 {
        return Err(BinaryError::Truncated {
            file: file.to_path_buf(),
            record: 0,
            offset: n as u64,
            reason: "the file ends inside the header",
        });
    }
    let (major, minor) = (u16_at(&pre, 8), u16_at(&pre, 10));
    if major != VERSION_MAJOR {
        return Err(BinaryError::UnsupportedVersion {
            file: file.to_path_buf(),
            found_major: major,
            found_minor: minor,
            supported_major: VERSION_MAJOR,
            supported_minor: VERSION_MINOR,
        });
    }
    let len = u32_at(&pre, 12);
    let min = FIXED_HEADER_BYTES as u32 + 4;
    if !(min..=MAX_HEADER_BYTES).contains(&len) {
        return Err(bad(12, format!("header length {len} outside {min}..={MAX_HEADER_BYTES}")));
    }
    let mut h = vec![0u8; len as usize];
    h[..16].copy_from_slice(&pre);
    let got = read_full(r, &mut h[16..]).map_err(read_err(16))?;
    if got < h.len() - 16 {
        return Err(BinaryError::Truncated {
            file: file.to_path_buf(),
            record: 0,
            offset: (16 + got) as u64,
            reason: "the file ends inside the header",
        });
    }
    let body = h.len() - 4;
    let stored = u32_at(&h, body);
    let computed = crc32fast::hash(&h[..body]);
    if stored != computed {
        return Err(bad(
            body,
            format!("header CRC mismatch (stored {stored:#010x}, computed {computed:#010x})"),
        ));
    }
    let code = u16_at(&h, 16);
    let kind = StreamKind::from_code(code).ok_or_else(|| bad(16, format!("unknown stream kind {code}")))?;
    let record_size = u16_at(&h, 18);
    let field_hash = u32_at(&h, 20);
    let block_records = u32_at(&h, 24);
    if !(1..=MAX_BLOCK_RECORDS).contains(&block_records) {
        return Err(bad(24, format!("records per block {block_records} outside 1..={MAX_BLOCK_RECORDS}")));
    }
    let mut info = CreationInfo::default();
    let mut unknown_fields = Vec::new();
    let mut at = FIXED_HEADER_BYTES;
    while at < body {
        if at + 4 > body {
            return Err(bad(at, "optional field header runs past the header end".to_owned()));
        }
        let tag = u16_at(&h, at);
        let flen = usize::from(u16_at(&h, at + 2));
        let start = at + 4;
        if start + flen > body {
            return Err(bad(at, format!("optional field {tag} ({flen} bytes) runs past the header end")));
        }
        let bytes = &h[start..start + flen];
        let text = || {
            String::from_utf8(bytes.to_vec())
                .map_err(|_| bad(start, format!("optional field {tag} is not UTF-8")))
        };
        match tag {
            TAG_TOOL => info.tool = Some(text()?),
            TAG_SOURCE => info.source = Some(text()?),
            TAG_CREATED_UNIX_S if flen == 8 => info.created_unix_s = Some(u64_at(bytes, 0)),
            TAG_CREATED_UNIX_S => return Err(bad(start, format!("creation time is {flen} bytes, not 8"))),
            _ => unknown_fields.push((tag, bytes.to_vec())),
        }
        at = start + flen;
    }
    Ok(Header { major, minor, kind, record_size, field_hash, block_records, info, unknown_fields, len })
}
