//! The recording file formats (a public contract, see `docs/formats.md`): one
//! directory per recording, CSV files with a header line, `#` comments allowed.
//! Rows are kept in file units (degrees, deg/h); conversion to SI happens in the
//! code that consumes them.
//!
//! Readers are strict and streaming: columns are found by header name, every
//! defect is an error naming file, line and column, and a reader is an iterator
//! of `Result<Row, RecordingError>` that stops at the first error. Writers are
//! buffered and write round-trip-exact numbers.
//!
//! ```
//! use recording::{ImuReader, ImuRow, ImuWriter, RecordingError};
//!
//! # fn main() -> Result<(), RecordingError> {
//! let mut w = ImuWriter::from_writer("imu.csv", Vec::new(), &[] as &[&str])?;
//! w.write(&ImuRow { t_s: 0.0, ..ImuRow::default() })?; // first row: start time only
//! w.write(&ImuRow { t_s: 0.01, dtheta_rad: [0.0, 3.6e-9, 6.2e-9], dv_mps: [0.0, 0.0, 0.0981] })?;
//! let bytes = w.into_inner()?;
//!
//! let mut rows = Vec::new();
//! for row in ImuReader::from_reader("imu.csv", &bytes[..])? {
//!     rows.push(row?); // stops at the first error; rows before it stay valid
//! }
//! assert_eq!(rows[1].dv_mps[2], 0.0981);
//! # Ok(())
//! # }
//! ```

pub mod binary;
pub mod error;
pub mod imu_limits;
pub mod kinds;
mod lines;
pub mod reader;
pub mod recording;
pub mod records;
pub mod shortest;
pub mod table;
pub mod writer;

pub use error::RecordingError;
pub use kinds::{Implausible, RowKind, SENSOR_COLUMNS, estimates_columns};
pub use lines::MAX_LINE_BYTES;
pub use reader::{GnssReader, ImuReader, LogReader, NavReader, RowLocator, RowReader, SensorTruthReader};
pub use recording::{FileKind, Recording};
pub use records::*;
pub use table::{Column, TIME_COLUMN, TableReader};
pub use writer::{CsvWriter, GnssWriter, ImuWriter, LogWriter, NavWriter, RowWriter, SensorTruthWriter};
