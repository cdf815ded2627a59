//! A recording directory: which of the contract's files it holds, and readers
//! for them. `imu.csv` is required; every other file is optional.

use std::path::{Path, PathBuf};

use crate::error::RecordingError;
use crate::reader::{GnssReader, ImuReader, LogReader, NavReader, SensorTruthReader};
use crate::table::TableReader;

/// The files of the contract (docs/formats.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FileKind {
    /// `imu.csv` — angle and velocity increments (required).
    Imu,
    /// `gnss.csv` — GNSS position and velocity.
    Gnss,
    /// `log.csv` — water-speed log.
    Log,
    /// `truth.csv` — true navigation state (simulations).
    Truth,
    /// `truth_sensors.csv` — true sensor errors and current (simulations).
    SensorTruth,
    /// `nav.csv` — navigation output of a run.
    Nav,
    /// `estimates.csv` — sensor-error estimates output by a run.
    Estimates,
}

impl FileKind {
    /// Every kind, in contract order.
    pub const ALL: [Self; 7] =
        [Self::Imu, Self::Gnss, Self::Log, Self::Truth, Self::SensorTruth, Self::Nav, Self::Estimates];

    /// The file name inside a recording directory.
    #[must_use]
    pub const fn file_name(self) -> &'static str {
        match self {
            Self::Imu => "imu.csv",
            Self::Gnss => "gnss.csv",
            Self::Log => "log.csv",
            Self::Truth => "truth.csv",
            Self::SensorTruth => "truth_sensors.csv",
            Self::Nav => "nav.csv",
            Self::Estimates => "estimates.csv",
        }
    }
}

/// An opened recording directory (files are only opened when a reader is asked for).
#[derive(Debug, Clone)]
pub struct Recording {
    dir: PathBuf,
    present: Vec<FileKind>,
}

impl Recording {
    /// Looks at `dir`: it must exist and hold `imu.csv`.
    ///
    /// # Errors
    /// [`RecordingError::MissingFile`] naming the directory or `dir/imu.csv`.
    pub fn open(dir: impl AsRef<Path>) -> Result<Self, RecordingError> {
        let dir = dir.as_ref().to_path_buf();
        if !dir.is_dir() {
            return Err(RecordingError::MissingFile { file: dir });
        }
        let present: Vec<FileKind> =
            FileKind::ALL.into_iter().filter(|k| dir.join(k.file_name()).is_file()).collect();
        if !present.contains(&FileKind::Imu) {
            return Err(RecordingError::MissingFile { file: dir.join(FileKind::Imu.file_name()) });
        }
        Ok(Self { dir, present })
    }

    /// The directory.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The files found when the recording was opened, in contract order.
    #[must_use]
    pub fn present(&self) -> &[FileKind] {
        &self.present
    }

    /// Whether the file of `kind` was found.
    #[must_use]
    pub fn has(&self, kind: FileKind) -> bool {
        self.present.contains(&kind)
    }

    /// Path of the file of `kind` (whether present or not).
    #[must_use]
    pub fn path(&self, kind: FileKind) -> PathBuf {
        self.dir.join(kind.file_name())
    }

    /// Reader of `imu.csv`.
    ///
    /// # Errors
    /// As [`crate::RowReader::open`].
    pub fn imu(&self) -> Result<ImuReader, RecordingError> {
        ImuReader::open(self.path(FileKind::Imu))
    }

    /// Reader of `gnss.csv`, `None` if absent.
    ///
    /// # Errors
    /// As [`crate::RowReader::open`].
    pub fn gnss(&self) -> Result<Option<GnssReader>, RecordingError> {
        self.optional(FileKind::Gnss, GnssReader::open)
    }

    /// Reader of `log.csv`, `None` if absent.
    ///
    /// # Errors
    /// As [`crate::RowReader::open`].
    pub fn log(&self) -> Result<Option<LogReader>, RecordingError> {
        self.optional(FileKind::Log, LogReader::open)
    }

    /// Reader of `truth.csv`, `None` if absent.
    ///
    /// # Errors
    /// As [`crate::RowReader::open`].
    pub fn truth(&self) -> Result<Option<NavReader>, RecordingError> {
        self.optional(FileKind::Truth, NavReader::open)
    }

    /// Reader of `truth_sensors.csv`, `None` if absent.
    ///
    /// # Errors
    /// As [`crate::RowReader::open`].
    pub fn sensor_truth(&self) -> Result<Option<SensorTruthReader>, RecordingError> {
        self.optional(FileKind::SensorTruth, SensorTruthReader::open)
    }

    /// Typed reader of `nav.csv` (extra columns skipped), `None` if absent.
    ///
    /// # Errors
    /// As [`crate::RowReader::open`].
    pub fn nav(&self) -> Result<Option<NavReader>, RecordingError> {
        self.optional(FileKind::Nav, NavReader::open)
    }

    /// Table reader of any file of the recording (all columns by name), `None`
    /// if absent; `required` columns (and `t_s`) must be present and filled.
    ///
    /// # Errors
    /// As [`TableReader::open`].
    pub fn table(&self, kind: FileKind, required: &[&str]) -> Result<Option<TableReader>, RecordingError> {
        self.optional(kind, |p| TableReader::open(p, required))
    }

    fn optional<T>(
        &self,
        kind: FileKind,
        open: impl FnOnce(PathBuf) -> Result<T, RecordingError>,
    ) -> Result<Option<T>, RecordingError> {
        let path = self.path(kind);
        // Checked now rather than trusting `present`: the directory may have
        // changed since `open`.
        if path.is_file() { open(path).map(Some) } else { Ok(None) }
    }
}
