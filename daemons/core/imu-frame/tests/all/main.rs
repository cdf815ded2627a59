//! The IMU frame codec's integration tests, one binary.

mod codec;
mod splitter;
