//! The periodic [`Health`] report of a daemon: rates, drops, gate rejections, last error.

use std::time::{Duration, Instant};

use shared_types::messages::TextTooLong;
use shared_types::messages::{Header, Health, TIME_NONE_NS};

use crate::clock::monotonic_ns;
use crate::port::{PortError, Publisher};

/// Counts what a daemon does between reports and builds the [`Health`] message.
///
/// The daemon calls [`HealthReporter::inputs`] / [`HealthReporter::outputs`] as it
/// works and [`HealthReporter::publish`] on every loop tick (e.g. 1 Hz).
#[derive(Debug)]
pub struct HealthReporter {
    msg: Health,
    started: Instant,
    last_report: Instant,
    inputs: u64,
    outputs: u64,
}

impl HealthReporter {
    /// A reporter for daemon `name` (at most 32 bytes).
    pub fn new(name: &str) -> Result<Self, TextTooLong> {
        let mut msg = Health::new(name)?;
        msg.pid = std::process::id();
        let now = Instant::now();
        Ok(Self { msg, started: now, last_report: now, inputs: 0, outputs: 0 })
    }

    /// `n` input messages were processed.
    pub fn inputs(&mut self, n: u64) {
        self.inputs += n;
    }

    /// `n` output messages were published.
    pub fn outputs(&mut self, n: u64) {
        self.outputs += n;
    }

    /// Total input drops since start (e.g. the sum of the subscribers' `drops()`).
    pub fn set_drops(&mut self, total: u64) {
        self.msg.drops = total;
    }

    /// Total gate rejections since start.
    pub fn set_gate_rejections(&mut self, total: u64) {
        self.msg.gate_rejections = total;
    }

    /// The time of the latest input (`header.sensor_time_ns` of the report).
    pub fn set_latest_input_time(&mut self, sensor_time_ns: i64) {
        self.msg.header.sensor_time_ns = sensor_time_ns;
    }

    /// Set or clear a `Health::*` flag (`DEGRADED`, `INPUT_STALE`, `STOPPING`).
    pub fn set_flag(&mut self, mask: u32, on: bool) {
        self.msg.header.set(mask, on);
    }

    /// Record an error (code ≠ 0, text cut to 64 bytes) and log it.
    pub fn error(&mut self, code: u32, text: &str) {
        tracing::warn!(code, "{text}");
        self.msg.set_last_error(code, monotonic_ns(), text);
    }

    /// The report for a period of length `period` since the previous one: rates are
    /// counts / period (NaN for a zero period), then the counts restart.
    pub fn report(&mut self, period: Duration, uptime: Duration) -> Health {
        let secs = period.as_secs_f64();
        let rate = |n: u64| if secs > 0.0 { n as f64 / secs } else { f64::NAN };
        self.msg.input_rate_hz = rate(self.inputs);
        self.msg.output_rate_hz = rate(self.outputs);
        self.msg.uptime_ns = i64::try_from(uptime.as_nanos()).unwrap_or(i64::MAX);
        self.inputs = 0;
        self.outputs = 0;
        self.msg
    }

    /// Build the report for the time since the previous one and publish it.
    pub fn publish(&mut self, publisher: &Publisher<Health>) -> Result<Header, PortError> {
        let now = Instant::now();
        let msg = self.report(now - self.last_report, now - self.started);
        self.last_report = now;
        publisher.send(msg)
    }

    /// The last report (with the current flags and error).
    #[must_use]
    pub fn message(&self) -> &Health {
        &self.msg
    }

    /// `true` if an error was recorded.
    #[must_use]
    pub fn has_error(&self) -> bool {
        self.msg.last_error_time_ns != TIME_NONE_NS
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_are_counts_over_the_period() -> Result<(), TextTooLong> {
        let mut h = HealthReporter::new("sinsd-imu")?;
        h.inputs(250);
        h.outputs(100);
        h.set_drops(3);
        // 250 inputs in 2.5 s = 100 Hz, 100 outputs = 40 Hz (exact in binary floating point).
        let m = h.report(Duration::from_millis(2500), Duration::from_secs(10));
        assert_eq!((m.input_rate_hz, m.output_rate_hz, m.drops), (100.0, 40.0, 3));
        assert_eq!(m.uptime_ns, 10_000_000_000);
        assert_eq!(m.pid, std::process::id());
        let m = h.report(Duration::from_secs(1), Duration::from_secs(11));
        assert_eq!(m.input_rate_hz, 0.0, "counts restart after a report");
        assert!(h.report(Duration::ZERO, Duration::ZERO).input_rate_hz.is_nan());
        assert!(!h.has_error());
        h.error(7, "imu stale");
        assert!(h.has_error());
        assert_eq!(h.message().last_error_text(), Ok("imu stale"));
        Ok(())
    }
}
