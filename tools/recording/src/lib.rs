//! The recording file formats (a public contract, see `docs/formats.md`): one
//! directory per recording, CSV files with a header line, `#` comments allowed.
//! Rows are kept in file units (degrees, deg/h); conversion to SI happens in the
//! code that consumes them.
//!
//! Readers are strict and streaming: columns are found by header name, every
//! defect is an error naming file, line and column, and a reader is an iterator
//! of `Result<Row, RecordingError>` that stops at the first error. Writers are
//! buffered and write round-trip-exact numbers.

pub mod error;
pub mod kinds;
mod lines;
pub mod reader;
pub mod recording;
pub mod records;
pub mod table;
pub mod writer;

pub use error::RecordingError;
pub use kinds::{RowKind, SENSOR_COLUMNS, estimates_columns};
pub use lines::MAX_LINE_BYTES;
pub use reader::{GnssReader, ImuReader, LogReader, NavReader, RowLocator, RowReader, SensorTruthReader};
pub use recording::{FileKind, Recording};
pub use records::*;
pub use table::{Column, TIME_COLUMN, TableReader};
pub use writer::{CsvWriter, GnssWriter, ImuWriter, LogWriter, NavWriter, RowWriter, SensorTruthWriter};
