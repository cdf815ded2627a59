//! `Health`: a daemon's periodic self-report.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::header::{Header, TIME_NONE_NS};
use super::layout::message_layout;
use super::text::{self, TextNotUtf8, TextTooLong};

/// Capacity of [`Health::daemon_name`] in bytes.
pub const DAEMON_NAME_LEN: usize = 32;
/// Capacity of [`Health::last_error_text`] in bytes.
pub const ERROR_TEXT_LEN: usize = 64;

/// One daemon's health, published periodically (e.g. 1 Hz) on one shared
/// service by all daemons; `daemon_name` tells them apart. `header.sensor_time_ns`
/// is the daemon's latest input time (`TIME_NONE_NS` before any input);
/// `header.flags` carries the `Health::*` bits.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.Health.v1"))]
#[repr(C)]
pub struct Health {
    /// Common header.
    pub header: Header,
    /// Time since the daemon started. `[ns]` `[@clock monotonic]` `[@invalid < 0]`
    pub uptime_ns: i64,
    /// Input messages per second over the last report period. `[Hz]`
    /// `[@invalid NaN = unknown / no input port]`
    pub input_rate_hz: f64,
    /// Output messages per second over the last report period. `[Hz]`
    /// `[@invalid NaN = unknown / no output port]`
    pub output_rate_hz: f64,
    /// Input messages lost since start (sequence gaps and overflows). `[count]`
    /// `[@invalid none]`
    pub drops: u64,
    /// Measurements rejected by an innovation or plausibility gate since start.
    /// `[count]` `[@invalid none]`
    pub gate_rejections: u64,
    /// When the last error happened. `[ns]` `[@clock monotonic]`
    /// `[@invalid TIME_NONE_NS = no error yet]`
    pub last_error_time_ns: i64,
    /// Code of the last error, daemon-specific; 0 = no error. `[code]` `[@invalid none]`
    pub last_error_code: u32,
    /// Process id of the daemon. `[pid]` `[@invalid 0]`
    pub pid: u32,
    /// Daemon name, UTF-8, NUL-padded (see [`Health::daemon_name`]). `[text]`
    /// `[@invalid empty]`
    pub daemon_name: [u8; DAEMON_NAME_LEN],
    /// Short text of the last error, UTF-8, NUL-padded, cut at a character boundary
    /// (see [`Health::last_error_text`]). `[text]` `[@invalid empty = no error]`
    pub last_error_text: [u8; ERROR_TEXT_LEN],
}

message_layout!(Health, size = 184, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    uptime_ns: i64 = "i64" @ 32,
    input_rate_hz: f64 = "f64" @ 40,
    output_rate_hz: f64 = "f64" @ 48,
    drops: u64 = "u64" @ 56,
    gate_rejections: u64 = "u64" @ 64,
    last_error_time_ns: i64 = "i64" @ 72,
    last_error_code: u32 = "u32" @ 80,
    pid: u32 = "u32" @ 84,
    daemon_name: [u8; DAEMON_NAME_LEN] = "u8[32]" @ 88,
    last_error_text: [u8; ERROR_TEXT_LEN] = "u8[64]" @ 120,
});

impl Health {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.Health.v1";

    /// `header.flags`: the daemon runs but with reduced function (an input is
    /// stale, a measurement type is missing).
    pub const DEGRADED: u32 = 1 << 0;
    /// `header.flags`: an input has not delivered within its expected period.
    pub const INPUT_STALE: u32 = 1 << 1;
    /// `header.flags`: the daemon is shutting down; this is its last report.
    pub const STOPPING: u32 = 1 << 2;

    /// A report for daemon `name` with nothing measured yet.
    pub fn new(name: &str) -> Result<Self, TextTooLong> {
        let mut h = Self::default();
        h.set_daemon_name(name)?;
        Ok(h)
    }

    /// The daemon name.
    pub fn daemon_name(&self) -> Result<&str, TextNotUtf8> {
        text::read(&self.daemon_name, "daemon_name")
    }

    /// Set the daemon name; refuses names longer than [`DAEMON_NAME_LEN`] bytes.
    pub fn set_daemon_name(&mut self, name: &str) -> Result<(), TextTooLong> {
        text::write_exact(&mut self.daemon_name, name, "daemon_name")
    }

    /// The text of the last error (empty if none).
    pub fn last_error_text(&self) -> Result<&str, TextNotUtf8> {
        text::read(&self.last_error_text, "last_error_text")
    }

    /// Record an error: its code, time and text, cut to [`ERROR_TEXT_LEN`] bytes
    /// at a character boundary. Returns `true` if the text was cut.
    pub fn set_last_error(&mut self, code: u32, time_ns: i64, message: &str) -> bool {
        self.last_error_code = code;
        self.last_error_time_ns = time_ns;
        text::write_truncated(&mut self.last_error_text, message)
    }
}

impl Default for Health {
    /// Empty name, rates unknown, no error.
    fn default() -> Self {
        Self {
            header: Header { sensor_time_ns: TIME_NONE_NS, ..Header::default() },
            uptime_ns: 0,
            input_rate_hz: f64::NAN,
            output_rate_hz: f64::NAN,
            drops: 0,
            gate_rejections: 0,
            last_error_time_ns: TIME_NONE_NS,
            last_error_code: 0,
            pid: 0,
            daemon_name: [0; DAEMON_NAME_LEN],
            last_error_text: [0; ERROR_TEXT_LEN],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn name_and_error_text() {
        let mut h = Health::new("sinsd-integrator").expect("16 bytes fit in 32");
        assert_eq!(h.daemon_name(), Ok("sinsd-integrator"));
        assert!(Health::new(&"x".repeat(DAEMON_NAME_LEN + 1)).is_err());
        let long = "e".repeat(100);
        assert!(h.set_last_error(7, 123, &long));
        assert_eq!(h.last_error_text().map(str::len), Ok(ERROR_TEXT_LEN));
        assert!(!h.set_last_error(8, 124, "imu stale"));
        assert_eq!(h.last_error_text(), Ok("imu stale"));
        assert_eq!((h.last_error_code, h.last_error_time_ns), (8, 124));
    }
}
