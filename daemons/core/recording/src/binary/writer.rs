//! Block writer: records are collected in a block buffer and each full block
//! goes out in one `write_all` with its count and CRC-32. Rows the reader
//! would reject are refused here, so a written file always reads back.

use std::fs::File;
use std::io::Write;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use super::error::BinaryError;
use super::header::{self, CreationInfo, DEFAULT_BLOCK_RECORDS, MAX_BLOCK_RECORDS};
use super::layout::{BinaryKind, FaultKind, field_hash};
use crate::records::{GnssRow, ImuRow, LogRow};

/// Writer of one stream to a `.sinsrec` file.
///
/// Call [`BinaryWriter::finish`] at the end: it writes the last (partial)
/// block and the end marker. A writer dropped without `finish` (or a process
/// killed) leaves the complete blocks on disk, which a reader yields before
/// reporting [`BinaryError::Truncated`]; [`BinaryWriter::flush`] closes the
/// current block early, so a recorder bounds what a crash can lose.
#[derive(Debug)]
pub struct BinaryWriter<K, W: Write = File> {
    out: W,
    file: PathBuf,
    /// The open block: 4-byte count then the records (CRC added on close).
    block: Vec<u8>,
    in_block: u32,
    block_records: u32,
    written: u64,
    prev_time: f64,
    kind: PhantomData<K>,
}

/// Writer of `imu.sinsrec`.
pub type ImuBinWriter<W = File> = BinaryWriter<ImuRow, W>;
/// Writer of `gnss.sinsrec`.
pub type GnssBinWriter<W = File> = BinaryWriter<GnssRow, W>;
/// Writer of `log.sinsrec`.
pub type LogBinWriter<W = File> = BinaryWriter<LogRow, W>;

impl<K: BinaryKind> BinaryWriter<K, File> {
    /// Creates (truncates) `path` and writes the header; blocks of
    /// [`DEFAULT_BLOCK_RECORDS`] records.
    ///
    /// # Errors
    /// The file cannot be created, or writing the header fails.
    pub fn create(path: impl AsRef<Path>, info: &CreationInfo) -> Result<Self, BinaryError> {
        let path = path.as_ref();
        let f =
            File::create(path).map_err(|source| BinaryError::Open { file: path.to_path_buf(), source })?;
        Self::from_writer(path, f, info, DEFAULT_BLOCK_RECORDS)
    }
}

impl<K: BinaryKind, W: Write> BinaryWriter<K, W> {
    /// Writes to `out`, naming it `file` in errors, with blocks of
    /// `block_records` records (clamped to 1..=[`MAX_BLOCK_RECORDS`]).
    ///
    /// # Errors
    /// The creation info does not fit the header, or writing fails.
    pub fn from_writer(
        file: impl Into<PathBuf>,
        mut out: W,
        info: &CreationInfo,
        block_records: u32,
    ) -> Result<Self, BinaryError> {
        let file = file.into();
        let block_records = block_records.clamp(1, MAX_BLOCK_RECORDS);
        let record_size = u16::try_from(K::RECORD_SIZE).unwrap_or(u16::MAX);
        let h = header::encode(&file, K::KIND, record_size, field_hash::<K>(), block_records, info)?;
        out.write_all(&h).map_err(|source| BinaryError::Write { file: file.clone(), source })?;
        let mut block = Vec::with_capacity(8 + block_records as usize * K::RECORD_SIZE);
        block.extend_from_slice(&0u32.to_le_bytes());
        Ok(Self {
            out,
            file,
            block,
            in_block: 0,
            block_records,
            written: 0,
            prev_time: f64::NEG_INFINITY,
            kind: PhantomData,
        })
    }

    /// Writes one row.
    ///
    /// # Errors
    /// [`BinaryError::BadValue`] for NaN/inf in a required field, ±inf in an
    /// optional one, or a time not after the previous row's (nothing is
    /// written then); [`BinaryError::Write`] when writing a full block fails.
    pub fn write(&mut self, row: &K) -> Result<(), BinaryError> {
        let start = self.block.len();
        self.block.resize(start + K::RECORD_SIZE, 0);
        row.encode(&mut self.block[start..]);
        // The reader's own check, on the bytes that will be stored.
        let refused = match K::decode(&self.block[start..]) {
            Err(f) => Some((
                f.field,
                f.value,
                match f.kind {
                    FaultKind::NotFinite => "not finite",
                    FaultKind::FlagMismatch => "presence flag disagrees",
                },
            )),
            Ok(_) if row.time() <= self.prev_time => {
                Some(("t_s", row.time(), "time not after the previous row's"))
            }
            Ok(_) => None,
        };
        if let Some((field, value, reason)) = refused {
            self.block.truncate(start);
            return Err(BinaryError::BadValue {
                file: self.file.clone(),
                record: self.written,
                field,
                value,
                reason,
            });
        }
        self.prev_time = row.time();
        self.written += 1;
        self.in_block += 1;
        if self.in_block == self.block_records {
            self.close_block()?;
        }
        Ok(())
    }

    /// Rows accepted so far.
    #[must_use]
    pub fn records_written(&self) -> u64 {
        self.written
    }

    /// The file name used in errors.
    #[must_use]
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The underlying writer, e.g. to `sync_data()` a `File` after
    /// [`BinaryWriter::flush`] when rows must survive a power loss too.
    #[must_use]
    pub fn get_ref(&self) -> &W {
        &self.out
    }

    /// Closes the current block (if it holds records) and flushes `W`: after
    /// it, every row written so far is readable even if the process dies
    /// (it is in the OS; `flush` does not `fsync`).
    ///
    /// # Errors
    /// Writing fails.
    pub fn flush(&mut self) -> Result<(), BinaryError> {
        self.close_block()?;
        self.out.flush().map_err(|source| BinaryError::Write { file: self.file.clone(), source })
    }

    /// Writes the last block and the end marker, flushes, and returns `W`.
    ///
    /// # Errors
    /// Writing fails.
    pub fn finish(mut self) -> Result<W, BinaryError> {
        self.close_block()?;
        let mut end = [0u8; 16];
        end[4..12].copy_from_slice(&self.written.to_le_bytes());
        let crc = crc32fast::hash(&end[..12]);
        end[12..].copy_from_slice(&crc.to_le_bytes());
        let file = self.file;
        let werr = |source| BinaryError::Write { file: file.clone(), source };
        self.out.write_all(&end).map_err(werr)?;
        self.out.flush().map_err(werr)?;
        Ok(self.out)
    }

    /// Writes the open block (count, records, CRC) in one `write_all`.
    fn close_block(&mut self) -> Result<(), BinaryError> {
        if self.in_block == 0 {
            return Ok(());
        }
        self.block[..4].copy_from_slice(&self.in_block.to_le_bytes());
        let crc = crc32fast::hash(&self.block);
        self.block.extend_from_slice(&crc.to_le_bytes());
        let result = self.out.write_all(&self.block);
        self.block.truncate(4);
        self.in_block = 0;
        result.map_err(|source| BinaryError::Write { file: self.file.clone(), source })
    }
}
