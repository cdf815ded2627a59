//! The sinsd binary IMU frame (the contract is docs/imu-frame.md).
//!
//! One frame carries one IMU output interval: a sequence counter, the sensor time
//! of the end of the interval, the angle and velocity increments as IEEE-754 f64
//! and status bits, protected by a CRC-32. Fixed little-endian layout, 76 bytes.
//!
//! * [`Frame`], [`encode`] / [`decode`]: one frame to and from its bytes;
//! * [`Splitter`]: a byte stream (serial, TCP) or datagrams (UDP) cut into frames,
//!   resynchronising after garbage, partial frames and CRC failures, counting every
//!   error per [`ErrorKind`];
//! * [`SequenceTracker`]: lost frames (gaps), repeats and restarts of the counter,
//!   with the u32 wrap-around.

mod error;
mod layout;
mod sequence;
mod splitter;

pub use error::{ErrorKind, FrameError};
pub use layout::{
    CRC_OFFSET, FRAME_LEN, Frame, HEADER_LEN, SYNC, Status, TEMPERATURE_ABSENT, VERSION, decode, encode,
    encode_into,
};
pub use sequence::{SeqEvent, SequenceCounters, SequenceTracker};
pub use splitter::{Counters, Splitter};
