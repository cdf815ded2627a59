//! Block reader: one `read` per block into a reused buffer, the block's CRC
//! checked before any of its records is yielded, then records decoded in place
//! (no allocation per record). Yields the same row structs as the CSV readers.

use std::fs::File;
use std::io::Read;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use super::error::BinaryError;
use super::header::{self, Header, read_full, u32_at, u64_at};
use super::layout::{BinaryKind, FaultKind, field_hash};
use crate::records::{GnssRow, ImuRow, LogRow};

/// Streaming reader of one `.sinsrec` stream: an `Iterator` of
/// `Result<Row, BinaryError>`.
///
/// It stops at the first error; the rows it yielded before stay valid. A
/// damaged block yields none of its records (they cannot be trusted) but all
/// the blocks before it were yielded, so a torn file loses at most one block.
#[derive(Debug)]
pub struct BinaryReader<K, R = File> {
    src: R,
    file: PathBuf,
    header: Header,
    /// The current block's records, CRC-checked (plus its CRC at the end).
    buf: Vec<u8>,
    /// Records in the current block, and the next one to yield.
    n: usize,
    pos: usize,
    /// File offset of the current block's count field.
    block_offset: u64,
    /// File offset of the next unread byte.
    next_offset: u64,
    /// Index of the next record to yield.
    record: u64,
    /// Index of the next block to read.
    block: u64,
    prev_time: f64,
    finished: bool,
    kind: PhantomData<K>,
}

/// Reader of `imu.sinsrec`.
pub type ImuBinReader<R = File> = BinaryReader<ImuRow, R>;
/// Reader of `gnss.sinsrec`.
pub type GnssBinReader<R = File> = BinaryReader<GnssRow, R>;
/// Reader of `log.sinsrec`.
pub type LogBinReader<R = File> = BinaryReader<LogRow, R>;

impl<K: BinaryKind> BinaryReader<K, File> {
    /// Opens `path` and checks its header.
    ///
    /// # Errors
    /// The file cannot be opened, or its header is invalid or of another kind.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, BinaryError> {
        let path = path.as_ref();
        let f = File::open(path).map_err(|source| BinaryError::Open { file: path.to_path_buf(), source })?;
        Self::from_reader(path, f)
    }
}

impl<K: BinaryKind, R: Read> BinaryReader<K, R> {
    /// Reads from `src`, naming it `file` in errors, and checks the header:
    /// magic, major version, header CRC, stream kind, record size, field list.
    ///
    /// # Errors
    /// As listed; see [`BinaryError`].
    pub fn from_reader(file: impl Into<PathBuf>, mut src: R) -> Result<Self, BinaryError> {
        let file = file.into();
        let header = header::read(&file, &mut src)?;
        if header.kind != K::KIND {
            return Err(BinaryError::WrongKind { file, expected: K::KIND, found: header.kind.code() });
        }
        if usize::from(header.record_size) != K::RECORD_SIZE {
            return Err(BinaryError::WrongRecordSize {
                file,
                kind: K::KIND,
                expected: u16::try_from(K::RECORD_SIZE).unwrap_or(u16::MAX),
                found: header.record_size,
            });
        }
        let expected = field_hash::<K>();
        if header.field_hash != expected {
            return Err(BinaryError::WrongFieldList {
                file,
                kind: K::KIND,
                expected,
                found: header.field_hash,
            });
        }
        let next_offset = u64::from(header.len);
        Ok(Self {
            src,
            file,
            header,
            buf: Vec::new(),
            n: 0,
            pos: 0,
            block_offset: next_offset,
            next_offset,
            record: 0,
            block: 0,
            prev_time: f64::NEG_INFINITY,
            finished: false,
            kind: PhantomData,
        })
    }

    /// The header.
    #[must_use]
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// The file name used in errors.
    #[must_use]
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Rows yielded so far.
    #[must_use]
    pub fn records_read(&self) -> u64 {
        self.record
    }

    fn truncated(&self, offset: u64, reason: &'static str) -> BinaryError {
        BinaryError::Truncated { file: self.file.clone(), record: self.record, offset, reason }
    }

    fn read_err(&self, offset: u64) -> impl FnOnce(std::io::Error) -> BinaryError + use<K, R> {
        let file = self.file.clone();
        move |source| BinaryError::Read { file, offset, source }
    }

    /// Reads and checks the next block. `Ok(false)` after a valid end marker.
    fn load_block(&mut self) -> Result<bool, BinaryError> {
        let at = self.next_offset;
        let mut count = [0u8; 4];
        let got = read_full(&mut self.src, &mut count).map_err(self.read_err(at))?;
        if got == 0 {
            return Err(self.truncated(at, "no end marker (the writer did not finish)"));
        }
        if got < 4 {
            return Err(self.truncated(at + got as u64, "the file ends inside a block count"));
        }
        let n = u32_at(&count, 0);
        if n == 0 {
            return self.end_marker(at);
        }
        if n > self.header.block_records {
            return Err(BinaryError::BadBlockCount {
                file: self.file.clone(),
                record: self.record,
                offset: at,
                count: n,
                max: self.header.block_records,
            });
        }
        let len = n as usize * K::RECORD_SIZE;
        self.buf.resize(len + 4, 0);
        let got = read_full(&mut self.src, &mut self.buf[..len + 4]).map_err(self.read_err(at + 4))?;
        if got < len + 4 {
            return Err(self.truncated(at + 4 + got as u64, "the file ends inside a block"));
        }
        let mut h = crc32fast::Hasher::new();
        h.update(&count);
        h.update(&self.buf[..len]);
        let computed = h.finalize();
        let stored = u32_at(&self.buf, len);
        if stored != computed {
            return Err(BinaryError::CrcMismatch {
                file: self.file.clone(),
                block: self.block,
                record: self.record,
                offset: at,
                stored,
                computed,
            });
        }
        self.n = n as usize;
        self.pos = 0;
        self.block_offset = at;
        self.next_offset = at + 4 + len as u64 + 4;
        self.block += 1;
        Ok(true)
    }

    /// Checks the end marker at `at` (its zero count already read) and that
    /// nothing follows it.
    fn end_marker(&mut self, at: u64) -> Result<bool, BinaryError> {
        let mut rest = [0u8; 12];
        let got = read_full(&mut self.src, &mut rest).map_err(self.read_err(at + 4))?;
        if got < 12 {
            return Err(self.truncated(at + 4 + got as u64, "the file ends inside the end marker"));
        }
        let mut h = crc32fast::Hasher::new();
        h.update(&0u32.to_le_bytes());
        h.update(&rest[..8]);
        let computed = h.finalize();
        let stored = u32_at(&rest, 8);
        if stored != computed {
            return Err(BinaryError::CrcMismatch {
                file: self.file.clone(),
                block: self.block,
                record: self.record,
                offset: at,
                stored,
                computed,
            });
        }
        let stated = u64_at(&rest, 0);
        if stated != self.record {
            return Err(BinaryError::CountMismatch {
                file: self.file.clone(),
                offset: at,
                stated,
                found: self.record,
            });
        }
        let mut one = [0u8; 1];
        let end = at + 16;
        if read_full(&mut self.src, &mut one).map_err(self.read_err(end))? > 0 {
            return Err(BinaryError::TrailingData { file: self.file.clone(), offset: end });
        }
        Ok(false)
    }

    fn next_row(&mut self) -> Result<Option<K>, BinaryError> {
        if self.pos == self.n && !self.load_block()? {
            return Ok(None);
        }
        let rs = K::RECORD_SIZE;
        let offset = self.block_offset + 4 + (self.pos * rs) as u64;
        let row = K::decode(&self.buf[self.pos * rs..(self.pos + 1) * rs]).map_err(|f| {
            let (file, record, offset) = (self.file.clone(), self.record, offset + f.at as u64);
            match f.kind {
                FaultKind::NotFinite => {
                    BinaryError::NotFinite { file, record, offset, field: f.field, value: f.value }
                }
                FaultKind::FlagMismatch => {
                    BinaryError::FlagMismatch { file, record, offset, field: f.field, value: f.value }
                }
            }
        })?;
        let t = row.time();
        if t <= self.prev_time {
            return Err(BinaryError::TimeNotIncreasing {
                file: self.file.clone(),
                record: self.record,
                offset,
                previous: self.prev_time,
                time: t,
            });
        }
        self.prev_time = t;
        self.pos += 1;
        self.record += 1;
        Ok(Some(row))
    }
}

impl<K: BinaryKind, R: Read> Iterator for BinaryReader<K, R> {
    type Item = Result<K, BinaryError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.finished {
            return None;
        }
        let result = self.next_row();
        if !matches!(result, Ok(Some(_))) {
            self.finished = true;
        }
        result.transpose()
    }
}

impl<K: BinaryKind, R: Read> std::iter::FusedIterator for BinaryReader<K, R> {}
