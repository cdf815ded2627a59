//! Sensor streams of a recording directory in either format, behind one type,
//! so a consumer (the `sinsctl run` merge loop) takes CSV or binary alike.

use std::path::Path;

use super::convert::{BinaryRecording, FormatError};
use super::layout::BinaryKind;
use super::reader::BinaryReader;
use crate::kinds::RowKind;
use crate::reader::RowReader;
use crate::recording::Recording;
use crate::records::{GnssRow, ImuRow, LogRow};

/// The file format of a recording's sensor streams.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `imu.csv`, `gnss.csv`, `log.csv`.
    Csv,
    /// `imu.sinsrec`, `gnss.sinsrec`, `log.sinsrec`.
    Binary,
}

impl Format {
    /// The format of `dir`: binary if it holds `imu.sinsrec` (the faster one
    /// wins when both are present), else CSV (whose reader reports a missing
    /// `imu.csv`).
    #[must_use]
    pub fn detect(dir: impl AsRef<Path>) -> Self {
        if BinaryRecording::detect(dir) { Self::Binary } else { Self::Csv }
    }
}

/// A reader of one sensor stream in either format; its items carry the
/// error of either format as a [`FormatError`].
#[derive(Debug)]
pub enum SensorReader<K> {
    /// A CSV file.
    Csv(RowReader<K>),
    /// A `.sinsrec` file.
    Binary(BinaryReader<K>),
}

impl<K: RowKind + BinaryKind> SensorReader<K> {
    /// CSV header columns the reader does not know (none for binary files).
    #[must_use]
    pub fn ignored_columns(&self) -> &[String] {
        match self {
            Self::Csv(r) => r.ignored_columns(),
            Self::Binary(_) => &[],
        }
    }

    /// The file being read.
    #[must_use]
    pub fn file(&self) -> &Path {
        match self {
            Self::Csv(r) => r.file(),
            Self::Binary(r) => r.file(),
        }
    }
}

impl<K: RowKind + BinaryKind> Iterator for SensorReader<K> {
    type Item = Result<K, FormatError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self {
            Self::Csv(r) => r.next().map(|x| x.map_err(FormatError::from)),
            Self::Binary(r) => r.next().map(|x| x.map_err(FormatError::from)),
        }
    }
}

/// The sensor streams of a recording: IMU always, GNSS and log if present.
#[derive(Debug)]
pub struct SensorStreams {
    /// The format that was opened.
    pub format: Format,
    /// IMU increments.
    pub imu: SensorReader<ImuRow>,
    /// GNSS fixes, `None` if the recording has none.
    pub gnss: Option<SensorReader<GnssRow>>,
    /// Log speeds, `None` if the recording has none.
    pub log: Option<SensorReader<LogRow>>,
}

/// Opens the sensor streams of `dir` in `format` (`None`: [`Format::detect`]).
///
/// # Errors
/// The IMU file is missing, or a file cannot be opened or has a bad header.
pub fn open_sensor_streams(dir: &Path, format: Option<Format>) -> Result<SensorStreams, FormatError> {
    let format = format.unwrap_or_else(|| Format::detect(dir));
    Ok(match format {
        Format::Csv => {
            let rec = Recording::open(dir)?;
            SensorStreams {
                format,
                imu: SensorReader::Csv(rec.imu()?),
                gnss: rec.gnss()?.map(SensorReader::Csv),
                log: rec.log()?.map(SensorReader::Csv),
            }
        }
        Format::Binary => {
            let rec = BinaryRecording::open(dir)?;
            SensorStreams {
                format,
                imu: SensorReader::Binary(rec.imu()?),
                gnss: rec.gnss()?.map(SensorReader::Binary),
                log: rec.log()?.map(SensorReader::Binary),
            }
        }
    })
}
