//! Strict NMEA 0183 / IEC 61162-1 sentences in and out, with the IEC 61162-450
//! UDP datagram header and tag blocks. docs/nmea.md is the user's page.
//!
//! Strict means: the `*hh` checksum is mandatory, a sentence is at most 82
//! characters with `<CR><LF>`, every byte is printable ASCII, a null field is
//! `None` (never zero), a field is checked against its layout and range, and every
//! failure is a typed [`Error`] naming the sentence and field. The talker is not
//! interpreted (`GP`, `GN`, `GL`, `GA`, `II`, `VW`, ... all read the same).
//!
//! Layers, each in its file:
//! * [`splitter`] — bytes → lines (any line end, pieces across reads or datagrams,
//!   bounded buffer);
//! * [`frame`] — a line → tag block, address, fields, checksum;
//! * [`sentence`] — the sentences read and written;
//! * [`decoder`] — all of it chained with counters per error kind;
//! * [`write`] — fixed-decimal writing; [`iec450`] — datagrams;
//! * [`gnss`] — sentences → the project's GNSS fix and log speed, with validity;
//! * [`import`] — NMEA log files (optionally time-prefixed lines) → timed measurements.

pub mod decoder;
pub mod error;
pub mod field;
pub mod frame;
pub mod gnss;
pub mod iec450;
pub mod import;
pub mod sentence;
pub mod splitter;
pub mod tag_block;
pub mod time;
pub mod write;

pub use decoder::{Counters, Decoder, LogLimiter, decode_line, decode_line_with};
pub use error::{Error, ErrorKind};
pub use frame::ReadOptions;
pub use frame::Talker;
pub use sentence::{Decimals, Decoded, Sentence};
pub use tag_block::TagBlock;
pub use time::{UtcDate, UtcTime};

/// One international knot [m/s] (1852 m per hour).
pub const KNOT_MPS: f64 = 1852.0 / 3600.0;
