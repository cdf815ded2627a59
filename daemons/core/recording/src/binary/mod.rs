//! The project's binary recording format (`.sinsrec`, spec in
//! `docs/formats.md`, section "Binary recording"): one file per stream
//! (`imu.sinsrec`, `gnss.sinsrec`, `log.sinsrec`) in a recording directory,
//! like the CSV files, so `sinsctl run`'s merge by time stays the same three
//! independent time-ordered streams; fixed-size little-endian records in
//! CRC-32-checked blocks after a versioned header.
//!
//! Readers yield the same row structs as the CSV readers ([`crate::ImuRow`],
//! …) and stop at the first error, which names the file, the 0-based record
//! index and the byte offset.
//!
//! ```
//! use recording::ImuRow;
//! use recording::binary::{CreationInfo, ImuBinReader, ImuBinWriter, BinaryError};
//!
//! # fn main() -> Result<(), BinaryError> {
//! let mut w = ImuBinWriter::from_writer("imu.sinsrec", Vec::new(), &CreationInfo::default(), 4096)?;
//! w.write(&ImuRow { t_s: 0.0, ..ImuRow::default() })?;
//! w.write(&ImuRow { t_s: 0.01, dtheta_rad: [0.0, 3.6e-9, 6.2e-9], dv_mps: [0.0, 0.0, 0.0981] })?;
//! let bytes = w.finish()?; // writes the last block and the end marker
//!
//! let rows: Vec<ImuRow> = ImuBinReader::from_reader("imu.sinsrec", &bytes[..])?.collect::<Result<_, _>>()?;
//! assert_eq!(rows[1].dv_mps[2], 0.0981);
//! # Ok(())
//! # }
//! ```

pub mod convert;
pub mod error;
pub mod header;
pub mod layout;
pub mod reader;
pub mod source;
pub mod writer;

pub use convert::{BinaryRecording, ConvertSummary, FormatError, binary_to_csv, csv_to_binary};
pub use error::BinaryError;
pub use header::{CreationInfo, Header, StreamKind, VERSION_MAJOR, VERSION_MINOR};
pub use layout::{BinaryKind, field_hash};
pub use reader::{BinaryReader, GnssBinReader, ImuBinReader, LogBinReader};
pub use source::{Format, SensorReader, SensorStreams, open_sensor_streams};
pub use writer::{BinaryWriter, GnssBinWriter, ImuBinWriter, LogBinWriter};
