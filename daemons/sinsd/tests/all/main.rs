//! The sinsd integration tests, one binary (one link instead of one per file).
//! Most start the daemon binaries as processes (`CARGO_BIN_EXE_*`), each test with
//! its own iceoryx2 prefix, so they run in parallel without sharing a service.

mod advisor_worker;
mod config_errors;
mod faults;
mod imu_fault_events;
mod imu_frame_source;
mod nmea_daemon;
mod nmea_out_roundtrip;
mod nmea_out_serial;
mod nmea_sources;
