//! The recording file formats (a public contract, see `docs/formats.md`): one
//! directory per recording, CSV files with a header line, `#` comments allowed.
//! Rows are kept in file units (degrees, deg/h); conversion to SI happens in the
//! code that consumes them.

pub mod records;

pub use records::*;
