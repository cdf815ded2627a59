//! A binary recording directory (`imu.sinsrec`, optional `gnss.sinsrec`,
//! `log.sinsrec`) and the converters between it and the CSV directory of the
//! same recording. CSV → binary → CSV gives back the CSV writer's bytes.

use std::path::{Path, PathBuf};

use super::error::BinaryError;
use super::header::{CreationInfo, StreamKind};
use super::layout::BinaryKind;
use super::reader::{BinaryReader, GnssBinReader, ImuBinReader, LogBinReader};
use super::writer::BinaryWriter;
use crate::error::RecordingError;
use crate::kinds::RowKind;
use crate::recording::{FileKind, Recording};
use crate::writer::RowWriter;

/// An error from either recording format: the CSV side or the binary side of
/// a conversion, or a [`super::SensorReader`] of either kind.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// Reading or writing a CSV file.
    #[error(transparent)]
    Csv(#[from] RecordingError),
    /// Reading or writing a binary file.
    #[error(transparent)]
    Binary(#[from] BinaryError),
    /// The output directory could not be created.
    #[error("{}: cannot create directory: {source}", dir.display())]
    CreateDir {
        /// The directory.
        dir: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

/// Records converted per stream (`None`: the stream is not in the recording).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ConvertSummary {
    /// IMU records.
    pub imu: u64,
    /// GNSS records.
    pub gnss: Option<u64>,
    /// Log records.
    pub log: Option<u64>,
}

/// An opened binary recording directory (files are opened on request).
#[derive(Debug, Clone)]
pub struct BinaryRecording {
    dir: PathBuf,
}

impl BinaryRecording {
    /// Whether `dir` holds a binary recording (an `imu.sinsrec`).
    #[must_use]
    pub fn detect(dir: impl AsRef<Path>) -> bool {
        dir.as_ref().join(StreamKind::Imu.file_name()).is_file()
    }

    /// Looks at `dir`: it must exist and hold `imu.sinsrec`.
    ///
    /// # Errors
    /// [`BinaryError::MissingFile`] naming the directory or `dir/imu.sinsrec`.
    pub fn open(dir: impl AsRef<Path>) -> Result<Self, BinaryError> {
        let dir = dir.as_ref().to_path_buf();
        if !dir.is_dir() {
            return Err(BinaryError::MissingFile { file: dir });
        }
        let imu = dir.join(StreamKind::Imu.file_name());
        if !imu.is_file() {
            return Err(BinaryError::MissingFile { file: imu });
        }
        Ok(Self { dir })
    }

    /// The directory.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Path of the file of `kind` (whether present or not).
    #[must_use]
    pub fn path(&self, kind: StreamKind) -> PathBuf {
        self.dir.join(kind.file_name())
    }

    /// Whether the file of `kind` is present.
    #[must_use]
    pub fn has(&self, kind: StreamKind) -> bool {
        self.path(kind).is_file()
    }

    /// Reader of `imu.sinsrec`.
    ///
    /// # Errors
    /// As [`BinaryReader::open`].
    pub fn imu(&self) -> Result<ImuBinReader, BinaryError> {
        ImuBinReader::open(self.path(StreamKind::Imu))
    }

    /// Reader of `gnss.sinsrec`, `None` if absent.
    ///
    /// # Errors
    /// As [`BinaryReader::open`].
    pub fn gnss(&self) -> Result<Option<GnssBinReader>, BinaryError> {
        self.optional(StreamKind::Gnss)
    }

    /// Reader of `log.sinsrec`, `None` if absent.
    ///
    /// # Errors
    /// As [`BinaryReader::open`].
    pub fn log(&self) -> Result<Option<LogBinReader>, BinaryError> {
        self.optional(StreamKind::Log)
    }

    fn optional<K: BinaryKind>(&self, kind: StreamKind) -> Result<Option<BinaryReader<K>>, BinaryError> {
        let p = self.path(kind);
        if p.is_file() { BinaryReader::open(p).map(Some) } else { Ok(None) }
    }
}

fn create_dir(dir: &Path) -> Result<(), FormatError> {
    std::fs::create_dir_all(dir).map_err(|source| FormatError::CreateDir { dir: dir.to_path_buf(), source })
}

/// Copies CSV rows into a new binary file. On a CSV error the complete blocks
/// are flushed but no end marker is written, so the output reads as truncated
/// rather than as a complete recording.
fn to_binary<K: BinaryKind>(
    rows: impl Iterator<Item = Result<K, RecordingError>>,
    out: &Path,
    info: &CreationInfo,
) -> Result<u64, FormatError> {
    let mut w = BinaryWriter::<K>::create(out, info)?;
    for row in rows {
        match row {
            Ok(r) => w.write(&r)?,
            Err(e) => {
                w.flush()?;
                return Err(e.into());
            }
        }
    }
    let n = w.records_written();
    w.finish()?;
    Ok(n)
}

/// Converts the sensor streams of the CSV recording `dir_in` (`imu.csv`,
/// and `gnss.csv`, `log.csv` if present) into `out_dir/{imu,gnss,log}.sinsrec`
/// (`out_dir` is created; it may be `dir_in`). Other files are not touched.
/// `info.source`, when `None`, is set per file to `csv <input path>`.
///
/// # Errors
/// The first CSV or binary error; files converted before it are complete.
pub fn csv_to_binary(
    dir_in: &Path,
    out_dir: &Path,
    info: &CreationInfo,
) -> Result<ConvertSummary, FormatError> {
    let rec = Recording::open(dir_in)?;
    create_dir(out_dir)?;
    let info_for = |kind: FileKind| {
        let mut i = info.clone();
        if i.source.is_none() {
            i.source = Some(format!("csv {}", rec.path(kind).display()));
        }
        i
    };
    let out = |k: StreamKind| out_dir.join(k.file_name());
    let imu = to_binary(rec.imu()?, &out(StreamKind::Imu), &info_for(FileKind::Imu))?;
    let gnss = match rec.gnss()? {
        Some(r) => Some(to_binary(r, &out(StreamKind::Gnss), &info_for(FileKind::Gnss))?),
        None => None,
    };
    let log = match rec.log()? {
        Some(r) => Some(to_binary(r, &out(StreamKind::Log), &info_for(FileKind::Log))?),
        None => None,
    };
    Ok(ConvertSummary { imu, gnss, log })
}

/// Copies binary rows into a new CSV file; on a binary error the rows before
/// it are flushed to the CSV file, then the error is returned.
fn to_csv<K: BinaryKind + RowKind>(
    rows: impl Iterator<Item = Result<K, BinaryError>>,
    out: &Path,
) -> Result<u64, FormatError> {
    let mut w = RowWriter::<K>::create(out, &[] as &[&str])?;
    let mut n = 0;
    for row in rows {
        match row {
            Ok(r) => {
                w.write(&r)?;
                n += 1;
            }
            Err(e) => {
                w.flush()?;
                return Err(e.into());
            }
        }
    }
    w.flush()?;
    Ok(n)
}

/// Converts the binary recording `dir_in` into `out_dir/{imu,gnss,log}.csv`
/// with the CSV writers (`out_dir` is created; it may be `dir_in`).
///
/// # Errors
/// The first binary or CSV error; the rows before it are in the CSV file.
pub fn binary_to_csv(dir_in: &Path, out_dir: &Path) -> Result<ConvertSummary, FormatError> {
    let rec = BinaryRecording::open(dir_in)?;
    create_dir(out_dir)?;
    let out = |k: FileKind| out_dir.join(k.file_name());
    let imu = to_csv(rec.imu()?, &out(FileKind::Imu))?;
    let gnss = match rec.gnss()? {
        Some(r) => Some(to_csv(r, &out(FileKind::Gnss))?),
        None => None,
    };
    let log = match rec.log()? {
        Some(r) => Some(to_csv(r, &out(FileKind::Log))?),
        None => None,
    };
    Ok(ConvertSummary { imu, gnss, log })
}
